// FaceExtractor (face_extractor.hpp): video mode on synthetic videos made from real FG-NET photos
// (a stable id while the face is tracked, a broken frame is a failed row and a new id after it;
// two faces followed at once, each with its own id); photo mode against the chain it runs, called step by
// step (CheckedFaceDetector's first face, SDM fit, IDO in the corners' region, the committed refiner, eq
// 3-4); identity and expression models trained here on Yale photographs, the extractor's labels
// against FaceRecognizer's own predictions on the same face; options and intrinsics.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>

#include "../../support/data_path.hpp"
#include "../../support/scratch_dir.hpp"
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

/// A Yale A image (GIF, which OpenCV 4.6 reads through VideoCapture, not imread), grey; empty if absent.
cv::Mat read_yale(const std::filesystem::path& root, int subject, const std::string& kind) {
  char name[64];
  std::snprintf(name, sizeof name, "subject%02d.%s", subject, kind.c_str());
  cv::VideoCapture capture((root / name).string());
  cv::Mat frame, grey;
  if (capture.read(frame)) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

TEST(FaceExtractor, IdentityAndExpressionAreTheRecognisersOwnPredictions) {
  RIGSENSE_REQUIRE_DATA(root, "expressions/yalefaces");
  if (read_yale(root, 1, "normal").empty())
    GTEST_SKIP() << "this OpenCV cannot decode GIF through VideoCapture";
  // Identity: subjects 1-8, six photographs each; held out: their "noglasses" and "wink" ones.
  // Expression: 0 normal, 1 happy, 2 sad (the seed's codes) of subjects 1-15 (subject04.sad is a
  // copy of subject04.normal: left out).
  std::vector<cv::Mat> id_images, expression_images;
  std::vector<int> id_labels, expression_labels;
  for (int s = 1; s <= 15; ++s) {
    if (s <= 8) {
      for (const char* kind : {"normal", "happy", "sad", "sleepy", "surprised", "glasses"}) {
        id_images.push_back(read_yale(root, s, kind));
        id_labels.push_back(s);
      }
    }
    const char* expressions[] = {"normal", "happy", "sad"};
    for (int e = 0; e < 3; ++e) {
      if (s == 4 && e == 2) continue;
      expression_images.push_back(read_yale(root, s, expressions[e]));
      expression_labels.push_back(e);
    }
  }
  FaceRecognizer identity(identity_recognizer_options()), expression(expression_recognizer_options());
  identity.train(id_images, id_labels);
  expression.train(expression_images, expression_labels);
  const auto& scratch = testing::process_scratch_dir("rigsense_test_face_extractor");
  FaceExtractorOptions options;
  options.mode = ExtractionMode::photos;
  options.identity_model = (scratch / "identity.model").string();
  options.expression_model = (scratch / "expression.model").string();
  identity.save(options.identity_model);
  expression.save(options.expression_model);
  FaceExtractor extractor(options);
  FaceExtractorOptions plain_options;
  plain_options.mode = ExtractionMode::photos;
  FaceExtractor plain(plain_options);

  int faces_found = 0, recognised = 0, correct = 0;
  for (int s = 1; s <= 8; ++s) {
    for (const char* kind : {"noglasses", "wink"}) {
      const cv::Mat grey = read_yale(root, s, kind);
      ASSERT_FALSE(grey.empty()) << s << " " << kind;
      const auto faces = extractor.process(grey);
      ASSERT_EQ(faces.size(), 1u);
      const ExtractedFace& face = faces[0];
      if (!face.success) {
        EXPECT_FALSE(face.identity || face.expression);
        continue;
      }
      ++faces_found;
      EXPECT_FALSE(plain.process(grey)[0].identity);  // no model, no identity
      // The oracle: the recognisers' own predictions on the region of the extractor's landmarks.
      std::vector<Eigen::Vector2d> points;
      for (int i = 0; i < face.landmarks.rows(); ++i)
        points.emplace_back(face.landmarks(i, 0), face.landmarks(i, 1));
      const cv::Mat region = grey(recognition_region(points, grey.size()));
      const FaceRecognition want_id = identity.predict(region), want_expression = expression.predict(region);
      ASSERT_TRUE(face.identity && face.expression) << s << " " << kind;
      ASSERT_EQ(face.identity->success, want_id.success) << s << " " << kind;
      ASSERT_EQ(face.expression->success, want_expression.success) << s << " " << kind;
      if (!want_id.success) continue;
      EXPECT_EQ(face.identity->label, want_id.label);
      EXPECT_EQ(face.identity->probability, want_id.probability);
      EXPECT_EQ(face.expression->label, want_expression.label);
      EXPECT_EQ(face.expression->probability, want_expression.probability);
      ++recognised;
      correct += face.identity->label == s;
    }
  }
  std::cout << "Yale held out: " << faces_found << " of 16 faces, " << recognised << " recognised, "
            << correct << " identities right\n";
  EXPECT_GE(faces_found, 14);
  EXPECT_GE(recognised, 14);
  EXPECT_GE(correct, 14);  // of 16 (16 on 2026-12-24)
}

TEST(FaceExtractor, AnUnreadableRecognitionModelNamesTheFile) {
  const auto& scratch = testing::process_scratch_dir("rigsense_test_face_extractor");
  const std::string garbage = (scratch / "garbage.model").string();
  std::ofstream(garbage) << "not a model";
  for (const std::string& path : {garbage, (scratch / "missing.model").string()}) {
    FaceExtractorOptions options;
    options.expression_model = path;
    try {
      FaceExtractor extractor(options);
      FAIL() << path << " accepted";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("expression_model: " + path, 0), 0u) << what;
    }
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
