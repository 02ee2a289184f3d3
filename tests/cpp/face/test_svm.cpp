// SvmClassifier against closed forms and scikit-learn-free facts: separable data is learnt,
// probabilities sum to 1 and rank the true class first, save/load round-trips bit for bit, and
// bad input gives clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "rigsense/face/cross_validation.hpp"
#include "rigsense/face/svm_classifier.hpp"

namespace rigsense::face {
namespace {

// Three Gaussian blobs of non-negative "histograms" (so chi2 applies), 30 samples each.
void blobs(cv::Mat& x, std::vector<int>& y, unsigned seed, int per_class = 30, int dims = 12) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0, 0.05f);
  x.create(3 * per_class, dims, CV_32F);
  y.clear();
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < per_class; ++i) {
      float* row = x.ptr<float>(k * per_class + i);
      for (int d = 0; d < dims; ++d) row[d] = std::max(0.0f, (d % 3 == k ? 0.6f : 0.2f) + noise(rng));
      y.push_back(10 + 5 * k);  // labels need not be 0..n-1
    }
  }
}

class SvmKernels : public ::testing::TestWithParam<SvmKernel> {};

TEST_P(SvmKernels, LearnsSeparableBlobsAndGivesCalibratedProbabilities) {
  cv::Mat x_train, x_test;
  std::vector<int> y_train, y_test;
  blobs(x_train, y_train, 1);
  blobs(x_test, y_test, 2);
  SvmOptions options;
  options.kernel = GetParam();
  SvmClassifier svm(options);
  svm.train(x_train, y_train);
  EXPECT_EQ(svm.classes(), (std::vector<int>{10, 15, 20}));
  const std::vector<int> predicted = svm.predict(x_test);
  EXPECT_GE(confusion_matrix(y_test, predicted).accuracy(), 0.97);
  const cv::Mat p = svm.predict_probability(x_test);
  ASSERT_EQ(p.cols, 3);
  int argmax_right = 0;
  for (int i = 0; i < p.rows; ++i) {
    EXPECT_NEAR(cv::sum(p.row(i))[0], 1.0, 1e-9);
    cv::Point best;
    cv::minMaxLoc(p.row(i), nullptr, nullptr, nullptr, &best);
    argmax_right += svm.classes()[best.x] == y_test[i];
  }
  EXPECT_GE(argmax_right, int(0.97 * p.rows));
}

INSTANTIATE_TEST_SUITE_P(AllKernels, SvmKernels,
                         ::testing::Values(SvmKernel::linear, SvmKernel::rbf, SvmKernel::chi2));

TEST(Svm, LinearTwoClassDecisionMatchesTheMaximumMarginClosedForm) {
  // Points +-1 on x0 with a free x1: the maximum-margin separator is x0 = 0.
  cv::Mat x = (cv::Mat_<float>(4, 2) << -1, 0, -1, 1, 1, 0, 1, 1);
  const std::vector<int> y{0, 0, 1, 1};
  SvmOptions options;
  options.C = 100;
  options.probability = false;
  SvmClassifier svm(options);
  svm.train(x, y);
  const cv::Mat probe = (cv::Mat_<float>(4, 2) << -0.1f, 5, 0.1f, -5, -0.9f, 0, 0.9f, 0);
  EXPECT_EQ(svm.predict(probe), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_THROW(svm.predict_probability(probe), InvalidArgument);
}

TEST(Svm, SaveLoadRoundTripsPredictionsAndProbabilities) {
  cv::Mat x, x_test;
  std::vector<int> y, y_test;
  blobs(x, y, 3);
  blobs(x_test, y_test, 4);
  for (SvmKernel kernel : {SvmKernel::linear, SvmKernel::chi2}) {
    SvmOptions options;
    options.kernel = kernel;
    options.scaling = FeatureScaling::min_max;
    SvmClassifier svm(options);
    svm.train(x, y);
    const auto path = std::filesystem::temp_directory_path() / "rigsense_test_svm_roundtrip.model";
    svm.save(path.string());
    const SvmClassifier loaded = SvmClassifier::load(path.string());
    EXPECT_EQ(loaded.predict(x_test), svm.predict(x_test));
    EXPECT_EQ(cv::norm(loaded.predict_probability(x_test), svm.predict_probability(x_test), cv::NORM_INF),
              0.0);
    EXPECT_EQ(loaded.gamma(), svm.gamma());
    std::filesystem::remove(path);
  }
}

TEST(Svm, CorruptOrTruncatedModelFilesThrowFileError) {
  cv::Mat x;
  std::vector<int> y;
  blobs(x, y, 5);
  SvmClassifier svm;
  svm.train(x, y);
  const auto path = std::filesystem::temp_directory_path() / "rigsense_test_svm_corrupt.model";
  svm.save(path.string());
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << content;
  };
  write(bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(SvmClassifier::load(path.string()), FileError);
  std::string flipped = bytes;
  flipped[flipped.size() - 40] ^= 0x5a;
  write(flipped);
  EXPECT_THROW(SvmClassifier::load(path.string()), FileError);
  write("this is not a model\n");
  EXPECT_THROW(SvmClassifier::load(path.string()), FileError);
  write("");
  EXPECT_THROW(SvmClassifier::load(path.string()), FileError);
  std::filesystem::remove(path);
  EXPECT_THROW(SvmClassifier::load(path.string()), FileError);
}

TEST(Svm, BadTrainingInputThrowsNamingTheArgument) {
  SvmClassifier svm;
  const cv::Mat x = cv::Mat::ones(4, 3, CV_32F);
  try {
    svm.train(x, {1, 1, 1, 1});
    FAIL() << "one class accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("two classes"), std::string::npos) << e.what();
  }
  EXPECT_THROW(svm.train(x, {1, 2}), InvalidArgument);
  EXPECT_THROW(svm.train(cv::Mat(), {}), InvalidArgument);
  cv::Mat with_nan = x.clone();
  with_nan.at<float>(1, 1) = NAN;
  EXPECT_THROW(svm.train(with_nan, {0, 1, 0, 1}), InvalidArgument);
  SvmOptions chi2;
  chi2.kernel = SvmKernel::chi2;
  EXPECT_THROW(SvmClassifier(chi2).train(-x, {0, 1, 0, 1}), InvalidArgument);
  EXPECT_THROW(svm.predict(x), InvalidArgument);  // not trained
  SvmOptions bad;
  bad.C = -1;
  EXPECT_THROW(SvmClassifier{bad}, InvalidArgument);
}

TEST(Svm, CrossValidationAndGridSearchAreDeterministicAndPickAWorkingC) {
  cv::Mat x;
  std::vector<int> y;
  blobs(x, y, 6);
  const std::vector<int> folds = stratified_folds(y, 5, 42);
  EXPECT_EQ(folds, stratified_folds(y, 5, 42));
  for (int f = 0; f < 5; ++f) EXPECT_EQ(std::count(folds.begin(), folds.end(), f), 18);
  SvmOptions options;
  options.kernel = SvmKernel::rbf;
  const SvmGridSearchResult grid = svm_grid_search(options, x, y, folds, {0.01, 1, 100}, {0.1, 1});
  EXPECT_EQ(grid.cells.size(), 6u);
  EXPECT_GE(grid.best_accuracy, 0.95);
  EXPECT_EQ(svm_cross_validation_accuracy(options, x, y, folds),
            svm_cross_validation_accuracy(options, x, y, folds));
}

}  // namespace
}  // namespace rigsense::face
