#pragma once
// Gaussian-mixture PHD filter (Vo and Ma, "The Gaussian mixture probability hypothesis density
// filter", IEEE TSP 54(11), 2006), linear-Gaussian model, fixed state size N, measurement size M.
//
//   predict (Table I, step 2):  w <- p_S w,  m <- F m,  P <- F P F' + Q;  births appended
//   update  (step 3-4):  for each z:  w_j(z) = p_D w_j q_j(z) / (kappa + sum_l p_D w_l q_l(z)),
//            q_j(z) = N(z; H m_j, S_j), S_j = H P_j H' + R, m_j(z) = m_j + K_j (z - H m_j),
//            P_j <- (I - K_j H) P_j;  missed detections (1 - p_D) w_j
//   gating  (Vo's gate_meas_gms.m): only measurements inside some component's gate
//            (z - H m_j)' S_j^-1 (z - H m_j) < gate_threshold enter the update
//   reduce  (Table II): prune, merge, cap (gaussian_mixture.hpp)
//   extract (Table III): components with w > 0.5, round(w) copies each ("toolbox" extraction), or
//            one labelled track per label with confirmation and deletion (track_manager.hpp).
//
// Labels (track identities) ride on the components: births get fresh labels, updates keep the
// label of the predicted component, merges the label of the heaviest member ("the same object
// between two consecutive frames associated with the highest weight", report 001 §3.3).
//
// Measurement-driven birth (adaptive birth, Ristic, Clark, Vo, Vo 2012): after each update every
// measurement z spawns a birth component for the next scan at (z, zero velocity) with weight
// birth_weight * (1 - r(z)), r(z) = sum_j w_j(z) the share of z already explained by the mixture.
// Report 001 cites an entropy-distribution birth (Zhou, Li, He 2014) that also places births at
// measurements not covered by the current targets; docs/tracking.md says how the two relate.
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <functional>
#include <vector>

#include "rigsense/core/errors.hpp"
#include "rigsense/tracking/gaussian_mixture.hpp"
#include "rigsense/tracking/track_manager.hpp"

namespace rigsense::tracking {

/// chi2inv(0.999, 2) = -2 ln(0.001): the oracle's and Vo's toolbox gate for 2-D measurements.
inline constexpr double kGate999TwoDof = 13.815510557964274;

template <int N, int M, typename Scalar = double>
struct LinearGaussianModel {
  Eigen::Matrix<Scalar, N, N> F = Eigen::Matrix<Scalar, N, N>::Identity();  ///< state transition
  Eigen::Matrix<Scalar, N, N> Q = Eigen::Matrix<Scalar, N, N>::Identity();  ///< process noise
  Eigen::Matrix<Scalar, M, N> H = Eigen::Matrix<Scalar, M, N>::Identity();  ///< measurement matrix
  Eigen::Matrix<Scalar, M, M> R = Eigen::Matrix<Scalar, M, M>::Identity();  ///< measurement noise
  Scalar p_survival = 0.99, p_detection = 0.98;
  Scalar clutter_intensity = 1.5e-5;  ///< kappa = clutter rate x clutter density (per unit^M)

  void check() const {
    require(F.allFinite() && Q.allFinite() && H.allFinite() && R.allFinite(), "model",
            "matrices must be finite");
    require(p_survival > 0 && p_survival <= 1, "p_survival", "must be in (0, 1], got ", p_survival);
    require(p_detection > 0 && p_detection < 1, "p_detection", "must be in (0, 1), got ", p_detection);
    require(clutter_intensity > 0 && std::isfinite(clutter_intensity), "clutter_intensity",
            "must be positive and finite, got ", clutter_intensity);
  }
};

struct ReductionOptions {
  double prune_threshold = 1e-5;  ///< T in Table II
  double merge_threshold = 4.0;   ///< U in Table II (squared Mahalanobis distance)
  int max_components = 100;       ///< J_max
  double extract_threshold = 0.5;
  double gate_threshold = kGate999TwoDof;  ///< squared Mahalanobis; 0 turns gating off
  MergeStyle merge_style = MergeStyle::toolbox;
  MergedLabel merged_label = MergedLabel::heaviest;

  void check() const {
    require(prune_threshold >= 0 && std::isfinite(prune_threshold), "prune_threshold", "must be >= 0, got ",
            prune_threshold);
    require(merge_threshold >= 0 && std::isfinite(merge_threshold), "merge_threshold", "must be >= 0, got ",
            merge_threshold);
    require(max_components >= 1, "max_components", "must be >= 1, got ", max_components);
    require(extract_threshold >= 0 && std::isfinite(extract_threshold), "extract_threshold",
            "must be >= 0, got ", extract_threshold);
    require(gate_threshold >= 0, "gate_threshold", "must be >= 0 (0: no gating), got ", gate_threshold);
  }
};

template <int N, int M, typename Scalar = double>
struct MeasurementBirthOptions {
  bool enabled = false;
  double weight = 0.05;  ///< weight of a birth at a measurement nobody explains
  /// Birth covariance (position block from R is typical; velocity block wide enough for the
  /// fastest newcomer).
  Eigen::Matrix<Scalar, N, N> cov = Eigen::Matrix<Scalar, N, N>::Identity();
  /// Back-projection of a measurement to a state: x = H_pinv z (position from z, velocity 0).
  Eigen::Matrix<Scalar, N, M> state_from_measurement = Eigen::Matrix<Scalar, N, M>::Zero();

  void check() const {
    require(weight > 0 && weight <= 1, "birth_weight", "must be in (0, 1], got ", weight);
    require(cov.allFinite(), "birth_cov", "must be finite");
  }
};

struct StepReport {
  int n_measurements = 0;  ///< rows given
  int n_rejected = 0;      ///< rows dropped because a coordinate was NaN or infinite
  int n_gated = 0;         ///< measurements inside some gate (those that entered the update)
  int n_after_update = 0, n_after_prune = 0, n_after_merge = 0, n_components = 0;
};

template <int N, int M, typename Scalar = double>
class GmPhdFilter {
 public:
  using Component = GaussianComponent<N, Scalar>;
  using Components = ComponentList<N, Scalar>;
  using State = Eigen::Matrix<Scalar, N, 1>;
  using StateCov = Eigen::Matrix<Scalar, N, N>;
  using Measurement = Eigen::Matrix<Scalar, M, 1>;
  using Measurements = Eigen::Matrix<Scalar, Eigen::Dynamic, M, Eigen::RowMajor>;
  using Estimates = EstimateList<N, Scalar>;
  using Model = LinearGaussianModel<N, M, Scalar>;
  using BirthOptions = MeasurementBirthOptions<N, M, Scalar>;

  /// `labelled` false: the oracle's extraction (round(w) copies of each heavy component, ids are
  /// the component labels, possibly repeated); true: TrackManager with `tracks`.
  GmPhdFilter(const Model& model, const ReductionOptions& reduction, bool labelled = false,
              const TrackOptions& tracks = {}, const BirthOptions& measurement_birth = {})
      : model_(model),
        reduction_(reduction),
        labelled_(labelled),
        tracks_(tracks),
        measurement_birth_(measurement_birth) {
    model_.check();
    reduction_.check();
    if (measurement_birth_.enabled) measurement_birth_.check();
  }

  /// A fixed birth component, added at every prediction (with a fresh label each time).
  void add_birth(Scalar weight, const State& mean, const StateCov& cov) {
    require(weight > 0 && std::isfinite(weight), "weight", "must be positive and finite, got ", weight);
    require(mean.allFinite(), "mean", "must be finite");
    require(cov.allFinite() && cov.isApprox(cov.transpose()), "cov", "must be finite and symmetric");
    Component c;
    c.weight = weight;
    c.mean = mean;
    c.cov = cov;
    births_.push_back(c);
  }
  const Components& births() const { return births_; }

  /// Predicts the mixture one step and appends the births (fixed and measurement-driven).
  void predict() {
    for (Component& c : components_) {
      c.weight *= model_.p_survival;
      c.mean = model_.F * c.mean;
      c.cov = model_.F * c.cov * model_.F.transpose() + model_.Q;
    }
    for (Component c : pending_births_) {
      c.mean = model_.F * c.mean;
      c.cov = model_.F * c.cov * model_.F.transpose() + model_.Q;
      components_.push_back(c);
    }
    pending_births_.clear();
    // Fixed births go first, like the oracle's concatenation order (births, survivors).
    Components births = births_;
    for (Component& c : births) c.label = next_label_++;
    components_.insert(components_.begin(), births.begin(), births.end());
    predicted_ = true;
  }

  /// Update with the measurements (one per row), then prune, merge, cap and extract. Rows with
  /// a non-finite coordinate are dropped (counted in the report). Calls predict() first if the
  /// last call was not predict().
  StepReport update(const Eigen::Ref<const Measurements>& measurements) {
    if (!predicted_) predict();
    predicted_ = false;
    StepReport report;
    report.n_measurements = int(measurements.rows());
    Measurements Z(measurements.rows(), M);
    int n_finite = 0;
    for (Eigen::Index r = 0; r < measurements.rows(); ++r) {
      if (measurements.row(r).allFinite()) Z.row(n_finite++) = measurements.row(r);
    }
    report.n_rejected = report.n_measurements - n_finite;

    const int J = int(components_.size());
    innovation_.resize(J);
    for (int j = 0; j < J; ++j) innovation_[j] = Innovation(components_[j], model_);

    gated_.clear();
    for (int r = 0; r < n_finite; ++r) {
      const Measurement z = Z.row(r).transpose();
      bool inside = reduction_.gate_threshold <= 0;
      for (int j = 0; j < J && !inside; ++j) inside = innovation_[j].distance2(z) < reduction_.gate_threshold;
      if (inside) gated_.push_back(r);
    }
    report.n_gated = int(gated_.size());

    const Scalar prune = Scalar(reduction_.prune_threshold);
    detection_.resize(J);
    for (int j = 0; j < J; ++j) {
      detection_[j] =
          detection_probability_ ? detection_probability_(components_[j].mean) : model_.p_detection;
    }
    Components updated;
    updated.reserve(J * (1 + gated_.size()));
    for (int j = 0; j < J; ++j) {  // missed detections
      Component c = components_[j];
      c.weight *= (1 - detection_[j]);
      if (c.weight > prune) updated.push_back(c);
    }
    int n_after_update = J;
    likelihood_.resize(J);
    for (const int r : gated_) {
      const Measurement z = Z.row(r).transpose();
      Scalar denominator = model_.clutter_intensity;
      for (int j = 0; j < J; ++j) {
        likelihood_[j] = detection_[j] * components_[j].weight * innovation_[j].density(z);
        denominator += likelihood_[j];
      }
      Scalar explained = 0;
      for (int j = 0; j < J; ++j) {
        const Scalar w = likelihood_[j] / denominator;
        explained += w;
        if (!(w > prune)) continue;
        Component c;
        c.weight = w;
        c.mean = components_[j].mean + innovation_[j].gain * (z - innovation_[j].predicted);
        c.cov = innovation_[j].cov_updated;
        c.label = components_[j].label;
        updated.push_back(c);
      }
      n_after_update += J;
      if (measurement_birth_.enabled) add_measurement_birth(z, explained);
    }
    if (measurement_birth_.enabled) {  // measurements outside every gate are wholly unexplained
      for (int r = 0, g = 0; r < n_finite; ++r) {
        if (g < int(gated_.size()) && gated_[g] == r) {
          ++g;
          continue;
        }
        add_measurement_birth(Z.row(r).transpose(), 0);
      }
    }
    report.n_after_update = n_after_update;
    report.n_after_prune = int(updated.size());
    components_ = merge_components<N, Scalar>(updated, Scalar(reduction_.merge_threshold),
                                              reduction_.merge_style, reduction_.merged_label);
    report.n_after_merge = int(components_.size());
    cap_components<N, Scalar>(components_, reduction_.max_components);
    report.n_components = int(components_.size());
    extract();
    return report;
  }

  /// A state-dependent detection probability p_D(x) for the next updates (an occlusion map: 0
  /// where a hand covers the object); empty: the model's constant p_detection.
  void set_detection_probability(std::function<Scalar(const State&)> p_detection) {
    detection_probability_ = std::move(p_detection);
  }

  /// predict() then update().
  StepReport step(const Eigen::Ref<const Measurements>& measurements) {
    predict();
    return update(measurements);
  }

  /// The estimates of the last update (see the constructor for the two extraction styles).
  const Estimates& estimates() const { return estimates_; }
  const Components& components() const { return components_; }
  const Model& model() const { return model_; }

  /// Forgets every component and track (the births stay).
  void reset() {
    components_.clear();
    pending_births_.clear();
    estimates_.clear();
    tracks_.reset();
    predicted_ = false;
  }

 private:
  /// What the update needs of one predicted component, computed once per scan.
  struct Innovation {
    Measurement predicted;
    Eigen::Matrix<Scalar, M, M> S_inverse;
    Eigen::Matrix<Scalar, N, M> gain;
    StateCov cov_updated;
    Scalar normaliser = 0;  ///< 1 / sqrt((2 pi)^M det S)
    Innovation() = default;
    Innovation(const Component& c, const Model& model) {
      predicted = model.H * c.mean;
      const Eigen::Matrix<Scalar, N, M> PHt = c.cov * model.H.transpose();
      const Eigen::Matrix<Scalar, M, M> S = model.H * PHt + model.R;
      S_inverse = S.inverse();
      gain = PHt * S_inverse;
      cov_updated = c.cov - gain * model.H * c.cov;
      cov_updated = Scalar(0.5) * (cov_updated + cov_updated.transpose()).eval();
      normaliser = Scalar(1) / std::sqrt(std::pow(Scalar(2 * M_PI), Scalar(M)) * S.determinant());
    }
    Scalar distance2(const Measurement& z) const {
      const Measurement nu = z - predicted;
      return nu.dot(S_inverse * nu);
    }
    Scalar density(const Measurement& z) const { return normaliser * std::exp(Scalar(-0.5) * distance2(z)); }
    EIGEN_MAKE_ALIGNED_OPERATOR_NEW
  };

  void add_measurement_birth(const Measurement& z, Scalar explained) {
    const Scalar w = Scalar(measurement_birth_.weight) * std::max(Scalar(0), Scalar(1) - explained);
    if (!(w > Scalar(reduction_.prune_threshold))) return;
    Component c;
    c.weight = w;
    c.mean = measurement_birth_.state_from_measurement * z;
    c.cov = measurement_birth_.cov;
    c.label = next_label_++;
    pending_births_.push_back(c);
  }

  void extract() {
    if (labelled_) {
      estimates_ = tracks_.update(components_, Scalar(reduction_.extract_threshold), next_label_);
      return;
    }
    estimates_.clear();
    for (const Component& c : components_) {
      if (!(c.weight > reduction_.extract_threshold)) continue;
      // numpy's round (half to even) like the oracle; int(round(w)) copies
      const int copies = int(std::nearbyint(c.weight));
      for (int k = 0; k < copies; ++k) {
        TrackEstimate<N, Scalar> e;
        e.id = c.label;
        e.state = c.mean;
        e.weight = c.weight;
        estimates_.push_back(e);
      }
    }
  }

  Model model_;
  ReductionOptions reduction_;
  bool labelled_;
  TrackManager<N, Scalar> tracks_;
  BirthOptions measurement_birth_;
  Components births_, components_, pending_births_;
  Estimates estimates_;
  TrackLabel next_label_ = 1;
  bool predicted_ = false;
  std::vector<Innovation, Eigen::aligned_allocator<Innovation>> innovation_;
  std::vector<int> gated_;
  std::vector<Scalar> likelihood_, detection_;
  std::function<Scalar(const State&)> detection_probability_;
};

}  // namespace rigsense::tracking
