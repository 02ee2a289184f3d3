// The landmark evaluation of rigsense-train-landmarks --evaluate (evaluate.hpp).
#include "evaluate.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>

#include "rigsense/face/landmark_error.hpp"

namespace rigsense::apps {

namespace {

constexpr double no_face = std::numeric_limits<double>::infinity();  // NME of a miss

struct Row {
  std::vector<double> nme, pupil;  // per image; infinity when no face was found
};

double median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const size_t mid = values.size() / 2;
  return values.size() % 2 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

double share_at_most(const std::vector<double>& values, double bound) {
  return double(std::count_if(values.begin(), values.end(), [bound](double v) { return v <= bound; })) /
         double(values.size());
}

double mean_finite(const std::vector<double>& values) {
  double sum = 0;
  int count = 0;
  for (double v : values)
    if (std::isfinite(v)) sum += v, ++count;
  return count ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

void print_row(const char* name, const Row& row) {
  std::printf("| %s | %.4f | %.4f | %.1f %% | %.1f %% | %.1f %% | %.1f %% |\n", name, median(row.nme),
              mean_finite(row.nme), 100 * share_at_most(row.nme, 0.05), 100 * share_at_most(row.nme, 0.10),
              100 * (1 - share_at_most(row.nme, 0.10)), 100 * share_at_most(row.pupil, 0.10));
}

}  // namespace

int evaluate_landmarks(const std::vector<LabelledImage>& images, const face::SdmLandmarkDetector& detector,
                       const std::string& per_image_csv) {
  if (images.empty()) throw InvalidArgument("evaluation: no images in the subject range");
  Row baseline, sdm;
  int misses = 0;
  double fit_seconds = 0;
  std::ofstream csv;
  if (!per_image_csv.empty()) {
    csv.open(per_image_csv);
    if (!csv) throw FileError(per_image_csv + ": cannot open for writing");
    csv << "image,detected,iod_px,nme_mean_shape,nme_sdm,pupil_e_mean_shape,pupil_e_sdm\n";
  }
  for (const auto& image : images) {
    double nme0 = no_face, nme1 = no_face, e0 = no_face, e1 = no_face;
    if (image.detected) {
      const face::Landmarks start = detector.initial_shape(image.box);
      const auto t0 = std::chrono::steady_clock::now();
      const face::Landmarks fitted = detector.fit(image.grey, image.box);
      fit_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      nme0 = face::normalised_mean_error(start, image.truth);
      nme1 = face::normalised_mean_error(fitted, image.truth);
      e0 = face::pupil_error(start, image.truth);
      e1 = face::pupil_error(fitted, image.truth);
    } else {
      ++misses;
    }
    baseline.nme.push_back(nme0);
    baseline.pupil.push_back(e0);
    sdm.nme.push_back(nme1);
    sdm.pupil.push_back(e1);
    if (csv) {
      csv << image.name << ',' << int(image.detected) << ',' << face::interocular_px(image.truth) << ','
          << nme0 << ',' << nme1 << ',' << e0 << ',' << e1 << '\n';
    }
  }
  const int found = int(images.size()) - misses;
  const int by_fallback =
      int(std::count_if(images.begin(), images.end(), [](const LabelledImage& i) { return i.detector > 0; }));
  std::printf(
      "%zu test images, face found on %d (%.1f %%; %d by the fallback cascade); no face counts as NME = "
      "pupil e = infinity\n",
      images.size(), found, 100.0 * found / double(images.size()), by_fallback);
  std::printf(
      "| method | median NME | mean NME (faces found) | NME <= 0.05 | NME <= 0.10 | failure (no face or "
      "NME > 0.10) | pupil e <= 0.10 |\n|---|---|---|---|---|---|---|\n");
  print_row("mean shape in the face box (baseline)", baseline);
  print_row("SDM", sdm);
  if (found > 0) std::printf("SDM fit: %.2f ms per face (mean, this machine)\n", 1e3 * fit_seconds / found);
  return 0;
}

}  // namespace rigsense::apps
