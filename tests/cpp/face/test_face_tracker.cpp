// FaceTracker (face_tracker.hpp) on a synthetic video made from a real FG-NET photo: the photo,
// in a 640x480 frame, drifts and turns a few pixels / a fraction of a degree per frame
// (cv::warpAffine, the true landmarks moved by the same matrix). Tracking frames must keep the
// landmark error of the detection frames; a blank frame loses the face and detection returns.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../../support/data_path.hpp"
#include "rigsense/face/face_tracker.hpp"
#include "rigsense/face/landmark_error.hpp"

namespace rigsense::face {
namespace {

struct Video {
  std::vector<cv::Mat> frames;
  std::vector<Landmarks> truth;
};

/// `count` frames of `photo` (with its landmarks) placed in a 640x480 grey canvas, moved by
/// (2, 1) px and rotated by 0.4 deg about the canvas centre per frame.
Video drifting_video(const cv::Mat& photo, const Landmarks& points, int count) {
  const double scale = 0.8 * 480 / photo.rows;
  cv::Mat small;
  cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat canvas(480, 640, CV_8UC1, cv::Scalar(110));
  const int x0 = (640 - small.cols) / 2, y0 = (480 - small.rows) / 2;
  small.copyTo(canvas(cv::Rect(x0, y0, small.cols, small.rows)));
  Landmarks placed = points * scale;
  placed.col(0).array() += x0;
  placed.col(1).array() += y0;
  Video video;
  for (int k = 0; k < count; ++k) {
    cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(320, 240), 0.4 * k, 1.0);
    M.at<double>(0, 2) += 2.0 * k;
    M.at<double>(1, 2) += 1.0 * k;
    cv::Mat frame;
    cv::warpAffine(canvas, frame, M, canvas.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(110));
    Landmarks moved(points.rows(), 2);
    for (int i = 0; i < points.rows(); ++i) {
      const double u = placed(i, 0), v = placed(i, 1);
      moved(i, 0) = M.at<double>(0, 0) * u + M.at<double>(0, 1) * v + M.at<double>(0, 2);
      moved(i, 1) = M.at<double>(1, 0) * u + M.at<double>(1, 1) * v + M.at<double>(1, 2);
    }
    video.frames.push_back(frame);
    video.truth.push_back(moved);
  }
  return video;
}

TEST(FaceTracker, TrackingKeepsTheDetectionFramesLandmarkError) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  RIGSENSE_REQUIRE_DATA(points, "landmarks/fgnet/points");
  double worst_gap = 0;
  for (const char* name : {"060A05", "055A06", "062A18"}) {
    const cv::Mat photo = cv::imread((images / (std::string(name) + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(photo.empty()) << name;
    const Video video = drifting_video(photo, read_pts((points / (std::string(name) + ".pts")).string()), 20);
    FaceTracker tracker;  // detect_every = 10: frames 0 and 10 detect, the others track
    double detection_nme = 0, tracking_nme = 0;
    int detections = 0, trackings = 0;
    for (size_t k = 0; k < video.frames.size(); ++k) {
      const FaceTrackerResult r = tracker.update(video.frames[k]);
      ASSERT_TRUE(r.has_face()) << name << " frame " << k;
      ASSERT_EQ(r.landmarks.rows(), fgnet::num_points);
      const double nme = normalised_mean_error(r.landmarks, video.truth[k]);
      if (r.stage == FaceTrackerStage::detection) {
        detection_nme += nme, ++detections;
      } else {
        EXPECT_GE(r.confidence, 0.5) << name << " frame " << k;
        tracking_nme += nme, ++trackings;
      }
      EXPECT_GT(r.time_ms, 0);
    }
    ASSERT_EQ(detections, 2) << name;
    ASSERT_EQ(trackings, 18) << name;
    detection_nme /= detections;
    tracking_nme /= trackings;
    RecordProperty(std::string("nme_detection_") + name, std::to_string(detection_nme));
    RecordProperty(std::string("nme_tracking_") + name, std::to_string(tracking_nme));
    std::printf("%s: mean NME detection frames %.4f, tracking frames %.4f\n", name, detection_nme,
                tracking_nme);
    // The stated bound: tracking frames within 0.01 (1 % of the pupil distance) of detection.
    EXPECT_LT(tracking_nme, detection_nme + 0.01) << name;
    worst_gap = std::max(worst_gap, tracking_nme - detection_nme);
  }
  RecordProperty("worst_nme_gap", std::to_string(worst_gap));
}

TEST(FaceTracker, ABlankFrameLosesTheFaceAndDetectionReturns) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  RIGSENSE_REQUIRE_DATA(points, "landmarks/fgnet/points");
  const cv::Mat photo = cv::imread((images / "060A05.jpg").string(), cv::IMREAD_COLOR);
  cv::Mat grey;
  cv::cvtColor(photo, grey, cv::COLOR_BGR2GRAY);
  const Video video = drifting_video(grey, read_pts((points / "060A05.pts").string()), 4);
  FaceTracker tracker;
  cv::Mat bgr;
  cv::cvtColor(video.frames[0], bgr, cv::COLOR_GRAY2BGR);  // BGR input works too
  EXPECT_EQ(tracker.update(bgr).stage, FaceTrackerStage::detection);
  const FaceTrackerResult tracked = tracker.update(video.frames[1]);
  EXPECT_EQ(tracked.stage, FaceTrackerStage::tracking);
  EXPECT_GT(tracked.confidence, 0.8);
  const FaceTrackerResult blank = tracker.update(cv::Mat(480, 640, CV_8UC1, cv::Scalar(110)));
  EXPECT_EQ(blank.stage, FaceTrackerStage::lost);
  EXPECT_LT(blank.tracking_confidence, 0.5);  // tracking ran and failed, then detection found nothing
  EXPECT_GE(blank.tracking_confidence, 0.0);
  EXPECT_EQ(blank.confidence, 0.0);
  EXPECT_EQ(blank.landmarks.rows(), 0);
  const FaceTrackerResult back = tracker.update(video.frames[2]);
  EXPECT_EQ(back.stage, FaceTrackerStage::detection);
  EXPECT_EQ(back.landmarks.rows(), fgnet::num_points);
  EXPECT_EQ(tracker.update(video.frames[3]).stage, FaceTrackerStage::tracking);
  tracker.reset();
  EXPECT_EQ(tracker.update(video.frames[3]).stage, FaceTrackerStage::detection);
}

TEST(FaceTracker, AnExpectedPointChoosesTheFaceThereOfTwo) {
  // Two real FG-NET photographs side by side (a therapist beside the child): without a hint the
  // detector's first face is tracked; with the point where the skeletons put a head, that face.
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  RIGSENSE_REQUIRE_DATA(points, "landmarks/fgnet/points");
  cv::Mat canvas(480, 640, CV_8UC1, cv::Scalar(110));
  std::vector<Eigen::Vector2d> face_centres;
  int k = 0;
  for (const char* name : {"060A05", "055A05"}) {
    const cv::Mat photo = cv::imread((images / (std::string(name) + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(photo.empty()) << name;
    const double scale = std::min(300.0 / photo.cols, 460.0 / photo.rows);
    cv::Mat small;
    cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
    const cv::Point offset(10 + 320 * k, 10);
    small.copyTo(canvas(cv::Rect(offset, small.size())));
    const Landmarks truth = read_pts((points / (std::string(name) + ".pts")).string());
    face_centres.emplace_back(truth.col(0).mean() * scale + offset.x, truth.col(1).mean() * scale + offset.y);
    ++k;
  }
  FaceTracker tracker;
  const FaceTrackerResult plain = tracker.update(canvas);
  ASSERT_EQ(plain.stage, FaceTrackerStage::detection);
  for (const auto& centre : face_centres) {
    tracker.reset();
    tracker.set_expected_face_px(centre);
    const FaceTrackerResult hinted = tracker.update(canvas);
    ASSERT_EQ(hinted.stage, FaceTrackerStage::detection);
    EXPECT_TRUE(hinted.box.contains(cv::Point(int(centre.x()), int(centre.y()))))
        << "box " << hinted.box << " centre " << centre.transpose();
  }
  // a point where no face is: no face (another person's face is no face for the caller)
  tracker.reset();
  cv::Mat wide(480, 1280, CV_8UC1, cv::Scalar(110));
  canvas.copyTo(wide(cv::Rect(0, 0, 640, 480)));
  tracker.set_expected_face_px(Eigen::Vector2d(1100, 240));
  EXPECT_EQ(tracker.update(wide).stage, FaceTrackerStage::lost);
  // no hint: the detector's first face again
  tracker.reset();
  tracker.set_expected_face_px(std::nullopt);
  EXPECT_EQ(tracker.update(canvas).box, plain.box);
}

TEST(FaceTracker, BadInputAndOptions) {
  FaceTracker tracker;
  try {
    tracker.update(cv::Mat());
    FAIL() << "empty image accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("image"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tracker.update(cv::Mat(480, 640, CV_32FC1, cv::Scalar(0))), InvalidArgument);
  const FaceTrackerResult none = tracker.update(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)));
  EXPECT_EQ(none.stage, FaceTrackerStage::lost);
  EXPECT_EQ(none.landmarks.rows(), 0);
  FaceTrackerOptions options;
  options.detect_every = 0;
  EXPECT_THROW(FaceTracker{options}, InvalidArgument);
  options = {};
  options.min_confidence = 1.5;
  EXPECT_THROW(FaceTracker{options}, InvalidArgument);
  options = {};
  options.landmark_model = "/nonexistent/model.rsm";
  try {
    FaceTracker missing(options);
    FAIL() << "missing model accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/model.rsm"), std::string::npos) << e.what();
  }
}

TEST(FaceDetector, DownscaledDetectionFindsTheFullSizeFace) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  const cv::Mat photo = cv::imread((images / "060A05.jpg").string(), cv::IMREAD_GRAYSCALE);
  cv::Mat frame(960, 1280, CV_8UC1, cv::Scalar(110)), small;
  const double scale = 0.8 * 960 / photo.rows;
  cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
  small.copyTo(frame(cv::Rect((1280 - small.cols) / 2, (960 - small.rows) / 2, small.cols, small.rows)));
  FaceDetector full;
  FaceDetectorOptions options;
  options.max_detection_width_px = 640;
  FaceDetector downscaled(options);
  const auto a = full.detect(frame), b = downscaled.detect(frame);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  const double overlap = double((a[0].box & b[0].box).area()) / double((a[0].box | b[0].box).area());
  EXPECT_GT(overlap, 0.7) << a[0].box << " vs " << b[0].box;
  options.max_detection_width_px = -1;
  EXPECT_THROW(FaceDetector{options}, InvalidArgument);
}

}  // namespace
}  // namespace rigsense::face
