// rigsense._body: bindings of include/rigsense/body/ (the Python face is python/rigsense/body.py).
// Sequences cross as numpy arrays: joints (T, J, 3) float64 metres with NaN for joints that are not
// tracked, states (T, J) uint8 (0 not tracked, 1 inferred, 2 tracked), timestamps (T,) seconds.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>

#include "body_people_bindings.hpp"
#include "body_pose_bindings.hpp"
#include "module_common.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "rigsense/body/body.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::body;
using geometry::RigidTransformd;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using StatesArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

JointSet joint_set_of(const py::object& value) {
  if (py::isinstance<JointSet>(value)) return value.cast<JointSet>();
  require(py::isinstance<py::str>(value), "joint_set",
          "must be a str ('kinect_v1', 'kinect_v2', 'upper_body', 'azure_kinect')");
  return joint_set_from_name(value.cast<std::string>());
}

/// (T, J, 3) joints (+ optional (T, J) states, (T,) timestamps) -> skeletons. NaN rows are not tracked.
std::vector<Skeleton> frames_from(const Array& joints, JointSet set, const std::optional<Array>& timestamps_s,
                                  const std::optional<StatesArray>& states, const char* argument = "joints") {
  const int n = joint_count(set);
  require(joints.ndim() == 3 && joints.shape(2) == 3, argument, "must be a (T, J, 3) array, got ",
          joints.ndim(), " dimensions");
  require(joints.shape(1) == n, argument, "has ", joints.shape(1), " joints per frame but ",
          joint_set_name(set), " has ", n);
  const py::ssize_t frames = joints.shape(0);
  if (timestamps_s) {
    require(timestamps_s->ndim() == 1 && timestamps_s->shape(0) == frames, "timestamps_s",
            "must be (T,) with T = ", frames);
  }
  if (states) {
    require(states->ndim() == 2 && states->shape(0) == frames && states->shape(1) == n, "states",
            "must be (T, J) matching joints");
  }
  std::vector<Skeleton> out;
  out.reserve(std::size_t(frames));
  const double* data = joints.data();
  for (py::ssize_t t = 0; t < frames; ++t) {
    Skeleton s(set, timestamps_s ? timestamps_s->at(t) : double(t), 0);
    for (int j = 0; j < n; ++j) {
      const double* p = data + (t * n + j) * 3;
      const Eigen::Vector3d position(p[0], p[1], p[2]);
      if (!position.allFinite()) continue;
      TrackingState state = TrackingState::tracked;
      if (states) {
        const std::uint8_t code = states->at(t, j);
        require(code <= 2, "states", "must be 0, 1 or 2, got ", int(code));
        state = TrackingState(code);
      }
      if (state != TrackingState::not_tracked) s.set(j, position, state, 1.0);
    }
    out.push_back(std::move(s));
  }
  return out;
}

Skeleton skeleton_from(const Array& joints, JointSet set, double timestamp_s,
                       const std::optional<StatesArray>& states, const char* argument = "joints") {
  require(joints.ndim() == 2 && joints.shape(1) == 3, argument, "must be a (J, 3) array");
  Array batch = Array(std::vector<py::ssize_t>{1, joints.shape(0), 3}, joints.data());
  std::optional<StatesArray> batch_states;
  if (states) {
    require(states->ndim() == 1, "states", "must be (J,)");
    batch_states = StatesArray(std::vector<py::ssize_t>{1, states->shape(0)}, states->data());
  }
  Array t(std::vector<py::ssize_t>{1});
  t.mutable_at(0) = timestamp_s;
  return frames_from(batch, set, t, batch_states, argument).front();
}

py::dict sequence_to_dict(const SkeletonSequence& sequence) {
  const int n = joint_count(sequence.joint_set);
  const auto frames = py::ssize_t(sequence.frames.size());
  Array joints(std::vector<py::ssize_t>{frames, n, 3});
  StatesArray states(std::vector<py::ssize_t>{frames, n});
  Array timestamps(std::vector<py::ssize_t>{frames});
  py::array_t<std::int64_t> body_ids(std::vector<py::ssize_t>{frames});
  for (py::ssize_t t = 0; t < frames; ++t) {
    const Skeleton& s = sequence.frames[std::size_t(t)];
    timestamps.mutable_at(t) = s.timestamp_s;
    body_ids.mutable_at(t) = s.body_id;
    for (int j = 0; j < n; ++j) {
      const bool usable = s.usable(j);
      states.mutable_at(t, j) = usable ? std::uint8_t(s.states[std::size_t(j)]) : 0;
      for (int k = 0; k < 3; ++k) joints.mutable_at(t, j, k) = usable ? s.positions_m(j, k) : std::nan("");
    }
  }
  py::dict out;
  out["joint_set"] = joint_set_name(sequence.joint_set);
  out["joints"] = joints;
  out["states"] = states;
  out["timestamps_s"] = timestamps;
  out["body_ids"] = body_ids;
  out["frame_numbers"] =
      py::array_t<std::int64_t>(py::ssize_t(sequence.frame_numbers.size()), sequence.frame_numbers.data());
  out["duplicate_rows_dropped"] = sequence.duplicate_rows_dropped;
  out["out_of_order_rows_dropped"] = sequence.out_of_order_rows_dropped;
  out["non_finite_joints"] = sequence.non_finite_joints;
  out["truncated_last_line"] = sequence.truncated_last_line;
  return out;
}

Array positions_of(const Skeleton& s) {
  Array out(std::vector<py::ssize_t>{s.size(), 3});
  for (int j = 0; j < s.size(); ++j) {
    for (int k = 0; k < 3; ++k) out.mutable_at(j, k) = s.usable(j) ? s.positions_m(j, k) : std::nan("");
  }
  return out;
}

RigidTransformd transform_of(const py::handle& object, const char* argument) {
  if (py::isinstance<RigidTransformd>(object)) return object.cast<RigidTransformd>();
  const auto matrix = Array::ensure(object);
  require(bool(matrix) && matrix.ndim() == 2 && matrix.shape(0) == 4 && matrix.shape(1) == 4, argument,
          "every entry must be a RigidTransform or a 4x4 matrix");
  try {
    return RigidTransformd::from_matrix(
        Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(matrix.data()));
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
}

template <typename Options>
py::class_<Options> options_class(py::module_& m, const char* name, const char* doc) {
  py::class_<Options> cls(m, name, doc);
  cls.def(py::init([](const py::kwargs& kwargs) {
       auto options = std::make_unique<Options>();
       py::object self = py::cast(options.get(), py::return_value_policy::reference);
       set_options(self, kwargs);
       options->check();
       return options;
     }))
      .def("check", &Options::check, "Raises ValueError naming the first bad field.");
  return cls;
}

py::dict fused_to_dict(const FusedSkeleton& f) {
  py::dict out;
  out["joints"] = positions_of(f.skeleton);
  StatesArray states(f.skeleton.size());
  Array confidence(f.skeleton.size());
  for (int j = 0; j < f.skeleton.size(); ++j) {
    states.mutable_at(j) = f.skeleton.usable(j) ? std::uint8_t(f.skeleton.states[std::size_t(j)]) : 0;
    confidence.mutable_at(j) = f.skeleton.confidence(j);
  }
  out["states"] = states;
  out["confidence"] = confidence;
  out["used_sensors"] = py::array_t<std::uint32_t>(py::ssize_t(f.used_sensors.size()), f.used_sensors.data());
  out["rejected_sensors"] =
      py::array_t<std::uint32_t>(py::ssize_t(f.rejected_sensors.size()), f.rejected_sensors.data());
  out["source_body_ids"] = f.source_body_ids;
  out["substituted_joints"] = f.substituted_joints;
  out["rejected_joints"] = f.rejected_joints;
  out["timestamp_s"] = f.skeleton.timestamp_s;
  return out;
}

std::vector<RigidTransformd> transforms_of(const py::sequence& world_from_sensor) {
  std::vector<RigidTransformd> out;
  for (const py::object item : world_from_sensor) out.push_back(transform_of(item, "world_from_sensor"));
  return out;
}

void register_body(py::module_& m) {
  py::enum_<JointSet>(m, "JointSet")
      .value("kinect_v1", JointSet::kinect_v1)
      .value("kinect_v2", JointSet::kinect_v2)
      .value("upper_body", JointSet::upper_body)
      .value("azure_kinect", JointSet::azure_kinect);
  py::enum_<TrackingState>(m, "TrackingState")
      .value("not_tracked", TrackingState::not_tracked)
      .value("inferred", TrackingState::inferred)
      .value("tracked", TrackingState::tracked);

  m.def(
      "joint_names",
      [](const py::object& set) {
        const JointSet s = joint_set_of(set);
        std::vector<std::string> names;
        for (int j = 0; j < joint_count(s); ++j) names.push_back(joint_name(s, j));
        return names;
      },
      py::arg("joint_set"), "The SDK names of the set's joints, in its order.");
  m.def(
      "convert_joints",
      [](const Array& joints, const py::object& from_set, const py::object& to_set) {
        const JointSet from = joint_set_of(from_set), to = joint_set_of(to_set);
        const bool single = joints.ndim() == 2;
        const Array batch =
            single ? Array(std::vector<py::ssize_t>{1, joints.shape(0), joints.shape(1)}, joints.data())
                   : joints;
        const auto frames = frames_from(batch, from, std::nullopt, std::nullopt);
        const int n = joint_count(to);
        Array out(std::vector<py::ssize_t>{py::ssize_t(frames.size()), n, 3});
        for (std::size_t t = 0; t < frames.size(); ++t) {
          const Skeleton c = convert(frames[t], to);
          for (int j = 0; j < n; ++j) {
            for (int k = 0; k < 3; ++k)
              out.mutable_at(py::ssize_t(t), j, k) = c.usable(j) ? c.positions_m(j, k) : std::nan("");
          }
        }
        if (single) return Array(out.attr("reshape")(n, 3));
        return out;
      },
      py::arg("joints"), py::arg("from_set"), py::arg("to_set"),
      "Joints (T, J, 3) or (J, 3) of one set in another set's order (missing joints NaN; v2 Neck from v1 "
      "ShoulderCenter, thumbs and hand tips from the hands).");

  m.def(
      "load_utkinect",
      [](const std::string& path, double frame_rate_hz) {
        UtkinectOptions options;
        options.frame_rate_hz = frame_rate_hz;
        return sequence_to_dict(load_utkinect(path, options));
      },
      py::arg("path"), py::arg("frame_rate_hz") = 30.0, R"doc(
Reads a UTKinect-Action3D joints file (Kinect v1 order, metres).

Rows repeating the previous frame number are dropped (the first is kept; the dataset page: several
skeletons recorded of the same person); rows going backwards are dropped and counted.

Returns
-------
dict with joints (T, 20, 3), states (T, 20), timestamps_s (T,) = frame_no / frame_rate_hz,
frame_numbers (T,), duplicate_rows_dropped, out_of_order_rows_dropped, non_finite_joints.
Raises rigsense.FileError for a missing or empty file or a malformed row (naming the line).
)doc");
  m.def(
      "read_trajectory_log",
      [](const std::string& path) { return sequence_to_dict(read_trajectory_log(path)); }, py::arg("path"),
      "Reads a trajectory log (docs/body.md); a cut-off last line is dropped and flagged "
      "(truncated_last_line). Same dict as load_utkinect plus body_ids.");
  py::class_<TrajectoryLogWriter>(m, "TrajectoryLogWriter", R"doc(
Writes the trajectory log incrementally: one flushed line per skeleton.

Columns: timestamp_s (seconds, the caller's clock; the runner writes UTC Unix time), body_id,
then x, y, z (metres, world frame) and state for every joint of the set (empty when not tracked).
)doc")
      .def(py::init([](const std::string& path, const py::object& set) {
             return std::make_unique<TrajectoryLogWriter>(path, joint_set_of(set));
           }),
           py::arg("path"), py::arg("joint_set") = "kinect_v2")
      .def(
          "write",
          [](TrajectoryLogWriter& w, const Array& joints, double timestamp_s,
             std::optional<StatesArray> states, int body_id) {
            require(std::isfinite(timestamp_s), "timestamp_s", "must be finite, got ", timestamp_s);
            Skeleton s = skeleton_from(joints, w.joint_set(), timestamp_s, states);
            s.body_id = body_id;
            return w.write(s);
          },
          py::arg("joints"), py::arg("timestamp_s"), py::arg("states") = py::none(), py::arg("body_id") = 0,
          "Appends (J, 3) joints; returns False (and counts it) when the clock went backwards.")
      .def_property_readonly("lines_written", &TrajectoryLogWriter::lines_written)
      .def_property_readonly("out_of_order_dropped", &TrajectoryLogWriter::out_of_order_dropped);

  // --- features ---------------------------------------------------------------------------------
  m.def(
      "arm_angles",
      [](const Array& joints, const py::object& set) {
        const JointSet s = joint_set_of(set);
        const bool single = joints.ndim() == 2;
        const Array batch =
            single ? Array(std::vector<py::ssize_t>{1, joints.shape(0), joints.shape(1)}, joints.data())
                   : joints;
        const auto frames = frames_from(batch, s, std::nullopt, std::nullopt);
        Array out(std::vector<py::ssize_t>{py::ssize_t(frames.size()), 4});
        for (std::size_t t = 0; t < frames.size(); ++t) {
          const auto a = arm_angles_deg(frames[t]);
          for (int k = 0; k < 4; ++k) out.mutable_at(py::ssize_t(t), k) = a[std::size_t(k)];
        }
        if (single) return Array(out.attr("reshape")(4));
        return out;
      },
      py::arg("joints"), py::arg("joint_set") = "kinect_v1", R"doc(
getArmAngle (F2): [left_elevation, left_azimuth, right_elevation, right_azimuth] in degrees.

Upper arm u = elbow - shoulder in the body frame: elevation = asin(u·up/|u|) (-90 down, +90 up),
azimuth = atan2(u·outward, u·forward) (0 forward, +90 out to the side). NaN where joints are missing.
joints (T, J, 3) -> (T, 4), or (J, 3) -> (4,).
)doc");
  m.def(
      "relative_positions",
      [](const Array& joints, const py::object& set) -> py::object {
        const auto s = skeleton_from(joints, joint_set_of(set), 0, std::nullopt);
        const auto r = relative_positions(s);
        if (!r) return py::none();
        return py::cast(*r);
      },
      py::arg("joints"), py::arg("joint_set") = "kinect_v1",
      "Report 001's feature: p_i - p_j (i < j) in the body frame over the shoulder width, (J(J-1)/2, 3); "
      "None without both shoulders.");
  m.def(
      "body_centre",
      [](const Array& joints, const py::object& set) {
        const auto frames = frames_from(joints, joint_set_of(set), std::nullopt, std::nullopt);
        Array out(std::vector<py::ssize_t>{py::ssize_t(frames.size()), 3});
        for (std::size_t t = 0; t < frames.size(); ++t) {
          const auto c = body_centre(frames[t]);
          for (int k = 0; k < 3; ++k) out.mutable_at(py::ssize_t(t), k) = c ? (*c)[k] : std::nan("");
        }
        return out;
      },
      py::arg("joints"), py::arg("joint_set") = "kinect_v1",
      "getBody (F3): mean of the usable torso joints per frame, (T, 3); NaN where none.");

  // --- waving -------------------------------------------------------------------------------------
  options_class<WaveOptions>(m, "WaveOptions", "Options of the waving detector (docs/body.md).")
      .def_readwrite("amplitude_m", &WaveOptions::amplitude_m)
      .def_readwrite("min_legs", &WaveOptions::min_legs)
      .def_readwrite("max_leg_s", &WaveOptions::max_leg_s)
      .def_readwrite("raised_margin_m", &WaveOptions::raised_margin_m)
      .def_readwrite("up", &WaveOptions::up)
      .def_readwrite("min_leg_s", &WaveOptions::min_leg_s)
      .def_readwrite("forearm_amplitude_m", &WaveOptions::forearm_amplitude_m)
      .def_readwrite("forearm_raised_margin_m", &WaveOptions::forearm_raised_margin_m)
      .def_readwrite("elbow_margin_m", &WaveOptions::elbow_margin_m)
      .def_readwrite("max_depth_ratio", &WaveOptions::max_depth_ratio)
      .def_readwrite("max_cross_ratio", &WaveOptions::max_cross_ratio)
      .def_readwrite("clap_distance_m", &WaveOptions::clap_distance_m)
      .def_readwrite("vertical_strokes", &WaveOptions::vertical_strokes)
      .def_static("zigzag_only", &WaveOptions::zigzag_only,
                  "The original detector (the zig-zag alone, every gate off): docs/body.md's 'old' column.");
  m.def(
      "detect_waving",
      [](const Array& joints, const Array& timestamps_s, const py::object& set, const WaveOptions& options) {
        const auto frames = frames_from(joints, joint_set_of(set), timestamps_s, std::nullopt);
        WaveResult result;
        {
          py::gil_scoped_release release;
          result = detect_waving(frames, options);
        }
        py::dict out;
        py::array_t<bool> waving(py::ssize_t(result.waving.size()));
        for (std::size_t i = 0; i < result.waving.size(); ++i)
          waving.mutable_at(py::ssize_t(i)) = result.waving[i] != 0;
        out["waving"] = waving;
        out["frames_without_hands"] = result.frames_without_hands;
        out["out_of_order_frames"] = result.out_of_order_frames;
        out["waves"] = result.waves;
        return out;
      },
      py::arg("joints"), py::arg("timestamps_s"), py::arg("joint_set") = "kinect_v1",
      py::arg("options") = WaveOptions{},
      "Whole-sequence waving (wave.hpp); dict with waving (T,) bool and counts.");
  py::class_<WaveDetector>(m, "WaveDetector",
                           "Causal waving detector for a live stream (identifyTrajectory, F20).")
      .def(py::init([](const py::object& set, const WaveOptions& options) {
             (void)joint_set_of(set);
             return std::make_unique<WaveDetector>(options);
           }),
           py::arg("joint_set") = "kinect_v1", py::arg("options") = WaveOptions{})
      .def(
          "push",
          [](WaveDetector& d, const Array& joints, double timestamp_s, const py::object& set) {
            require(std::isfinite(timestamp_s), "timestamp_s", "must be finite, got ", timestamp_s);
            return d.push(skeleton_from(joints, joint_set_of(set), timestamp_s, std::nullopt));
          },
          py::arg("joints"), py::arg("timestamp_s"), py::arg("joint_set") = "kinect_v1",
          "Feeds (J, 3) joints; returns whether a hand waves now.")
      .def_property_readonly("waving", &WaveDetector::waving)
      .def_property_readonly("out_of_order_frames", &WaveDetector::out_of_order_frames)
      .def("reset", &WaveDetector::reset);

  // --- posture --------------------------------------------------------------------------------------
  options_class<PostureOptions>(m, "PostureOptions",
                                "Options of the sitting/standing classifier (docs/body.md).")
      .def_readwrite("sitting_below", &PostureOptions::sitting_below)
      .def_readwrite("standing_above", &PostureOptions::standing_above)
      .def_readwrite("head_ratio_mid", &PostureOptions::head_ratio_mid)
      .def_readwrite("head_ratio_scale", &PostureOptions::head_ratio_scale)
      .def_readwrite("knee_mid_deg", &PostureOptions::knee_mid_deg)
      .def_readwrite("knee_scale_deg", &PostureOptions::knee_scale_deg)
      .def_readwrite("hip_mid_deg", &PostureOptions::hip_mid_deg)
      .def_readwrite("hip_scale_deg", &PostureOptions::hip_scale_deg)
      .def_readwrite("head_height_mid_m", &PostureOptions::head_height_mid_m)
      .def_readwrite("head_height_scale_m", &PostureOptions::head_height_scale_m)
      .def_readwrite("up", &PostureOptions::up)
      .def_property(
          "floor_y",
          [](const PostureOptions& o) -> py::object {
            if (!o.floor) return py::none();
            return py::cast(o.floor->offset_m);
          },
          [](PostureOptions& o, const py::object& value) {
            if (value.is_none()) {
              o.floor.reset();
            } else {
              o.floor = FloorPlane::at_height(value.cast<double>(), o.up);
            }
          },
          "The floor's coordinate along `up` (None: fitted to the feet).");
  m.def(
      "classify_postures",
      [](const Array& joints, const Array& timestamps_s, const py::object& set,
         const PostureOptions& options) {
        const auto frames = frames_from(joints, joint_set_of(set), timestamps_s, std::nullopt);
        PostureResult result;
        {
          py::gil_scoped_release release;
          result = classify_postures(frames, options);
        }
        py::dict out;
        py::array_t<std::int8_t> codes(py::ssize_t(result.postures.size()));
        for (std::size_t i = 0; i < result.postures.size(); ++i)
          codes.mutable_at(py::ssize_t(i)) = std::int8_t(result.postures[i]);
        out["codes"] = codes;
        out["scores"] = py::array_t<double>(py::ssize_t(result.scores.size()), result.scores.data());
        out["floor_normal"] = result.floor ? py::cast(result.floor->normal) : py::none();
        out["floor_offset_m"] = result.floor ? py::cast(result.floor->offset_m) : py::none();
        out["stature_m"] = result.stature_m ? py::cast(*result.stature_m) : py::none();
        out["frames_without_cues"] = result.frames_without_cues;
        out["out_of_order_frames"] = result.out_of_order_frames;
        return out;
      },
      py::arg("joints"), py::arg("timestamps_s"), py::arg("joint_set") = "kinect_v1",
      py::arg("options") = PostureOptions{},
      "Whole-sequence posture (posture.hpp): codes 0 unknown, 1 sitting, 2 standing, the scores, the floor "
      "used.");
  m.def(
      "fit_floor",
      [](const Array& joints, const py::object& set) -> py::object {
        const auto fit = fit_floor(frames_from(joints, joint_set_of(set), std::nullopt, std::nullopt));
        if (!fit.success) return py::none();
        return py::make_tuple(fit.plane.normal, fit.plane.offset_m, fit.rms_m, fit.inliers);
      },
      py::arg("joints"), py::arg("joint_set") = "kinect_v1",
      "Floor plane from the feet: (normal, offset_m, rms_m, inliers) with height = normal·p - offset_m; None "
      "with too few feet.");
  py::class_<PostureClassifier>(m, "PostureClassifier", "Streaming sitting/standing with hysteresis.")
      .def(py::init([](const py::object& set, const PostureOptions& options) {
             (void)joint_set_of(set);
             return std::make_unique<PostureClassifier>(options);
           }),
           py::arg("joint_set") = "kinect_v1", py::arg("options") = PostureOptions{})
      .def(
          "push",
          [](PostureClassifier& c, const Array& joints, double timestamp_s, const py::object& set) {
            require(std::isfinite(timestamp_s), "timestamp_s", "must be finite, got ", timestamp_s);
            return std::string(
                posture_name(c.push(skeleton_from(joints, joint_set_of(set), timestamp_s, std::nullopt))));
          },
          py::arg("joints"), py::arg("timestamp_s"), py::arg("joint_set") = "kinect_v1",
          "Feeds (J, 3) joints; returns 'sitting', 'standing' or 'unknown'.")
      .def_property_readonly(
          "posture", [](const PostureClassifier& c) { return std::string(posture_name(c.posture())); })
      .def_property_readonly("out_of_order_frames", &PostureClassifier::out_of_order_frames);

  // --- fusion ---------------------------------------------------------------------------------------
  options_class<FusionOptions>(m, "FusionOptions", "Options of the skeleton fusion (fusion.hpp).")
      .def_readwrite("tracked_weight", &FusionOptions::tracked_weight)
      .def_readwrite("inferred_weight", &FusionOptions::inferred_weight)
      .def_readwrite("disagreement_m", &FusionOptions::disagreement_m)
      .def_readwrite("association_max_distance_m", &FusionOptions::association_max_distance_m)
      .def_readwrite("max_time_offset_s", &FusionOptions::max_time_offset_s)
      .def_readwrite("max_interpolation_gap_s", &FusionOptions::max_interpolation_gap_s);
  m.def(
      "fuse_instant",
      [](const py::list& bodies_per_sensor, const py::list& states_per_sensor,
         const py::sequence& world_from_sensor, const py::object& set, const FusionOptions& options) {
        const JointSet s = joint_set_of(set);
        const SkeletonFuser fuser(transforms_of(world_from_sensor), options);
        require(py::len(bodies_per_sensor) == std::size_t(fuser.sensor_count()), "bodies",
                "needs one entry per sensor");
        std::vector<std::vector<Skeleton>> bodies;
        for (std::size_t k = 0; k < py::len(bodies_per_sensor); ++k) {
          const Array joints = Array::ensure(bodies_per_sensor[k]);
          require(bool(joints), "bodies", "entries must be (B, J, 3) arrays");
          std::optional<StatesArray> states;
          if (!states_per_sensor[k].is_none()) states = StatesArray::ensure(states_per_sensor[k]);
          auto frames = frames_from(joints, s, std::nullopt, states, "bodies");
          for (std::size_t b = 0; b < frames.size(); ++b)
            frames[b].body_id = int(b), frames[b].timestamp_s = 0;
          bodies.push_back(std::move(frames));
        }
        py::list out;
        for (const FusedSkeleton& f : fuser.fuse(bodies, s)) out.append(fused_to_dict(f));
        return out;
      },
      py::arg("bodies"), py::arg("states"), py::arg("world_from_sensor"), py::arg("joint_set"),
      py::arg("options") = FusionOptions{}, "One instant (use rigsense.body.fuse).");
  m.def(
      "fuse_streams",
      [](const py::list& streams, const py::sequence& world_from_sensor, const Array& times_s,
         const py::object& set, const FusionOptions& options) {
        const JointSet s = joint_set_of(set);
        const SkeletonFuser fuser(transforms_of(world_from_sensor), options);
        require(py::len(streams) == std::size_t(fuser.sensor_count()), "streams",
                "needs one entry per sensor");
        require(times_s.ndim() == 1, "times_s", "must be (N,)");
        std::vector<SkeletonStream> sensor_streams(py::len(streams));
        py::list dropped;
        for (std::size_t k = 0; k < py::len(streams); ++k) {
          const py::dict stream = streams[k].cast<py::dict>();
          require(stream.contains("joints") && stream.contains("timestamps_s"), "streams",
                  "entries need 'joints' (T, J, 3) and 'timestamps_s' (T,)");
          std::optional<StatesArray> states;
          if (stream.contains("states") && !stream["states"].is_none())
            states = StatesArray::ensure(stream["states"]);
          const auto frames = frames_from(Array::ensure(stream["joints"]), s,
                                          Array::ensure(stream["timestamps_s"]), states, "streams");
          for (const Skeleton& f : frames) sensor_streams[k].push(SensorFrame{f.timestamp_s, {f}});
          dropped.append(sensor_streams[k].out_of_order_dropped());
        }
        const std::vector<double> times(times_s.data(), times_s.data() + times_s.shape(0));
        std::vector<std::vector<FusedSkeleton>> fused;
        {
          py::gil_scoped_release release;
          fused = fuser.fuse_streams(sensor_streams, times, s);
        }
        const int n = joint_count(s);
        const auto count = py::ssize_t(times.size());
        Array joints(std::vector<py::ssize_t>{count, n, 3});
        py::array_t<std::uint32_t> used(std::vector<py::ssize_t>{count, n}),
            rejected(std::vector<py::ssize_t>{count, n});
        py::array_t<std::int32_t> persons(count);
        for (py::ssize_t t = 0; t < count; ++t) {
          const auto& instant = fused[std::size_t(t)];
          persons.mutable_at(t) = std::int32_t(instant.size());
          for (int j = 0; j < n; ++j) {
            const bool have = !instant.empty() && instant[0].skeleton.usable(j);
            for (int k = 0; k < 3; ++k)
              joints.mutable_at(t, j, k) = have ? instant[0].skeleton.positions_m(j, k) : std::nan("");
            used.mutable_at(t, j) = instant.empty() ? 0 : instant[0].used_sensors[std::size_t(j)];
            rejected.mutable_at(t, j) = instant.empty() ? 0 : instant[0].rejected_sensors[std::size_t(j)];
          }
        }
        py::dict out;
        out["joints"] = joints;
        out["used_sensors"] = used;
        out["rejected_sensors"] = rejected;
        out["persons"] = persons;
        out["out_of_order_dropped"] = dropped;
        return out;
      },
      py::arg("streams"), py::arg("world_from_sensor"), py::arg("times_s"), py::arg("joint_set"),
      py::arg("options") = FusionOptions{}, "Streams of one body each (use rigsense.body.fuse_streams).");

  // --- zones and time ------------------------------------------------------------------------------
  py::class_<ZoneMap>(m, "ZoneMap", "Named floor regions (polygons on the floor's (u, v) = (x, z) for y up).")
      .def(py::init<const Eigen::Vector3d&>(), py::arg("up") = Eigen::Vector3d::UnitY())
      .def(
          "add",
          [](ZoneMap& map, const std::string& name,
             const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>& polygon) {
            Zone zone{name, {}};
            for (Eigen::Index i = 0; i < polygon.rows(); ++i)
              zone.polygon_uv_m.push_back(polygon.row(i).transpose());
            map.add(zone);
          },
          py::arg("name"), py::arg("polygon"), "Adds a zone: (N, 2) vertices in floor coordinates (metres).")
      .def_static("split_between", &ZoneMap::split_between, py::arg("name_a"), py::arg("sensor_a"),
                  py::arg("name_b"), py::arg("sensor_b"), py::arg("up") = Eigen::Vector3d::UnitY(),
                  py::arg("extent_m") = 100.0,
                  "The thesis's split at the midpoint between two sensor positions (world frame).")
      .def(
          "zone_names",
          [](const ZoneMap& map, const Eigen::Ref<const Positions>& points, const std::string& outside) {
            std::vector<std::string> out;
            for (Eigen::Index i = 0; i < points.rows(); ++i)
              out.push_back(map.zone_name(points.row(i).transpose(), outside));
            return out;
          },
          py::arg("points"), py::arg("outside") = "outside", "Zone name of each (N, 3) world point.")
      .def_property_readonly("names", [](const ZoneMap& map) {
        std::vector<std::string> names;
        for (const Zone& z : map.zones()) names.push_back(z.name);
        return names;
      });
  py::class_<TimeAccounting>(m, "TimeAccounting", R"doc(
Time per category with the thesis's gap rule: the interval to the next frame goes to the category of
its first frame unless it exceeds max_gap_s (2 s). Clocks going backwards: the frame is skipped and
counted.
)doc")
      .def(py::init([](double max_gap_s) {
             TimeAccountingOptions options;
             options.max_gap_s = max_gap_s;
             return std::make_unique<TimeAccounting>(options);
           }),
           py::arg("max_gap_s") = 2.0)
      .def("add", &TimeAccounting::add, py::arg("timestamp_s"), py::arg("category"))
      .def_property_readonly("seconds", &TimeAccounting::seconds)
      .def_property_readonly("fractions", &TimeAccounting::fractions)
      .def_property_readonly("total_s", &TimeAccounting::total_s)
      .def_property_readonly("frames", &TimeAccounting::frames)
      .def_property_readonly("gaps_dropped", &TimeAccounting::gaps_dropped)
      .def_property_readonly("dropped_s", &TimeAccounting::dropped_s)
      .def_property_readonly("out_of_order_frames", &TimeAccounting::out_of_order_frames);
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_body, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.body compiled kernels (use rigsense.body)";
  rigsense::python::register_body(m);
  rigsense::python::pose_bindings::register_pose(m);
  rigsense::python::people_bindings::register_people(m);
}
