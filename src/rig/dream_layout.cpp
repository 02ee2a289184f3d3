#include "rigsense/rig/dream_layout.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <sstream>

#include "rigsense/core/errors.hpp"

namespace rigsense::rig {
namespace {

constexpr double kMmPerM = 1000.0;

/// rigsense -> DREAM function names: the seed's two ports that rigsense splits (F11/F12
/// getHeadGaze, F13/F14 getObjects) were one port each in DREAM; selectedCamera has none (it is
/// getEyeGaze's fourth value there).
const std::map<std::string, std::string>& port_names() {
  static const std::map<std::string, std::string> names = {
      {"checkMutualGaze", "checkMutualGaze"},
      {"getArmAngle", "getArmAngle"},
      {"getBody", "getBody"},
      {"getBodyPose", "getBodyPose"},
      {"getEyeGaze", "getEyeGaze"},
      {"getEyes", "getEyes"},
      {"getFaces", "getFaces"},
      {"getGripLocation", "getGripLocation"},
      {"getHands", "getHands"},
      {"getHead", "getHead"},
      {"getHeadGaze2", "getHeadGaze"},  // the head's direction; F11's point on the table has no DREAM port
      {"getObjects1", "getObjects"},    // DREAM's list of every object; F14's region has no port
      {"getObjectTableDistance", "getObjectTableDistance"},
      {"getSoundDirection", "getSoundDirection"},
      {"identifyFace", "identifyFace"},
      {"identifyFaceExpression", "identifyFaceExpression"},
      {"identifyObject", "identifyObject"},
      {"identifyTrajectory", "identifyTrajectory"},
      {"identifyVoice", "identifyVoice"},
      {"recognizeSpeech", "recognizeSpeech"},
      {"trackFace", "trackFace"},
      {"trackHand", "trackHand"},
      {"trackObject", "trackObject"},
  };
  return names;
}

/// Points (x, y, z triples from index `first`) moved into DREAM's frame, in millimetres.
std::vector<double> points_mm(const std::vector<double>& v, const Eigen::Matrix3d& dream_from_world,
                              std::size_t first = 0) {
  std::vector<double> out(v.begin(), v.begin() + std::ptrdiff_t(std::min(first, v.size())));
  for (std::size_t k = first; k + 2 < v.size(); k += 3) {
    const Eigen::Vector3d p = kMmPerM * (dream_from_world * Eigen::Vector3d(v[k], v[k + 1], v[k + 2]));
    for (int c = 0; c < 3; ++c) out.push_back(p(c));
  }
  return out;
}

/// A direction (unit vector) moved into DREAM's frame, no unit change.
std::vector<double> direction(const std::vector<double>& v, const Eigen::Matrix3d& dream_from_world) {
  const Eigen::Vector3d d = dream_from_world * Eigen::Vector3d(v[0], v[1], v[2]);
  return {d.x(), d.y(), d.z()};
}

/// rigsense's expression codes (report 001: 0 neutral, 1 happy, 2 sad, 3 angry, 4 fearful) as
/// DREAM's component numbered them (0 happy, 1 sad, 2 angry, 3 fear, 4 neutral).
int dream_expression(int rigsense_code) {
  static const int map[5] = {4, 0, 1, 2, 3};
  return rigsense_code >= 0 && rigsense_code < 5 ? map[rigsense_code] : rigsense_code;
}

/// identifyTrajectory's slot 4 (DREAM: "arms extended"): an arm held straight (shoulder to hand
/// at least 90 % of the arm's length) with the hand no lower than 15 cm below its shoulder.
/// rigsense's rule: DREAM's own is not published, nor are its other eleven slots.
bool arms_extended(const world::Skeleton& s, const Eigen::Vector3d& up) {
  using world::Joint;
  for (const auto& [shoulder, elbow, hand] :
       {std::array<Joint, 3>{Joint::left_shoulder, Joint::left_elbow, Joint::left_hand},
        std::array<Joint, 3>{Joint::right_shoulder, Joint::right_elbow, Joint::right_hand}}) {
    const Eigen::Vector3d a = s[shoulder], b = s[elbow], c = s[hand];
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) continue;
    const double length = (b - a).norm() + (c - b).norm();
    if (length > 1e-6 && (c - a).norm() >= 0.9 * length && (c - a).dot(up.normalized()) >= -0.15) return true;
  }
  return false;
}

}  // namespace

void DreamLayoutOptions::check() const {
  require(dream_from_world.allFinite(), "dream_from_world", "must be finite");
  require((dream_from_world.transpose() * dream_from_world - Eigen::Matrix3d::Identity()).norm() < 1e-6,
          "dream_from_world", "must be a rotation or reflection (orthonormal)");
}

std::string dream_port(const std::string& function) {
  const auto it = port_names().find(function);
  return it == port_names().end() ? std::string() : "/sensoryAnalysis/" + it->second + ":o";
}

std::vector<Message> dream_messages(const std::vector<EvaluatedPrimitive>& evaluated,
                                    const std::vector<Message>& published,
                                    const world::WorldSnapshot& snapshot, const DreamLayoutOptions& options) {
  require(evaluated.size() == published.size(), "published", "must match evaluated one to one");
  const Eigen::Matrix3d& M = options.dream_from_world;
  double selected_camera = -1;
  for (std::size_t k = 0; k < evaluated.size(); ++k) {
    if (evaluated[k].function == "selectedCamera" && published[k].state == 1 && !published[k].vector.empty())
      selected_camera = published[k].vector[0];
  }
  std::vector<Message> out;
  for (std::size_t k = 0; k < evaluated.size(); ++k) {
    const Message& m = published[k];
    const std::string& f = evaluated[k].function;
    const auto name = port_names().find(f);
    if (name == port_names().end()) continue;
    Message d = m;
    d.topic = dream_port(f);
    d.function = name->second;
    d.note.clear();
    if (f == "checkMutualGaze") {  // -1 no face (sent), 0 no mutual gaze, 1 mutual gaze
      d.vector = {m.state == 1 ? m.vector.at(0) : -1.0};
      d.state = 1;
      out.push_back(std::move(d));
      continue;
    }
    if (f == "identifyTrajectory") {  // 12 motion slots, slot 4 = arms extended: valid with a skeleton
      if (!snapshot.skeleton.valid) continue;
      d.vector.assign(12, 0.0);
      d.vector[4] = arms_extended(snapshot.skeleton.value, options.up_in_world) ? 1 : 0;
      d.state = 1;
      out.push_back(std::move(d));
      continue;
    }
    if (m.state != 1) continue;  // DREAM wrote a port only when its result was valid
    const auto& v = m.vector;
    if (f == "getBody" || f == "getHead" || f == "getGripLocation" || f == "trackFace" || f == "trackHand" ||
        f == "trackObject" || f == "getEyes" || f == "getHands" || f == "getBodyPose") {
      d.vector = points_mm(v, M);
    } else if (f == "getEyeGaze") {  // [x y z selected_camera] (report 001: 3 values)
      d.vector = direction(v, M);
      d.vector.push_back(selected_camera);
    } else if (f == "getHeadGaze2") {
      d.vector = direction(v, M);
    } else if (f == "getFaces") {  // fixed 16 values: [N, up to 5 faces xyz, zero-padded]
      std::vector<double> faces = points_mm(v, M, 1);
      faces[0] = std::min(faces[0], 5.0);
      faces.resize(16, 0.0);
      d.vector = faces;
    } else if (f == "getObjects1") {  // [centre xyz, radius, then per object xyz id]
      if (!snapshot.objects.valid || snapshot.objects.value.empty()) continue;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const auto& o : snapshot.objects.value) centre += o.position_in_world;
      centre /= double(snapshot.objects.value.size());
      double radius = 0;
      for (const auto& o : snapshot.objects.value)
        radius = std::max(radius, (o.position_in_world - centre).norm());
      const Eigen::Vector3d c = kMmPerM * (M * centre);
      d.vector = {c.x(), c.y(), c.z(), kMmPerM * radius};
      for (const auto& o : snapshot.objects.value) {
        const Eigen::Vector3d p = kMmPerM * (M * o.position_in_world);
        for (int i = 0; i < 3; ++i) d.vector.push_back(p(i));
        d.vector.push_back(double(o.id));
      }
    } else if (f == "getObjectTableDistance") {
      d.vector = {kMmPerM * v.at(0)};
    } else if (f == "getSoundDirection") {  // [horizontal_deg, confidence]; negative = the child's left
      d.vector = {v.at(0), snapshot.sound.valid ? snapshot.sound.value.confidence : 0.0};
    } else if (f == "identifyFaceExpression") {
      d.vector = {double(dream_expression(int(v.at(0))))};
    } else if (f == "identifyVoice") {  // 0 therapist, 1 child
      const int label = int(v.at(0));
      d.vector = {options.child_voice_label ? (label == *options.child_voice_label ? 1.0 : 0.0)
                                            : double(label)};
    }
    out.push_back(std::move(d));
  }
  return out;
}

std::string dream_log_line(const Message& message, double wall_time_s) {
  const auto seconds = std::time_t(std::floor(wall_time_s));
  const int millis = std::min(999, int(std::lround((wall_time_s - std::floor(wall_time_s)) * 1000)));
  std::tm local{};
  localtime_r(&seconds, &local);
  std::ostringstream line;
  const std::string name = message.topic.rfind("/sensoryAnalysis/", 0) == 0
                               ? message.topic.substr(17, message.topic.size() - 19)
                               : message.function;
  line << name << ":i;" << std::put_time(&local, "%Y-%m-%d %H:%M:%S") << '.' << std::setw(3)
       << std::setfill('0') << millis << ';';
  if (!message.text.empty()) {
    line << message.text;
  } else {
    line << std::setfill(' ') << std::setprecision(9);
    for (std::size_t k = 0; k < message.vector.size(); ++k) line << (k ? " " : "") << message.vector[k];
  }
  return line.str();
}

}  // namespace rigsense::rig
