#pragma once
// The runner's output: a ZeroMQ PUB socket (one topic per primitive) and the JSONL log of every
// message published. The log line is written before the send, so a slow or absent subscriber
// (ZeroMQ drops at its high-water mark rather than block the publisher) never costs a log line;
// the log is flushed every `flush_every` lines, once its oldest unflushed line is `flush_every_s`
// old (flush_if_due(), which the runner calls every turn of its loop: a SIGKILL loses at most a
// second of the log), and on close().
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rigsense/rig/endpoint.hpp"
#include "rigsense/rig/message.hpp"

namespace rigsense::rig {

struct PublisherOptions {
  EndpointOptions bind{"tcp://127.0.0.1:5560"};
  int send_high_water_mark = 10000;  ///< messages queued per subscriber before ZeroMQ drops for it
  std::string jsonl_log;             ///< path of the log ("" = no log)
  int flush_every = 200;             ///< log lines between flushes
  double flush_every_s = 1.0;        ///< a line waits at most this long to be flushed
  void check() const;
};

class Publisher {
 public:
  /// Binds (throws InvalidArgument for a refused address, FileError for an unwritable log).
  explicit Publisher(PublisherOptions options);
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// Stamps sequence and published_s, logs, sends. Never blocks on subscribers.
  void publish(Message message);
  /// A preview message (preview.hpp): [topic, header] and, with `image`, a third part of raw bytes.
  /// Not logged and not counted in published(): the log is the primitives' record, and a
  /// thumbnail in it would multiply its size. Never blocks on subscribers either.
  void publish_preview(const std::string& topic, const std::string& header,
                       const std::vector<unsigned char>* image = nullptr);
  void flush();
  /// Flushes when the oldest unflushed line is flush_every_s old.
  void flush_if_due();
  void close();

  std::int64_t published() const { return published_; }
  const std::map<std::string, std::int64_t>& per_topic() const { return per_topic_; }
  /// The endpoint actually bound (resolves "tcp://127.0.0.1:*").
  const std::string& endpoint() const { return endpoint_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PublisherOptions options_;
  std::string endpoint_;
  std::int64_t published_ = 0;
  std::map<std::string, std::int64_t> per_topic_;
};

}  // namespace rigsense::rig
