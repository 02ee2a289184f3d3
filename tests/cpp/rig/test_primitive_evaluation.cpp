// The runner's primitives from one world snapshot: order and layouts as the world primitives
// give them (the oracle: world::primitives called directly), the inputs named as the world state
// names its entries, and the arguments rigsense chooses where the seed's ports take none.
#include <gtest/gtest.h>

#include "rigsense/rig/primitive_evaluation.hpp"
#include "rigsense/rig/primitive_topics.hpp"
#include "rigsense/rig/synthetic_person.hpp"

namespace {
using namespace rigsense;
using rig::evaluate_primitives;
using rig::PublishedPrimitiveArguments;

const rig::EvaluatedPrimitive& find(const std::vector<rig::EvaluatedPrimitive>& all, const std::string& f) {
  for (const auto& p : all)
    if (p.function == f) return p;
  throw std::runtime_error("no " + f);
}

TEST(PrimitiveEvaluation, OneResultPerTopicInOrderPlusTheSelectedCamera) {
  world::WorldState state;
  const auto all = evaluate_primitives(*state.snapshot(), {});
  ASSERT_EQ(all.size(), rig::kPrimitiveTopics.size() + 1);
  for (std::size_t k = 0; k < rig::kPrimitiveTopics.size(); ++k) {
    EXPECT_EQ(all[k].function, rig::kPrimitiveTopics[k].function);
    EXPECT_FALSE(all[k].success) << all[k].function;  // an empty world state has nothing to say
  }
  EXPECT_EQ(all.back().function, "selectedCamera");
  // Every input is an entry name the world state knows (invalidate throws for unknown names).
  for (const auto& p : all) {
    EXPECT_FALSE(p.inputs.empty()) << p.function;
    for (const auto& input : p.inputs) EXPECT_NO_THROW(state.invalidate(input, 1.0)) << p.function << ": " << input;
  }
}

TEST(PrimitiveEvaluation, SkeletonPrimitivesAreTheWorldPrimitives) {
  world::WorldState state;
  for (int i = 0; i < 40; ++i) state.set_skeleton(i / 30.0, rig::synthetic_person_in_world(i / 30.0));
  const auto snapshot = state.snapshot();
  const auto all = evaluate_primitives(*snapshot, {});
  EXPECT_EQ(find(all, "getArmAngle").vector, world::get_arm_angle(*snapshot).encode());
  EXPECT_EQ(find(all, "getBodyPose").vector, world::get_body_pose(*snapshot).encode());
  EXPECT_EQ(find(all, "getHands").vector, world::get_hands(*snapshot).encode());
  EXPECT_EQ(find(all, "trackHand").vector, world::track_hand(*snapshot, world::Hand::right).encode());
  EXPECT_EQ(find(all, "identifyTrajectory").vector, world::identify_trajectory(*snapshot).encode());
  EXPECT_TRUE(find(all, "getArmAngle").success);
  EXPECT_DOUBLE_EQ(find(all, "getBodyPose").timestamp_s, 39 / 30.0);
}

TEST(PrimitiveEvaluation, SoundBelowTheThresholdSaysSo) {
  world::WorldState state;
  world::SoundDirection sound;
  sound.horizontal_rad = 0.3;
  sound.level_db = -45;
  state.set_sound(2.0, sound);
  PublishedPrimitiveArguments arguments;
  arguments.sound_threshold_db = -40;
  const auto quiet = find(evaluate_primitives(*state.snapshot(), arguments), "getSoundDirection");
  EXPECT_FALSE(quiet.success);
  EXPECT_EQ(quiet.note, "below the sound_level threshold");
  arguments.sound_threshold_db = -50;
  const auto heard = find(evaluate_primitives(*state.snapshot(), arguments), "getSoundDirection");
  ASSERT_TRUE(heard.success);
  EXPECT_NEAR(heard.vector[0], 0.3 * 180 / M_PI, 1e-9);
}

TEST(PrimitiveEvaluation, ObjectArgumentsTheSeedLeavesImplicit) {
  world::WorldState state;
  state.set_table(1.0, {{0, 0.7, 1.0}, {0.5, 0.7, 1.0}, {0, 0.7, 1.5}});
  // id 7 on the table, id 3 on the table too, id 9 far above it (outside F14's region).
  state.set_objects(1.0, {{7, {0.2, 0.75, 1.2}}, {3, {0.1, 0.72, 1.1}}, {9, {0.1, 1.5, 1.1}}});
  const auto all = evaluate_primitives(*state.snapshot(), {});
  const auto tracked = find(all, "trackObject");  // F25: the lowest id
  ASSERT_TRUE(tracked.success);
  EXPECT_NEAR(tracked.vector[0], 0.1, 1e-12);
  const auto distance = find(all, "getObjectTableDistance");  // F15 of that object
  ASSERT_TRUE(distance.success);
  EXPECT_NEAR(distance.vector[0], 0.02, 1e-9);
  const auto in_region = find(all, "getObjects2");  // F14 around the table top
  ASSERT_TRUE(in_region.success);
  EXPECT_EQ(in_region.vector[0], 2.0);
  EXPECT_FALSE(find(all, "identifyObject").success);  // no skeleton: no hand to look at
}

TEST(EntrySources, KeepsTheLatestSensorsAndNotePerEntry) {
  rig::EntrySources sources;
  EXPECT_FALSE(sources.get("skeleton"));
  sources.set("skeleton", {"kinect0", "kinect1"});
  sources.set("skeleton", {"kinect1"}, "no tracked skeleton");
  const auto s = sources.get("skeleton");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->sensors, std::vector<std::string>{"kinect1"});
  EXPECT_EQ(s->note, "no tracked skeleton");
}

}  // namespace
