// GM-PHD filter: the slab merge against a plain all-pairs merge (Vo's gaus_merge.m written out),
// a single target tracked through clutter, labels kept, bad input, and both scalar types.
#include <gtest/gtest.h>

#include <random>

#include "rigsense/tracking/cv_gm_phd.hpp"

namespace rigsense::tracking {
namespace {

template <int N>
ComponentList<N, double> random_components(int n, std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> position(-spread, spread), weight(0.001, 1.0), var(5.0, 60.0);
  ComponentList<N, double> out(n);
  for (int i = 0; i < n; ++i) {
    out[i].weight = weight(rng);
    for (int d = 0; d < N; ++d) out[i].mean(d) = position(rng);
    Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Random();
    out[i].cov = A * A.transpose() + var(rng) * Eigen::Matrix<double, N, N>::Identity();
    out[i].label = TrackLabel(i + 1);
  }
  return out;
}

/// The oracle's loop: argmax weight over the remaining, test every remaining one.
template <int N>
ComponentList<N, double> all_pairs_merge(const ComponentList<N, double>& in, double U, MergeStyle style) {
  std::vector<char> left(in.size(), 1);
  ComponentList<N, double> out;
  for (;;) {
    int j = -1;
    for (int i = 0; i < int(in.size()); ++i)
      if (left[i] && (j < 0 || in[i].weight > in[j].weight)) j = i;
    if (j < 0) break;
    GaussianComponent<N, double> m;
    m.weight = 0;
    m.mean.setZero();
    m.cov.setZero();
    m.label = in[j].label;
    std::vector<int> members;
    for (int i = 0; i < int(in.size()); ++i) {
      if (!left[i]) continue;
      const auto d = (in[i].mean - in[j].mean).eval();
      const double d2 =
          style == MergeStyle::toolbox ? d.dot(in[j].cov.inverse() * d) : d.dot(in[i].cov.inverse() * d);
      if (d2 <= U) members.push_back(i);
    }
    for (int i : members) {
      m.weight += in[i].weight;
      m.mean += in[i].weight * in[i].mean;
      m.cov += in[i].weight * in[i].cov;
      left[i] = 0;
    }
    m.mean /= m.weight;
    if (style == MergeStyle::paper)
      for (int i : members) m.cov += in[i].weight * (m.mean - in[i].mean) * (m.mean - in[i].mean).transpose();
    m.cov /= m.weight;
    out.push_back(m);
  }
  return out;
}

TEST(GaussianMixture, SlabMergeEqualsAllPairsMerge) {
  std::mt19937_64 rng(7);
  for (const MergeStyle style : {MergeStyle::toolbox, MergeStyle::paper}) {
    for (int trial = 0; trial < 20; ++trial) {
      const auto in = random_components<4>(150, rng, trial % 2 ? 60.0 : 400.0);
      const auto ours = merge_components<4, double>(in, 4.0, style);
      const auto theirs = all_pairs_merge<4>(in, 4.0, style);
      ASSERT_EQ(ours.size(), theirs.size());
      for (size_t i = 0; i < ours.size(); ++i) {
        EXPECT_NEAR(ours[i].weight, theirs[i].weight, 1e-12);
        EXPECT_LT((ours[i].mean - theirs[i].mean).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_LT((ours[i].cov - theirs[i].cov).cwiseAbs().maxCoeff(), 1e-9);
        EXPECT_EQ(ours[i].label, theirs[i].label);
      }
    }
  }
}

TEST(GaussianMixture, PruneAndCap) {
  std::mt19937_64 rng(1);
  auto c = random_components<2>(50, rng, 10.0);
  prune_components<2, double>(c, 0.5);
  for (const auto& x : c) EXPECT_GT(x.weight, 0.5);
  cap_components<2, double>(c, 5);
  ASSERT_EQ(c.size(), 5u);
  for (size_t i = 1; i < c.size(); ++i) EXPECT_GE(c[i - 1].weight, c[i].weight);
}

template <typename Scalar>
void track_one_target_through_clutter(bool labelled) {
  GmPhdOptions options;
  options.add_birth(0.1, Eigen::Vector4d(0, 0, 0, 0), Eigen::Vector4d(100, 100, 100, 100).asDiagonal());
  options.labelled = labelled;
  // the templated filter built from the options' model, in Scalar
  const auto m = options.model();
  LinearGaussianModel<4, 2, Scalar> model;
  model.F = m.F.cast<Scalar>();
  model.Q = m.Q.cast<Scalar>();
  model.H = m.H.cast<Scalar>();
  model.R = m.R.cast<Scalar>();
  model.p_survival = Scalar(m.p_survival);
  model.p_detection = Scalar(m.p_detection);
  model.clutter_intensity = Scalar(m.clutter_intensity);
  GmPhdFilter<4, 2, Scalar> filter(model, options.reduction(), labelled, options.tracks);
  filter.add_birth(Scalar(0.1), Eigen::Matrix<Scalar, 4, 1>::Zero(),
                   Eigen::Matrix<Scalar, 4, 1>(100, 100, 100, 100).asDiagonal());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 10);
  std::uniform_real_distribution<double> clutter(-1000, 1000);
  Eigen::Vector2d position(0, 0);
  const Eigen::Vector2d velocity(8, -5);
  int found = 0;
  std::set<TrackLabel> ids;
  for (int k = 0; k < 40; ++k) {
    position += velocity;
    typename GmPhdFilter<4, 2, Scalar>::Measurements z(21, 2);
    z.row(0) << Scalar(position.x() + noise(rng)), Scalar(position.y() + noise(rng));
    for (int c = 1; c < 21; ++c) z.row(c) << Scalar(clutter(rng)), Scalar(clutter(rng));
    filter.step(z);
    if (k < 5) continue;
    const auto& e = filter.estimates();
    ASSERT_LE(e.size(), 2u) << "scan " << k;
    for (const auto& x : e) {
      if ((x.state.template head<2>().template cast<double>() - position).norm() < 30) {
        ++found;
        ids.insert(x.id);
      }
    }
  }
  EXPECT_GE(found, 33);
  if (labelled) {
    EXPECT_EQ(ids.size(), 1u) << "the target must keep one id";
  }
}

TEST(GmPhdFilter, TracksOneTargetThroughClutterDouble) { track_one_target_through_clutter<double>(false); }
TEST(GmPhdFilter, TracksOneTargetThroughClutterFloat) { track_one_target_through_clutter<float>(false); }
TEST(GmPhdFilter, LabelledTrackKeepsItsId) { track_one_target_through_clutter<double>(true); }

TEST(GmPhdFilter, NonFiniteRowsAreDroppedAndCounted) {
  auto filter = make_filter(GmPhdOptions::toolbox_scenario());
  CvGmPhdFilter::Measurements z(3, 2);
  z << std::nan(""), 0, 0, -10, 1, std::numeric_limits<double>::infinity();
  const StepReport report = filter.step(z);
  EXPECT_EQ(report.n_measurements, 3);
  EXPECT_EQ(report.n_rejected, 2);
  for (const auto& c : filter.components()) EXPECT_TRUE(c.mean.allFinite());
  EXPECT_NO_THROW(filter.step(CvGmPhdFilter::Measurements(0, 2)));
}

TEST(GmPhdFilter, DetectionProbabilityZeroKeepsTheWeight) {
  GmPhdOptions options;
  options.add_birth(0.9, Eigen::Vector4d::Zero(), Eigen::Vector4d(1, 1, 1, 1).asDiagonal());
  auto filter = make_filter(options);
  CvGmPhdFilter::Measurements none(0, 2);
  filter.set_detection_probability([](const Eigen::Vector4d&) { return 0.0; });
  filter.step(none);
  double total = 0;
  for (const auto& c : filter.components()) total += c.weight;
  EXPECT_NEAR(total, 0.9, 1e-12);  // nothing seen where nothing can be seen: no evidence against it
}

TEST(GmPhdOptions, CheckNamesTheBadField) {
  GmPhdOptions o;
  o.p_detection = 1.2;
  try {
    o.check();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("p_detection"), std::string::npos);
  }
  o = GmPhdOptions();
  o.max_components = 0;
  EXPECT_THROW(o.check(), InvalidArgument);
  EXPECT_THROW(o.add_birth(-1, Eigen::Vector4d::Zero(), Eigen::Matrix4d::Identity()), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::tracking
