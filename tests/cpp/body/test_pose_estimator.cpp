// PoseEstimator on a real photograph (the COCO annotation of ../shared/data/people as the oracle),
// its tracking path, and its errors. Skips when the models are not fetched (scripts/fetch-pose-model).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "../../support/data_path.hpp"
#include "rigsense/body/pose_estimator.hpp"
#include "rigsense/core/errors.hpp"

using namespace rigsense::body;

namespace {
bool models_fetched() {
  try {
    default_pose_model_path(PoseModelVariant::lite);
    return true;
  } catch (const rigsense::FileError&) {
    return false;
  }
}
#define REQUIRE_MODELS() \
  if (!models_fetched()) GTEST_SKIP() << "pose models not fetched (run scripts/fetch-pose-model)"

// COCO 000000000785.jpg, the one skier: left/right shoulder, elbow, wrist from test_coco.json.
const double kTruth[6][2] = {{399, 108}, {358, 129}, {433, 142}, {341, 159}, {449, 165}, {309, 178}};
}  // namespace

TEST(PoseEstimator, FindsTheSkiersArmsWithinTheCocoHeadSegment) {
  REQUIRE_MODELS();
  RIGSENSE_REQUIRE_DATA(path, "people/coco/000000000785.jpg");
  const cv::Mat bgr = cv::imread(path.string());
  PoseEstimator estimator;  // the full network (lite misses the right shoulder by 15 px here)
  const std::vector<DetectedPerson> people = estimator.detect(bgr);
  ASSERT_EQ(people.size(), 1u);
  const DetectedPerson& p = people[0];
  ASSERT_EQ(p.keypoints.rows(), 33);
  ASSERT_EQ(p.names().size(), 33u);
  EXPECT_GT(p.score, 0.9);
  const double head = 0.6 * std::hypot(kTruth[0][0] - kTruth[1][0], kTruth[0][1] - kTruth[1][1]);
  const char* names[6] = {"left_shoulder", "right_shoulder", "left_elbow",
                          "right_elbow",   "left_wrist",     "right_wrist"};
  int correct = 0;
  for (int j = 0; j < 6; ++j) {
    const int k = pose_keypoint_index(names[j]);
    const double error = std::hypot(p.keypoints(k, 0) - kTruth[j][0], p.keypoints(k, 1) - kTruth[j][1]);
    correct += error <= 0.5 * head;
    EXPECT_LT(error, 0.75 * head) << names[j];  // measured: all within 0.56 (the left wrist, 15 px)
    EXPECT_GE(p.keypoints(k, 2), 0.0);
    EXPECT_LE(p.keypoints(k, 2), 1.0);
  }
  EXPECT_GE(correct, 5);  // PCKh@0.5: 5 of 6 (docs/body-pose.md)
  // the box holds the confident keypoints, the next ROI stays on the person
  EXPECT_TRUE(p.box.contains(cv::Point2d(kTruth[0][0], kTruth[0][1])));
  EXPECT_LT((p.next_roi.centre_px - p.roi.centre_px).norm(), 0.25 * p.roi.size_px);

  // tracking: the second frame reuses next_roi (no detector) and finds the same arms
  const auto first = estimator.track(bgr);
  const auto second = estimator.track(bgr);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_DOUBLE_EQ(second[0].detection_score, 1.0);  // came from the ROI, not the detector
  for (const char* name : names) {
    const int k = pose_keypoint_index(name);
    EXPECT_LT((second[0].keypoints.row(k).head<2>() - first[0].keypoints.row(k).head<2>()).norm(), 0.5 * head)
        << name;
  }
}

TEST(PoseEstimator, NobodyInAUniformImage) {
  REQUIRE_MODELS();
  PoseEstimatorOptions o;
  o.variant = PoseModelVariant::lite;
  PoseEstimator estimator(o);
  EXPECT_TRUE(estimator.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150))).empty());
  EXPECT_TRUE(estimator.track(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))).empty());
}

TEST(PoseEstimator, AnEmptyViewIsLookedAtEveryEmptyRedetectIntervalFramesAndSomeoneWhoComesInIsFound) {
  REQUIRE_MODELS();
  RIGSENSE_REQUIRE_DATA(path, "people/coco/000000000785.jpg");
  const cv::Mat skier = cv::imread(path.string());
  const cv::Mat empty(skier.size(), CV_8UC3, cv::Scalar(90, 120, 150));
  PoseEstimatorOptions o;
  o.empty_redetect_interval = 4;
  PoseEstimator estimator(o);
  for (int frame = 0; frame < 8; ++frame) EXPECT_TRUE(estimator.track(empty).empty());
  EXPECT_EQ(estimator.detector_runs(), 2);  // frames 0 and 4
  // The skier comes in at frame 8: the detector is due again at frame 8 (4 frames after the last).
  EXPECT_EQ(estimator.track(skier).size(), 1u);
  EXPECT_EQ(estimator.detector_runs(), 3);
  estimator.track(empty);  // tracked: the landmark network on the ROI finds nobody, so the detector runs
  EXPECT_EQ(estimator.detector_runs(), 4);
  EXPECT_TRUE(estimator.track(empty).empty());  // and then waits again
  EXPECT_EQ(estimator.detector_runs(), 4);
  estimator.reset_tracking();
  estimator.track(empty);  // a reset looks at once
  EXPECT_EQ(estimator.detector_runs(), 5);

  PoseEstimatorOptions every_frame;  // the default: an empty view costs a detector run per frame
  PoseEstimator plain(every_frame);
  for (int frame = 0; frame < 3; ++frame) plain.track(empty);
  EXPECT_EQ(plain.detector_runs(), 3);
}

TEST(PoseEstimator, ErrorsNameTheFileOrTheArgument) {
  PoseEstimatorOptions o;
  o.model_dir = "/nonexistent/pose-models";
  try {
    PoseEstimator estimator(o);
    FAIL();
  } catch (const rigsense::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pose-models/pose_detection.onnx"), std::string::npos)
        << e.what();
  }
  o = {};
  o.max_people = 0;
  EXPECT_THROW(o.check(), rigsense::InvalidArgument);
  o = {};
  o.empty_redetect_interval = 0;
  EXPECT_THROW(o.check(), rigsense::InvalidArgument);
  o = {};
  o.detection_threshold = 1.5;
  EXPECT_THROW(PoseEstimator{o}, rigsense::InvalidArgument);
  EXPECT_THROW(pose_model_variant_from_name("medium"), rigsense::InvalidArgument);
  EXPECT_THROW(pose_keypoint_index("neck"), rigsense::InvalidArgument);
  EXPECT_EQ(pose_keypoint_index("left_wrist"), 15);

  REQUIRE_MODELS();
  o = {};
  o.variant = PoseModelVariant::lite;
  PoseEstimator estimator(o);
  try {
    estimator.detect(cv::Mat(48, 64, CV_32FC3));
    FAIL();
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("image:", 0), 0u) << e.what();
  }
  EXPECT_THROW(estimator.detect(cv::Mat()), rigsense::InvalidArgument);
  EXPECT_THROW(estimator.landmarks_in(cv::Mat(48, 64, CV_8UC3), PoseRoi{}), rigsense::InvalidArgument);
}

TEST(PoseEstimator, EnvironmentVariableNamesTheModelFolder) {
  const char* old = std::getenv("RIGSENSE_POSE_MODEL_DIR");
  const std::string saved = old ? old : "";
  setenv("RIGSENSE_POSE_MODEL_DIR", "/nonexistent/folder", 1);
  EXPECT_THROW(default_pose_model_dir(), rigsense::FileError);
  if (old) {
    setenv("RIGSENSE_POSE_MODEL_DIR", saved.c_str(), 1);
  } else {
    unsetenv("RIGSENSE_POSE_MODEL_DIR");
  }
}
