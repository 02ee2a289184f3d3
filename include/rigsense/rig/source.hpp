#pragma once
// Every sensor behind one interface (issue 11): OpenCV VideoCapture, Kinect v1 (libfreenect),
// OpenNI2, session replay and a synthetic source. A SourceWorker (source_worker.hpp) owns one on
// its own thread; the source itself need not be thread-safe.
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rigsense/rig/frame.hpp"

namespace rigsense::rig {

/// A device that cannot be opened or has gone away ("device not found", "stream ended early").
/// The worker reports it in status and retries with backoff; it is not a configuration error.
class SourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ReadStatus {
  frames,   ///< `frames` holds one or more new frames
  timeout,  ///< nothing new within the source's wait; call again
  ended,    ///< a file or a session ran out: no more frames, ever
  failed,   ///< the device went away; `message` says why (the worker reconnects)
};

struct ReadResult {
  ReadStatus status = ReadStatus::timeout;
  std::vector<Frame> frames;
  std::string message;
  /// Input the source received and could not use, counted by kind ("malformed", "out_of_order",
  /// "partial", "lost_messages"), with the latest one's description: the worker adds them up in its
  /// stats and the runner reports them (events, status, summary).
  std::map<std::string, std::int64_t> faults;
  std::string fault_note;

  static ReadResult failure(std::string why) {
    ReadResult r;
    r.status = ReadStatus::failed;
    r.message = std::move(why);
    return r;
  }
};

class Source {
 public:
  virtual ~Source() = default;
  /// The sensor id in the rig file.
  virtual const std::string& id() const = 0;
  /// "video", "freenect", "openni2", "replay", "synthetic", "tracker".
  virtual std::string kind() const = 0;
  /// Opens the device; throws SourceError (naming the device) when it is not there.
  virtual void open() = 0;
  /// Blocks for at most a short wait (~100 ms) so the worker can notice a stop request.
  virtual ReadResult read() = 0;
  virtual void close() = 0;
};

}  // namespace rigsense::rig
