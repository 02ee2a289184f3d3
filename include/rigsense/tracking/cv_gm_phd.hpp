#pragma once
// The GM-PHD filter for points moving in a plane: constant-velocity model, state [x, y, vx, vy],
// measurement [x, y] (Vo and Ma 2006 §VI; Vo's toolbox gen_model.m):
//   F = [I dt I; 0 I],   Q = sigma_v^2 B B',  B = [dt^2/2 I; dt I],   H = [I 0],   R = sigma_z^2 I.
// GmPhdOptions is what the Python contract exposes; make_filter() builds the templated filter.
#include <Eigen/Core>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/tracking/gm_phd.hpp"

namespace rigsense::tracking {

using CvGmPhdFilter = GmPhdFilter<4, 2, double>;

struct BirthComponent {
  double weight = 0.03;
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();  ///< [x, y, vx, vy]
  Eigen::Matrix4d cov = Eigen::Matrix4d::Identity() * 100.0;
};

struct GmPhdOptions {
  // model (defaults: Vo's toolbox demo)
  double dt = 1.0;        ///< s between scans
  double sigma_v = 5.0;   ///< process noise, acceleration std (units/s^2)
  double sigma_z = 10.0;  ///< measurement noise std (units)
  double p_survival = 0.99, p_detection = 0.98;
  double clutter_intensity = 1.5e-5;  ///< kappa = clutter rate / surveillance area (60 / 2000^2)
  // reduction and extraction (Table II/III)
  double prune_threshold = 1e-5, merge_threshold = 4.0;
  int max_components = 100;
  double extract_threshold = 0.5;
  double gate_threshold = kGate999TwoDof;  ///< 0: no gating
  MergeStyle merge_style = MergeStyle::toolbox;
  MergedLabel merged_label = MergedLabel::heaviest;
  std::vector<BirthComponent> births;
  // labelled tracks (off: the oracle's round(w)-copies extraction)
  bool labelled = false;
  TrackOptions tracks;
  // measurement-driven birth
  bool measurement_birth = false;
  double birth_weight = 0.05;
  double birth_sigma_position = 10.0;  ///< std of a measurement-born position (units)
  double birth_sigma_velocity = 15.0;  ///< std of a measurement-born velocity (units/s)

  void add_birth(double weight, const Eigen::Vector4d& mean, const Eigen::Matrix4d& cov) {
    require(weight > 0 && std::isfinite(weight), "weight", "must be positive and finite, got ", weight);
    require(mean.allFinite(), "mean", "must be finite");
    require(cov.allFinite() && cov.isApprox(cov.transpose()), "cov", "must be finite and symmetric");
    births.push_back({weight, mean, cov});
  }

  void check() const {
    require(dt > 0 && std::isfinite(dt), "dt", "must be positive and finite, got ", dt);
    require(sigma_v >= 0 && std::isfinite(sigma_v), "sigma_v", "must be >= 0 and finite, got ", sigma_v);
    require(sigma_z > 0 && std::isfinite(sigma_z), "sigma_z", "must be positive and finite, got ", sigma_z);
    require(birth_sigma_position > 0 && std::isfinite(birth_sigma_position), "birth_sigma_position",
            "must be positive and finite, got ", birth_sigma_position);
    require(birth_sigma_velocity > 0 && std::isfinite(birth_sigma_velocity), "birth_sigma_velocity",
            "must be positive and finite, got ", birth_sigma_velocity);
    model().check();
    reduction().check();
    tracks.check();
  }

  LinearGaussianModel<4, 2> model() const {
    LinearGaussianModel<4, 2> m;
    m.F.setIdentity();
    m.F.topRightCorner<2, 2>() = dt * Eigen::Matrix2d::Identity();
    Eigen::Matrix<double, 4, 2> B;
    B << dt * dt / 2, 0, 0, dt * dt / 2, dt, 0, 0, dt;
    m.Q = sigma_v * sigma_v * B * B.transpose();
    m.H.setZero();
    m.H.leftCols<2>().setIdentity();
    m.R = sigma_z * sigma_z * Eigen::Matrix2d::Identity();
    m.p_survival = p_survival;
    m.p_detection = p_detection;
    m.clutter_intensity = clutter_intensity;
    return m;
  }

  ReductionOptions reduction() const {
    ReductionOptions r;
    r.prune_threshold = prune_threshold;
    r.merge_threshold = merge_threshold;
    r.max_components = max_components;
    r.extract_threshold = extract_threshold;
    r.gate_threshold = gate_threshold;
    r.merge_style = merge_style;
    r.merged_label = merged_label;
    return r;
  }

  MeasurementBirthOptions<4, 2> birth() const {
    MeasurementBirthOptions<4, 2> b;
    b.enabled = measurement_birth;
    b.weight = birth_weight;
    b.cov = Eigen::Vector4d(
                birth_sigma_position * birth_sigma_position, birth_sigma_position * birth_sigma_position,
                birth_sigma_velocity * birth_sigma_velocity, birth_sigma_velocity * birth_sigma_velocity)
                .asDiagonal();
    b.state_from_measurement.setZero();
    b.state_from_measurement.topRows<2>().setIdentity();
    return b;
  }

  /// Vo's toolbox demo: four births of weight 0.03 at (0, 0), (400, -600), (-800, -200),
  /// (-200, 800), covariance diag(10^2).
  static GmPhdOptions toolbox_scenario() {
    GmPhdOptions o;
    const Eigen::Matrix4d P = Eigen::Vector4d::Constant(100.0).asDiagonal();
    for (const auto& xy : {Eigen::Vector2d(0, 0), Eigen::Vector2d(400, -600), Eigen::Vector2d(-800, -200),
                           Eigen::Vector2d(-200, 800)}) {
      o.add_birth(0.03, Eigen::Vector4d(xy.x(), xy.y(), 0, 0), P);
    }
    return o;
  }
};

/// The filter the options describe (checked).
inline CvGmPhdFilter make_filter(const GmPhdOptions& options) {
  options.check();
  CvGmPhdFilter filter(options.model(), options.reduction(), options.labelled, options.tracks,
                       options.birth());
  for (const BirthComponent& b : options.births) filter.add_birth(b.weight, b.mean, b.cov);
  return filter;
}

}  // namespace rigsense::tracking
