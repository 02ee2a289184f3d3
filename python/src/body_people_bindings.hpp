#pragma once
// rigsense._body: several people over time and the child among them (include/rigsense/body/
// person_tracker.hpp, child_selector.hpp). Included by body.cpp, registered from its module.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <vector>

#include "module_common.hpp"
#include "rigsense/body/child_selector.hpp"
#include "rigsense/body/person_tracker.hpp"

namespace rigsense::python {
namespace people_bindings {
namespace py = pybind11;
using namespace rigsense::body;
using Joints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

inline Joints joints_of(const Skeleton& s) {
  Joints out(s.size(), 3);
  for (int j = 0; j < s.size(); ++j) {
    if (s.usable(j)) {
      out.row(j) = s.positions_m.row(j);
    } else {
      out.row(j).setConstant(std::nan(""));
    }
  }
  return out;
}

inline void register_people(py::module_& m) {
  py::class_<TrackedPerson>(m, "TrackedPerson", "One person tracked over time (PersonTracker.update).")
      .def_readonly("id", &TrackedPerson::id)
      .def_property_readonly("joints_in_world",
                             [](const TrackedPerson& p) { return joints_of(p.skeleton_in_world); })
      .def_readonly("torso_in_world", &TrackedPerson::torso_in_world)
      .def_readonly("velocity_m_s", &TrackedPerson::velocity_m_s)
      .def_readonly("first_seen_s", &TrackedPerson::first_seen_s)
      .def_readonly("last_seen_s", &TrackedPerson::last_seen_s)
      .def_readonly("confirmed", &TrackedPerson::confirmed)
      .def_readonly("seen", &TrackedPerson::seen)
      .def("__repr__", [](const TrackedPerson& p) {
        return "<TrackedPerson " + std::to_string(p.id) + (p.confirmed ? "" : " (unconfirmed)") + ">";
      });
  py::class_<PersonTracker>(m, "PersonTracker", R"doc(
Several people over time with stable ids (docs/body.md, "Several people"): each update takes every
person seen at one instant in the world frame (one (J, 3) array each, metres, NaN rows not
tracked), assigns them to the tracks by minimum-cost assignment on the torso distance (gated),
starts, confirms and ends tracks. Ids start at 1 and are never reused.
)doc")
      .def(py::init([](double gate_m, double max_speed_m_s, double max_gate_m, int confirm_hits,
                       double forget_after_s) {
             PersonTrackerOptions o;
             o.gate_m = gate_m, o.max_speed_m_s = max_speed_m_s, o.max_gate_m = max_gate_m;
             o.confirm_hits = confirm_hits, o.forget_after_s = forget_after_s;
             return PersonTracker(o);
           }),
           py::arg("gate_m") = 0.5, py::arg("max_speed_m_s") = 1.5, py::arg("max_gate_m") = 1.2,
           py::arg("confirm_hits") = 3, py::arg("forget_after_s") = 2.0)
      .def(
          "update",
          [](PersonTracker& tracker, double timestamp_s, const std::vector<Joints>& people,
             const std::string& joint_set) {
            const JointSet set = joint_set_from_name(joint_set);
            std::vector<Skeleton> skeletons;
            for (std::size_t i = 0; i < people.size(); ++i) {
              require(people[i].rows() == joint_count(set), "people", "person ", i, " has ", people[i].rows(),
                      " joints, ", joint_set, " has ", joint_count(set));
              Skeleton s(set, timestamp_s);
              for (int j = 0; j < s.size(); ++j) {
                if (people[i].row(j).allFinite()) s.set(j, people[i].row(j).transpose());
              }
              skeletons.push_back(std::move(s));
            }
            return tracker.update(timestamp_s, skeletons);
          },
          py::arg("timestamp_s"), py::arg("people"), py::arg("joint_set") = "upper_body",
          "The confirmed people seen now, by id.")
      .def_property_readonly("tracks", &PersonTracker::tracks, "Every live track, confirmed or not.");
  py::class_<ChildSelector>(m, "ChildSelector", R"doc(
Which tracked person is the child: a face identity, else the one in the seat region
(seat_min/seat_max, world frame), else the one nearest the table's centre (horizontally), else the
one nearest the world origin; another person must be the rules' choice for switch_after_s before
the child changes.
)doc")
      .def(py::init([](const std::optional<Eigen::Vector3d>& seat_min,
                       const std::optional<Eigen::Vector3d>& seat_max, const Eigen::Vector3d& up,
                       double switch_after_s) {
             require(seat_min.has_value() == seat_max.has_value(), "seat_max",
                     "give seat_min and seat_max together");
             ChildSelectorOptions o;
             if (seat_min) o.seat_in_world = Eigen::AlignedBox3d(*seat_min, *seat_max);
             o.up_in_world = up;
             o.switch_after_s = switch_after_s;
             return ChildSelector(o);
           }),
           py::arg("seat_min") = std::nullopt, py::arg("seat_max") = std::nullopt,
           py::arg("up") = Eigen::Vector3d::UnitY(), py::arg("switch_after_s") = 1.0)
      .def(
          "update",
          [](ChildSelector& s, double timestamp_s, const std::vector<TrackedPerson>& people,
             const std::optional<Eigen::Vector3d>& table_centre, int identified_child_id) {
            const ChildChoice c = s.update(timestamp_s, people, table_centre, identified_child_id);
            return py::make_tuple(c.child_id, c.rule);
          },
          py::arg("timestamp_s"), py::arg("people"), py::arg("table_centre") = std::nullopt,
          py::arg("identified_child_id") = -1, "(child id or -1, the rule that chose it)")
      .def_property_readonly("child_id", &ChildSelector::child_id);
}

}  // namespace people_bindings
}  // namespace rigsense::python
