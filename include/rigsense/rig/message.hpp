#pragma once
// What goes over ZeroMQ: a two-part message [topic, JSON payload]. The payload carries the
// data's time (the clock frames were matched on), the seed's vector layout for the topic, and the
// state flag (1 valid, 0 invalid: the seed publishes invalid data too, so readers never block).
// The JSONL log holds the same payload, one per line.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace rigsense::rig {

struct Message {
  std::string topic;           ///< "/sensoryInterpretation/getArmAngle:o", "/rigsense/node/n1/skeleton"
  std::string function;        ///< "getArmAngle", or the node result's kind ("skeleton", "faces")
  double timestamp_s = 0;      ///< when the data was captured (session clock on replay, wall clock live)
  std::vector<double> vector;  ///< the seed's layout for this topic (angles in degrees where it says so)
  int state = 0;               ///< 1: valid, 0: no valid data (sensor out, nothing detected)
  std::string text;            ///< recognizeSpeech's words; empty otherwise
  std::string source;          ///< who produced it: "runner", "fuser", or the node id
  std::int64_t sequence = 0;   ///< per-topic counter from the publisher
  double published_s = 0;      ///< wall clock at publication
  double latency_s = std::numeric_limits<double>::quiet_NaN();  ///< frame-in to publish, when known
  std::string note;  ///< why the state is 0 ("kinect0 reconnecting", "no kernel yet"), what a module adds to
                     ///< a result ("probability 0.93"), or empty
};

/// One-line JSON (no newline).
std::string to_json(const Message& message);
/// Parses a payload; throws InvalidArgument("payload: ...") naming what is missing.
Message message_from_json(const std::string& payload);

}  // namespace rigsense::rig
