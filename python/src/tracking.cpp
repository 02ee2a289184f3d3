// rigsense._tracking: bindings of include/rigsense/tracking/.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "module_common.hpp"
#include "numpy_views.hpp"
#include "options_arguments.hpp"
#include "rigsense/tracking/clear_mot.hpp"
#include "rigsense/tracking/cv_gm_phd.hpp"
#include "rigsense/tracking/ospa.hpp"
#include "rigsense/tracking/table_tracker.hpp"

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
        set_options(py::cast(&options, py::return_value_policy::reference), kwargs, {"add_birth", "check"});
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

py::array_t<double> blob_centres(const std::vector<Blob>& blobs) {
  py::array_t<double> out({py::ssize_t(blobs.size()), py::ssize_t(2)});
  auto o = out.mutable_unchecked<2>();
  for (size_t i = 0; i < blobs.size(); ++i) {
    o(i, 0) = blobs[i].centre_px.x();
    o(i, 1) = blobs[i].centre_px.y();
  }
  return out;
}
py::array_t<double> blob_areas(const std::vector<Blob>& blobs) {
  py::array_t<double> out(py::ssize_t(blobs.size()));
  for (size_t i = 0; i < blobs.size(); ++i) out.mutable_at(i) = blobs[i].area_px;
  return out;
}
py::array_t<int> blob_boxes(const std::vector<Blob>& blobs) {
  py::array_t<int> out({py::ssize_t(blobs.size()), py::ssize_t(4)});
  auto o = out.mutable_unchecked<2>();
  for (size_t i = 0; i < blobs.size(); ++i) {
    o(i, 0) = blobs[i].bbox.x;
    o(i, 1) = blobs[i].bbox.y;
    o(i, 2) = blobs[i].bbox.width;
    o(i, 3) = blobs[i].bbox.height;
  }
  return out;
}

/// What detect_table_objects returns: the table area and the blobs in it.
struct TableDetection {
  TableRegion table;
  TableObjects objects;
};

cv::Mat bgr_view(const py::array& bgr) {
  if (bgr.size() == 0) return cv::Mat();  // an empty frame: success=false, not an error
  return mat_view(bgr, "bgr", {CV_8U}, {3});
}

void register_table(py::module_ m) {
  py::class_<TableDetectionOptions>(m, "TableDetectionOptions", R"doc(
Options of the table / object detector (report 001 §3.3.1). Keyword arguments set fields.

table_value_threshold: V threshold for the white table (0: Otsu's on V, raised to at least
min_table_value); min_table_fraction: the
table blob's minimum share of the image; table_margin_px: rim removed from the table area;
edge_band_px: blobs this close to the outline are edge blobs (hands); min_object_area_px,
max_object_fraction: blob size limits; min_contrast: grey levels the Otsu classes must differ by
(below: a bare table); open_px: radius of the speckle-removing opening.
)doc")
      .def(py::init([](py::kwargs kwargs) {
        TableDetectionOptions options;
        set_options(py::cast(&options, py::return_value_policy::reference), kwargs);
        options.check();
        return options;
      }))
      .def_readwrite("table_value_threshold", &TableDetectionOptions::table_value_threshold)
      .def_readwrite("min_table_value", &TableDetectionOptions::min_table_value)
      .def_readwrite("min_table_fraction", &TableDetectionOptions::min_table_fraction)
      .def_readwrite("table_margin_px", &TableDetectionOptions::table_margin_px)
      .def_readwrite("edge_band_px", &TableDetectionOptions::edge_band_px)
      .def_readwrite("min_object_area_px", &TableDetectionOptions::min_object_area_px)
      .def_readwrite("max_object_fraction", &TableDetectionOptions::max_object_fraction)
      .def_readwrite("min_contrast", &TableDetectionOptions::min_contrast)
      .def_readwrite("open_px", &TableDetectionOptions::open_px)
      .def("check", &TableDetectionOptions::check);

  py::class_<TableDetection>(m, "TableDetection", "Result of detect_table_objects.")
      .def_property_readonly(
          "success", [](const TableDetection& d) { return d.objects.success; },
          "False when the frame is empty or no table was found.")
      .def_property_readonly("table_found", [](const TableDetection& d) { return d.table.success; })
      .def_property_readonly("table_mask",
                             [](const TableDetection& d) -> py::object {
                               if (d.table.mask.empty()) return py::none();
                               return to_numpy<uint8_t>(d.table.mask.clone());
                             })
      .def_property_readonly("table_outline",
                             [](const TableDetection& d) {
                               py::array_t<int> out({py::ssize_t(d.table.outline.size()), py::ssize_t(2)});
                               for (size_t i = 0; i < d.table.outline.size(); ++i) {
                                 out.mutable_at(i, 0) = d.table.outline[i].x;
                                 out.mutable_at(i, 1) = d.table.outline[i].y;
                               }
                               return out;
                             })
      .def_property_readonly(
          "centres", [](const TableDetection& d) { return blob_centres(d.objects.objects); },
          "(K, 2) blob centres (u, v) in pixels")
      .def_property_readonly("areas", [](const TableDetection& d) { return blob_areas(d.objects.objects); })
      .def_property_readonly(
          "bboxes", [](const TableDetection& d) { return blob_boxes(d.objects.objects); },
          "(K, 4) int (x, y, width, height)")
      .def_property_readonly(
          "edge_centres", [](const TableDetection& d) { return blob_centres(d.objects.edge_blobs); },
          "blobs touching the table outline (hands)")
      .def_property_readonly("edge_bboxes",
                             [](const TableDetection& d) { return blob_boxes(d.objects.edge_blobs); })
      .def_property_readonly("object_mask",
                             [](const TableDetection& d) -> py::object {
                               if (d.objects.object_mask.empty()) return py::none();
                               return to_numpy<uint8_t>(d.objects.object_mask.clone());
                             })
      .def_property_readonly("grey_threshold",
                             [](const TableDetection& d) { return d.objects.grey_threshold; })
      .def_property_readonly("contrast", [](const TableDetection& d) { return d.objects.contrast; });

  m.def(
      "detect_table_objects",
      [](const py::array& bgr, std::optional<TableDetectionOptions> options) {
        const TableDetectionOptions o = options.value_or(TableDetectionOptions{});
        const cv::Mat image = bgr_view(bgr);
        TableDetection d;
        py::gil_scoped_release release;
        d.table = detect_table(image, o);
        d.objects = detect_objects(image, d.table, o);
        return d;
      },
      py::arg("bgr"), py::arg("options") = py::none(), R"doc(
Objects on a white table (report 001 §3.3.1): HSV, global threshold of V, the largest bright blob
(its convex hull) as the table; inside it grey + Otsu, dark blobs as objects (area, centre, box);
blobs touching the table outline are edge blobs (hands). No table or an empty frame:
success=False.

Parameters
----------
bgr : (H, W, 3) uint8 BGR image
options : TableDetectionOptions
)doc");

  py::class_<TableTrackerOptions>(
      m, "TableTrackerOptions",
      "detection (TableDetectionOptions), filter (GmPhdOptions in pixels/frames), and "
      "the pick-up thresholds lift_threshold_m, rest_frames.")
      .def(py::init([](py::kwargs kwargs) {
        TableTrackerOptions options;
        set_options(py::cast(&options, py::return_value_policy::reference), kwargs);
        options.check();
        return options;
      }))
      .def_readwrite("detection", &TableTrackerOptions::detection)
      .def_readwrite("filter", &TableTrackerOptions::filter)
      .def_property(
          "lift_threshold_m", [](const TableTrackerOptions& o) { return o.pickup.lift_threshold_m; },
          [](TableTrackerOptions& o, double v) { o.pickup.lift_threshold_m = v; })
      .def_property(
          "rest_frames", [](const TableTrackerOptions& o) { return o.pickup.rest_frames; },
          [](TableTrackerOptions& o, int v) { o.pickup.rest_frames = v; })
      .def_readwrite("depth_window_px", &TableTrackerOptions::depth_window_px);

  py::class_<TableFrame>(m, "TableFrame", "One frame of TableObjectTracker.process.")
      .def_readonly("success", &TableFrame::success)
      .def_property_readonly("ids",
                             [](const TableFrame& f) {
                               py::array_t<int64_t> ids(py::ssize_t(f.objects.size()));
                               for (size_t i = 0; i < f.objects.size(); ++i)
                                 ids.mutable_at(i) = f.objects[i].id;
                               return ids;
                             })
      .def_property_readonly(
          "centres",
          [](const TableFrame& f) {
            Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor> c(f.objects.size(), 2);
            for (size_t i = 0; i < f.objects.size(); ++i) c.row(i) = f.objects[i].centre_px.transpose();
            return c;
          },
          "(K, 2) tracked centres in pixels")
      .def_property_readonly(
          "positions",
          [](const TableFrame& f) {
            Points3 p(f.objects.size(), 3);
            for (size_t i = 0; i < f.objects.size(); ++i) p.row(i) = f.objects[i].position_in_cam.transpose();
            return p;
          },
          "(K, 3) metres in the colour camera frame (NaN without depth)")
      .def_property_readonly(
          "heights",
          [](const TableFrame& f) {
            Eigen::VectorXd h(f.objects.size());
            for (size_t i = 0; i < f.objects.size(); ++i) h[i] = f.objects[i].height_m;
            return h;
          },
          "(K,) metres above the table plane (F15 getObjectTableDistance)")
      .def_readonly("slots", &TableFrame::slots, "[o1.x, o1.y, o1.z, o1.state, o2.x, o2.y, o2.z, o2.state]")
      .def_property_readonly(
          "events",
          [](const TableFrame& f) {
            py::list out;
            for (const auto& e : f.events)
              out.append(py::make_tuple(e.id, e.frame,
                                        e.reason == PickupReason::lifted ? "lifted" : "vanished_under_hand"));
            return out;
          },
          "pick-ups this frame: (id, frame, 'lifted' | 'vanished_under_hand')")
      .def_property_readonly("detections",
                             [](const TableFrame& f) { return blob_centres(f.detections.objects); })
      .def_property_readonly("hands", [](const TableFrame& f) { return blob_boxes(f.detections.edge_blobs); })
      .def_property_readonly("plane", [](const TableFrame& f) {
        return py::make_tuple(f.plane.success, f.plane.normal, f.plane.offset, f.plane.rms_m);
      });

  py::class_<TableObjectTracker>(m, "TableObjectTracker", R"doc(
Detection + labelled GM-PHD tracking of the objects on a table, and with registered depth their
3-D positions, heights above the fitted table plane, the left/right slots and pick-up events.
)doc")
      .def(py::init([](std::optional<TableTrackerOptions> o) {
             return TableObjectTracker(o.value_or(TableTrackerOptions{}));
           }),
           py::arg("options") = py::none())
      .def(
          "process",
          [](TableObjectTracker& t, const py::array& bgr, const std::optional<py::array>& registered_depth,
             const std::optional<Eigen::Matrix3d>& K) {
            require(registered_depth.has_value() == K.has_value(), "K",
                    "give registered_depth and K together");
            const cv::Mat image = bgr_view(bgr);
            cv::Mat depth;
            std::optional<geometry::PinholeCamera<double>> camera;
            if (registered_depth) {
              depth = mat_view(*registered_depth, "registered_depth", {CV_32F}, {1});
              camera = geometry::PinholeCamera<double>(
                  geometry::Intrinsics<double>::from_matrix(*K, depth.cols, depth.rows));
            }
            py::gil_scoped_release release;
            return t.process(image, depth, camera);
          },
          py::arg("bgr"), py::arg("registered_depth") = py::none(), py::arg("K") = py::none(),
          "One frame: bgr (H, W, 3) uint8; registered_depth (H, W) float32 metres on the colour grid and the "
          "colour "
          "camera matrix K (3, 3), optional.")
      .def("refresh_table", &TableObjectTracker::refresh_table);
}

void register_clear_mot(py::module_ m) {
  py::class_<ClearMotAccumulator>(m, "ClearMot", R"doc(
CLEAR MOT (Bernardin and Stiefelhagen 2008): add_frame(truth_ids, truth_points, track_ids,
track_points) per frame; result() -> dict(mota, motp, misses, false_positives, id_switches,
truth, matches, id_switches_of_truth). Matches need distance < threshold.
)doc")
      .def(py::init<double>(), py::arg("threshold"))
      .def(
          "add_frame",
          [](ClearMotAccumulator& a, const std::vector<int64_t>& truth_ids, const py::object& truth_points,
             const std::vector<int64_t>& track_ids, const py::object& track_points) {
            const RowMatrix t = points_from(truth_points, "truth_points");
            const RowMatrix e = points_from(track_points, "track_points");
            a.add_frame(truth_ids, t, track_ids, e);
          },
          py::arg("truth_ids"), py::arg("truth_points"), py::arg("track_ids"), py::arg("track_points"))
      .def("result", [](const ClearMotAccumulator& a) {
        const ClearMot& r = a.result();
        py::dict d;
        d["mota"] = r.mota();
        d["motp"] = r.motp();
        d["truth"] = r.truth;
        d["matches"] = r.matches;
        d["misses"] = r.misses;
        d["false_positives"] = r.false_positives;
        d["id_switches"] = r.id_switches;
        d["id_switches_of_truth"] = r.id_switches_of_truth;
        return d;
      });

  m.def(
      "fit_table_plane",
      [](const Eigen::Ref<const Points3>& points, int iterations, double inlier_threshold_m,
         std::uint64_t seed) {
        PlaneFitOptions o;
        o.iterations = iterations;
        o.inlier_threshold_m = inlier_threshold_m;
        o.seed = seed;
        const TablePlane p = fit_table_plane(points, o);
        return py::make_tuple(p.success, p.normal, p.offset, p.n_inliers, p.rms_m);
      },
      py::arg("points"), py::arg("iterations") = 200, py::arg("inlier_threshold_m") = 0.01,
      py::arg("seed") = 1,
      "RANSAC + least-squares plane n.X + d = 0 (n towards the camera): (success, n, d, n_inliers, rms_m).");
}

}  // namespace
}  // namespace rigsense::python

PYBIND11_MODULE(_tracking, m) {
  rigsense::python::register_common(m);
  m.doc() = "rigsense.tracking compiled kernels (use rigsense.tracking)";
  rigsense::python::register_gm_phd(m);
  rigsense::python::register_metrics(m);
  rigsense::python::register_table(m);
  rigsense::python::register_clear_mot(m);
}
