// KnnClassifier against a brute-force nearest-neighbour search written here from the definition.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "rigsense/face/histogram_distance.hpp"
#include "rigsense/face/knn_classifier.hpp"

namespace rigsense::face {
namespace {

cv::Mat random_histograms(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(0, 1);
  cv::Mat x(rows, cols, CV_32F);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) x.at<float>(i, j) = uniform(rng) < 0.3f ? 0.0f : uniform(rng);
  }
  return x;
}

TEST(Knn, OneNearestEqualsBruteForceChiSquare) {
  const cv::Mat gallery = random_histograms(60, 20, 1), queries = random_histograms(25, 20, 2);
  std::vector<int> labels(60);
  for (int i = 0; i < 60; ++i) labels[i] = i;  // every gallery row its own class
  KnnClassifier knn;
  knn.train(gallery, labels);
  const std::vector<int> predicted = knn.predict(queries);
  for (int q = 0; q < queries.rows; ++q) {
    int best = -1;
    double best_distance = 1e300;
    for (int g = 0; g < gallery.rows; ++g) {
      const double d = chi_square_distance(queries.ptr<float>(q), gallery.ptr<float>(g), 20);
      if (d < best_distance) best_distance = d, best = g;
    }
    EXPECT_EQ(predicted[q], best);
  }
}

TEST(Knn, MajorityVoteAndVoteFractions) {
  // 1-D points: class 0 at 0, 0.1, 0.2; class 1 at 1.0, 1.1. Query 0.55 with k = 5: 3 vs 2.
  cv::Mat gallery = (cv::Mat_<float>(5, 1) << 0, 0.1f, 0.2f, 1.0f, 1.1f);
  KnnOptions options;
  options.k = 5;
  options.distance = KnnDistance::l2;
  KnnClassifier knn(options);
  knn.train(gallery, {0, 0, 0, 1, 1});
  const cv::Mat query = (cv::Mat_<float>(1, 1) << 0.9f);
  EXPECT_EQ(knn.predict(query)[0], 0);
  const cv::Mat p = knn.predict_probability(query);
  EXPECT_DOUBLE_EQ(p.at<double>(0, 0), 0.6);
  EXPECT_DOUBLE_EQ(p.at<double>(0, 1), 0.4);
}

TEST(Knn, KdTreesFindTheExactNeighbourOnEasyData) {
  const cv::Mat gallery = random_histograms(200, 8, 3);
  std::vector<int> labels(200);
  for (int i = 0; i < 200; ++i) labels[i] = i;
  KnnOptions options;
  options.distance = KnnDistance::l2;
  options.trees = 4;
  options.checks = 256;
  KnnClassifier knn(options);
  knn.train(gallery, labels);
  EXPECT_EQ(knn.predict(gallery), labels);  // each row's nearest is itself
}

TEST(Knn, SaveLoadAndBadInput) {
  const cv::Mat gallery = random_histograms(30, 6, 4);
  std::vector<int> labels(30);
  for (int i = 0; i < 30; ++i) labels[i] = i % 3;
  KnnClassifier knn;
  knn.train(gallery, labels);
  const auto path = std::filesystem::temp_directory_path() / "rigsense_test_knn.model";
  knn.save(path.string());
  EXPECT_EQ(KnnClassifier::load(path.string()).predict(gallery), knn.predict(gallery));
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << "rigsense-knn 1 5 0000\nxx";
  }
  EXPECT_THROW(KnnClassifier::load(path.string()), FileError);
  std::filesystem::remove(path);
  KnnOptions too_many;
  too_many.k = 31;
  EXPECT_THROW(KnnClassifier(too_many).train(gallery, labels), InvalidArgument);
  EXPECT_THROW(knn.predict(cv::Mat::ones(1, 5, CV_32F)), InvalidArgument);
  EXPECT_THROW(KnnClassifier().train(-gallery, labels), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
