// Runner::Impl, private to src/rig: the runner's state and the declarations of its parts. Each
// part is defined in its own file (the comments below name them); runner.cpp holds the public
// Runner and the start-up.
#pragma once

#include <atomic>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "people_stage.hpp"
#include "rigsense/body/skeleton_io.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/clock_offset.hpp"
#include "rigsense/rig/latency_histogram.hpp"
#include "rigsense/rig/module.hpp"
#include "rigsense/rig/primitive_evaluation.hpp"
#include "rigsense/rig/recorder.hpp"
#include "rigsense/rig/runner.hpp"
#include "rigsense/rig/subscriber.hpp"
#include "rigsense/world/session.hpp"

namespace rigsense::rig {

/// Fuse mode: what the fuser knows of one node.
struct NodeState {
  NodeEndpoints endpoints;
  ClockOffsetEstimator clock;
  int failed_probes = 0;
  std::optional<Message> skeleton, faces, people;
  std::int64_t bad_messages = 0;     ///< results the fuser could not read (reported in status)
  std::int64_t future_messages = 0;  ///< results stamped too far ahead, refused (status)
  std::int64_t past_messages = 0;    ///< results stamped too far back, refused (status)
  double refused_said_at_s = -1e300;
  std::string last_bad_message;
  double last_arrival_wall_s = 0;
  std::int64_t messages = 0;
  bool live = false;
};

struct Runner::Impl {
  RunnerConfig config;
  RunnerMode mode = RunnerMode::run;  ///< config.mode, parsed once
  geometry::Rig rig;
  std::vector<SourceConfig> sources;
  std::vector<std::unique_ptr<SourceWorker>> workers;
  std::vector<SourceState> last_states;
  /// Faults each source has reported so far, and when they were last said (at most once a second
  /// per source, so a sender spraying garbage does not flood the event log).
  std::vector<std::int64_t> faults_said;
  std::vector<double> faults_said_at_s;
  std::mutex wake_mutex;
  std::condition_variable wake;
  std::atomic<std::uint64_t> wake_count{0};
  std::unique_ptr<StreamMatcher> matcher;
  std::vector<std::unique_ptr<Module>> modules;
  /// A source is read flat out (ModuleContext::sources_flat_out): set at start.
  bool sources_flat_out = true;
  world::WorldState world;     ///< report 001 §2's V1-V29: the modules write it, the primitives read it
  EntrySources entry_sources;  ///< per world entry: its sensors and why it is invalid
  std::map<std::string, double> thresholds;
  mutable std::mutex thresholds_mutex;
  std::unique_ptr<Publisher> publisher;
  std::unique_ptr<ControlServer> control;
  std::unique_ptr<Recorder> recorder;
  std::int64_t recording_lost_said = 0;  ///< frames failed + dropped already said in an event
  double recording_said_at_s = -1e300;
  std::ofstream trajectory, events_log;
  std::ofstream dream_log;    ///< "primitive_layout": "dream": DREAM's sensoryInterpretationLogger lines
  double logs_flushed_s = 0;  ///< monotonic; a SIGKILL loses at most a second of the CSV logs
  /// people.csv: every tracked person's joints per frame set (body::TrajectoryLogWriter, upper body,
  /// body_id = the person's id), for per-person posture, zones and time (rigsense.rig.write_report).
  std::unique_ptr<body::TrajectoryLogWriter> people_log;
  double people_logged_at_s = -1e300;
  std::atomic<bool> paused{false}, shutdown_requested{false}, started{false}, finished{false};
  double start_wall_s = 0, start_monotonic_s = 0;
  std::int64_t sets_since_detection = 1 << 30;

  // Shared with the control thread (status) under status_mutex.
  mutable std::mutex status_mutex;
  std::int64_t frame_sets = 0, detection_sets = 0;
  LatencyHistogram latencies_ms;  ///< the whole run's, in constant memory
  std::vector<double> recent_latencies_ms;
  /// Per module: its time per frame set (what bounds the rig; status.json "module_ms").
  struct ModuleCost {
    std::int64_t calls = 0;
    double total_ms = 0;
    std::vector<double> recent_ms;  ///< the last 1000, for the median and p95
    void add(double ms) {
      ++calls;
      total_ms += ms;
      if (recent_ms.size() == 1000) recent_ms.erase(recent_ms.begin());
      recent_ms.push_back(ms);
    }
  };
  std::map<std::string, ModuleCost> module_costs;
  std::map<std::string, std::int64_t> processed;  ///< frames per stream that reached a published set
  std::map<std::string, std::pair<double, double>> processed_span;  ///< first/last publish wall time
  std::vector<std::string> events;
  std::map<std::string, std::string> module_status;
  std::vector<NodeState> nodes;  ///< fuse mode
  std::vector<std::string> last_fused_nodes;
  std::thread probe_thread;
  std::atomic<bool> stop_probes{false};
  std::unique_ptr<Subscriber> node_subscriber;
  double last_fused_time_s = -1e300;
  std::optional<PeopleStage> people_stage;                 ///< fuse mode: people across the nodes
  std::map<std::string, std::string> fused_people_status;  ///< its status, under status_mutex
  std::vector<std::string> pending_events;  ///< said under status_mutex, logged after it is released
  std::string publish_endpoint, control_endpoint;
  std::vector<std::string> session_issues;  ///< what the replayed folders' readers skipped
  /// The preview stream (preview.hpp): when it is next due (monotonic) and what it has cost the
  /// pipeline thread (status.json "preview"; its fields under status_mutex).
  std::map<std::string, double> preview_due_s;  ///< by sensor id, and the scene's topic
  struct PreviewCost {
    std::int64_t scenes = 0, images = 0, bytes = 0;
    double encode_ms = 0, scene_ms = 0;
  } preview_cost;

  double node_clock() const { return wall_time_s() + config.simulated_clock_offset_s; }

  /// A node result stamped more than kMaxFutureS ahead of the fuser's clock (a node clock that
  /// jumped, a forged message) is refused and counted: kept, it would be "the newest" for an hour
  /// and hold back every other node's results (fuse_tolerance_s from the newest). One stamped
  /// further back than the node timeout (or kMinPastS) is refused too: it would replace the node's
  /// current result with one the fuser leaves out as stale, so a node whose clock stepped back
  /// would look live and never be fused. A stamp that is not finite is refused as either. Called
  /// under status_mutex; said in an event at most once a second per node.
  static constexpr double kMaxFutureS = 2.0;
  static constexpr double kMinPastS = 2.0;

  // runner.cpp: set-up: sources, outputs and modules at start; what both loops do each turn
  void event(const std::string& text);
  /// A previous run's outputs are not replaced (a second run into one folder once deleted the
  /// first's primitives.jsonl): they move to output/previous/<UTC time>/, and the move is said in
  /// an event; overwrite_output replaces them instead. A restarted node keeps working as before.
  /// Returns where they went ("" when there was nothing to keep).
  std::string keep_a_previous_run() const;
  /// The streams a session holds for one sensor. A replay source declares exactly these to the
  /// matcher: a declared stream that never delivers would hold every frame set for max_wait_s
  /// (it did: 100 ms of latency per set at recorded speed, 2 s flat out).
  static std::vector<std::string> recorded_streams(const world::Session& session,
                                                   const std::string& sensor_id);
  void prepare_sources();
  void start();
  bool duration_reached();
  void report_status_every_second(const std::function<void(const std::string&)>& on_status,
                                  double& next_status);
  void note_why_stopped(const std::atomic<bool>& stop);

  // runner_pipeline.cpp: run and node modes: sources -> matcher -> modules, source health
  /// A recording that loses frames says so at once (at most once a second), not at exit.
  void watch_recorder(bool at_exit = false);
  /// What the recording lost, in words ("" when it holds every frame and was finalised).
  std::string recording_problem() const;
  void watch_sources();
  bool sensor_healthy(const std::string& id, std::string& why) const;
  /// What the modules see of the config and the world, with `thresholds` as they are now.
  ModuleContext module_context(std::map<std::string, double>& thresholds_now);
  void process(const FrameSet& set);
  bool all_sources_done() const;
  void run_sources(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status);

  // runner_publish.cpp: what goes out: primitives, people, node results, preview, trajectory logs
  void record_latency(double latency_ms);
  PublishedPrimitiveArguments primitive_arguments();
  /// One message per primitive from one world snapshot: the result's vector, state 1 only when it
  /// succeeded, is fresh, and every sensor behind its inputs is healthy.
  Message message_for(const EvaluatedPrimitive& p, double timestamp_s, const std::string& topic,
                      const std::string& source);
  /// /rigsense/people:o (beyond the 25 primitives): everyone tracked (V30), [N, then per person
  /// id, is_child (0/1), head x, y, z, shoulder centre x, y, z, unseen_s], metres, world frame;
  /// unseen_s is 0 for a person seen now, else how long ago a sensor last saw it (a hidden child,
  /// kept where it was last seen).
  Message people_message(const world::WorldSnapshot& snapshot, double timestamp_s, const std::string& source);
  void publish_primitives(double timestamp_s, double frame_in_wall_s, const std::string& source);
  /// The live view's thumbnails and scene, each sensor's and the scene's at most preview.fps times
  /// a second of wall time (a flat-out replay does not encode more), on this thread: the frames
  /// are the set's own, and the cost shows in status.json beside the modules'. Each has its own
  /// due time because a set need not hold every sensor (an audio-led set holds no image).
  void publish_preview_if_due(const FrameSet& set);
  void write_trajectory(const world::WorldSnapshot& snapshot, double timestamp_s);
  /// trajectory.csv and dream_log.csv at least once a second: a SIGKILL loses at most that.
  void flush_logs_if_due();
  void publish_node_results(const FrameSet& set);

  // runner_fuse.cpp: fuse mode: node results over ZeroMQ, clocks, one world
  void start_fuser();
  void run_fuser(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_status);
  /// A node's newest result on people: its people message (this version's nodes), else its
  /// skeleton message (one person, an older node).
  static const Message* node_result(const NodeState& n);
  /// The bodies a node's result holds, as views of sensor `sensor` in the world frame.
  void add_node_views(NodeState& n, const Message& result, double local_s, int sensor,
                      std::vector<body::BodyView>& views);
  /// Merges a node's faces into `faces_vector` ([N, x, y, z, ...]): one face per person, so a face
  /// within 0.25 m of one already listed is the same face.
  static void merge_node_faces(const NodeState& n, std::vector<double>& faces_vector);
  bool stamp_refused(NodeState& n, const Message& m);
  void fuse_tick();

  // runner_status.cpp: control commands and status
  std::string handle(const std::string& request);
  std::string status_json() const;
  std::string status_line() const;
};

}  // namespace rigsense::rig
