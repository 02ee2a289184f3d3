// NeuralFaceDetector (BlazeFace) on real photographs: FG-NET's subjects 051-066 (not those the
// alt2-frame constants were measured on) with their true pupils as the oracle; MediaPipe's anchor
// layouts; errors. Skips when the models are not fetched (scripts/fetch-pose-model).
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../../support/data_path.hpp"
#include "fgnet_eyes.hpp"
#include "rigsense/core/errors.hpp"
#include "rigsense/core/ssd_detector.hpp"
#include "rigsense/face/face_detector.hpp"
#include "rigsense/face/neural_face_detector.hpp"

using namespace rigsense;
using namespace rigsense::face;

namespace {
bool models_fetched() {
  try {
    return std::filesystem::is_regular_file(std::filesystem::path(default_face_detection_model_dir()) /
                                            "face_detection_short_range.onnx");
  } catch (const FileError&) {
    return false;
  }
}
#define REQUIRE_MODELS() \
  if (!models_fetched()) GTEST_SKIP() << "face detection models not fetched (run scripts/fetch-pose-model)"

bool holds(const cv::Rect2d& box, const cv::Point2d& p) {
  return p.x >= box.x && p.x <= box.x + box.width && p.y >= box.y && p.y <= box.y + box.height;
}
}  // namespace

TEST(SsdAnchors, HaveMediaPipesCountsAndCentres) {
  // BlazeFace short range: 16^2 x 2 + 8^2 x 6; full range 48^2 x 1; the BlazePose detector 2254.
  const auto short_range = ssd_anchor_centres(128, {8, 16, 16, 16}, 2);
  ASSERT_EQ(short_range.size(), 896u);
  EXPECT_DOUBLE_EQ(short_range[0].x(), 0.5 / 16);
  EXPECT_DOUBLE_EQ(short_range[1].x(), 0.5 / 16);  // two anchors per cell in the first layer
  EXPECT_DOUBLE_EQ(short_range[2].x(), 1.5 / 16);
  EXPECT_DOUBLE_EQ(short_range[512].x(), 0.5 / 8);  // first cell of the shared stride-16 layers
  EXPECT_DOUBLE_EQ(short_range[517].x(), 0.5 / 8);
  EXPECT_DOUBLE_EQ(short_range[518].x(), 1.5 / 8);
  EXPECT_DOUBLE_EQ(short_range.back().y(), 7.5 / 8);
  EXPECT_EQ(ssd_anchor_centres(192, {4}, 1).size(), 2304u);
  EXPECT_EQ(ssd_anchor_centres(224, {8, 16, 32, 32, 32}, 2).size(), 2254u);
}

TEST(SquareTiles, CoverTheLongSideWithHalfATileOverlap) {
  EXPECT_TRUE(square_tiles(cv::Size(480, 480)).empty());
  const auto tiles = square_tiles(cv::Size(1280, 480));
  ASSERT_EQ(tiles.size(), 5u);  // ceil(2 x 1280 / 480) - 1
  EXPECT_EQ(tiles.front(), cv::Rect(0, 0, 480, 480));
  EXPECT_EQ(tiles.back(), cv::Rect(800, 0, 480, 480));
  for (std::size_t i = 1; i < tiles.size(); ++i) EXPECT_LE(tiles[i].x - tiles[i - 1].x, 240);
  EXPECT_EQ(square_tiles(cv::Size(300, 400)).back(), cv::Rect(0, 100, 300, 300));
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 2, 2}, {1, 0, 2, 2}), 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(box_iou({0, 0, 0, 0}, {0, 0, 0, 0}), 0.0);
}

TEST(NeuralFaceDetector, FindsTheFaceBetweenTheTruePupilsOnUnseenFgnetSubjects) {
  REQUIRE_MODELS();
  RIGSENSE_REQUIRE_DATA(fgnet, "landmarks/fgnet/eyes.csv");
  NeuralFaceDetector detector;
  FaceDetector alt2;
  int photos = 0, right = 0, eyes_close = 0, cascade_frames = 0, cascade_agree = 0;
  for (const auto& row : rigsense::testing::read_fgnet_eyes(fgnet.string())) {
    if (std::stoi(row.image.substr(0, 3)) < 51 || (photos++ % 4) != 0) continue;  // every 4th of 051-066
    const cv::Mat bgr = cv::imread((fgnet.parent_path() / "images" / row.image).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(bgr.empty()) << row.image;
    const auto faces = detector.detect(bgr);
    if (faces.empty() || !holds(faces[0].box, row.pupil_a) || !holds(faces[0].box, row.pupil_b)) continue;
    ++right;
    const NeuralFaceDetection& f = faces[0];
    EXPECT_GE(f.confidence, 0.5);
    EXPECT_LE(f.confidence, 1.0);
    // The person's right eye is on the image's left (eye A) in a frontal photograph.
    const double iod = cv::norm(row.pupil_b - row.pupil_a);
    const cv::Point2d right_eye_px(f.keypoints[NeuralFaceKeypoint::right_eye](0),
                                   f.keypoints[NeuralFaceKeypoint::right_eye](1));
    const cv::Point2d left_eye_px(f.keypoints[NeuralFaceKeypoint::left_eye](0),
                                  f.keypoints[NeuralFaceKeypoint::left_eye](1));
    eyes_close +=
        cv::norm(right_eye_px - row.pupil_a) < 0.25 * iod && cv::norm(left_eye_px - row.pupil_b) < 0.25 * iod;
    // In alt2's frame: overlapping alt2's own box of the same face.
    const auto boxes = alt2.detect(bgr);
    if (!boxes.empty() && holds(boxes[0].box, row.pupil_a) && holds(boxes[0].box, row.pupil_b)) {
      ++cascade_frames;
      cascade_agree += box_iou(cv::Rect2d(boxes[0].box), cv::Rect2d(f.cascade_box)) >= 0.6;
    }
  }
  ASSERT_GE(photos, 150);
  const int tried = (photos + 3) / 4;
  EXPECT_GE(right, tried - 1) << "of " << tried;         // measured: all of them
  EXPECT_GE(eyes_close, 0.9 * right) << "of " << right;  // eye keypoints within a quarter IOD
  ASSERT_GE(cascade_frames, 30);
  EXPECT_GE(cascade_agree, 0.9 * cascade_frames) << "of " << cascade_frames;
}

TEST(NeuralFaceDetector, GreyEqualsItsBgrAndABlankImageHasNoFace) {
  REQUIRE_MODELS();
  RIGSENSE_REQUIRE_DATA(photo, "landmarks/fgnet/images/051A02.jpg");
  NeuralFaceDetector detector;
  const cv::Mat grey = cv::imread(photo.string(), cv::IMREAD_GRAYSCALE);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  const auto a = detector.detect(grey), b = detector.detect(bgr);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a[0].box, b[0].box);
  EXPECT_EQ(a[0].cascade_box, b[0].cascade_box);
  EXPECT_TRUE(detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150))).empty());
  // tiles: the same face again, kept once
  NeuralFaceDetectorOptions tiled;
  tiled.tiles = true;
  cv::Mat wide;
  cv::copyMakeBorder(bgr, wide, 0, 0, 0, 2 * bgr.cols, cv::BORDER_CONSTANT, cv::Scalar::all(128));
  const auto t = NeuralFaceDetector(tiled).detect(wide);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_GT(box_iou(t[0].box, a[0].box), 0.5);
}

TEST(NeuralFaceDetector, CascadeBoxFollowsTheEyes) {
  const cv::Rect box = cascade_box_from_eyes({100, 200}, {140, 200});
  EXPECT_NEAR(box.width, kCascadeWidthOverEyeDistance * 40, 1);
  EXPECT_NEAR(box.x + box.width / 2.0, 120, 1);
  EXPECT_NEAR(box.y + box.height / 2.0, 200 + kCascadeCentreBelowEyes * 40, 1);
  // eyes given the other way round: the same box (below is the face's down either way)
  EXPECT_EQ(cascade_box_from_eyes({140, 200}, {100, 200}), box);
}

TEST(NeuralFaceDetector, RefusesBadInputAndNamesAMissingModel) {
  NeuralFaceDetectorOptions bad;
  bad.score_threshold = 1.5;
  EXPECT_THROW(bad.check(), InvalidArgument);
  bad = {};
  bad.max_faces = -1;
  EXPECT_THROW(bad.check(), InvalidArgument);
  EXPECT_THROW(neural_face_model_from_name("long_range"), InvalidArgument);
  NeuralFaceDetectorOptions missing;
  missing.model_dir = "/nonexistent/face_models";
  try {
    NeuralFaceDetector detector(missing);
    FAIL() << "a missing model loaded";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/face_models/face_detection_short_range.onnx"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("fetch-pose-model"), std::string::npos) << e.what();
  }
  REQUIRE_MODELS();
  NeuralFaceDetector detector;
  EXPECT_THROW(detector.detect(cv::Mat()), InvalidArgument);
  EXPECT_THROW(detector.detect(cv::Mat(10, 10, CV_16UC1, cv::Scalar(0))), InvalidArgument);
}
