// The improved IDO (eq 3-3): ring kernels, both convolution paths against cv::filter2D, the
// argmax against a dense re-implementation, synthetic eyes with known centres, bad input, and
// a subset of FG-NET's true pupils.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "data_path.hpp"
#include "fgnet_eyes.hpp"
#include "rigsense/face/detail/eye_synthetic.hpp"
#include "rigsense/face/eye_centre.hpp"
#include "rigsense/face/eye_region.hpp"
#include "rigsense/face/ido.hpp"

namespace rigsense::face {
namespace {

TEST(RingKernel, WeightsSumToOneAndSkipTheLidArcs) {
  for (int r : {2, 5, 9, 14}) {
    const detail::RingKernel ring = detail::make_ring_kernel(r, 1.0, 45 * CV_PI / 180);
    ASSERT_FALSE(ring.points.empty());
    EXPECT_NEAR(ring.weight() * ring.points.size(), 1.0, 1e-6);
    for (const auto& p : ring.points) {
      const double distance = std::hypot(p.dx, p.dy);
      EXPECT_LE(std::abs(distance - r), 0.5 + 1e-9);
      EXPECT_LE(std::abs(p.dy), std::abs(p.dx)) << "a point of the upper or lower arc at r=" << r;
      EXPECT_LE(std::max(std::abs(p.dx), std::abs(p.dy)), r) << "kernel size must be 2r+1";
    }
    // Point symmetry (convolution == correlation).
    for (const auto& p : ring.points) {
      const bool mirrored =
          std::any_of(ring.points.begin(), ring.points.end(),
                      [&](const detail::RingPoint& q) { return q.dx == -p.dx && q.dy == -p.dy; });
      EXPECT_TRUE(mirrored);
    }
  }
}

cv::Mat random_image(cv::Size size, int seed) {
  cv::Mat image(size, CV_8U);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(), 1.5);
  return image;
}

TEST(ImprovedIdo, DirectAndFftRingMeansMatchFilter2D) {
  const cv::Mat image = random_image({120, 90}, 7);
  const cv::Rect region(30, 25, 50, 30);
  const int r_lo = 3, r_hi = 12, margin = r_hi + 1;
  cv::Mat patch;
  image(cv::Rect(region.x - margin, region.y - margin, region.width + 2 * margin, region.height + 2 * margin))
      .convertTo(patch, CV_32F);
  for (ConvolutionMode mode : {ConvolutionMode::direct, ConvolutionMode::fft}) {
    ImprovedIdoOptions options;
    options.convolution = mode;
    ImprovedIdo ido(options);
    const auto means = ido.ring_means_for(patch, region.size(), margin, r_lo, r_hi);
    ASSERT_EQ(int(means.size()), r_hi - r_lo + 1);
    for (int r = r_lo; r <= r_hi; ++r) {
      cv::Mat oracle;
      cv::filter2D(patch, oracle, CV_32F, detail::dense_ring_kernel(ido.ring(r), r + 1));
      const double error = cv::norm(
          means[r - r_lo], oracle(cv::Rect(margin, margin, region.width, region.height)), cv::NORM_INF);
      EXPECT_LT(error, 2e-3) << "radius " << r << (mode == ConvolutionMode::fft ? " (fft)" : " (direct)");
    }
  }
}

TEST(ImprovedIdo, ArgmaxMatchesADenseImplementationOfEq33) {
  detail::SyntheticEye eye;
  eye.iris_centre_px = {76.3, 57.8};
  const cv::Mat gray = eye.render();
  const cv::Rect region(55, 45, 50, 28);
  // Plain eq 3-3 (no position prior), then with the prior: D_r times p(x, y)^lambda.
  for (double prior_weight : {0.0, 0.05}) {
    ImprovedIdoOptions options;
    options.subpixel = false;
    options.centre_weight = 0.4;  // exercise the centre weight too
    options.pre_blur_sigma_px = 0;
    options.r_min_px = 6, options.r_max_px = 16;
    options.position_prior_weight = prior_weight;
    const EyeCentreResult found = improved_ido(gray, region, options);
    ASSERT_TRUE(found.success);
    // Dense oracle: filter2D with K_r (ring + centre weight) and K'_{r+1} on the whole image.
    cv::Mat image;
    gray.convertTo(image, CV_32F);
    cv::Mat prior(region.size(), CV_32F);
    const double sigma_x = 0.09 * region.width, sigma_y = 0.09 * region.height;
    for (int y = 0; y < region.height; ++y) {
      for (int x = 0; x < region.width; ++x) {
        const double u = (x - 0.5 * (region.width - 1)) / sigma_x,
                     v = (y - 0.5 * (region.height - 1)) / sigma_y;
        prior.at<float>(y, x) = float(std::exp(-0.5 * prior_weight * (u * u + v * v)));
      }
    }
    double best = -1;
    cv::Point best_at;
    int best_r = 0;
    std::vector<cv::Mat> ratios;  // D_r over the region, r = 6..16
    for (int r = 6; r <= 16; ++r) {
      const int extent = r + 1;
      cv::Mat inner, outer;
      cv::filter2D(image, inner, CV_32F,
                   detail::dense_ring_kernel(detail::make_ring_kernel(r, 1.0, CV_PI / 4), extent, 0.4f));
      cv::filter2D(image, outer, CV_32F,
                   detail::dense_ring_kernel(detail::make_ring_kernel(r + 1, 1.0, CV_PI / 4), extent));
      ratios.push_back(outer(region) / (inner(region) + 1.0));
      const cv::Mat score = ratios.back().mul(prior);
      double peak;
      cv::Point at;
      cv::minMaxLoc(score, nullptr, &peak, nullptr, &at);
      if (peak > best) best = peak, best_at = at, best_r = r;
    }
    // The prior picks the peak; the point is the local maximum of D_r reached from there.
    for (bool moved = true; moved;) {
      moved = false;
      cv::Point next_at = best_at;
      int next_r = best_r;
      float next = ratios[best_r - 6].at<float>(best_at);
      for (int r = std::max(6, best_r - 1); r <= std::min(16, best_r + 1); ++r)
        for (int y = std::max(0, best_at.y - 1); y <= std::min(region.height - 1, best_at.y + 1); ++y)
          for (int x = std::max(0, best_at.x - 1); x <= std::min(region.width - 1, best_at.x + 1); ++x)
            if (ratios[r - 6].at<float>(y, x) > next)
              next = ratios[r - 6].at<float>(y, x), next_at = {x, y}, next_r = r, moved = true;
      best_at = next_at, best_r = next_r;
    }
    EXPECT_EQ(found.centre_px, cv::Point2d(region.x + best_at.x, region.y + best_at.y)) << prior_weight;
    EXPECT_EQ(found.radius_px, best_r) << prior_weight;
  }
}

TEST(ImprovedIdo, PositionPriorPrefersTheDiscNearTheMiddleOverADarkerOneAtTheEdge) {
  // Two dark discs of the searched radius on a bright ground: the "iris" 4 px right of the
  // region's centre, a slightly darker one (an eye corner's shadow) at its left edge. Plain eq
  // 3-3 takes the darker one; with the position prior (the default) the central one wins.
  cv::Mat gray(120, 160, CV_8U, cv::Scalar(200));
  const cv::Rect region(59, 49, 42, 27);  // centre (79.5, 62)
  const cv::Point iris(84, 62), shadow(60, 62);
  cv::circle(gray, iris, 12, cv::Scalar(80), cv::FILLED, cv::LINE_AA);
  cv::circle(gray, shadow, 12, cv::Scalar(74), cv::FILLED, cv::LINE_AA);
  ImprovedIdoOptions plain;
  plain.position_prior_weight = 0;
  const EyeCentreResult old_peak = improved_ido(gray, region, plain);
  ASSERT_TRUE(old_peak.success);
  EXPECT_LT(cv::norm(old_peak.centre_px - cv::Point2d(shadow)), 2.0) << "the darker disc wins eq 3-3";
  const EyeCentreResult found = improved_ido(gray, region);
  ASSERT_TRUE(found.success);
  EXPECT_LT(cv::norm(found.centre_px - cv::Point2d(iris)), 1.0);
  EXPECT_NEAR(found.radius_px, 12, 1.5);
}

TEST(ImprovedIdo, PositionPriorChoosesThePeakButDoesNotPullTheCentre) {
  // One iris well off the region's centre (a sideways gaze): the prior has nothing to choose
  // between, so the centre, sub-pixel step included, must be plain eq 3-3's to the bit. A prior
  // that weighted the whole map would pull it towards the middle, i.e. every gaze towards
  // straight ahead (on the simulated session: mutual gaze 0.79 -> 0.65).
  for (double dx : {-9.3, -4.6, 2.2, 8.8}) {
    detail::SyntheticEye eye;
    eye.iris_centre_px = {80.0 + dx, 60.4};
    const cv::Mat gray = eye.render();
    const cv::Rect region = eye_region_from_corners(eye.outer_corner_px(), eye.inner_corner_px());
    ImprovedIdoOptions plain;
    plain.position_prior_weight = 0;
    const EyeCentreResult reference = improved_ido(gray, region, plain);
    const EyeCentreResult found = improved_ido(gray, region);
    ASSERT_TRUE(reference.success && found.success) << dx;
    EXPECT_EQ(found.centre_px, reference.centre_px) << dx;
    EXPECT_EQ(found.radius_px, reference.radius_px) << dx;
    EXPECT_LT(cv::norm(found.centre_px - eye.iris_centre_px), 1.0) << dx;
  }
}

TEST(ImprovedIdo, FindsSyntheticIrisCentresWithinAPixel) {
  int trial = 0;
  for (double dx : {-9.0, -3.5, 0.0, 4.2, 8.7}) {
    for (double dy : {-3.0, 0.0, 2.5}) {
      detail::SyntheticEye eye;
      eye.iris_centre_px = eye.opening_centre_px + cv::Point2d(dx, dy);
      eye.seed = ++trial;
      const cv::Mat gray = eye.render();
      const cv::Rect region =
          eye_region_from_corners(eye.outer_corner_px(), eye.inner_corner_px(), {0.7, 0.45, 0.0});
      for (ConvolutionMode mode : {ConvolutionMode::direct, ConvolutionMode::fft}) {
        ImprovedIdoOptions options;
        options.convolution = mode;
        const EyeCentreResult found = improved_ido(gray, region, options);
        ASSERT_TRUE(found.success);
        EXPECT_LT(cv::norm(found.centre_px - eye.iris_centre_px), 1.0) << "dx " << dx << " dy " << dy;
        EXPECT_NEAR(found.radius_px, eye.iris_radius_px, 2.0);
        EXPECT_GT(found.confidence, 0.5);
      }
    }
  }
}

TEST(ImprovedIdo, BadInputGivesLowConfidenceNeverNaN) {
  const cv::Mat uniform(100, 100, CV_8U, cv::Scalar(128));
  const cv::Mat black(100, 100, CV_8U, cv::Scalar(0));
  for (const cv::Mat& gray : {uniform, black}) {
    const EyeCentreResult found = improved_ido(gray, {30, 30, 40, 25});
    EXPECT_FALSE(found.success);
    EXPECT_EQ(found.confidence, 0);
    EXPECT_TRUE(std::isfinite(found.centre_px.x) && std::isfinite(found.centre_px.y));
  }
  detail::SyntheticEye eye;
  const cv::Mat gray = eye.render();
  // At the image border, half outside, far outside, smaller than r_max.
  for (const cv::Rect& region : {cv::Rect(-20, 40, 45, 30), cv::Rect(140, 100, 45, 30),
                                 cv::Rect(500, 500, 40, 20), cv::Rect(78, 58, 3, 2), cv::Rect(0, 0, 1, 1)}) {
    const EyeCentreResult found = improved_ido(gray, region);
    EXPECT_TRUE(std::isfinite(found.centre_px.x) && std::isfinite(found.centre_px.y));
    EXPECT_TRUE(std::isfinite(found.radius_px));
    EXPECT_GE(found.confidence, 0);
    EXPECT_LE(found.confidence, 1);
  }
  // A closed eye: the lids meet, skin and a dark lash line only.
  eye.opening_height_px = 1.0;
  const EyeCentreResult closed = improved_ido(eye.render(), {59, 49, 42, 27});
  detail::SyntheticEye open_eye;
  const EyeCentreResult open = improved_ido(open_eye.render(), {59, 49, 42, 27});
  EXPECT_LT(closed.confidence, 0.5 * open.confidence);
  EXPECT_THROW(improved_ido(cv::Mat(), {0, 0, 10, 10}), InvalidArgument);
  EXPECT_THROW(improved_ido(cv::Mat(10, 10, CV_8UC3), {0, 0, 10, 10}), InvalidArgument);
  EXPECT_THROW(improved_ido(uniform, {0, 0, 0, 10}), InvalidArgument);
  ImprovedIdoOptions bad;
  bad.centre_weight = -1;
  EXPECT_THROW(bad.check(), InvalidArgument);
  bad = {};
  bad.position_prior_weight = -0.1;
  EXPECT_THROW(bad.check(), InvalidArgument);
  bad = {};
  bad.position_prior_sigma_per_region_size = 0;
  EXPECT_THROW(bad.check(), InvalidArgument);
}

// A face box with two synthetic eyes where eye_regions_from_face_box expects them.
cv::Mat synthetic_face(const cv::Rect& face_box, cv::Point2d& left_iris, cv::Point2d& right_iris) {
  cv::Mat image(300, 300, CV_8U, cv::Scalar(160));
  const EyeRegionFromFaceOptions face;
  const double L = face.corner_distance_per_face_width * face_box.width;
  int seed = 0;
  for (double share : {face.centre_x_left, face.centre_x_right}) {
    detail::SyntheticEye eye;
    eye.image_size = {80, 60};
    eye.opening_centre_px = {40, 30};
    eye.corner_distance_px = L;
    eye.opening_height_px = 0.4 * L;
    eye.iris_radius_px = 0.23 * L;
    eye.iris_centre_px = {40 + 0.06 * L * (seed == 0 ? 1 : -1), 30};
    eye.seed = ++seed;
    const cv::Point2d where(face_box.x + share * face_box.width,
                            face_box.y + face.centre_y * face_box.height);
    const cv::Point corner(int(std::lround(where.x)) - 40, int(std::lround(where.y)) - 30);
    eye.render().copyTo(image(cv::Rect(corner, eye.image_size)));
    (seed == 1 ? left_iris : right_iris) = cv::Point2d(corner) + eye.iris_centre_px;
  }
  return image;
}

TEST(ImprovedIdo, BothEyesFromAFaceBoxAlone) {
  const cv::Rect face_box(50, 50, 200, 200);
  cv::Point2d left, right;
  const cv::Mat gray = synthetic_face(face_box, left, right);
  for (EyeCentreMethod method : {EyeCentreMethod::improved_ido, EyeCentreMethod::gradient}) {
    const auto [a, b] = locate_eyes_in_face_box(gray, face_box, method);
    ASSERT_TRUE(a.success && b.success);
    EXPECT_LT(cv::norm(a.centre_px - left), 1.5);
    EXPECT_LT(cv::norm(b.centre_px - right), 1.5);
  }
  EXPECT_THROW(EyeCascadeRegions("/nonexistent/eye.xml"), FileError);
  const std::string cascade_path = "/usr/share/opencv4/haarcascades/haarcascade_eye.xml";
  if (std::filesystem::exists(cascade_path)) {
    EyeCascadeRegions cascade(cascade_path);
    const auto [a, b] =
        locate_eyes_in_face_box(gray, face_box, EyeCentreMethod::improved_ido, {}, {}, {}, {}, &cascade);
    EXPECT_TRUE(std::isfinite(a.centre_px.x) && std::isfinite(b.centre_px.y));
    EXPECT_LT(cv::norm(a.centre_px - left), 3.0) << "synthetic eyes may or may not fire the cascade";
  }
}

TEST(ImprovedIdo, FgnetTruePupilsWithRegionsFromTrueCorners) {
  RIGSENSE_REQUIRE_DATA(fgnet, "landmarks/fgnet/eyes.csv");
  const auto rows = testing::read_fgnet_eyes(fgnet.string());
  ASSERT_GT(rows.size(), 100u);
  // Held-out subjects (the defaults were tuned on subjects 001-033): every 8th image of 034-066.
  int n = 0, within_005 = 0, within_010 = 0, midpoint_005 = 0;
  ImprovedIdo ido;
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    if (std::stoi(row.image.substr(0, 3)) < 34 || i % 8 != 0) continue;
    const cv::Mat gray =
        cv::imread((fgnet.parent_path() / "images" / row.image).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty()) << row.image;
    const auto a = ido.locate(gray, eye_region_from_corners(row.outer_a, row.inner_a));
    const auto b = ido.locate(gray, eye_region_from_corners(row.outer_b, row.inner_b));
    const double iod = cv::norm(row.pupil_a - row.pupil_b);
    const double e = std::max(cv::norm(a.centre_px - row.pupil_a), cv::norm(b.centre_px - row.pupil_b)) / iod;
    const double e_mid = std::max(cv::norm(0.5 * (row.outer_a + row.inner_a) - row.pupil_a),
                                  cv::norm(0.5 * (row.outer_b + row.inner_b) - row.pupil_b)) /
                         iod;
    ++n;
    within_005 += e <= 0.05;
    within_010 += e <= 0.10;
    midpoint_005 += e_mid <= 0.05;
  }
  ASSERT_GT(n, 30);
  const double share_005 = double(within_005) / n, share_010 = double(within_010) / n;
  RecordProperty("share_e005", std::to_string(share_005));
  // Measured 87.5 % / 97.9 % (48 images); plain eq 3-3 without the position prior and with the
  // old min_contrast 0.02 scored 81.2 % / 93.8 % here and fails both.
  EXPECT_GE(share_005, 0.85) << within_005 << " of " << n;
  EXPECT_GE(share_010, 0.95) << within_010 << " of " << n;
  EXPECT_GT(share_005, double(midpoint_005) / n + 0.15) << "must beat the corners' midpoint";
}

}  // namespace
}  // namespace rigsense::face
