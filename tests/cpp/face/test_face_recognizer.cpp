// The face pipeline: eye alignment against its closed form, identity on an AT&T subset against
// OpenCV's LBPH (the peer), detection on Yale, save/load, and the expected misses.
#include <gtest/gtest.h>

#include <opencv2/face.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>

#include "data_path.hpp"
#include "rigsense/face/face_recognizer.hpp"

namespace rigsense::face {
namespace {

TEST(FaceAlignment, EyesLandAtTheirCanonicalPlaces) {
  // Two bright dots (the "eyes") on a dark image, tilted by 15 degrees and 60 px apart.
  cv::Mat image(240, 320, CV_8U, cv::Scalar(0));
  const cv::Point2d centre(160, 110);
  const double half = 30, angle = 15 * M_PI / 180;
  const cv::Point2d left = centre - half * cv::Point2d(std::cos(angle), std::sin(angle));
  const cv::Point2d right = centre + half * cv::Point2d(std::cos(angle), std::sin(angle));
  cv::circle(image, cv::Point(cvRound(left.x), cvRound(left.y)), 2, cv::Scalar(255), cv::FILLED);
  cv::circle(image, cv::Point(cvRound(right.x), cvRound(right.y)), 2, cv::Scalar(255), cv::FILLED);
  FaceAlignmentOptions options;
  options.crop = FaceCrop::box;  // no eye cascade needed for align_with_eyes
  const FaceAligner aligner(options);
  const cv::Mat crop = aligner.align_with_eyes(image, left, right);
  ASSERT_EQ(crop.size(), cv::Size(128, 128));
  // Expected: (64 -+ 32, 0.35 * 128 = 44.8). Find the two blobs' centroids.
  cv::Mat labels, stats, centroids;
  cv::Mat binary = crop > 100;
  ASSERT_EQ(cv::connectedComponentsWithStats(binary, labels, stats, centroids), 3);
  std::vector<cv::Point2d> found{{centroids.at<double>(1, 0), centroids.at<double>(1, 1)},
                                 {centroids.at<double>(2, 0), centroids.at<double>(2, 1)}};
  std::sort(found.begin(), found.end(), [](auto& a, auto& b) { return a.x < b.x; });
  EXPECT_NEAR(found[0].x, 32, 1.0);
  EXPECT_NEAR(found[1].x, 96, 1.0);
  EXPECT_NEAR(found[0].y, 44.8, 1.0);
  EXPECT_NEAR(found[1].y, 44.8, 1.0);
  EXPECT_THROW(aligner.align_with_eyes(image, left, left), InvalidArgument);
}

TEST(FaceAlignment, NoFaceIsAnExpectedMissAndBadCascadeIsAFileError) {
  const FaceAligner aligner;
  const AlignedFace face = aligner.align(cv::Mat(240, 320, CV_8U, cv::Scalar(128)));
  EXPECT_FALSE(face.success);
  FaceAlignmentOptions missing;
  missing.face_cascade_path = "/nonexistent/cascade.xml";
  EXPECT_THROW(FaceAligner{missing}, FileError);
  EXPECT_THROW(aligner.align(cv::Mat()), InvalidArgument);
}

struct AttSplit {
  std::vector<cv::Mat> train_images, test_images;
  std::vector<int> train_labels, test_labels;
};

AttSplit att_split(const std::filesystem::path& root, int subjects) {
  AttSplit split;
  for (int s = 1; s <= subjects; ++s) {
    for (int k = 1; k <= 10; ++k) {
      cv::Mat image = cv::imread((root / ("s" + std::to_string(s)) / (std::to_string(k) + ".pgm")).string(),
                                 cv::IMREAD_GRAYSCALE);
      (k <= 8 ? split.train_images : split.test_images).push_back(image);
      (k <= 8 ? split.train_labels : split.test_labels).push_back(s);
    }
  }
  return split;
}

FaceRecognizerOptions att_options() {
  FaceRecognizerOptions options = identity_recognizer_options();
  options.input = FaceInput::cropped;  // AT&T images are already tight face crops
  options.resize_cropped = false;
  return options;
}

TEST(FaceRecognizer, IdentityOnAttSubsetBeatsOrMatchesOpenCvLbph) {
  RIGSENSE_REQUIRE_DATA(root, "faces/att_faces");
  const AttSplit split = att_split(root, 20);
  FaceRecognizer recognizer(att_options());
  const FaceTrainingReport report = recognizer.train(split.train_images, split.train_labels);
  EXPECT_EQ(report.used, 160);
  auto lbph = cv::face::LBPHFaceRecognizer::create(1, 8, 8, 8);
  lbph->train(split.train_images, split.train_labels);
  int ours = 0, peer = 0;
  for (size_t i = 0; i < split.test_images.size(); ++i) {
    const FaceRecognition r = recognizer.predict(split.test_images[i]);
    ASSERT_TRUE(r.success);
    EXPECT_GT(r.probability, 0.0);
    EXPECT_LE(r.probability, 1.0);
    ours += r.label == split.test_labels[i];
    peer += lbph->predict(split.test_images[i]) == split.test_labels[i];
  }
  EXPECT_GE(ours, 38) << "of 40; OpenCV LBPH got " << peer;  // >= 95 %
  EXPECT_GE(ours, peer - 1);
}

TEST(FaceRecognizer, SaveLoadRoundTripAndCorruptFile) {
  RIGSENSE_REQUIRE_DATA(root, "faces/att_faces");
  const AttSplit split = att_split(root, 5);
  for (ClassifierKind kind : {ClassifierKind::svm, ClassifierKind::knn}) {
    FaceRecognizerOptions options = att_options();
    options.classifier = kind;
    FaceRecognizer recognizer(options);
    recognizer.train(split.train_images, split.train_labels);
    const auto path = std::filesystem::temp_directory_path() / "rigsense_test_face_recognizer.model";
    recognizer.save(path.string());
    const FaceRecognizer loaded = FaceRecognizer::load(path.string());
    for (const cv::Mat& image : split.test_images) {
      const FaceRecognition a = recognizer.predict(image), b = loaded.predict(image);
      EXPECT_EQ(a.label, b.label);
      EXPECT_EQ(a.probability, b.probability);
    }
    std::string bytes;
    {
      std::ifstream in(path, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out << bytes.substr(0, bytes.size() - 100);
    }
    EXPECT_THROW(FaceRecognizer::load(path.string()), FileError);
    std::filesystem::remove(path);
  }
}

TEST(FaceRecognizer, DetectsFacesOnYaleAndTrainingNeedsTwoClasses) {
  RIGSENSE_REQUIRE_DATA(root, "expressions/yalefaces");
  // Yale is GIF, which OpenCV 4.6 reads through VideoCapture, not imread.
  auto read_gif = [](const std::filesystem::path& path) {
    cv::VideoCapture capture(path.string());
    cv::Mat frame, grey;
    if (capture.read(frame)) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    return grey;
  };
  std::vector<cv::Mat> images;
  std::vector<int> labels;
  for (int s : {1, 2, 3, 5}) {
    char name[64];
    for (const char* label : {"normal", "happy"}) {
      std::snprintf(name, sizeof name, "subject%02d.%s", s, label);
      images.push_back(read_gif(root / name));
      if (images.back().empty()) GTEST_SKIP() << "this OpenCV cannot decode GIF through VideoCapture";
      labels.push_back(std::string(label) == "happy");
    }
  }
  FaceRecognizer recognizer(expression_recognizer_options());
  const FaceTrainingReport report = recognizer.train(images, labels);
  EXPECT_EQ(report.used, 8) << report.skipped.size() << " images without a face";
  const FaceRecognition r = recognizer.predict(images[0]);
  EXPECT_TRUE(r.success);
  EXPECT_GT(r.face_box_px.width, 80);
  EXPECT_FALSE(recognizer.predict(cv::Mat(243, 320, CV_8U, cv::Scalar(200))).success);
  EXPECT_THROW(recognizer.train(images, std::vector<int>(images.size(), 1)), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
