// rigsense._tracking: bindings of include/rigsense/tracking/.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "module_common.hpp"
#include "numpy_views.hpp"
#include "rigsense/tracking/cv_gm_phd.hpp"
#include "rigsense/tracking/ospa.hpp"

namespace rigsense::python {
namespace {
namespace py = pybind11;
using namespace rigsense::tracking;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// (n, d) float64 from any array-like; an empty input (size 0) becomes (0, d).
RowMatrix points_from(const py::object& object, const char* argument, int columns = -1) {
  const DoubleArray array = DoubleArray::ensure(object);
  require(bool(array), argument, "must be a numeric array");
  if (array.size() == 0) return RowMatrix(0, columns > 0 ? columns : 0);
  require(array.ndim() == 2, argument, "must be a 2-D (n, d) array, got ", array.ndim(), " dimensions");
  require(columns < 0 || array.shape(1) == columns, argument, "must have ", columns, " columns, got ",
          array.shape(1));
  return Eigen::Map<const RowMatrix>(array.data(), array.shape(0), array.shape(1));
}

MergeStyle merge_style_from(const std::string& name) {
  if (name == "toolbox") return MergeStyle::toolbox;
  if (name == "paper") return MergeStyle::paper;
  throw InvalidArgument("merge_style: must be 'toolbox' or 'paper', got '" + name + "'");
}

void register_gm_phd(py::module_ m) {
  py::class_<GmPhdOptions>(m, "GmPhdOptions", R"doc(
Options of the constant-velocity GM-PHD filter (Vo and Ma 2006), state [x, y, vx, vy],
measurements [x, y]. Defaults: Vo's toolbox demo model, without births (use add_birth or
GmPhdOptions.toolbox_scenario()). Keyword arguments set fields; unknown names raise ValueError.

Model: F = [I dt I; 0 I], Q = sigma_v^2 B B' with B = [dt^2/2 I; dt I], H = [I 0],
R = sigma_z^2 I; clutter_intensity = clutter rate / area (kappa in Table I).
Reduction (Table II): prune_threshold (T), merge_threshold (U), max_components (J_max);
extraction (Table III) keeps components with weight > extract_threshold.
labelled=True: one track per label with confirm_frames / max_coast_frames;
measurement_birth=True: adaptive births at unexplained measurements (birth_weight,
birth_sigma_position, birth_sigma_velocity). merge_style: 'toolbox' (gaus_merge.m) or 'paper'.
)doc")
      .def(py::init([](py::kwargs kwargs) {
        GmPhdOptions options;
        py::object self = py::cast(&options, py::return_value_policy::reference);
        for (const auto& item : kwargs) {
          const std::string key = py::str(item.first);
          require(py::hasattr(self, key.c_str()) && key.rfind("_", 0) != 0 && key != "add_birth" &&
                      key != "check",
                  "GmPhdOptions", "unknown option '", key, "'");
          self.attr(key.c_str()) = item.second;
        }
        options.check();
        return options;
      }))
      .def_readwrite("dt", &GmPhdOptions::dt)
      .def_readwrite("sigma_v", &GmPhdOptions::sigma_v)
      .def_readwrite("sigma_z", &GmPhdOptions::sigma_z)
      .def_readwrite("p_survival", &GmPhdOptions::p_survival)
      .def_readwrite("p_detection", &GmPhdOptions::p_detection)
      .def_readwrite("clutter_intensity", &GmPhdOptions::clutter_intensity)
      .def_readwrite("prune_threshold", &GmPhdOptions::prune_threshold)
      .def_readwrite("merge_threshold", &GmPhdOptions::merge_threshold)
      .def_readwrite("max_components", &GmPhdOptions::max_components)
      .def_readwrite("extract_threshold", &GmPhdOptions::extract_threshold)
      .def_readwrite("gate_threshold", &GmPhdOptions::gate_threshold)
      .def_property(
          "merge_style",
          [](const GmPhdOptions& o) {
            return std::string(o.merge_style == MergeStyle::toolbox ? "toolbox" : "paper");
          },
          [](GmPhdOptions& o, const std::string& name) { o.merge_style = merge_style_from(name); })
      .def_property(
          "merged_label",
          [](const GmPhdOptions& o) {
            return std::string(o.merged_label == MergedLabel::heaviest ? "heaviest" : "oldest");
          },
          [](GmPhdOptions& o, const std::string& name) {
            require(name == "heaviest" || name == "oldest", "merged_label",
                    "must be 'heaviest' or 'oldest', got '", name, "'");
            o.merged_label = name == "heaviest" ? MergedLabel::heaviest : MergedLabel::oldest;
          })
      .def_readwrite("labelled", &GmPhdOptions::labelled)
      .def_property(
          "confirm_frames", [](const GmPhdOptions& o) { return o.tracks.confirm_frames; },
          [](GmPhdOptions& o, int v) { o.tracks.confirm_frames = v; })
      .def_property(
          "max_coast_frames", [](const GmPhdOptions& o) { return o.tracks.max_coast_frames; },
          [](GmPhdOptions& o, int v) { o.tracks.max_coast_frames = v; })
      .def_property(
          "confirm_weight", [](const GmPhdOptions& o) { return o.tracks.confirm_weight; },
          [](GmPhdOptions& o, double v) { o.tracks.confirm_weight = v; })
      .def_property(
          "split_confirm_frames", [](const GmPhdOptions& o) { return o.tracks.split_confirm_frames; },
          [](GmPhdOptions& o, int v) { o.tracks.split_confirm_frames = v; })
      .def_readwrite("measurement_birth", &GmPhdOptions::measurement_birth)
      .def_readwrite("birth_weight", &GmPhdOptions::birth_weight)
      .def_readwrite("birth_sigma_position", &GmPhdOptions::birth_sigma_position)
      .def_readwrite("birth_sigma_velocity", &GmPhdOptions::birth_sigma_velocity)
      .def("add_birth", &GmPhdOptions::add_birth, py::arg("weight"), py::arg("mean"), py::arg("cov"),
           "Adds a fixed birth component N(mean (4,), cov (4, 4)) of the given weight, born every scan.")
      .def_property_readonly("n_births", [](const GmPhdOptions& o) { return o.births.size(); })
      .def("check", &GmPhdOptions::check, "Raises ValueError naming the first bad field.")
      .def_static(
          "toolbox_scenario", &GmPhdOptions::toolbox_scenario,
          "Vo's toolbox demo: 4 births of weight 0.03 at (0,0), (400,-600), (-800,-200), (-200,800).");

  py::class_<StepReport>(m, "StepReport", "What one filter step did (counts).")
      .def_readonly("n_measurements", &StepReport::n_measurements)
      .def_readonly("n_rejected", &StepReport::n_rejected, "rows dropped for a NaN/inf coordinate")
      .def_readonly("n_gated", &StepReport::n_gated)
      .def_readonly("n_after_update", &StepReport::n_after_update)
      .def_readonly("n_after_prune", &StepReport::n_after_prune)
      .def_readonly("n_after_merge", &StepReport::n_after_merge)
      .def_readonly("n_components", &StepReport::n_components);

  using Filter = CvGmPhdFilter;
  py::class_<Filter>(m, "GmPhdFilter", R"doc(
GM-PHD filter (Vo and Ma 2006, Tables I-III) with labels, gating and optional track management.

step(Z) = predict() + update(Z): Kalman update of every component with every gated measurement,
w_j(z) = p_D w_j N(z; H m_j, S_j) / (kappa + sum_l p_D w_l N(z; H m_l, S_l)), then prune,
merge, cap and extract. Rows of Z with NaN/inf are dropped (StepReport.n_rejected).
)doc")
      .def(py::init([](const GmPhdOptions& options) { return make_filter(options); }), py::arg("options"))
      .def("predict", &Filter::predict)
      .def(
          "update",
          [](Filter& f, const py::object& Z) {
            const Filter::Measurements z = points_from(Z, "measurements", 2);
            py::gil_scoped_release release;
            return f.update(z);
          },
          py::arg("measurements"), "Update with (M, 2) measurements, then prune/merge/cap/extract.")
      .def(
          "step",
          [](Filter& f, const py::object& Z) {
            const Filter::Measurements z = points_from(Z, "measurements", 2);
            py::gil_scoped_release release;
            return f.step(z);
          },
          py::arg("measurements"), "predict() + update(measurements (M, 2)).")
      .def(
          "estimates",
          [](const Filter& f) {
            const auto& e = f.estimates();
            py::array_t<int64_t> ids(py::ssize_t(e.size()));
            Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> states(e.size(), 4);
            for (size_t i = 0; i < e.size(); ++i) {
              ids.mutable_at(i) = int64_t(e[i].id);
              states.row(i) = e[i].state.transpose();
            }
            return py::make_tuple(ids, states);
          },
          "(ids (K,) int64, states (K, 4) [x, y, vx, vy]) of the last update.")
      .def(
          "estimate_weights",
          [](const Filter& f) {
            Eigen::VectorXd w(f.estimates().size());
            for (size_t i = 0; i < f.estimates().size(); ++i) w[i] = f.estimates()[i].weight;
            return w;
          },
          "(K,) the weight of the component each estimate was read from.")
      .def(
          "components",
          [](const Filter& f) {
            const auto& c = f.components();
            Eigen::VectorXd w(c.size());
            Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> means(c.size(), 4);
            py::array_t<double> covs({py::ssize_t(c.size()), py::ssize_t(4), py::ssize_t(4)});
            py::array_t<int64_t> labels(py::ssize_t(c.size()));
            auto cv = covs.mutable_unchecked<3>();
            for (size_t i = 0; i < c.size(); ++i) {
              w[i] = c[i].weight;
              means.row(i) = c[i].mean.transpose();
              labels.mutable_at(i) = int64_t(c[i].label);
              for (int r = 0; r < 4; ++r)
                for (int k = 0; k < 4; ++k) cv(i, r, k) = c[i].cov(r, k);
            }
            return py::make_tuple(w, means, covs, labels);
          },
          "(weights (J,), means (J, 4), covs (J, 4, 4), labels (J,)) of the mixture.")
      .def("reset", &Filter::reset);
}

void register_metrics(py::module_ m) {
  m.def(
      "ospa",
      [](const py::object& X, const py::object& Y, double c, double p) {
        return ospa(points_from(X, "X"), points_from(Y, "Y"), c, p).distance;
      },
      py::arg("X"), py::arg("Y"), py::arg("c") = 100.0, py::arg("p") = 1.0, R"doc(
OSPA distance (Schuhmacher, Vo, Vo 2008, eq. 3) between point sets X (n, d) and Y (m, d):
d = ((min_pi sum_i min(c, |x_i - y_pi(i)|)^p + c^p |m - n|) / max(m, n))^(1/p); 0 for two empty sets.
)doc");
  m.def(
      "ospa_components",
      [](const py::object& X, const py::object& Y, double c, double p) {
        const OspaResult r = ospa(points_from(X, "X"), points_from(Y, "Y"), c, p);
        return py::make_tuple(r.distance, r.localisation, r.cardinality);
      },
      py::arg("X"), py::arg("Y"), py::arg("c") = 100.0, py::arg("p") = 1.0,
      "(distance, localisation, cardinality) parts of OSPA, as Vo's ospa_dist.m.");
  m.def(
      "gospa",
      [](const py::object& X, const py::object& Y, double c, double p) {
        const GospaResult r = gospa(points_from(X, "X"), points_from(Y, "Y"), c, p);
        py::dict d;
        d["distance"] = r.distance;
        d["localisation"] = r.localisation;
        d["missed"] = r.missed;
        d["false_alarms"] = r.false_alarms;
        d["n_missed"] = r.n_missed;
        d["n_false"] = r.n_false;
        return d;
      },
      py::arg("X"), py::arg("Y"), py::arg("c") = 100.0, py::arg("p") = 1.0,
      "GOSPA, alpha = 2 (Rahmathullah et al. 2017): dict with distance and its parts.");
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_tracking, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.tracking compiled kernels (use rigsense.tracking)";
  rigsense::python::register_gm_phd(m);
  rigsense::python::register_metrics(m);
}
