// FLANN behind KnnClassifier (include/rigsense/face/knn_classifier.hpp).
#include "rigsense/face/knn_classifier.hpp"

#include <flann/flann.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "feature_rows.hpp"
#include "model_file.hpp"

namespace rigsense::face {

KnnDistance knn_distance_from_name(const std::string& name, const char* argument) {
  if (name == "chi2") return KnnDistance::chi2;
  if (name == "l2") return KnnDistance::l2;
  throw InvalidArgument(
      rigsense::detail::concat(argument, ": unknown distance '", name, "' (expected 'chi2' or 'l2')"));
}

namespace {
template <typename Distance>
std::unique_ptr<flann::Index<Distance>> build(const cv::Mat& gallery, const KnnOptions& options) {
  flann::Matrix<float> data(const_cast<float*>(gallery.ptr<float>()), size_t(gallery.rows),
                            size_t(gallery.cols));
  std::unique_ptr<flann::Index<Distance>> index;
  if (options.trees > 0) {
    flann::seed_random(options.seed);
    index = std::make_unique<flann::Index<Distance>>(data, flann::KDTreeIndexParams(options.trees));
  } else {
    index = std::make_unique<flann::Index<Distance>>(data, flann::LinearIndexParams());
  }
  index->buildIndex();
  return index;
}
}  // namespace

struct KnnClassifier::Index {
  cv::Mat gallery;  // N x D CV_32F; FLANN indexes point into it
  std::vector<int> labels;
  std::vector<int> classes;
  std::unique_ptr<flann::Index<flann::ChiSquareDistance<float>>> chi2;
  std::unique_ptr<flann::Index<flann::L2<float>>> l2;

  void search(const cv::Mat& queries, int k, int checks, cv::Mat& indices, cv::Mat& distances) const {
    indices.create(queries.rows, k, CV_32S);
    distances.create(queries.rows, k, CV_32F);
    flann::Matrix<float> q(const_cast<float*>(queries.ptr<float>()), size_t(queries.rows),
                           size_t(queries.cols));
    flann::Matrix<int> i(indices.ptr<int>(), size_t(queries.rows), size_t(k));
    flann::Matrix<float> d(distances.ptr<float>(), size_t(queries.rows), size_t(k));
    flann::SearchParams params(checks);
    params.cores = 1;
    if (chi2) {
      chi2->knnSearch(q, i, d, size_t(k), params);
    } else {
      l2->knnSearch(q, i, d, size_t(k), params);
    }
  }
};

KnnClassifier::KnnClassifier(const KnnOptions& options) : options_(options) { options_.check(); }
KnnClassifier::~KnnClassifier() = default;
KnnClassifier::KnnClassifier(KnnClassifier&&) noexcept = default;
KnnClassifier& KnnClassifier::operator=(KnnClassifier&&) noexcept = default;

bool KnnClassifier::trained() const { return index_ != nullptr; }
int KnnClassifier::feature_count() const { return index_ ? index_->gallery.cols : 0; }
const std::vector<int>& KnnClassifier::classes() const {
  static const std::vector<int> none;
  return index_ ? index_->classes : none;
}

void KnnClassifier::train(const cv::Mat& features, const std::vector<int>& labels) {
  auto index = std::make_unique<Index>();
  index->gallery = detail::float_feature_rows(
      features, "features", -1, options_.distance == KnnDistance::chi2 ? "the chi2 distance" : nullptr);
  require(int(labels.size()) == index->gallery.rows, "labels", "has ", labels.size(), " entries for ",
          index->gallery.rows, " feature rows");
  require(options_.k <= index->gallery.rows, "k", "is ", options_.k, " but the gallery has only ",
          index->gallery.rows, " samples");
  index->labels = labels;
  index->classes = labels;
  std::sort(index->classes.begin(), index->classes.end());
  index->classes.erase(std::unique(index->classes.begin(), index->classes.end()), index->classes.end());
  if (options_.distance == KnnDistance::chi2) {
    index->chi2 = build<flann::ChiSquareDistance<float>>(index->gallery, options_);
  } else {
    index->l2 = build<flann::L2<float>>(index->gallery, options_);
  }
  index_ = std::move(index);
}

void KnnClassifier::neighbours(const cv::Mat& features, cv::Mat& indices, cv::Mat& distances) const {
  require(trained(), "classifier", "is not trained");
  const cv::Mat queries =
      detail::float_feature_rows(features, "features", index_->gallery.cols,
                                 options_.distance == KnnDistance::chi2 ? "the chi2 distance" : nullptr);
  index_->search(queries, options_.k, options_.checks, indices, distances);
}

cv::Mat KnnClassifier::predict_probability(const cv::Mat& features) const {
  cv::Mat indices, distances;
  neighbours(features, indices, distances);
  cv::Mat out(indices.rows, int(index_->classes.size()), CV_64F, cv::Scalar(0));
  for (int i = 0; i < indices.rows; ++i) {
    for (int j = 0; j < indices.cols; ++j) {
      const int label = index_->labels[size_t(indices.at<int>(i, j))];
      const int column = int(std::lower_bound(index_->classes.begin(), index_->classes.end(), label) -
                             index_->classes.begin());
      out.at<double>(i, column) += 1.0 / indices.cols;
    }
  }
  return out;
}

std::vector<int> KnnClassifier::predict(const cv::Mat& features) const {
  cv::Mat indices, distances;
  neighbours(features, indices, distances);
  std::vector<int> out(size_t(indices.rows));
  for (int i = 0; i < indices.rows; ++i) {
    std::map<int, std::pair<int, double>> votes;  // label -> (count, summed distance)
    for (int j = 0; j < indices.cols; ++j) {
      auto& vote = votes[index_->labels[size_t(indices.at<int>(i, j))]];
      ++vote.first;
      vote.second += distances.at<float>(i, j);
    }
    auto best = votes.begin();
    for (auto it = votes.begin(); it != votes.end(); ++it) {
      if (it->second.first > best->second.first ||
          (it->second.first == best->second.first && it->second.second < best->second.second)) {
        best = it;
      }
    }
    out[size_t(i)] = best->first;
  }
  return out;
}

void KnnClassifier::write(std::ostream& out) const {
  require(trained(), "classifier", "is not trained; nothing to save");
  std::ostringstream header;
  header << "k " << options_.k << "\n"
         << "distance " << (options_.distance == KnnDistance::chi2 ? "chi2" : "l2") << "\n"
         << "trees " << options_.trees << "\n"
         << "checks " << options_.checks << "\n"
         << "seed " << options_.seed << "\n"
         << "rows " << index_->gallery.rows << "\n"
         << "cols " << index_->gallery.cols << "\n";
  std::string blob;
  serial::append_floats(blob, index_->gallery.ptr<float>(), index_->gallery.total());
  serial::append_ints(blob, std::vector<int32_t>(index_->labels.begin(), index_->labels.end()));
  serial::write_section(out, "rigsense-knn 1", header.str());
  serial::write_section(out, "arrays", blob);
}

KnnClassifier KnnClassifier::read(std::istream& in, const std::string& source_name) {
  serial::Reader reader(in, source_name);
  const serial::KeyValues header = reader.key_values("rigsense-knn 1");
  const std::string blob = reader.section("arrays");
  KnnOptions options;
  try {
    options.k = int(header.integer("k"));
    options.distance = knn_distance_from_name(header.text("distance"));
    options.trees = int(header.integer("trees"));
    options.checks = int(header.integer("checks"));
    options.seed = uint32_t(header.integer("seed"));
    options.check();
  } catch (const InvalidArgument& e) {
    throw FileError(source_name + ": bad kNN header: " + e.what());
  }
  const long rows = header.integer("rows"), cols = header.integer("cols");
  if (rows <= 0 || cols <= 0 || rows > (1 << 24) || cols > (1 << 24) ||
      blob.size() != size_t(rows) * size_t(cols) * sizeof(float) + size_t(rows) * sizeof(int32_t)) {
    throw FileError(source_name + ": kNN arrays do not match their header");
  }
  cv::Mat gallery(int(rows), int(cols), CV_32F);
  std::memcpy(gallery.ptr<float>(), blob.data(), gallery.total() * sizeof(float));
  std::vector<int32_t> labels(static_cast<size_t>(rows));
  std::memcpy(labels.data(), blob.data() + gallery.total() * sizeof(float), labels.size() * sizeof(int32_t));
  KnnClassifier out(options);
  try {
    out.train(gallery, std::vector<int>(labels.begin(), labels.end()));
  } catch (const InvalidArgument& e) {
    throw FileError(source_name + ": bad kNN gallery: " + e.what());
  }
  return out;
}

void KnnClassifier::save(const std::string& path) const {
  require(trained(), "classifier", "is not trained; nothing to save");
  serial::save_model_file(path, [&](std::ostream& out) { write(out); });
}

KnnClassifier KnnClassifier::load(const std::string& path) {
  return serial::load_model_file(path, &KnnClassifier::read);
}

}  // namespace rigsense::face
