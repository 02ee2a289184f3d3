#pragma once
// DREAM's primitives as its live component (sensoryAnalysis) sent them (issue 27 part 2;
// ../shared/data/dream/README.txt): one port per primitive, "/sensoryAnalysis/<name>:o", a result
// only when it is valid, millimetres in DREAM's world frame (Kinect0's colour camera: x right,
// y down, z forward in the image, origin at Kinect0) and DREAM's own layouts where they differ
// from report 001's (docs/primitives.md has the table both ways). The runner publishes these
// instead of its own layout with `"primitive_layout": "dream"`.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rigsense/rig/message.hpp"
#include "rigsense/rig/primitive_evaluation.hpp"
#include "rigsense/world/state.hpp"

namespace rigsense::rig {

struct DreamLayoutOptions {
  /// DREAM's frame from rigsense's world frame (the front Kinect's skeleton space: x, y up, z
  /// towards the child): Kinect0's colour camera has x and y the other way (diag(-1, -1, 1)),
  /// which puts ObjectFile.xml's RobotHead (0, -140, 130) mm 14 cm above and 13 cm in front of
  /// Kinect0, where the robot sits. Identity publishes rigsense's axes in millimetres.
  Eigen::Matrix3d dream_from_world = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  /// identifyVoice: DREAM says 0 therapist, 1 child; the speaker model's label of the child
  /// (unset: the label is published as it is).
  std::optional<int> child_voice_label;
  Eigen::Vector3d up_in_world = Eigen::Vector3d::UnitY();  ///< identifyTrajectory's "arms extended"
  void check() const;
};

/// The DREAM component's port for a rigsense function name ("getHeadGaze2" -> getHeadGaze);
/// empty for a function DREAM had no port for.
std::string dream_port(const std::string& function);

/// DREAM's messages for one frame set: `evaluated` is what evaluate_primitives() gave (in its
/// order), `published` the runner's messages for them (same order; state 0 where a sensor is
/// out or a result stale), `snapshot` the world they came from (getObjects needs every object).
/// Only valid results, except checkMutualGaze, which DREAM sent as -1 when it saw no face.
std::vector<Message> dream_messages(const std::vector<EvaluatedPrimitive>& evaluated,
                                    const std::vector<Message>& published,
                                    const world::WorldSnapshot& snapshot, const DreamLayoutOptions& options);

/// One line of DREAM's sensoryInterpretationLogger: "port;YYYY-MM-DD hh:mm:ss.sss;values" (local
/// time; values space-separated as a YARP Bottle prints them, the text for recognizeSpeech).
std::string dream_log_line(const Message& message, double wall_time_s);

}  // namespace rigsense::rig
