// FaceExtractor (face_extractor.hpp): video mode on synthetic videos made from real FG-NET photos
// (a stable id while the face is tracked, a broken frame is a failed row and a new id after it;
// two faces followed at once, each with its own id); photo mode against the chain it runs, called step by
// step (CheckedFaceDetector's first face, SDM fit, IDO in the corners' region, the committed refiner, eq
// 3-4); options and intrinsics.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "../../support/data_path.hpp"
#include "rigsense/face/eye_centre.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/face_extractor.hpp"

namespace rigsense::face {
namespace {

/// `photo` in a 640x480 BGR canvas, moved 2 px to the right per frame.
std::vector<cv::Mat> moving_video(const cv::Mat& photo, int count) {
  const double scale = 0.5 * 480 / photo.rows;
  cv::Mat small;
  cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
  std::vector<cv::Mat> frames;
  for (int k = 0; k < count; ++k) {
    cv::Mat canvas(480, 640, CV_8UC3, cv::Scalar(90, 110, 130));
    small.copyTo(canvas(cv::Rect(150 + 2 * k, (480 - small.rows) / 2, small.cols, small.rows)));
    frames.push_back(canvas);
  }
  return frames;
}

TEST(FaceExtractor, VideoModeKeepsTheIdAndABrokenFrameStartsANewOne) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  const cv::Mat photo = cv::imread((images / "060A05.jpg").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(photo.empty());
  const std::vector<cv::Mat> frames = moving_video(photo, 12);
  FaceExtractor extractor;
  std::vector<int> ids;
  for (const cv::Mat& frame : frames) {
    const auto faces = extractor.process(frame);
    ASSERT_EQ(faces.size(), 1u);
    ASSERT_TRUE(faces[0].success) << faces[0].stage;
    EXPECT_TRUE(faces[0].head_pose.success);
    EXPECT_TRUE(faces[0].eyes[0].success && faces[0].eyes[1].success);
    EXPECT_TRUE(faces[0].gaze_success);
    EXPECT_NEAR(faces[0].gaze_in_cam.norm(), 1.0, 1e-9);
    // the image-left eye is on the image's left
    EXPECT_LT(faces[0].eyes[0].centre_px.x, faces[0].eyes[1].centre_px.x);
    ids.push_back(faces[0].face_id);
  }
  EXPECT_EQ(ids, std::vector<int>(frames.size(), 0));
  const auto broken = extractor.process(cv::Mat());
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_FALSE(broken[0].success);
  EXPECT_EQ(broken[0].face_id, -1);
  EXPECT_EQ(broken[0].stage, "lost");
  const auto after = extractor.process(frames.back());
  ASSERT_TRUE(after[0].success);
  EXPECT_EQ(after[0].face_id, 1);
  EXPECT_EQ(after[0].stage, "detection");
}

TEST(FaceExtractor, VideoModeFollowsSeveralFacesWithTheirOwnIds) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  cv::Mat a = cv::imread((images / "051A00.jpg").string(), cv::IMREAD_COLOR);
  cv::Mat b = cv::imread((images / "060A05.jpg").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(a.empty() || b.empty());
  const double scale = 0.42 * 480 / a.rows;
  cv::resize(a, a, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::resize(b, b, cv::Size(), 0.42 * 480 / b.rows, 0.42 * 480 / b.rows, cv::INTER_AREA);
  FaceExtractorOptions options;
  options.max_faces = 2;
  FaceExtractor extractor(options);
  std::vector<int> left_ids, right_ids;
  for (int k = 0; k < 14; ++k) {  // past a re-detection (every 10th frame)
    cv::Mat frame(480, 640, CV_8UC3, cv::Scalar(90, 110, 130));
    a.copyTo(frame(cv::Rect(20 + k, (480 - a.rows) / 2, a.cols, a.rows)));
    b.copyTo(frame(cv::Rect(640 - b.cols - 20 - k, (480 - b.rows) / 2, b.cols, b.rows)));
    const auto faces = extractor.process(frame);
    ASSERT_EQ(faces.size(), 2u) << "frame " << k;
    for (const auto& face : faces) {
      ASSERT_TRUE(face.success);
      (face.box.x < 320 ? left_ids : right_ids).push_back(face.face_id);
    }
  }
  ASSERT_EQ(left_ids.size(), 14u);
  ASSERT_EQ(right_ids.size(), 14u);
  EXPECT_EQ(std::set<int>(left_ids.begin(), left_ids.end()).size(), 1u);
  EXPECT_EQ(std::set<int>(right_ids.begin(), right_ids.end()).size(), 1u);
  EXPECT_NE(left_ids[0], right_ids[0]);
}

TEST(FaceExtractor, PhotoModeIsTheChainStepByStep) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  FaceExtractorOptions options;
  options.mode = ExtractionMode::photos;
  FaceExtractor extractor(options);
  CheckedFaceDetector detector;
  const SdmLandmarkDetector landmarks = SdmLandmarkDetector::load(default_landmark_model_path());
  const PupilRefiner refiner = PupilRefiner::load(default_pupil_refiner_path());
  for (const char* name : {"051A00.jpg", "055A06.jpg", "062A18.jpg"}) {
    const cv::Mat grey = cv::imread((images / name).string(), cv::IMREAD_GRAYSCALE);
    if (grey.empty()) continue;
    const auto faces = extractor.process(grey);
    ASSERT_EQ(faces.size(), 1u) << name;
    const auto found = detector.detect(grey);
    ASSERT_FALSE(found.empty()) << name;
    ASSERT_TRUE(faces[0].success) << name;
    EXPECT_EQ(faces[0].box, found[0].box) << name;
    EXPECT_EQ(faces[0].face_id, 0);
    const Landmarks points = landmarks.fit(grey, found[0].box);
    EXPECT_EQ((faces[0].landmarks - points).cwiseAbs().maxCoeff(), 0.0) << name;
    const std::pair<int, int> corners[2] = {{fgnet::outer_corner_a, fgnet::inner_corner_a},
                                            {fgnet::outer_corner_b, fgnet::inner_corner_b}};
    for (int e = 0; e < 2; ++e) {
      const cv::Point2d outer(points(corners[e].first, 0), points(corners[e].first, 1));
      const cv::Point2d inner(points(corners[e].second, 0), points(corners[e].second, 1));
      const EyeCentreResult ido = locate_eye_centre(grey, eye_region_from_corners(outer, inner));
      ASSERT_EQ(faces[0].eyes[e].success, ido.success) << name;
      if (!ido.success) continue;
      const cv::Point2d refined = refiner.refine(grey, outer, inner, ido.centre_px);
      EXPECT_EQ(faces[0].eyes[e].ido_centre_px, ido.centre_px) << name;
      EXPECT_EQ(faces[0].eyes[e].centre_px, refined) << name;
      const EyeAngles angles = gaze_angles(refined, outer, inner);
      EXPECT_DOUBLE_EQ(faces[0].eyes[e].angles.theta_rad, angles.theta_rad);
      EXPECT_DOUBLE_EQ(faces[0].eyes[e].angles.phi_rad, angles.phi_rad);
    }
    const HeadPoseResult pose = head_pose(points, intrinsics_for_image_size(grey.size()));
    ASSERT_EQ(faces[0].head_pose.success, pose.success);
    EXPECT_DOUBLE_EQ(faces[0].head_pose.yaw_rad, pose.yaw_rad);
  }
}

TEST(FaceExtractor, NoFaceIsOneFailedRow) {
  FaceExtractorOptions options;
  options.mode = ExtractionMode::photos;
  FaceExtractor extractor(options);
  const auto faces = extractor.process(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)));
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_FALSE(faces[0].success);
  EXPECT_EQ(faces[0].face_id, -1);
  const auto wrong_type = extractor.process(cv::Mat(10, 10, CV_32FC1, cv::Scalar(0)));
  ASSERT_EQ(wrong_type.size(), 1u);
  EXPECT_FALSE(wrong_type[0].success);
}

TEST(FaceExtractor, OptionsAndIntrinsics) {
  FaceExtractorOptions options;
  options.max_faces = 0;
  try {
    options.check();
    FAIL() << "max_faces 0 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("max_faces", 0), 0u) << e.what();
  }
  options.max_faces = 1;
  options.same_face_min_iou = 1.5;
  EXPECT_THROW(options.check(), InvalidArgument);
  const auto k = intrinsics_for_image_size(cv::Size(1280, 960));
  EXPECT_DOUBLE_EQ(k.fx, 1000.0);
  EXPECT_DOUBLE_EQ(k.fy, 1000.0);
  EXPECT_DOUBLE_EQ(k.cx, 639.5);
  EXPECT_DOUBLE_EQ(k.cy, 479.5);
  EXPECT_THROW(intrinsics_for_image_size(cv::Size(0, 10)), InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
