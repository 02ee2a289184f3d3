#pragma once
// Evaluation protocols for the recognisers: stratified image-level k-fold and
// leave-one-group-out (leave-one-subject-out), cross-validated predictions and a confusion matrix.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "rigsense/core/errors.hpp"

namespace rigsense::face {

/// Fold index (0..k-1) per sample: each class is shuffled with `seed` and dealt round-robin, so
/// every fold holds about 1/k of every class (scikit-learn's StratifiedKFold idea).
inline std::vector<int> stratified_folds(const std::vector<int>& labels, int k, uint32_t seed = 0) {
  require(k >= 2, "k", "needs at least 2 folds, got ", k);
  require(int(labels.size()) >= k, "labels", "has ", labels.size(), " samples, fewer than k = ", k);
  std::map<int, std::vector<int>> by_class;
  for (int i = 0; i < int(labels.size()); ++i) by_class[labels[i]].push_back(i);
  std::mt19937 rng(seed);
  std::vector<int> folds(labels.size());
  int next = 0;  // continue dealing where the previous class stopped, so fold sizes stay even
  for (auto& [label, members] : by_class) {
    (void)label;
    std::shuffle(members.begin(), members.end(), rng);
    for (int i : members) folds[i] = next++ % k;
  }
  return folds;
}

/// Fold index per sample for leave-one-group-out: one fold per distinct group (e.g. subject).
inline std::vector<int> leave_one_group_out_folds(const std::vector<int>& groups) {
  std::map<int, int> fold_of;
  for (int g : groups) fold_of.emplace(g, 0);
  int next = 0;
  for (auto& [g, f] : fold_of) (void)g, f = next++;
  std::vector<int> folds(groups.size());
  for (size_t i = 0; i < groups.size(); ++i) folds[i] = fold_of[groups[i]];
  return folds;
}

/// Rows of `features` whose fold is (or is not) `fold`.
inline cv::Mat select_rows(const cv::Mat& features, const std::vector<int>& folds, int fold, bool in_fold) {
  cv::Mat out;
  for (int i = 0; i < features.rows; ++i) {
    if ((folds[i] == fold) == in_fold) out.push_back(features.row(i));
  }
  return out;
}

/// Each sample predicted by a model trained on the other folds. `train_predict(X_train, y_train,
/// X_test)` returns the labels of X_test.
template <typename TrainPredict>
std::vector<int> cross_validated_predictions(const cv::Mat& features, const std::vector<int>& labels,
                                             const std::vector<int>& folds, TrainPredict&& train_predict) {
  require(features.rows == int(labels.size()), "labels", "has ", labels.size(), " entries for ",
          features.rows, " feature rows");
  require(folds.size() == labels.size(), "folds", "has ", folds.size(), " entries for ", labels.size(),
          " labels");
  std::vector<int> predicted(labels.size(), 0);
  const int n_folds = folds.empty() ? 0 : *std::max_element(folds.begin(), folds.end()) + 1;
  for (int fold = 0; fold < n_folds; ++fold) {
    std::vector<int> train_labels, test_index;
    for (int i = 0; i < int(labels.size()); ++i) {
      if (folds[i] == fold) {
        test_index.push_back(i);
      } else {
        train_labels.push_back(labels[i]);
      }
    }
    if (test_index.empty()) continue;
    const std::vector<int> fold_predictions = train_predict(
        select_rows(features, folds, fold, false), train_labels, select_rows(features, folds, fold, true));
    for (size_t j = 0; j < test_index.size(); ++j) predicted[test_index[j]] = fold_predictions[j];
  }
  return predicted;
}

struct ConfusionMatrix {
  std::vector<int> classes;              ///< sorted labels
  std::vector<std::vector<int>> counts;  ///< counts[true][predicted], indices into classes

  double accuracy() const {
    long correct = 0, total = 0;
    for (size_t i = 0; i < counts.size(); ++i) {
      for (size_t j = 0; j < counts[i].size(); ++j) {
        total += counts[i][j];
        if (i == j) correct += counts[i][j];
      }
    }
    return total > 0 ? double(correct) / double(total) : 0.0;
  }
};

inline ConfusionMatrix confusion_matrix(const std::vector<int>& truth, const std::vector<int>& predicted) {
  require(truth.size() == predicted.size(), "predicted", "has ", predicted.size(), " labels for ",
          truth.size(), " true labels");
  ConfusionMatrix out;
  out.classes = truth;
  out.classes.insert(out.classes.end(), predicted.begin(), predicted.end());
  std::sort(out.classes.begin(), out.classes.end());
  out.classes.erase(std::unique(out.classes.begin(), out.classes.end()), out.classes.end());
  const size_t n = out.classes.size();
  out.counts.assign(n, std::vector<int>(n, 0));
  auto index = [&](int label) {
    return size_t(std::lower_bound(out.classes.begin(), out.classes.end(), label) - out.classes.begin());
  };
  for (size_t i = 0; i < truth.size(); ++i) ++out.counts[index(truth[i])][index(predicted[i])];
  return out;
}

}  // namespace rigsense::face
