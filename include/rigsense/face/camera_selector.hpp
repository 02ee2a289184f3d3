#pragma once
// Best-camera selection with hysteresis (report 001 §5.1, report 000 §2.1): each frame set,
// every camera's view is scored (camera_score.hpp) and the camera with the highest score is the
// candidate. The selection moves to a candidate only when its score beats the current camera's
// by `switch_margin` for `switch_frames` consecutive frame sets, so noise near a tie does not
// flicker; it moves at once when the current camera loses the face.
// Output follows the seed's port /cameraSelection/cameraID:o, [id, state]: state = 1 with the
// selected id, state = 0 when no camera sees a face (id then keeps the last selected camera,
// -1 before the first one; report 001 §4: "the invalid information is still output").
#include <map>
#include <optional>

#include "rigsense/face/camera_score.hpp"

namespace rigsense::face {

struct CameraSelectorOptions {
  double switch_margin = 0.01;  ///< score lead a challenger needs (scores are in [0, 1])
  int switch_frames = 2;        ///< consecutive frame sets it must lead by that much
  CameraScoreOptions score{};
  void check() const {
    require(std::isfinite(switch_margin) && switch_margin >= 0 && switch_margin < 1, "switch_margin",
            "must be in [0, 1), got ", switch_margin);
    require(switch_frames >= 1 && switch_frames <= 1000, "switch_frames", "must be in [1, 1000], got ",
            switch_frames);
    score.check();
  }
};

/// One camera's input for one frame set: landmarks (68 FG-NET rows or one per model point)
/// with the detection confidence, or no face.
struct CameraObservation {
  std::optional<Landmarks> landmarks;  ///< nullopt: no face in this view
  double detection_confidence = 1.0;
};

struct CameraSelection {
  int id = -1;    ///< the selected camera (last one selected when state = 0; -1 before any)
  int state = 0;  ///< 1: valid, 0: no camera sees a face
  double score = 0;
  std::map<int, CameraScore> scores;  ///< every camera's score this frame set
  bool switched = false;              ///< the selection changed this frame set
};

class CameraSelector {
 public:
  /// `cameras`: each camera's id and intrinsics (pixels are taken as undistorted).
  explicit CameraSelector(std::map<int, geometry::Intrinsics<double>> cameras,
                          const CameraSelectorOptions& options = {},
                          FaceModel3D model = FaceModel3D::fgnet_generic())
      : cameras_(std::move(cameras)), options_(options), model_(std::move(model)) {
    options_.check();
    require(!cameras_.empty(), "cameras", "must list at least one camera");
    for (const auto& [id, K] : cameras_) K.check("cameras");
  }

  const CameraSelectorOptions& options() const { return options_; }

  /// Scores the views of one frame set and updates the selection. A camera missing from
  /// `views` counts as no face; an id that is not one of the cameras throws InvalidArgument.
  CameraSelection update(const std::map<int, CameraObservation>& views) {
    CameraSelection out;
    for (const auto& [id, view] : views) {
      require(cameras_.count(id) == 1, "views", "camera id ", id, " is not one of the selector's cameras");
      if (!view.landmarks) continue;
      out.scores[id] =
          score_camera(*view.landmarks, cameras_.at(id), view.detection_confidence, model_, options_.score);
    }
    int best = -1;
    double best_score = 0;
    for (const auto& [id, s] : out.scores) {
      if (s.face && s.score > best_score) best = id, best_score = s.score;
    }
    const auto current = out.scores.find(current_);
    const bool current_sees =
        current != out.scores.end() && current->second.face && current->second.score > 0;
    if (best < 0) {
      challenger_ = -1, lead_frames_ = 0;
      out.id = current_, out.state = 0;
      return out;
    }
    if (!current_sees) {
      out.switched = best != current_;
      current_ = best, challenger_ = -1, lead_frames_ = 0;
    } else if (best != current_ && best_score > current->second.score + options_.switch_margin) {
      lead_frames_ = best == challenger_ ? lead_frames_ + 1 : 1;
      challenger_ = best;
      if (lead_frames_ >= options_.switch_frames) {
        current_ = best, challenger_ = -1, lead_frames_ = 0;
        out.switched = true;
      }
    } else {
      challenger_ = -1, lead_frames_ = 0;
    }
    out.id = current_;
    out.state = 1;
    out.score = out.scores.at(current_).score;
    return out;
  }

  /// Forgets the selection (the next update selects the best view at once).
  void reset() { current_ = -1, challenger_ = -1, lead_frames_ = 0; }

 private:
  std::map<int, geometry::Intrinsics<double>> cameras_;
  CameraSelectorOptions options_;
  FaceModel3D model_;
  int current_ = -1, challenger_ = -1, lead_frames_ = 0;
};

}  // namespace rigsense::face
