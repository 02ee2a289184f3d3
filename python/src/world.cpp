// rigsense._world: bindings of include/rigsense/world/ (world state, primitives F1-F25) and of the
// session format (include/rigsense/world/session*.hpp).
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "module_common.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "rigsense/core/printable_text.hpp"
#include "rigsense/world/primitives.hpp"
#include "rigsense/world/session.hpp"
#include "rigsense/world/session_writer.hpp"
#include "rigsense/world/state.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::world;
using Vec3 = Eigen::Vector3d;
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using JointsArray = Eigen::Matrix<double, kJointCount, 3, Eigen::RowMajor>;

/// A path as Python's os functions take it: the filesystem encoding with surrogateescape
/// (os.fsdecode), so a file name that is not UTF-8 still names its file instead of raising.
py::str filesystem_text(const std::string& path) {
  PyObject* text = PyUnicode_DecodeFSDefaultAndSize(path.data(), Py_ssize_t(path.size()));
  if (!text) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(text);
}
constexpr double kPi = 3.14159265358979323846;

Skeleton skeleton_from(const Eigen::Ref<const Points>& joints, bool tracked, const char* argument) {
  require(joints.rows() == kJointCount, argument, "must be (10, 3): the joints in report 001 order, got (",
          joints.rows(), ", 3)");
  // A tracked skeleton may miss joints (NaN rows: not tracked, as the runner's own skeletons do), but
  // has one joint at least, and nothing infinite or half-known.
  int known = 0;
  for (int j = 0; j < kJointCount && tracked; ++j) {
    const bool finite = joints.row(j).allFinite(), missing = joints.row(j).array().isNaN().all();
    require(finite || missing, argument, "joint ", j,
            " must be finite or all NaN (not tracked) in a tracked skeleton");
    known += finite ? 1 : 0;
  }
  require(!tracked || known > 0, argument, "a tracked skeleton needs one finite joint at least");
  Skeleton k;
  k.tracked = tracked;
  for (int j = 0; j < kJointCount; ++j) k.joints[j] = joints.row(j).transpose();
  return k;
}

JointsArray joints_of(const Skeleton& k) {
  JointsArray out;
  for (int j = 0; j < kJointCount; ++j) out.row(j) = k.joints[j].transpose();
  return out;
}

py::array_t<double> as_array(const std::vector<double>& values) {
  py::array_t<double> out(py::ssize_t(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

/// Value of a timed entry, or None when it is not valid.
template <typename T, typename Convert>
py::object value_or_none(const Timed<T>& entry, Convert convert) {
  if (!entry.valid) return py::none();
  return py::cast(convert(entry.value));
}

geometry::RigidTransformd transform_from(const py::object& object, const char* argument) {
  if (py::isinstance<geometry::RigidTransformd>(object)) return object.cast<geometry::RigidTransformd>();
  const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  require(bool(m) && m.ndim() == 2 &&
              ((m.shape(0) == 3 && m.shape(1) == 3) || (m.shape(0) == 4 && m.shape(1) == 4)),
          argument, "must be a RigidTransform, a 3x3 rotation or a 4x4 matrix");
  try {
    if (m.shape(0) == 4) {
      return geometry::RigidTransformd::from_matrix(
          Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data()), 1e-6);
    }
    return geometry::RigidTransformd(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data()),
                                     Vec3::Zero(), 1e-6);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(argument) + ": " + e.what());
  }
}

std::shared_ptr<const WorldSnapshot> snapshot_of(const py::object& world) {
  if (py::isinstance<WorldState>(world)) return world.cast<const WorldState&>().snapshot();
  if (py::isinstance<WorldSnapshot>(world)) return world.cast<std::shared_ptr<const WorldSnapshot>>();
  throw InvalidArgument("world: must be a WorldState or a WorldSnapshot");
}

template <typename Result>
void bind_result(py::module_& m, const char* name, const char* doc) {
  py::class_<Result>(m, name, doc)
      .def_readonly("success", &Result::success)
      .def_readonly("timestamp_s", &Result::timestamp_s)
      .def(
          "encode", [](const Result& r) { return as_array(r.encode()); },
          "The report 001 §4.4 vector layout (metres, degrees); empty when success is False "
          "(except layouts with a state, which then hold state 0).")
      .def("__bool__", [](const Result& r) { return r.success; });
}

void register_entries(py::module_& m) {
  py::class_<Eyes>(m, "Eyes", "V4: eye centres in the world frame (metres).")
      .def(py::init([](const Vec3& l, const Vec3& r) {
             return Eyes{l, r};
           }),
           py::arg("left_in_world"), py::arg("right_in_world"))
      .def_readwrite("left_in_world", &Eyes::left_in_world)
      .def_readwrite("right_in_world", &Eyes::right_in_world);
  py::class_<Gaze>(m, "Gaze", "V7: gaze ray in the world frame (origin between the eyes, unit direction).")
      .def(py::init([](const Vec3& o, const Vec3& d) {
             return Gaze{o, d};
           }),
           py::arg("origin_in_world"), py::arg("direction_in_world"))
      .def_readwrite("origin_in_world", &Gaze::origin_in_world)
      .def_readwrite("direction_in_world", &Gaze::direction_in_world);
  py::class_<SoundDirection>(m, "SoundDirection",
                             "V17: loudest sound. horizontal_rad > 0 towards the child's right (world +x).")
      .def(py::init([](double h, double v, double level_db, double confidence) {
             return SoundDirection{h, v, level_db, confidence};
           }),
           py::arg("horizontal_rad"), py::arg("vertical_rad") = 0.0, py::arg("level_db") = 0.0,
           py::arg("confidence") = 1.0)
      .def_readwrite("horizontal_rad", &SoundDirection::horizontal_rad)
      .def_readwrite("vertical_rad", &SoundDirection::vertical_rad)
      .def_readwrite("level_db", &SoundDirection::level_db)
      .def_readwrite("confidence", &SoundDirection::confidence);
  py::class_<TrackedObject>(m, "TrackedObject", "V21/V22: an object with its id.")
      .def(py::init([](int id, const Vec3& p) {
             return TrackedObject{id, p};
           }),
           py::arg("id"), py::arg("position_in_world"))
      .def_readwrite("id", &TrackedObject::id)
      .def_readwrite("position_in_world", &TrackedObject::position_in_world)
      .def("__repr__", [](const TrackedObject& o) {
        std::ostringstream out;
        out << "TrackedObject(id=" << o.id << ", position_in_world=[" << o.position_in_world.transpose()
            << "])";
        return out.str();
      });
  py::class_<Plane>(m, "Plane", "A plane n . x = offset in the world frame (F11's surface).")
      .def(py::init([](const Vec3& n, double offset) {
             require(n.allFinite() && n.norm() > 1e-12, "normal", "must be a finite non-zero vector");
             return Plane{n.normalized(), offset / n.norm()};
           }),
           py::arg("normal"), py::arg("offset"))
      .def_static("through", &Plane::through, py::arg("p0"), py::arg("p1"), py::arg("p2"),
                  py::arg("up_in_world") = Vec3::UnitY())
      .def_readonly("normal", &Plane::normal)
      .def_readonly("offset", &Plane::offset)
      .def("signed_distance", &Plane::signed_distance, py::arg("x"));
  py::class_<Region>(m, "Region", "An axis-aligned box in the world frame (F14's region).")
      .def(py::init([](const Vec3& lo, const Vec3& hi) {
             return Region{lo, hi};
           }),
           py::arg("min_in_world"), py::arg("max_in_world"))
      .def("contains", &Region::contains, py::arg("x"));
  py::class_<PrimitiveOptions>(m, "PrimitiveOptions", "Thresholds of the primitives (radians, metres, dB).")
      .def(py::init([](py::kwargs kwargs) {
        PrimitiveOptions o;
        set_options(py::cast(&o, py::return_value_policy::reference), kwargs);
        o.check();
        return o;
      }))
      .def_readwrite("up_in_world", &PrimitiveOptions::up_in_world)
      .def_readwrite("mutual_gaze_max_angle_rad", &PrimitiveOptions::mutual_gaze_max_angle_rad)
      .def_readwrite("mutual_gaze_radius_m", &PrimitiveOptions::mutual_gaze_radius_m)
      .def_readwrite("sound_threshold_db", &PrimitiveOptions::sound_threshold_db)
      .def_readwrite("sound_middle_half_width_rad", &PrimitiveOptions::sound_middle_half_width_rad)
      .def_readwrite("lift_threshold_m", &PrimitiveOptions::lift_threshold_m)
      .def_readwrite("identify_max_distance_m", &PrimitiveOptions::identify_max_distance_m)
      .def_readwrite("waving_window_s", &PrimitiveOptions::waving_window_s)
      .def_readwrite("waving_min_amplitude_m", &PrimitiveOptions::waving_min_amplitude_m)
      .def_readwrite("waving_min_reversals", &PrimitiveOptions::waving_min_reversals)
      .def("check", &PrimitiveOptions::check);
  m.attr("JOINT_NAMES") = py::cast(std::vector<std::string>(kJointNames.begin(), kJointNames.end()));
}

void register_state(py::module_& m) {
  py::class_<WorldSnapshot, std::shared_ptr<WorldSnapshot>>(
      m, "WorldSnapshot",
      "One consistent, immutable view of the world state. Entries not valid read as None.")
      .def_readonly("sequence", &WorldSnapshot::sequence)
      .def_property_readonly(
          "selected_camera",
          [](const WorldSnapshot& s) { return value_or_none(s.selected_camera, [](int v) { return v; }); })
      .def_property_readonly(
          "eyes",
          [](const WorldSnapshot& s) { return value_or_none(s.eyes, [](const Eyes& v) { return v; }); })
      .def_property_readonly("world_from_head",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.head_pose,
                                                    [](const HeadPose& v) { return v.world_from_head; });
                             })
      .def_property_readonly("faces_in_world",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.faces_in_world, [](const std::vector<Vec3>& v) {
                                 Points out(Eigen::Index(v.size()), 3);
                                 for (std::size_t i = 0; i < v.size(); ++i)
                                   out.row(Eigen::Index(i)) = v[i].transpose();
                                 return out;
                               });
                             })
      .def_property_readonly(
          "gaze",
          [](const WorldSnapshot& s) { return value_or_none(s.gaze, [](const Gaze& v) { return v; }); })
      .def_property_readonly("head_in_world",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.head_in_world, [](const Vec3& v) { return v; });
                             })
      .def_property_readonly("robot_head_in_world",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.robot_head_in_world, [](const Vec3& v) { return v; });
                             })
      .def_property_readonly("sound",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.sound, [](const SoundDirection& v) { return v; });
                             })
      .def_property_readonly(
          "face_source",
          [](const WorldSnapshot& s) { return value_or_none(s.face_source, [](int v) { return v; }); })
      .def_property_readonly("skeleton_in_world",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.skeleton,
                                                    [](const Skeleton& k) { return joints_of(k); });
                             })
      .def_property_readonly("objects",
                             [](const WorldSnapshot& s) {
                               return value_or_none(s.objects,
                                                    [](const std::vector<TrackedObject>& v) { return v; });
                             })
      .def_property_readonly(
          "face_id", [](const WorldSnapshot& s) { return value_or_none(s.face_id, [](int v) { return v; }); })
      .def_property_readonly(
          "expression_id",
          [](const WorldSnapshot& s) { return value_or_none(s.expression_id, [](int v) { return v; }); })
      .def_property_readonly(
          "voice_id",
          [](const WorldSnapshot& s) { return value_or_none(s.voice_id, [](int v) { return v; }); })
      .def_property_readonly("speech",
                             [](const WorldSnapshot& s) {
                               return value_or_none(
                                   s.speech, [](const Speech& v) { return std::make_pair(v.id, v.text); });
                             })
      .def_property_readonly("sensor_poses",
                             [](const WorldSnapshot& s) {
                               std::map<std::string, geometry::RigidTransformd> out;
                               for (const auto& p : s.sensor_poses) out[p.sensor] = p.world_from_sensor;
                               return out;
                             })
      .def(
          "object_history",
          [](const WorldSnapshot& s, int id) -> py::object {
            const ObjectHistory* h = s.history_of(id);
            if (!h) return py::none();
            Eigen::VectorXd t(Eigen::Index(h->samples.size()));
            Points p(Eigen::Index(h->samples.size()), 3);
            for (std::size_t i = 0; i < h->samples.size(); ++i) {
              t(Eigen::Index(i)) = h->samples[i].timestamp_s;
              p.row(Eigen::Index(i)) = h->samples[i].position_in_world.transpose();
            }
            return py::make_tuple(t, p);
          },
          py::arg("object_id"), "V26: (timestamps (N,), positions (N, 3)) of one object id, or None.")
      .def(
          "child_head_in_world",
          [](const WorldSnapshot& s, double now_s, double fresh_s) -> py::object {
            const auto head = s.child_head_in_world(now_s, fresh_s);
            if (!head) return py::none();
            return py::cast(Eigen::Vector3d(*head));
          },
          py::arg("now_s"), py::arg("fresh_s") = 0.5,
          "Where the child's head is (3,) by the skeletons as of now_s: V20 while a sensor sees the "
          "child, else where V30 last saw it; None when neither is within fresh_s of now_s.")
      .def_property_readonly("skeleton_history_length",
                             [](const WorldSnapshot& s) { return s.skeleton_history.size(); })
      .def_property_readonly(
          "people",
          [](const WorldSnapshot& s) {
            return value_or_none(s.people, [](const std::vector<Person>& people) {
              std::vector<py::dict> out;
              for (const auto& p : people) {
                py::dict d;
                d["id"] = p.id;
                d["is_child"] = p.is_child;
                d["joints_in_world"] = joints_of(p.skeleton_in_world);
                d["unseen_s"] = p.unseen_s;
                out.push_back(d);
              }
              return out;
            });
          },
          "V30: everyone tracked, [{id, is_child, joints_in_world (10, 3), unseen_s}], or None "
          "(unseen_s > 0: hidden now, kept where last seen that long ago)");

  py::class_<WorldState>(m, "WorldState", R"doc(
The world state: report 001 §2's global buffer V1-V29, typed and timestamped, in the world frame
(front Kinect skeleton space: x to the child's right, y up, z towards the child; metres, radians).

Writers on any thread call the ``set_*`` methods (each is one atomic update); readers call
``snapshot()`` and get an immutable, consistent view. The GIL is released while updating.

Parameters
----------
object_history_length, skeleton_history_length : samples kept in V26 / V29
)doc")
      .def(py::init([](std::size_t object_history_length, std::size_t skeleton_history_length) {
             WorldStateOptions o;
             o.object_history_length = object_history_length;
             o.skeleton_history_length = skeleton_history_length;
             return std::make_unique<WorldState>(o);
           }),
           py::arg("object_history_length") = 600, py::arg("skeleton_history_length") = 300)
      .def("snapshot",
           [](const WorldState& w) { return std::const_pointer_cast<WorldSnapshot>(w.snapshot()); })
      .def("set_selected_camera", &WorldState::set_selected_camera, py::arg("timestamp_s"), py::arg("camera"),
           py::call_guard<py::gil_scoped_release>())
      .def(
          "set_eyes",
          [](WorldState& w, double t, const Vec3& l, const Vec3& r) {
            w.set_eyes(t, Eyes{l, r});
          },
          py::arg("timestamp_s"), py::arg("left_in_world"), py::arg("right_in_world"))
      .def(
          "set_head_pose",
          [](WorldState& w, double t, const py::object& world_from_head) {
            w.set_head_pose(t, HeadPose{transform_from(world_from_head, "world_from_head")});
          },
          py::arg("timestamp_s"), py::arg("world_from_head"),
          "V5: world_from_head (RigidTransform, 3x3 or 4x4); head frame z = where the face points, y = down.")
      .def(
          "set_faces",
          [](WorldState& w, double t, const Eigen::Ref<const Points>& faces, int source) {
            std::vector<Vec3> v;
            for (Eigen::Index i = 0; i < faces.rows(); ++i) v.push_back(faces.row(i).transpose());
            w.set_faces(t, v, source);
          },
          py::arg("timestamp_s"), py::arg("faces_in_world"), py::arg("face_source") = -1)
      .def(
          "set_gaze",
          [](WorldState& w, double t, const Vec3& o, const Vec3& d) {
            w.set_gaze(t, Gaze{o, d});
          },
          py::arg("timestamp_s"), py::arg("origin_in_world"), py::arg("direction_in_world"))
      .def(
          "set_sensor_poses",
          [](WorldState& w, const std::map<std::string, geometry::RigidTransformd>& poses) {
            std::vector<SensorPose> v;
            for (const auto& [id, T] : poses) v.push_back({id, T});
            w.set_sensor_poses(v);
          },
          py::arg("world_from_sensor"))
      .def("set_head", &WorldState::set_head, py::arg("timestamp_s"), py::arg("head_in_world"))
      .def(
          "set_hands",
          [](WorldState& w, double t, const Vec3& l, const Vec3& r) {
            w.set_hands(t, Hands{l, r});
          },
          py::arg("timestamp_s"), py::arg("left_in_world"), py::arg("right_in_world"))
      .def("set_robot_head", &WorldState::set_robot_head, py::arg("timestamp_s"),
           py::arg("robot_head_in_world"))
      .def("set_sound", &WorldState::set_sound, py::arg("timestamp_s"), py::arg("sound"))
      .def(
          "set_table",
          [](WorldState& w, double t, const Eigen::Ref<const Points>& points) {
            require(points.rows() == 3, "points", "must be (3, 3): three points on the table top");
            w.set_table(t, TablePoints{points.row(0).transpose(), points.row(1).transpose(),
                                       points.row(2).transpose()});
          },
          py::arg("timestamp_s"), py::arg("points"))
      .def(
          "set_skeleton",
          [](WorldState& w, double t, const Eigen::Ref<const Points>& joints, bool tracked) {
            const Skeleton k = skeleton_from(joints, tracked, "joints_in_world");
            py::gil_scoped_release release;
            w.set_skeleton(t, k);
          },
          py::arg("timestamp_s"), py::arg("joints_in_world"), py::arg("tracked") = true,
          "V20 (+ V29 history, V12 hands): (10, 3) joints in report 001 order (JOINT_NAMES).")
      .def(
          "set_people",
          [](WorldState& w, double t, const std::vector<int>& ids, const std::vector<Points>& joints,
             int child_id) {
            require(ids.size() == joints.size(), "joints_in_world", "must have one (10, 3) array per id");
            std::vector<Person> people;
            for (std::size_t i = 0; i < ids.size(); ++i) {
              people.push_back(
                  {ids[i], ids[i] == child_id, skeleton_from(joints[i], true, "joints_in_world")});
              people.back().skeleton_in_world.id = ids[i];
            }
            py::gil_scoped_release release;
            w.set_people(t, people);
          },
          py::arg("timestamp_s"), py::arg("ids"), py::arg("joints_in_world"), py::arg("child_id") = -1,
          "V30: everyone tracked (ids, one (10, 3) array each); child_id marks the child (-1: none).")
      .def(
          "set_objects",
          [](WorldState& w, double t, const std::vector<int>& ids,
             const Eigen::Ref<const Points>& positions) {
            require(Eigen::Index(ids.size()) == positions.rows(), "positions_in_world",
                    "must have one row per id");
            std::vector<TrackedObject> objects;
            for (std::size_t i = 0; i < ids.size(); ++i)
              objects.push_back({ids[i], positions.row(Eigen::Index(i)).transpose()});
            w.set_objects(t, objects);
          },
          py::arg("timestamp_s"), py::arg("ids"), py::arg("positions_in_world"))
      .def("set_face_id", &WorldState::set_face_id, py::arg("timestamp_s"), py::arg("face_id"))
      .def("set_expression_id", &WorldState::set_expression_id, py::arg("timestamp_s"),
           py::arg("expression_id"))
      .def("set_voice_id", &WorldState::set_voice_id, py::arg("timestamp_s"), py::arg("voice_id"))
      .def(
          "set_speech",
          [](WorldState& w, double t, int id, const std::string& text) {
            w.set_speech(t, Speech{id, text});
          },
          py::arg("timestamp_s"), py::arg("speech_id"), py::arg("text") = "")
      .def("invalidate", &WorldState::invalidate, py::arg("entry"), py::arg("timestamp_s"));
}

void register_primitives(py::module_& m) {
  py::module_ p = m.def_submodule("primitives", R"doc(
The 25 perception primitives of report 001 Table 2.1 (F1-F25). Each takes a WorldState or a
WorldSnapshot and returns a result with ``success``, typed fields and ``encode()`` (the §4.4
vector layout, metres and degrees). See docs/primitives.md.
)doc");
  bind_result<PointResult>(p, "PointResult", "[x, y, z]");
  py::class_<PointResult>(p.attr("PointResult")).def_readonly("value", &PointResult::value);
  bind_result<MutualGazeResult>(p, "MutualGazeResult", "F1 [state]");
  py::class_<MutualGazeResult>(p.attr("MutualGazeResult"))
      .def_readonly("mutual_gaze", &MutualGazeResult::mutual_gaze)
      .def_readonly("angle_to_robot_rad", &MutualGazeResult::angle_to_robot_rad);
  bind_result<ArmAngleResult>(p, "ArmAngleResult",
                              "F2 [left_elevation, left_azimuth, right_elevation, right_azimuth] deg");
  py::class_<ArmAngleResult>(p.attr("ArmAngleResult"))
      .def_readonly("left_elevation_rad", &ArmAngleResult::left_elevation_rad)
      .def_readonly("left_azimuth_rad", &ArmAngleResult::left_azimuth_rad)
      .def_readonly("right_elevation_rad", &ArmAngleResult::right_elevation_rad)
      .def_readonly("right_azimuth_rad", &ArmAngleResult::right_azimuth_rad);
  bind_result<BodyPoseResult>(p, "BodyPoseResult", "F4: 30 values");
  py::class_<BodyPoseResult>(p.attr("BodyPoseResult"))
      .def_property_readonly("joints_in_world",
                             [](const BodyPoseResult& r) { return joints_of(r.skeleton_in_world); });
  bind_result<PairResult>(p, "PairResult", "[left xyz, right xyz]");
  py::class_<PairResult>(p.attr("PairResult"))
      .def_readonly("left", &PairResult::left)
      .def_readonly("right", &PairResult::right);
  bind_result<PointsResult>(p, "PointsResult", "[N, xyz...]");
  py::class_<PointsResult>(p.attr("PointsResult"))
      .def_readonly("points", &PointsResult::points)
      .def_readonly("ids", &PointsResult::ids);
  bind_result<TableObjectsResult>(p, "TableObjectsResult", "F13 [o1 xyz, state, o2 xyz, state]");
  py::class_<TableObjectsResult>(p.attr("TableObjectsResult"))
      .def_readonly("left", &TableObjectsResult::left)
      .def_readonly("right", &TableObjectsResult::right);
  bind_result<DistanceResult>(p, "DistanceResult", "F15 [vertical_distance] m");
  py::class_<DistanceResult>(p.attr("DistanceResult"))
      .def_readonly("distance_m", &DistanceResult::distance_m);
  bind_result<SoundDirectionResult>(p, "SoundDirectionResult", "F16 [horizontal, vertical] deg");
  py::class_<SoundDirectionResult>(p.attr("SoundDirectionResult"))
      .def_readonly("horizontal_rad", &SoundDirectionResult::horizontal_rad)
      .def_readonly("vertical_rad", &SoundDirectionResult::vertical_rad)
      .def_property_readonly("side", [](const SoundDirectionResult& r) { return to_string(r.side); });
  bind_result<IdResult>(p, "IdResult", "[id]");
  py::class_<IdResult>(p.attr("IdResult")).def_readonly("id", &IdResult::id);
  bind_result<TrajectoryResult>(p, "TrajectoryResult", "F20 [state] (1 = waving)");
  py::class_<TrajectoryResult>(p.attr("TrajectoryResult")).def_readonly("waving", &TrajectoryResult::waving);
  bind_result<SpeechResult>(p, "SpeechResult", "F22 [speech_id] + text");
  py::class_<SpeechResult>(p.attr("SpeechResult"))
      .def_readonly("id", &SpeechResult::id)
      .def_readonly("text", &SpeechResult::text);
  bind_result<HandTrackResult>(p, "HandTrackResult", "F24 [x, y, z] + trajectory");
  py::class_<HandTrackResult>(p.attr("HandTrackResult"))
      .def_readonly("position", &HandTrackResult::position)
      .def_property_readonly("trajectory", [](const HandTrackResult& r) {
        Points out(Eigen::Index(r.trajectory.size()), 3);
        for (std::size_t i = 0; i < r.trajectory.size(); ++i)
          out.row(Eigen::Index(i)) = r.trajectory[i].position_in_world.transpose();
        return out;
      });

  const auto O = [](const std::optional<PrimitiveOptions>& o) { return o.value_or(PrimitiveOptions{}); };
  const auto w = py::arg("world");
  const auto opt = py::arg("options") = py::none();
  using OptO = std::optional<PrimitiveOptions>;
  p.def(
      "checkMutualGaze",
      [O](const py::object& x, OptO o) { return check_mutual_gaze(*snapshot_of(x), O(o)); }, w, opt,
      "F1: is the gaze ray (V7) within options.mutual_gaze_max_angle_rad of the robot head (V16)? Layout "
      "[state].");
  p.def(
      "getArmAngle", [O](const py::object& x, OptO o) { return get_arm_angle(*snapshot_of(x), O(o)); }, w,
      opt,
      "F2: upper-arm elevation (0 down, 90 horizontal, 180 up) and azimuth (0 sideways, +90 forward), deg.");
  p.def(
      "getBody", [](const py::object& x) { return get_body(*snapshot_of(x)); }, w,
      "F3: body centre [x, y, z].");
  p.def(
      "getBodyPose", [](const py::object& x) { return get_body_pose(*snapshot_of(x)); }, w,
      "F4: 10 joints, 30 values.");
  p.def(
      "getEyeGaze", [](const py::object& x) { return get_eye_gaze(*snapshot_of(x)); }, w,
      "F5: unit gaze direction.");
  p.def(
      "getEyes", [](const py::object& x) { return get_eyes(*snapshot_of(x)); }, w,
      "F6: [left xyz, right xyz].");
  p.def(
      "getFaces", [](const py::object& x) { return get_faces(*snapshot_of(x)); }, w, "F7: [N, xyz...].");
  p.def(
      "getGripLocation",
      [O](const py::object& x, int id, OptO o) { return get_grip_location(*snapshot_of(x), id, O(o)); }, w,
      py::arg("object_id") = -1, opt, "F8: where the object was when last picked up.");
  p.def(
      "getHands", [](const py::object& x) { return get_hands(*snapshot_of(x)); }, w,
      "F9: [left xyz, right xyz].");
  p.def(
      "getHead", [](const py::object& x) { return get_head(*snapshot_of(x)); }, w, "F10: head position.");
  p.def(
      "getHeadGaze",
      [O](const py::object& x, std::optional<Plane> plane, bool on_table, OptO o) -> py::object {
        const auto s = snapshot_of(x);
        if (plane || on_table) return py::cast(get_head_gaze_on_plane(*s, plane, O(o)));
        return py::cast(get_head_gaze(*s));
      },
      w, py::arg("plane") = py::none(), py::arg("on_table") = false, opt,
      "F12 (no plane): unit head direction. F11 (plane given, or on_table=True): where the head ray meets "
      "it.");
  p.def(
      "getObjects",
      [](const py::object& x, std::optional<Region> region) -> py::object {
        const auto s = snapshot_of(x);
        if (region) return py::cast(get_objects_in_region(*s, *region));
        return py::cast(get_objects(*s));
      },
      w, py::arg("region") = py::none(),
      "F13 (no region): [o1 xyz, state, o2 xyz, state]. F14 (region): [N, xyz...] inside the box.");
  p.def(
      "getObjectTableDistance",
      [O](const py::object& x, const Vec3& location, OptO o) {
        return get_object_table_distance(*snapshot_of(x), location, O(o));
      },
      w, py::arg("location_in_world"), opt, "F15: height above the table plane (V19), metres.");
  p.def(
      "getSoundDirection",
      [O](const py::object& x, std::optional<double> threshold_db, OptO o) {
        return get_sound_direction(*snapshot_of(x), threshold_db, O(o));
      },
      w, py::arg("threshold_db") = py::none(), opt,
      "F16: [horizontal, vertical] deg of a sound above the threshold.");
  p.def(
      "identifyFace", [](const py::object& x) { return identify_face(*snapshot_of(x)); }, w,
      "F17: [faceID].");
  p.def(
      "identifyFaceExpression", [](const py::object& x) { return identify_face_expression(*snapshot_of(x)); },
      w, "F18: [ExpressionID] (0 neutral, 1 happy, 2 sad, 3 angry, 4 fearful).");
  p.def(
      "identifyObject",
      [O](const py::object& x, const Vec3& location, OptO o) {
        return identify_object(*snapshot_of(x), location, O(o));
      },
      w, py::arg("location_in_world"), opt, "F19: [objectID] of the object nearest to a location.");
  p.def(
      "identifyTrajectory",
      [O](const py::object& x, OptO o) { return identify_trajectory(*snapshot_of(x), O(o)); }, w, opt,
      "F20: [state], 1 when a raised hand moves sideways and back (waving) within the window.");
  p.def(
      "identifyVoice", [](const py::object& x) { return identify_voice(*snapshot_of(x)); }, w, "F21: [ID].");
  p.def(
      "recognizeSpeech", [](const py::object& x) { return recognize_speech(*snapshot_of(x)); }, w,
      "F22: [speech_id] + text.");
  p.def(
      "trackFace", [](const py::object& x) { return track_face(*snapshot_of(x)); }, w,
      "F23: tracked face [x, y, z].");
  p.def(
      "trackHand",
      [](const py::object& x, const std::string& hand) {
        require(hand == "left" || hand == "right", "hand", "must be 'left' or 'right', got '", hand, "'");
        return track_hand(*snapshot_of(x), hand == "left" ? Hand::left : Hand::right);
      },
      w, py::arg("hand") = "right", "F24: hand position [x, y, z] and trajectory (V29).");
  p.def(
      "trackObject", [](const py::object& x, int id) { return track_object(*snapshot_of(x), id); }, w,
      py::arg("object_id"), "F25: position of one object id.");
  p.def(
      "sound_side", [](double h, double half_width_rad) { return to_string(sound_side(h, half_width_rad)); },
      py::arg("horizontal_rad"), py::arg("middle_half_width_rad") = 5.0 * kPi / 180.0,
      "'left' / 'middle' / 'right' (report 001 §3.5: middle within +-5 deg).");
  p.def(
      "arm_angles",
      [](const Eigen::Ref<const Points>& joints, const Vec3& up) {
        return arm_angles(skeleton_from(joints, true, "joints_in_world"), up);
      },
      py::arg("joints_in_world"), py::arg("up_in_world") = Vec3::UnitY(),
      "F2's definition on a (10, 3) skeleton.");
}

void register_session(py::module_& m) {
  py::class_<SessionIssue>(m, "SessionIssue")
      .def_property_readonly("file", [](const SessionIssue& i) { return filesystem_text(i.file); })
      .def_readonly("line", &SessionIssue::line)
      .def_property_readonly("message", [](const SessionIssue& i) { return printable_text(i.message); })
      .def("__str__", &SessionIssue::to_string)
      .def("__repr__", [](const SessionIssue& i) { return "SessionIssue('" + i.to_string() + "')"; });
  py::class_<Stream>(m, "Stream", "One stream of a session (docs/session-format.md).")
      .def_readonly("sensor", &Stream::sensor)
      .def_property_readonly("kind", [](const Stream& s) { return to_string(s.kind); })
      .def_readonly("name", &Stream::name)
      .def_property_readonly("index_file", [](const Stream& s) { return s.index_file.string(); })
      .def("__len__", &Stream::size)
      .def_property_readonly(
          "timestamps_s",
          [](const Stream& s) {
            std::vector<double> t;
            for (const auto& f : s.frames) t.push_back(f.timestamp_s);
            for (const auto& k : s.skeletons) t.push_back(k.timestamp_s);
            for (const auto& r : s.rows) t.push_back(r.timestamp_s);
            return as_array(t);
          },
          "(N,) per-frame / per-row timestamps (empty for audio).")
      .def_property_readonly("files",
                             [](const Stream& s) {
                               py::list out;
                               for (const auto& f : s.frames) out.append(filesystem_text(f.file.string()));
                               return out;
                             })
      .def_property_readonly("columns",
                             [](const Stream& s) {
                               std::vector<std::string> out;
                               for (const auto& c : s.columns) out.push_back(printable_text(c));
                               return out;
                             })
      .def_property_readonly(
          "values",
          [](const Stream& s) {
            Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(
                Eigen::Index(s.rows.size()), Eigen::Index(s.columns.size()));
            for (std::size_t r = 0; r < s.rows.size(); ++r)
              for (std::size_t c = 0; c < s.columns.size(); ++c)
                out(Eigen::Index(r), Eigen::Index(c)) = s.rows[r].values[c];
            return out;
          },
          "log: (N, C) values")
      .def_property_readonly(
          "joints",
          [](const Stream& s) {
            py::array_t<double> out(
                {py::ssize_t(s.skeletons.size()), py::ssize_t(kJointCount), py::ssize_t(3)});
            auto v = out.mutable_unchecked<3>();
            for (std::size_t i = 0; i < s.skeletons.size(); ++i)
              for (int j = 0; j < kJointCount; ++j)
                for (int c = 0; c < 3; ++c)
                  v(py::ssize_t(i), j, c) = s.skeletons[i].skeleton_in_sensor.joints[j](c);
            return out;
          },
          "skeleton: (N, 10, 3) joints in the sensor frame")
      .def_property_readonly("tracked",
                             [](const Stream& s) {
                               std::vector<bool> out;
                               for (const auto& k : s.skeletons) out.push_back(k.skeleton_in_sensor.tracked);
                               return out;
                             })
      .def_property_readonly(
          "bodies",
          [](const Stream& s) {
            py::list out;
            for (const auto& k : s.skeletons) {
              py::dict instant;
              const auto& bodies = k.bodies_in_sensor.empty() ? std::vector<Skeleton>{k.skeleton_in_sensor}
                                                              : k.bodies_in_sensor;
              for (const auto& b : bodies) {
                if (!b.tracked) continue;
                py::array_t<double> joints({py::ssize_t(kJointCount), py::ssize_t(3)});
                auto v = joints.mutable_unchecked<2>();
                for (int j = 0; j < kJointCount; ++j)
                  for (int c = 0; c < 3; ++c) v(j, c) = b.joints[std::size_t(j)](c);
                instant[py::int_(b.id)] = joints;
              }
              out.append(instant);
            }
            return out;
          },
          "skeleton: per instant, a dict body id -> (10, 3) joints of every tracked body (sensor frame)")
      .def_property_readonly("audio_info", [](const Stream& s) -> py::object {
        if (!s.audio) return py::none();
        py::dict d;
        d["file"] = s.audio->file.string();
        d["sample_rate_hz"] = s.audio->sample_rate_hz;
        d["channels"] = s.audio->channels;
        d["frames"] = s.audio->frames;
        d["start_timestamp_s"] = s.audio->start_timestamp_s;
        return std::move(d);
      });
  py::class_<Session>(m, "Session")
      .def_readonly("version", &Session::version)
      .def_property_readonly("root", [](const Session& s) { return s.root.string(); })
      .def_readonly("name", &Session::name)
      .def_readonly("rig", &Session::rig)
      .def_readonly("duration_s", &Session::duration_s)
      .def_readonly("streams", &Session::streams)
      .def_readonly("issues", &Session::issues)
      .def(
          "find",
          [](const Session& s, const std::string& sensor, const std::string& kind) -> py::object {
            const Stream* st = s.find(sensor, stream_kind_from_string(kind));
            return st ? py::cast(*st) : py::none();
          },
          py::arg("sensor"), py::arg("kind"))
      .def(
          "find_log",
          [](const Session& s, const std::string& name) -> py::object {
            const Stream* st = s.find_log(name);
            return st ? py::cast(*st) : py::none();
          },
          py::arg("name"));
  m.def(
      "open_session",
      [](const std::string& directory, bool verify_last_frame, bool check_frame_files,
         bool require_all_streams) {
        SessionReadOptions o;
        o.verify_last_frame = verify_last_frame;
        o.check_frame_files = check_frame_files;
        o.require_all_streams = require_all_streams;
        py::gil_scoped_release release;
        return open_session(directory, o);
      },
      py::arg("directory"), py::arg("verify_last_frame") = true, py::arg("check_frame_files") = true,
      py::arg("require_all_streams") = false,
      "Reads a session folder; raises rigsense.FileError (file:line) when nothing can be replayed, lists "
      "what it skipped in .issues.");
  m.def(
      "read_colour",
      [](const std::string& file) {
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = read_colour(FrameEntry{0, 0, file});
        }
        return to_numpy<uint8_t>(image.isContinuous() ? image : image.clone());
      },
      py::arg("file"), "(H, W, 3) uint8 BGR");
  m.def(
      "read_depth",
      [](const std::string& file) {
        cv::Mat depth;
        {
          py::gil_scoped_release release;
          depth = read_depth(FrameEntry{0, 0, file});
        }
        return to_numpy<uint16_t>(depth);
      },
      py::arg("file"), "(H, W) uint16 raw depth");
  m.def(
      "read_audio",
      [](const Stream& stream) {
        require(stream.audio.has_value(), "stream", "is not an audio stream");
        AudioClip clip;
        {
          py::gil_scoped_release release;
          clip = read_audio(*stream.audio);
        }
        return py::make_tuple(to_numpy<float>(clip.samples), clip.sample_rate_hz, clip.start_timestamp_s);
      },
      py::arg("stream"), "(samples (N, C) float32 in [-1, 1], sample_rate_hz, start_timestamp_s)");

  py::class_<SessionWriter>(m, "SessionWriter", R"doc(
Writes a session folder as it goes (docs/session-format.md): images first, then their index line, flushed.

Parameters
----------
directory : a new folder
rig : rigsense.geometry Rig (e.g. from parse_rig)
name, colour_format ("jpg" | "png"), jpeg_quality, duration_s
)doc")
      .def(py::init([](const std::string& dir, const geometry::Rig& rig, const std::string& name,
                       const std::string& colour_format, int jpeg_quality, double duration_s) {
             SessionWriterOptions o;
             o.name = name;
             o.colour_format = colour_format;
             o.jpeg_quality = jpeg_quality;
             o.duration_s = duration_s;
             return std::make_unique<SessionWriter>(dir, rig, o);
           }),
           py::arg("directory"), py::arg("rig"), py::arg("name") = "session",
           py::arg("colour_format") = "jpg", py::arg("jpeg_quality") = 90, py::arg("duration_s") = 0.0)
      .def(
          "add_colour",
          [](SessionWriter& w, const std::string& sensor, double t, const py::array& image) {
            const cv::Mat view = mat_view(image, "image", {CV_8U}, {1, 3});
            py::gil_scoped_release release;
            w.add_colour(sensor, t, view);
          },
          py::arg("sensor"), py::arg("timestamp_s"), py::arg("image"))
      .def(
          "add_depth",
          [](SessionWriter& w, const std::string& sensor, double t, const py::array& depth) {
            const cv::Mat view = mat_view(depth, "depth", {CV_16U}, {1});
            py::gil_scoped_release release;
            w.add_depth(sensor, t, view);
          },
          py::arg("sensor"), py::arg("timestamp_s"), py::arg("depth"))
      .def(
          "add_audio",
          [](SessionWriter& w, const std::string& sensor, double start, const py::array& samples, int rate) {
            const cv::Mat view = mat_view(samples, "samples", {CV_32F, CV_16S}, {1});
            w.add_audio(sensor, start, view, rate);
          },
          py::arg("sensor"), py::arg("start_timestamp_s"), py::arg("samples"), py::arg("sample_rate_hz"),
          "samples: (N, channels) float32 in [-1, 1] or int16")
      .def(
          "add_skeleton",
          [](SessionWriter& w, const std::string& sensor, double t, const Eigen::Ref<const Points>& joints,
             bool tracked, int body_id, const std::vector<std::pair<int, Points>>& others) {
            Skeleton primary = skeleton_from(joints, tracked, "joints_in_sensor");
            primary.id = body_id;
            std::vector<Skeleton> bodies;
            for (const auto& [id, other] : others) {
              require(id != body_id, "others", "an other body has the primary's id ", id);
              bodies.push_back(skeleton_from(other, true, "others"));
              bodies.back().id = id;
            }
            w.add_skeleton(sensor, t, primary, bodies);
          },
          py::arg("sensor"), py::arg("timestamp_s"), py::arg("joints_in_sensor"), py::arg("tracked") = true,
          py::arg("body_id") = -1, py::arg("others") = std::vector<std::pair<int, Points>>{},
          "One instant of a skeleton stream: the primary body (with its body id), then `others`, a list of "
          "(body id, (10, 3) joints) of the other people the sensor sees.")
      .def("add_log", &SessionWriter::add_log, py::arg("name"), py::arg("timestamp_s"), py::arg("values"),
           py::arg("columns"))
      .def("set_duration", &SessionWriter::set_duration, py::arg("duration_s"))
      .def("close", &SessionWriter::close)
      .def_property_readonly("directory", [](const SessionWriter& w) { return w.directory().string(); })
      .def(
          "__enter__", [](SessionWriter& w) -> SessionWriter& { return w; },
          py::return_value_policy::reference)
      .def("__exit__", [](SessionWriter& w, py::args) { w.close(); });
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_world, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.world compiled kernels (use rigsense.world)";
  rigsense::python::register_entries(m);
  rigsense::python::register_state(m);
  rigsense::python::register_primitives(m);
  rigsense::python::register_session(m);
}
