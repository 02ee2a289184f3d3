// Face detection against OpenCV's own detectMultiScale (the oracle), on real FG-NET photos,
// and the bad-input tiers (empty, tiny, no face, missing cascade).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "../../support/data_path.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/landmarks.hpp"

namespace rigsense::face {
namespace {
namespace fs = std::filesystem;

std::vector<fs::path> first_images(const fs::path& dir, size_t count) {
  std::vector<fs::path> paths;
  for (const auto& entry : fs::directory_iterator(dir)) paths.push_back(entry.path());
  std::sort(paths.begin(), paths.end());
  // Every 20th image: children and adults, grey scans and colour.
  std::vector<fs::path> picked;
  for (size_t i = 0; i < paths.size() && picked.size() < count; i += 20) picked.push_back(paths[i]);
  return picked;
}

TEST(FaceDetector, MatchesOpenCVsDetectMultiScaleOnFgnet) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  FaceDetector detector;
  cv::CascadeClassifier oracle(detector.cascade_path());
  ASSERT_FALSE(oracle.empty());
  int compared = 0;
  for (const auto& path : first_images(images, 6)) {
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << path;
    const auto faces = detector.detect(image);
    cv::Mat grey;
    detector.to_grey(image, grey);
    std::vector<cv::Rect> boxes;
    std::vector<int> levels;
    std::vector<double> weights;
    oracle.detectMultiScale(grey, boxes, levels, weights, 1.1, 3, 0, cv::Size(30, 30), cv::Size(), true);
    ASSERT_EQ(faces.size(), boxes.size()) << path;
    for (const auto& face : faces) {
      bool found = false;
      for (size_t i = 0; i < boxes.size(); ++i) {
        found = found || (boxes[i] == face.box && std::abs(weights[i] - face.score) < 1e-9);
      }
      EXPECT_TRUE(found) << path << ": box " << face.box << " not among OpenCV's";
      EXPECT_GE(face.confidence, 0.0);
      EXPECT_LE(face.confidence, 1.0);
    }
    for (size_t i = 1; i < faces.size(); ++i) EXPECT_GE(faces[i - 1].score, faces[i].score);
    ++compared;
  }
  EXPECT_EQ(compared, 6);
}

TEST(FaceDetector, BestFaceContainsBothPupilsOnMostFgnetPhotos) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  RIGSENSE_REQUIRE_DATA(points, "landmarks/fgnet/points");
  FaceDetector detector;
  int hits = 0, total = 0;
  for (const auto& path : first_images(images, 15)) {
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    const Landmarks truth = read_pts((points / (path.stem().string() + ".pts")).string());
    const auto faces = detector.detect(image);
    ++total;
    if (faces.empty()) continue;
    const cv::Rect box = faces.front().box;
    const cv::Point2d a(truth(fgnet::pupil_a, 0), truth(fgnet::pupil_a, 1));
    const cv::Point2d b(truth(fgnet::pupil_b, 0), truth(fgnet::pupil_b, 1));
    if (box.contains(cv::Point(a)) && box.contains(cv::Point(b))) ++hits;
  }
  // FG-NET has scans with strong pose and old-photo blur: not every face is found.
  EXPECT_GE(hits, int(0.8 * total)) << hits << " of " << total;
}

TEST(FaceDetector, NoFaceAndTinyImagesGiveEmptyLists) {
  FaceDetector detector;
  cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(detector.detect(flat).empty());
  cv::Mat noise(240, 320, CV_8UC3);
  cv::randu(noise, 0, 255);
  EXPECT_TRUE(detector.detect(noise).empty());
  cv::Mat tiny(10, 10, CV_8UC1, cv::Scalar(50));
  EXPECT_TRUE(detector.detect(tiny).empty());
}

TEST(FaceDetector, BadInputThrowsNamingTheArgument) {
  FaceDetector detector;
  try {
    detector.detect(cv::Mat());
    FAIL() << "empty image accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("image"), std::string::npos);
  }
  EXPECT_THROW(detector.detect(cv::Mat(100, 100, CV_32FC1, cv::Scalar(0))), InvalidArgument);
  FaceDetectorOptions options;
  options.scale_factor = 1.0;
  EXPECT_THROW(FaceDetector{options}, InvalidArgument);
  options = {};
  options.cascade = "/nonexistent/no_such_cascade.xml";
  try {
    FaceDetector{options};
    FAIL() << "missing cascade accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_cascade.xml"), std::string::npos);
  }
}

TEST(FaceDetector, ReadPtsNamesTheFile) {
  const auto path = fs::temp_directory_path() / "rigsense_face_bad.pts";
  {
    std::ofstream out(path);
    out << "version: 1\nn_points: 3\n{\n1 2\n3\n}\n";
  }
  try {
    read_pts(path.string());
    FAIL() << "truncated pts accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("rigsense_face_bad.pts"), std::string::npos);
  }
  fs::remove(path);
}

}  // namespace
}  // namespace rigsense::face
