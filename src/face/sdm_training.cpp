// train_sdm (include/rigsense/face/landmark_detector.hpp): the SDM cascade learned by ridge
// regression from perturbed initialisations (Xiong and De la Torre 2013, §3 and §4.1).
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "rigsense/face/landmark_detector.hpp"
#include "rigsense/face/landmark_error.hpp"
#include "sdm_features.hpp"

namespace rigsense::face {

void SdmTrainingOptions::check() const {
  require(!cell_px.empty() && cell_px.size() <= 32, "cell_px", "needs 1 to 32 stages, got ", cell_px.size());
  for (int c : cell_px) require(c >= 1 && c <= 64, "cell_px", "entries must be in [1, 64], got ", c);
  require(descriptor_dims >= 1 && descriptor_dims <= sdm::descriptor_size, "descriptor_dims",
          "must be in [1, 128], got ", descriptor_dims);
  require(std::isfinite(ridge) && ridge >= 0, "ridge", "must be >= 0, got ", ridge);
  require(perturbations >= 1 && perturbations <= 1000, "perturbations", "must be in [1, 1000], got ",
          perturbations);
  require(scale_sigma >= 0 && shift_sigma >= 0 && rotation_sigma_rad >= 0, "sigmas", "must be >= 0");
  require(reference_iod_px >= 8 && reference_iod_px <= 400, "reference_iod_px", "must be in [8, 400], got ",
          reference_iod_px);
}

namespace {
using MatrixXdR = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Generalised Procrustes mean of the true shapes, pupil distance `iod_px`, centred at the origin.
Landmarks procrustes_mean(const std::vector<SdmTrainingSample>& samples, double iod_px) {
  auto normalise = [iod_px](Landmarks shape) {
    shape.rowwise() -= shape.colwise().mean();
    return Landmarks(shape * (iod_px / interocular_px(shape)));
  };
  Landmarks mean = normalise(samples.front().truth);
  for (int iteration = 0; iteration < 4; ++iteration) {
    Landmarks sum = Landmarks::Zero(mean.rows(), 2);
    for (const auto& s : samples) sum += sdm::fit_similarity(s.truth, mean).apply(s.truth);
    mean = normalise(sum / double(samples.size()));
  }
  // Upright: the pupil line horizontal, pupil A (image left) at smaller x.
  const Eigen::RowVector2d d = mean.row(fgnet::pupil_b) - mean.row(fgnet::pupil_a);
  const double angle = -std::atan2(d.y(), d.x());
  const sdm::Similarity upright{std::cos(angle), std::sin(angle), 0, 0};
  return upright.apply(mean);
}

/// The FG-NET point that each point becomes in a left-right mirrored face: the nearest point of
/// the mirrored (upright, symmetric-ish) mean shape. Checked to be an involution that swaps the
/// pupils and keeps the chin, else InvalidArgument (the layout is then not the FG-NET one).
std::vector<int> mirror_permutation(const Landmarks& upright_mean) {
  const int n = int(upright_mean.rows());
  const double axis = 0.5 * (upright_mean(fgnet::pupil_a, 0) + upright_mean(fgnet::pupil_b, 0));
  std::vector<int> out(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::RowVector2d mirrored(2 * axis - upright_mean(i, 0), upright_mean(i, 1));
    Eigen::Index nearest = 0;
    (upright_mean.rowwise() - mirrored).rowwise().squaredNorm().minCoeff(&nearest);
    out[i] = int(nearest);
  }
  bool ok = out[fgnet::pupil_a] == fgnet::pupil_b && out[fgnet::chin] == fgnet::chin &&
            out[fgnet::outer_corner_a] == fgnet::outer_corner_b;
  for (int i = 0; i < n; ++i) ok = ok && out[out[i]] == i;
  require(ok, "mirror",
          "the mean shape gives no consistent left-right point pairing; train with mirror = false");
  return out;
}

SdmTrainingSample mirrored(const SdmTrainingSample& s, const std::vector<int>& permutation) {
  SdmTrainingSample out;
  cv::flip(s.grey, out.grey, 1);
  const double width = s.grey.cols - 1;  // pixel centres: x -> (W - 1) - x
  out.truth.resize(s.truth.rows(), 2);
  for (Eigen::Index i = 0; i < s.truth.rows(); ++i) {
    out.truth(permutation[i], 0) = width - s.truth(i, 0);
    out.truth(permutation[i], 1) = s.truth(i, 1);
  }
  out.box = cv::Rect(s.grey.cols - s.box.x - s.box.width, s.box.y, s.box.width, s.box.height);
  return out;
}

struct Initialisation {
  size_t sample;
  Landmarks shape;
};

std::vector<Initialisation> initialisations(const std::vector<SdmTrainingSample>& samples,
                                            const SdmModel& model, const SdmTrainingOptions& options) {
  std::mt19937 random(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Initialisation> out;
  out.reserve(samples.size() * size_t(options.perturbations));
  for (size_t i = 0; i < samples.size(); ++i) {
    const cv::Rect2d box = samples[i].box;
    const Landmarks start = mean_shape_in_box(model, box);
    out.push_back({i, start});
    const Eigen::RowVector2d centre(box.x + box.width / 2, box.y + box.height / 2);
    for (int j = 1; j < options.perturbations; ++j) {
      const double scale = std::exp(options.scale_sigma * normal(random));
      const double angle = options.rotation_sigma_rad * normal(random);
      const Eigen::RowVector2d shift(options.shift_sigma * box.width * normal(random),
                                     options.shift_sigma * box.height * normal(random));
      const sdm::Similarity jitter{scale * std::cos(angle), scale * std::sin(angle), 0, 0};
      Landmarks shape = start;
      for (Eigen::Index p = 0; p < shape.rows(); ++p) {
        const Eigen::RowVector2d r = shape.row(p) - centre;
        shape.row(p) = centre + shift + jitter.apply_linear(r.x(), r.y()).transpose();
      }
      out.push_back({i, shape});
    }
  }
  return out;
}

double mean_nme(const std::vector<SdmTrainingSample>& samples, const std::vector<Initialisation>& inits) {
  double sum = 0;
  for (const auto& init : inits) sum += normalised_mean_error(init.shape, samples[init.sample].truth);
  return sum / double(inits.size());
}

/// Top `dims` principal directions (128 x dims) and the mean of descriptor rows.
void descriptor_pca(const std::vector<float>& raw, size_t rows, int dims, SdmStage& stage) {
  const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, sdm::descriptor_size, Eigen::RowMajor>> d(
      raw.data(), Eigen::Index(rows), sdm::descriptor_size);
  const Eigen::RowVectorXd mean = d.cast<double>().colwise().mean();
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(sdm::descriptor_size, sdm::descriptor_size);
  constexpr Eigen::Index block = 8192;  // rows per product: bounded scratch
  for (Eigen::Index start = 0; start < Eigen::Index(rows); start += block) {
    const Eigen::Index count = std::min<Eigen::Index>(block, Eigen::Index(rows) - start);
    const Eigen::MatrixXd centred = d.middleRows(start, count).cast<double>().rowwise() - mean;
    covariance.noalias() += centred.transpose() * centred;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);  // ascending eigenvalues
  stage.descriptor_mean = mean.transpose().cast<float>();
  stage.descriptor_basis = eigen.eigenvectors().rightCols(dims).rowwise().reverse().cast<float>();
}
}  // namespace

SdmModel train_sdm(const std::vector<SdmTrainingSample>& given, const SdmTrainingOptions& options,
                   SdmTrainingReport* report) {
  options.check();
  require(!given.empty(), "samples", "is empty");
  const int n = fgnet::num_points;
  for (const auto& s : given) {
    require(!s.grey.empty() && s.grey.type() == CV_8UC1, "samples", "images must be non-empty CV_8UC1");
    require(s.truth.rows() == n && s.truth.allFinite(), "samples", "shapes must be finite (68, 2)");
    require(s.box.width > 0 && s.box.height > 0, "samples", "boxes must not be empty");
  }

  std::vector<SdmTrainingSample> flipped;
  if (options.mirror) {
    const std::vector<int> permutation = mirror_permutation(procrustes_mean(given, options.reference_iod_px));
    flipped = given;
    for (auto& s : flipped) s = mirrored(s, permutation);
    flipped.insert(flipped.begin(), given.begin(), given.end());
  }
  const std::vector<SdmTrainingSample>& samples = options.mirror ? flipped : given;

  SdmModel model;
  // Reference frame: the Procrustes mean, centred in a canvas with room for the largest patch.
  Landmarks mean = procrustes_mean(samples, options.reference_iod_px);
  const int margin = 2 * *std::max_element(options.cell_px.begin(), options.cell_px.end()) + 4;
  const Eigen::RowVector2d low = mean.colwise().minCoeff(), high = mean.colwise().maxCoeff();
  model.canvas_px = int(std::ceil((high - low).maxCoeff())) + 2 * margin;
  mean.rowwise() += Eigen::RowVector2d::Constant(model.canvas_px / 2.0) - (low + high) / 2;
  model.mean_shape_ref = mean;
  // Box frame: where the detector's box puts each point on average.
  model.mean_shape_box = Landmarks::Zero(n, 2);
  for (const auto& s : samples) {
    Landmarks u = s.truth;
    u.col(0) = (u.col(0).array() - s.box.x) / s.box.width;
    u.col(1) = (u.col(1).array() - s.box.y) / s.box.height;
    model.mean_shape_box += u;
  }
  model.mean_shape_box /= double(samples.size());

  std::vector<Initialisation> inits = initialisations(samples, model, options);
  if (report) report->mean_nme = {mean_nme(samples, inits)};
  const size_t count = inits.size();
  const int p = options.descriptor_dims, features = n * options.descriptor_dims;
  std::vector<float> raw(count * size_t(n) * sdm::descriptor_size);
  std::vector<sdm::Similarity> to_ref(count);
  sdm::ReferenceGradients gradients;

  for (int cell_px : options.cell_px) {
    SdmStage stage;
    stage.cell_px = cell_px;
    MatrixXdR Y(count, 2 * n);  // targets: true minus current shape, reference frame
    for (size_t i = 0; i < count; ++i) {
      const auto& sample = samples[inits[i].sample];
      to_ref[i] = sdm::fit_similarity(inits[i].shape, model.mean_shape_ref);
      gradients.compute(sample.grey, to_ref[i], model.canvas_px);
      const Landmarks current = to_ref[i].apply(inits[i].shape);
      sdm::raw_descriptors(gradients, current, cell_px, raw.data() + i * n * sdm::descriptor_size);
      Y.row(i) = (sdm::flatten(to_ref[i].apply(sample.truth)) - sdm::flatten(current)).transpose();
    }
    descriptor_pca(raw, count * size_t(n), p, stage);
    MatrixXdR X(count, features);
    for (size_t i = 0; i < count; ++i) {
      X.row(i) = sdm::project(stage, raw.data() + i * n * sdm::descriptor_size, n).cast<double>().transpose();
    }
    // Ridge on centred data; the bias absorbs the means: b = mean(Y) - R^T mean(X).
    const Eigen::RowVectorXd x_mean = X.colwise().mean(), y_mean = Y.colwise().mean();
    X.rowwise() -= x_mean;
    Y.rowwise() -= y_mean;
    Eigen::MatrixXd gram(features, features);
    gram.setZero();
    gram.selfadjointView<Eigen::Lower>().rankUpdate(X.transpose());
    gram = gram.selfadjointView<Eigen::Lower>();
    const double lambda = options.ridge * gram.trace() / features;
    gram.diagonal().array() += std::max(lambda, 1e-9);
    const Eigen::MatrixXd R = gram.ldlt().solve(X.transpose() * Y);
    stage.R = R.cast<float>();
    stage.b = (y_mean - x_mean * R).transpose().cast<float>();

    // Apply the stage to every initialisation (through the float model, as fit() will).
    for (size_t i = 0; i < count; ++i) {
      const Eigen::VectorXf phi = sdm::project(stage, raw.data() + i * n * sdm::descriptor_size, n);
      const Eigen::VectorXf step = stage.R.transpose() * phi + stage.b;
      const Landmarks current = to_ref[i].apply(inits[i].shape);
      const sdm::Similarity to_image = to_ref[i].inverse();
      for (int k = 0; k < n; ++k) {
        inits[i].shape.row(k) =
            to_image.apply(current(k, 0) + step(2 * k), current(k, 1) + step(2 * k + 1)).transpose();
      }
    }
    model.stages.push_back(std::move(stage));
    if (report) report->mean_nme.push_back(mean_nme(samples, inits));
  }
  return model;
}

}  // namespace rigsense::face
