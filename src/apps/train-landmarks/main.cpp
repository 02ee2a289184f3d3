// rigsense-train-landmarks: learns an SDM landmark model (landmark_detector.hpp) from FG-NET style
// images + 68-point .pts files, or evaluates one (--evaluate) against the mean-shape baseline.
//
//   rigsense-train-landmarks --subjects 001-050 --out models/landmarks/sdm_fgnet.rsm
//       [--data DIR (images/ and points/ under it; default <data>/landmarks/fgnet)]
//       [--cells 8,7,6,5,4] [--dims 24] [--ridge 3] [--perturbations 10] [--seed 4] [--mirror 1|0]
//   rigsense-train-landmarks --evaluate --model M.rsm --subjects 051-066 [--per-image out.csv]
//       [--fallback-cascade 1|0 (frontalface_default when alt2 finds no face; default 1)]
//       [--face-detector alt2|checked (alt2's best-scoring face, the default; or CheckedFaceDetector's
//        first face, alt2 cross-checked by the LBP cascade; the fallback after either)]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "evaluate.hpp"
#include "fgnet_set.hpp"
#include "rigsense/face/checked_face_detector.hpp"
#include "rigsense/face/landmark_detector.hpp"

namespace {
using namespace rigsense;

void usage() {
  std::fprintf(
      stderr,
      "usage: rigsense-train-landmarks --subjects 001-050 --out MODEL [--data DIR] [--cells 8,7,6,5,4]\n"
      "           [--dims 24] [--ridge 3] [--perturbations 10] [--seed 4] [--stride 1]\n"
      "           [--mirror 1|0]\n"
      "       rigsense-train-landmarks --evaluate --model MODEL --subjects 051-066 [--data DIR]\n"
      "           [--per-image OUT.csv] [--fallback-cascade 1|0] [--face-detector alt2|checked]\n"
      "DIR holds images/*.jpg and points/*.pts (default: the FG-NET set under the data folder)\n");
}

std::vector<int> parse_ints(const std::string& text) {
  std::vector<int> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    out.push_back(std::atoi(text.substr(start, comma - start).c_str()));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string command_line(int argc, char** argv) {
  std::string text = "rigsense-train-landmarks";
  for (int i = 1; i < argc; ++i) text += std::string(" ") + argv[i];
  return text;
}

int train(const std::vector<apps::LabelledImage>& images, const face::SdmTrainingOptions& options,
          const std::string& out_path, const std::string& provenance) {
  std::vector<face::SdmTrainingSample> samples;
  for (const auto& image : images) {
    if (image.has_pupil_box) samples.push_back({image.grey, image.truth, image.pupil_box});
  }
  std::printf(
      "training on %zu of %zu images (the others: no detected face holding both pupils)%s, %d "
      "initialisations each\n",
      samples.size(), images.size(), options.mirror ? " and their mirror images" : "", options.perturbations);
  const auto start = std::chrono::steady_clock::now();
  face::SdmTrainingReport report;
  face::SdmModel model = face::train_sdm(samples, options, &report);
  model.provenance = provenance;
  std::printf("trained %zu stages in %.1f s; mean training NME per stage:", model.stages.size(),
              seconds_since(start));
  for (double nme : report.mean_nme) std::printf(" %.4f", nme);
  std::printf("\n");
  face::SdmLandmarkDetector(model).save(out_path);
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = std::string(RIGSENSE_DEFAULT_DATA_DIR) + "/landmarks/fgnet";
  if (const char* env = std::getenv("RIGSENSE_DATA"); env && *env)
    data_dir = std::string(env) + "/landmarks/fgnet";
  std::string subjects = "001-050", out_path, model_path, per_image_path;
  bool evaluate = false, fallback = true;
  std::string face_detector = "alt2";
  int stride = 1;
  face::SdmTrainingOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      usage();
      return 0;
    }
    if (flag == "--evaluate") {
      evaluate = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "rigsense-train-landmarks: %s needs a value\n", flag.c_str());
      usage();
      return 2;
    }
    const std::string value = argv[++i];
    if (flag == "--data")
      data_dir = value;
    else if (flag == "--subjects")
      subjects = value;
    else if (flag == "--out")
      out_path = value;
    else if (flag == "--model")
      model_path = value;
    else if (flag == "--per-image")
      per_image_path = value;
    else if (flag == "--cells")
      options.cell_px = parse_ints(value);
    else if (flag == "--dims")
      options.descriptor_dims = std::atoi(value.c_str());
    else if (flag == "--ridge")
      options.ridge = std::atof(value.c_str());
    else if (flag == "--perturbations")
      options.perturbations = std::atoi(value.c_str());
    else if (flag == "--seed")
      options.seed = unsigned(std::atol(value.c_str()));
    else if (flag == "--fallback-cascade")
      fallback = value != "0";
    else if (flag == "--face-detector")
      face_detector = value;
    else if (flag == "--mirror")
      options.mirror = value != "0";
    else if (flag == "--stride")
      stride = std::atoi(value.c_str());
    else {
      std::fprintf(stderr, "rigsense-train-landmarks: unknown flag %s\n", flag.c_str());
      usage();
      return 2;
    }
  }
  try {
    if (evaluate ? model_path.empty() : out_path.empty()) {
      usage();
      return 2;
    }
    const auto start = std::chrono::steady_clock::now();
    // The face detector's default cascade (frontalface_alt2), then, when it finds no face,
    // frontalface_default: its boxes match alt2's (width ratio 0.98 +- 0.04 on subjects 001-050),
    // so the same mean shape in the box initialises SDM.
    // --face-detector checked: CheckedFaceDetector's first face (checked_face_detector.hpp) first.
    require(face_detector == "alt2" || face_detector == "checked", "--face-detector",
            "must be alt2 or checked, got '", face_detector, "'");
    face::FaceDetector alt2;
    face::FaceDetectorOptions second;
    second.cascade = "haarcascade_frontalface_default.xml";
    face::FaceDetector fallback_detector(second);
    std::optional<face::CheckedFaceDetector> checked;
    std::vector<apps::FaceBoxFinder> detectors;
    if (face_detector == "checked") {
      detectors.push_back(apps::boxes_of(checked.emplace()));
    } else {
      detectors.push_back(apps::boxes_of(alt2));
    }
    if (fallback) detectors.push_back(apps::boxes_of(fallback_detector));
    const auto images = apps::load_fgnet(data_dir + "/images", data_dir + "/points",
                                         apps::parse_subject_range(subjects), detectors, stride);
    std::printf("loaded %zu images of subjects %s from %s in %.1f s\n", images.size(), subjects.c_str(),
                data_dir.c_str(), seconds_since(start));
    if (evaluate) {
      const auto detector_model = face::SdmLandmarkDetector::load(model_path);
      return apps::evaluate_landmarks(images, detector_model, per_image_path);
    }
    return train(
        images, options, out_path,
        "SDM trained on FG-NET subjects " + subjects + " (" + data_dir + "); " + command_line(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rigsense-train-landmarks: %s\n", e.what());
    return 1;
  }
}
