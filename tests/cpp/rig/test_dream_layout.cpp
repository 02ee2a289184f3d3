// DREAM's layout (issue 27 part 2) from a world state whose values are known: the ports, the
// millimetres and DREAM's frame, the fixed and re-coded layouts, and "valid results only".
// The oracle is ../shared/data/dream/README.txt's description, written out by hand here.
#include <gtest/gtest.h>

#include <regex>

#include "rigsense/rig/dream_layout.hpp"
#include "rigsense/rig/primitive_evaluation.hpp"
#include "rigsense/rig/synthetic_person.hpp"

namespace {
using namespace rigsense;

/// What the runner would publish for `evaluated` with every sensor healthy and nothing stale.
std::vector<rig::Message> published(const std::vector<rig::EvaluatedPrimitive>& evaluated) {
  std::vector<rig::Message> out;
  for (const auto& e : evaluated) {
    rig::Message m;
    m.function = e.function;
    m.vector = e.vector;
    m.state = e.success ? 1 : 0;
    m.text = e.text;
    out.push_back(m);
  }
  return out;
}

const rig::Message* port(const std::vector<rig::Message>& messages, const std::string& name) {
  for (const auto& m : messages)
    if (m.topic == "/sensoryAnalysis/" + name + ":o") return &m;
  return nullptr;
}

/// The vector sent on `name`; fails the test (and returns an empty one) when nothing was sent.
std::vector<double> sent(const std::vector<rig::Message>& messages, const std::string& name) {
  const rig::Message* m = port(messages, name);
  EXPECT_NE(m, nullptr) << "nothing sent on " << name;
  return m ? m->vector : std::vector<double>{};
}

}  // namespace

TEST(DreamLayout, PortsMillimetresFrameAndLayoutsAsTheComponentSentThem) {
  world::WorldState state;
  const world::Skeleton person = rig::synthetic_person_in_world(0.0);
  state.set_skeleton(1.0, person);
  state.set_faces(1.0, {Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(-0.5, 0.3, 1.2)});
  state.set_selected_camera(1.0, 2);
  world::Gaze gaze;
  gaze.origin_in_world = Eigen::Vector3d(0, 0.5, 1.0);
  gaze.direction_in_world = Eigen::Vector3d(0, 0, -1);
  state.set_gaze(1.0, gaze);
  world::SoundDirection sound;
  sound.horizontal_rad = -0.3;
  sound.level_db = -20;
  sound.confidence = 0.7;
  state.set_sound(1.0, sound);
  state.set_expression_id(1.0, 0);  // rigsense / report 001: 0 neutral
  state.set_objects(1.0, {{3, Eigen::Vector3d(0.2, 0.0, 0.8)}, {5, Eigen::Vector3d(0.4, 0.0, 0.8)}});
  const auto snapshot = state.snapshot();
  const auto evaluated = rig::evaluate_primitives(*snapshot, {});
  const auto dream = rig::dream_messages(evaluated, published(evaluated), *snapshot, {});

  for (const auto& m : dream) {
    EXPECT_EQ(m.topic.rfind("/sensoryAnalysis/", 0), 0u) << m.topic;
    EXPECT_EQ(m.state, 1) << m.topic;  // valid only
  }
  EXPECT_EQ(port(dream, "getHeadGaze2"), nullptr);
  EXPECT_EQ(port(dream, "getObjects2"), nullptr);
  EXPECT_EQ(sent(dream, "checkMutualGaze"), std::vector<double>{-1});  // no robot head: -1 sent
  EXPECT_EQ(port(dream, "identifyFace"), nullptr);                     // nothing identified: nothing sent

  // getBodyPose: 30 values, millimetres, Kinect0's colour camera axes (x and y the other way)
  const auto& pose = sent(dream, "getBodyPose");
  ASSERT_EQ(pose.size(), 30u);
  for (int j = 0; j < world::kJointCount; ++j) {
    EXPECT_NEAR(pose.at(std::size_t(3 * j)), -1000 * person.joints[std::size_t(j)].x(), 1e-9);
    EXPECT_NEAR(pose[std::size_t(3 * j + 1)], -1000 * person.joints[std::size_t(j)].y(), 1e-9);
    EXPECT_NEAR(pose[std::size_t(3 * j + 2)], 1000 * person.joints[std::size_t(j)].z(), 1e-9);
  }
  // getFaces: fixed 16 values [N, up to five xyz, zero-padded]
  const std::vector<double> faces = {2, -100, -200, 1000, 500, -300, 1200, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(sent(dream, "getFaces").size(), 16u);
  for (std::size_t k = 0; k < 16; ++k) EXPECT_NEAR(sent(dream, "getFaces").at(k), faces[k], 1e-9) << k;
  // getEyeGaze: [x y z selected_camera], a direction (no unit change)
  EXPECT_EQ(sent(dream, "getEyeGaze"), (std::vector<double>{0, 0, -1, 2}));
  // getSoundDirection: [horizontal_deg, confidence]
  ASSERT_EQ(sent(dream, "getSoundDirection").size(), 2u);
  EXPECT_NEAR(sent(dream, "getSoundDirection").at(0), -0.3 * 180 / M_PI, 1e-9);
  EXPECT_DOUBLE_EQ(sent(dream, "getSoundDirection").at(1), 0.7);
  // identifyFaceExpression: DREAM's codes (0 happy, 1 sad, 2 angry, 3 fear, 4 neutral)
  EXPECT_EQ(sent(dream, "identifyFaceExpression"), std::vector<double>{4});
  // getObjects: [centre xyz, radius, then per object xyz id]
  EXPECT_EQ(sent(dream, "getObjects").size(), 4u + 2 * 4);
  EXPECT_NEAR(sent(dream, "getObjects").at(0), -300, 1e-9);
  EXPECT_NEAR(sent(dream, "getObjects").at(3), 100, 1e-9);
  EXPECT_NEAR(sent(dream, "getObjects").at(7), 3, 1e-9);
  // identifyTrajectory: 12 motion slots
  EXPECT_EQ(sent(dream, "identifyTrajectory").size(), 12u);
}

TEST(DreamLayout, ArmsExtendedIsSlotFourAndTheVoiceIsTherapistOrChild) {
  world::WorldState state;
  world::Skeleton s = rig::synthetic_person_in_world(5.0);
  using world::Joint;
  const Eigen::Vector3d shoulder = s[Joint::right_shoulder];
  s[Joint::right_elbow] = shoulder + Eigen::Vector3d(0.05, -0.28, 0);  // the right forearm forward, bent
  s[Joint::right_wrist] = shoulder + Eigen::Vector3d(0.05, -0.28, -0.22);
  s[Joint::right_hand] = shoulder + Eigen::Vector3d(0.05, -0.28, -0.3);
  const auto evaluate = [&](const rig::DreamLayoutOptions& options) {
    state.set_skeleton(1.0, s);
    const auto snapshot = state.snapshot();
    const auto evaluated = rig::evaluate_primitives(*snapshot, {});
    return rig::dream_messages(evaluated, published(evaluated), *snapshot, options);
  };
  EXPECT_EQ(sent(evaluate({}), "identifyTrajectory").at(4), 0.0);
  // the right arm held straight out to the side at shoulder height
  s[Joint::right_elbow] = shoulder + Eigen::Vector3d(0.28, 0, 0);
  s[Joint::right_wrist] = shoulder + Eigen::Vector3d(0.52, 0, 0);
  s[Joint::right_hand] = shoulder + Eigen::Vector3d(0.6, 0, 0);
  EXPECT_EQ(sent(evaluate({}), "identifyTrajectory").at(4), 1.0);

  state.set_voice_id(1.0, 7);
  rig::DreamLayoutOptions options;
  EXPECT_EQ(sent(evaluate(options), "identifyVoice"), std::vector<double>{7});  // no child label: as is
  options.child_voice_label = 7;
  EXPECT_EQ(sent(evaluate(options), "identifyVoice"), std::vector<double>{1});
  options.child_voice_label = 3;
  EXPECT_EQ(sent(evaluate(options), "identifyVoice"), std::vector<double>{0});
}

TEST(DreamLayout, TheLoggerLineIsPortDateTimeAndValues) {
  rig::Message m;
  m.topic = "/sensoryAnalysis/getHead:o";
  m.vector = {12.5, -3, 1000};
  const std::string line = rig::dream_log_line(m, 1766534400.25);  // a quarter past a whole second
  EXPECT_TRUE(
      std::regex_match(line, std::regex(R"(getHead:i;\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.250;12\.5 -3 1000)")))
      << line;
  m.topic = "/sensoryAnalysis/recognizeSpeech:o";
  m.vector = {2};
  m.text = "hello robot";
  EXPECT_NE(rig::dream_log_line(m, 0).find(";hello robot"), std::string::npos);
  EXPECT_EQ(rig::dream_port("getHeadGaze2"), "/sensoryAnalysis/getHeadGaze:o");
  EXPECT_EQ(rig::dream_port("getHeadGaze1"), "");
  EXPECT_EQ(rig::dream_port("selectedCamera"), "");
}
