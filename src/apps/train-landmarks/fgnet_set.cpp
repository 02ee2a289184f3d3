// FG-NET loading for rigsense-train-landmarks (fgnet_set.hpp).
#include "fgnet_set.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>

namespace rigsense::apps {

std::pair<int, int> parse_subject_range(const std::string& text) {
  const auto dash = text.find('-');
  try {
    const int first = std::stoi(text.substr(0, dash));
    const int last = dash == std::string::npos ? first : std::stoi(text.substr(dash + 1));
    require(first >= 0 && last >= first, "--subjects", "must be FIRST-LAST with FIRST <= LAST, got ", text);
    return {first, last};
  } catch (const std::logic_error&) {
    throw InvalidArgument("--subjects: must look like 001-050, got '" + text + "'");
  }
}

std::vector<LabelledImage> load_fgnet(const std::string& images_dir, const std::string& points_dir,
                                      std::pair<int, int> subjects,
                                      const std::vector<FaceBoxFinder>& detectors, int stride) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(images_dir)) throw FileError(images_dir + ": not a folder of images");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(images_dir)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".jpg" || stem.size() < 3) continue;
    const int subject = std::atoi(stem.substr(0, 3).c_str());
    if (subject >= subjects.first && subject <= subjects.second) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<LabelledImage> out;
  for (size_t i = 0; i < files.size(); i += size_t(std::max(stride, 1))) {
    LabelledImage item;
    item.name = files[i].stem().string();
    const cv::Mat image = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) throw FileError(files[i].string() + ": cannot decode");
    item.grey = image;
    item.truth = face::read_pts((fs::path(points_dir) / (item.name + ".pts")).string());
    std::vector<cv::Rect> faces;
    for (size_t d = 0; d < detectors.size() && faces.empty(); ++d) {
      faces = detectors[d](image);
      if (!faces.empty()) {
        item.detected = true;
        item.detector = int(d);
        item.box = faces.front();
      }
    }
    for (const auto& box : faces) {
      const auto inside = [&](int point) {
        return box.contains(cv::Point(int(item.truth(point, 0)), int(item.truth(point, 1))));
      };
      if (inside(face::fgnet::pupil_a) && inside(face::fgnet::pupil_b)) {
        item.has_pupil_box = true;
        item.pupil_box = box;
        break;
      }
    }
    out.push_back(std::move(item));
  }
  return out;
}

}  // namespace rigsense::apps
