// face::head_pose_multi_view (include/rigsense/face/head_pose_multi_view.hpp has the model): compiled once
// here.
#include "rigsense/face/head_pose_multi_view.hpp"

#include <cmath>
#include <limits>

namespace rigsense::face {
namespace {

Eigen::Matrix3d skew_of(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

/// The model points' pixels in each used view (rows in model order).
struct ViewObservations {
  Eigen::Matrix3d camera_from_world;
  geometry::Intrinsics<double> intrinsics;
  geometry::PnPPixels<double> pixels;
};

/// Pixel residual of a camera-frame point against model point i's pixel (distortion-free).
Eigen::Vector2d pixel_residual(const ViewObservations& v, const Eigen::Vector3d& x_in_camera, int i) {
  const auto& K = v.intrinsics;
  const double iz = 1.0 / x_in_camera.z();
  return {K.fx * x_in_camera.x() * iz + K.skew * x_in_camera.y() * iz + K.cx - v.pixels(i, 0),
          K.fy * x_in_camera.y() * iz + K.cy - v.pixels(i, 1)};
}

/// Sum of squared residuals; +inf when a point is not in front of a camera.
double multi_view_cost(const std::vector<ViewObservations>& views, const FaceModel3D& model,
                       const Eigen::Matrix3d& world_from_head, const std::vector<Eigen::Vector3d>& t) {
  double cost = 0;
  for (size_t k = 0; k < views.size(); ++k) {
    const Eigen::Matrix3d camera_from_head = views[k].camera_from_world * world_from_head;
    for (int i = 0; i < model.size(); ++i) {
      const Eigen::Vector3d x = camera_from_head * model.points_in_head_m.row(i).transpose() + t[k];
      if (!(x.z() > 1e-9)) return std::numeric_limits<double>::infinity();
      cost += pixel_residual(views[k], x, i).squaredNorm();
    }
  }
  return cost;
}

}  // namespace

MultiViewHeadPoseResult head_pose_multi_view(const std::vector<HeadPoseView>& views, const FaceModel3D& model,
                                             const MultiViewHeadPoseOptions& options) {
  options.check();
  MultiViewHeadPoseResult out;
  const size_t n_views = views.size();
  out.view_used.assign(n_views, false);
  out.head_in_camera_m.assign(n_views, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  if (views.empty()) {
    out.message = "no views";
    return out;
  }
  // Each view's own pose.
  std::vector<HeadPoseResult> single(n_views);
  for (size_t k = 0; k < n_views; ++k) {
    try {
      single[k] = head_pose(views[k].landmarks, views[k].intrinsics, model, options.single_view);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("views[" + std::to_string(k) + "]: " + e.what());
    }
    if (single[k].success &&
        (out.reference_view < 0 ||
         std::abs(single[k].yaw_rad) < std::abs(single[size_t(out.reference_view)].yaw_rad))) {
      out.reference_view = int(k);
    }
  }
  if (out.reference_view < 0) {
    out.message = "no view's own head pose succeeded: " + single.front().message;
    return out;
  }
  if (options.reference_view >= 0) {
    require(size_t(options.reference_view) < n_views, "reference_view", "is ", options.reference_view,
            " for ", n_views, " views");
    if (!single[size_t(options.reference_view)].success) {
      out.message =
          "the reference view's own head pose failed: " + single[size_t(options.reference_view)].message;
      out.reference_view = -1;
      return out;
    }
    out.reference_view = options.reference_view;
  }
  const auto world_rotation_of = [&](size_t k) -> Eigen::Matrix3d {
    return views[k].world_from_camera.rotation() * single[k].pose.R();
  };
  const Eigen::Matrix3d reference = world_rotation_of(size_t(out.reference_view));
  // The face's direction is along the head frame's z axis (face_model_3d.hpp): the angle
  // between two views' z axes in the world is the angle between their face directions.
  const double cos_gate = std::cos(options.max_view_disagreement_deg * 3.14159265358979323846 / 180.0);
  std::vector<ViewObservations> used;
  std::vector<size_t> used_index;
  std::vector<Eigen::Vector3d> t;
  for (size_t k = 0; k < n_views; ++k) {
    if (!single[k].success) {
      out.message += "views[" + std::to_string(k) + "] left out: " + single[k].message + "; ";
      continue;
    }
    if (world_rotation_of(k).col(2).dot(reference.col(2)) < cos_gate) {
      out.message += "views[" + std::to_string(k) + "] left out: its face direction is more than " +
                     std::to_string(options.max_view_disagreement_deg) + " deg from the reference view's; ";
      continue;
    }
    ViewObservations v;
    v.camera_from_world = views[k].world_from_camera.rotation().transpose();
    v.intrinsics = views[k].intrinsics;
    v.pixels = model_pixels(views[k].landmarks, model);  // checked by head_pose above
    used.push_back(v);
    used_index.push_back(k);
    // The view's own position, taken into the joint frame: the start is the reference's rotation,
    // so keep where the view put the head's origin.
    t.push_back(single[k].pose.t());
  }

  // Levenberg-Marquardt on (omega, t_1..t_N).
  Eigen::Matrix3d R = reference;
  const int n_params = 3 + 3 * int(used.size());
  double cost = multi_view_cost(used, model, R, t);
  double lambda = options.initial_damping;
  for (out.iterations = 0; out.iterations < options.max_iterations && std::isfinite(cost); ++out.iterations) {
    Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(n_params, n_params);
    Eigen::VectorXd Jtr = Eigen::VectorXd::Zero(n_params);
    for (size_t k = 0; k < used.size(); ++k) {
      const auto& v = used[k];
      for (int i = 0; i < model.size(); ++i) {
        const Eigen::Vector3d X_world = R * model.points_in_head_m.row(i).transpose();
        const Eigen::Vector3d x = v.camera_from_world * X_world + t[k];
        const double iz = 1.0 / x.z();
        const auto& K = v.intrinsics;
        Eigen::Matrix<double, 2, 3> dpix_dx;
        dpix_dx << K.fx * iz, K.skew * iz, -(K.fx * x.x() + K.skew * x.y()) * iz * iz, 0, K.fy * iz,
            -K.fy * x.y() * iz * iz;
        Eigen::Matrix<double, 2, Eigen::Dynamic> J =
            Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, n_params);
        J.leftCols<3>() = dpix_dx * (-v.camera_from_world * skew_of(X_world));
        J.middleCols<3>(3 + 3 * int(k)) = dpix_dx;
        const Eigen::Vector2d r = pixel_residual(v, x, i);
        JtJ.noalias() += J.transpose() * J;
        Jtr.noalias() += J.transpose() * r;
      }
    }
    bool improved = false;
    Eigen::VectorXd step;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      step = -A.ldlt().solve(Jtr);
      const Eigen::Vector3d omega = step.head<3>();
      const Eigen::Matrix3d R_new =
          omega.norm() > 0 ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix() * R : R;
      std::vector<Eigen::Vector3d> t_new = t;
      for (size_t k = 0; k < used.size(); ++k) t_new[k] += step.segment<3>(3 + 3 * int(k));
      const double new_cost = multi_view_cost(used, model, R_new, t_new);
      if (new_cost < cost) {
        R = R_new, t = t_new, cost = new_cost, lambda = std::max(lambda / 10, 1e-12), improved = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved || step.norm() < options.step_tolerance) break;
  }
  if (!std::isfinite(cost)) {
    out.message += "the joint fit put a point behind a camera";
    return out;
  }
  out.success = true;
  out.world_from_head = R;
  out.views_used = int(used.size());
  for (size_t k = 0; k < used.size(); ++k) {
    out.view_used[used_index[k]] = true;
    out.head_in_camera_m[used_index[k]] = t[k];
  }
  out.rms_residual_px = std::sqrt(cost / double(used.size() * size_t(model.size())));
  return out;
}

}  // namespace rigsense::face
