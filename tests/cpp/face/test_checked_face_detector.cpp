// CheckedFaceDetector: its tiers against the two cascades run by hand and matched here with a
// float box mapping (the oracle), on real FG-NET photographs; the photographs where alt2's largest
// face is wrong or missing; room frames without a face; bad options.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "../../support/data_path.hpp"
#include "rigsense/face/checked_face_detector.hpp"
#include "rigsense/face/landmarks.hpp"

namespace rigsense::face {
namespace {
namespace fs = std::filesystem;

/// The oracle's evidence for one alt2 box: IoU of float boxes, the checker box mapped by the
/// measured ratios written out here rather than taken from the header.
bool confirmed_by_hand(const cv::Rect& alt2, const std::vector<FaceDetection>& lbp) {
  for (const auto& face : lbp) {
    const double width = face.box.width / 0.718;
    const cv::Rect2d mapped(face.box.x + face.box.width / 2.0 - width / 2,
                            face.box.y + face.box.height / 2.0 - 0.081 * width - width / 2, width, width);
    const cv::Rect2d a(alt2);
    const double overlap = (a & mapped).area();
    if (overlap / (a.area() + mapped.area() - overlap) >= 0.5) return true;
  }
  return false;
}

bool holds_both_pupils(const cv::Rect& box, const Landmarks& truth) {
  return box.contains(cv::Point(int(truth(fgnet::pupil_a, 0)), int(truth(fgnet::pupil_a, 1)))) &&
         box.contains(cv::Point(int(truth(fgnet::pupil_b, 0)), int(truth(fgnet::pupil_b, 1))));
}

TEST(CheckedFaceDetector, TiersAgreeWithTheTwoCascadesMatchedByHandOnFgnet) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  CheckedFaceDetector checked;
  FaceDetector alt2, lbp(lbp_frontal_face_options());
  int n_both = 0, n_primary_only = 0, n_checker_only = 0;
  // 053A01 and 057A18: alt2 finds no face, LBP does; 059A14: alt2's largest box is a false face.
  for (const char* name : {"001A02.jpg", "010A07b.jpg", "020A08.jpg", "033A02.jpg", "045A48.jpg",
                           "053A01.jpg", "057A18.jpg", "059A14.jpg"}) {
    const cv::Mat image = cv::imread((images / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << name;
    const auto faces = checked.detect(image);
    const auto alt2_faces = alt2.detect(image), lbp_faces = lbp.detect(image);
    size_t n_alt2_seen = 0;
    for (size_t i = 0; i < faces.size(); ++i) {
      const auto& face = faces[i];
      if (i > 0) {
        ASSERT_LE(int(faces[i - 1].evidence), int(face.evidence)) << name << ": tiers out of order";
        if (faces[i - 1].evidence == face.evidence) {  // braced: gtest's macro hides an if/else
          EXPECT_GE(faces[i - 1].box.area(), face.box.area()) << name;
        }
      }
      if (face.evidence == FaceEvidence::checker_only) {
        ++n_checker_only;
        EXPECT_TRUE(std::isnan(face.primary_score));
        EXPECT_FALSE(std::isnan(face.checker_score));
        continue;
      }
      ++n_alt2_seen;
      const bool is_alt2_box = std::any_of(alt2_faces.begin(), alt2_faces.end(), [&](const FaceDetection& f) {
        return f.box == face.box && f.score == face.primary_score;
      });
      EXPECT_TRUE(is_alt2_box) << name << ": " << face.box << " is not one of alt2's boxes";
      EXPECT_EQ(face.evidence == FaceEvidence::both, confirmed_by_hand(face.box, lbp_faces))
          << name << face.box;
      (face.evidence == FaceEvidence::both ? n_both : n_primary_only) += 1;
    }
    EXPECT_EQ(n_alt2_seen, alt2_faces.size()) << name << ": every alt2 box is kept by default";
  }
  // The chosen photographs exercise every tier.
  EXPECT_GT(n_both, 0);
  EXPECT_GT(n_primary_only, 0);
  EXPECT_GT(n_checker_only, 0);
}

TEST(CheckedFaceDetector, FirstFaceIsRightWhereAlt2sLargestIsWrongOrMissing) {
  RIGSENSE_REQUIRE_DATA(images, "landmarks/fgnet/images");
  RIGSENSE_REQUIRE_DATA(points, "landmarks/fgnet/points");
  CheckedFaceDetector checked;
  FaceDetector alt2;
  // From the four photographs of subjects 051-066 where alt2's largest face (then
  // frontalface_default's) is wrong or missing; the fourth, 051A17, stays wrong (a false face both
  // cascades miss the true face beside).
  for (const char* stem : {"053A01", "057A18", "059A14"}) {
    const cv::Mat image = cv::imread((images / (std::string(stem) + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
    const Landmarks truth = read_pts((points / (std::string(stem) + ".pts")).string());
    const auto alt2_faces = alt2.detect(image);
    const bool alt2_right =
        !alt2_faces.empty() &&
        holds_both_pupils(std::max_element(alt2_faces.begin(), alt2_faces.end(),
                                           [](const FaceDetection& a, const FaceDetection& b) {
                                             return a.box.area() < b.box.area();
                                           })
                              ->box,
                          truth);
    EXPECT_FALSE(alt2_right) << stem << ": alt2 alone is no longer wrong here; the test lost its point";
    const auto faces = checked.detect(image);
    ASSERT_FALSE(faces.empty()) << stem;
    EXPECT_TRUE(holds_both_pupils(faces.front().box, truth)) << stem << ": first face " << faces.front().box;
  }
}

TEST(CheckedFaceDetector, RoomFramesWithoutAFaceGiveNoCheckedFace) {
  RIGSENSE_REQUIRE_DATA(rgbd, "rgbd");
  CheckedFaceDetectorOptions options;
  options.keep_primary_only = false;
  CheckedFaceDetector checked(options);
  int frames = 0;
  for (const auto& entry : fs::recursive_directory_iterator(rgbd)) {
    const std::string path = entry.path().string();
    if (path.find("color") == std::string::npos && path.find("ch7") == std::string::npos) continue;
    if (path.find("depth") != std::string::npos || !entry.is_regular_file()) continue;
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) continue;
    ++frames;
    const auto faces = checked.detect(image);
    EXPECT_TRUE(faces.empty()) << path << ": " << faces.size() << " faces, the first " << faces.front().box
                               << " (" << to_string(faces.front().evidence) << ")";
  }
  EXPECT_GE(frames, 10);
}

TEST(CheckedFaceDetector, NoFaceAndBadInput) {
  CheckedFaceDetector checked;
  EXPECT_TRUE(checked.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128))).empty());
  EXPECT_TRUE(checked.detect(cv::Mat(10, 10, CV_8UC1, cv::Scalar(50))).empty());
  EXPECT_THROW(checked.detect(cv::Mat()), InvalidArgument);
  const auto throws_naming = [](const CheckedFaceDetectorOptions& options, const std::string& field) {
    try {
      CheckedFaceDetector{options};
      ADD_FAILURE() << field << ": accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  // Reset from a named copy: `options = {}` makes GCC 12 warn (falsely) about the temporary's strings.
  const CheckedFaceDetectorOptions defaults;
  CheckedFaceDetectorOptions options;
  options.min_iou = 0;
  throws_naming(options, "min_iou");
  options = defaults;
  options.checker_width_in_primary = std::nan("");
  throws_naming(options, "checker_width_in_primary");
  options = defaults;
  options.checker_drop_in_primary = 2;
  throws_naming(options, "checker_drop_in_primary");
  options = defaults;
  options.checker.scale_factor = 1.0;
  throws_naming(options, "scale_factor");
  options = defaults;
  options.checker.cascade = "/nonexistent/no_such_checker.xml";
  try {
    CheckedFaceDetector{options};
    FAIL() << "missing checker cascade accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_checker.xml"), std::string::npos);
  }
}

TEST(CheckedFaceDetector, CheckerBoxMapsIntoThePrimarysFrame) {
  const CheckedFaceDetectorOptions options;
  // A 718-px LBP box is a 1000-px alt2 box, its centre 81 px higher.
  const cv::Rect mapped = checker_box_in_primary_frame(cv::Rect(141, 300, 718, 718), options);
  EXPECT_EQ(mapped, cv::Rect(0, 659 - 81 - 500, 1000, 1000));
  EXPECT_DOUBLE_EQ(intersection_over_union(cv::Rect(0, 0, 10, 10), cv::Rect(5, 0, 10, 10)), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(intersection_over_union(cv::Rect(0, 0, 10, 10), cv::Rect(20, 0, 10, 10)), 0.0);
}

}  // namespace
}  // namespace rigsense::face
