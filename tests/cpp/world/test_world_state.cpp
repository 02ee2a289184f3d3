// The world state's writers, snapshots and histories.
#include <gtest/gtest.h>

#include "rigsense/world/state.hpp"

using namespace rigsense;
using namespace rigsense::world;

TEST(WorldState, SnapshotIsImmutableAfterLaterUpdates) {
  WorldState world;
  world.set_head(1.0, Eigen::Vector3d(0.1, 0.2, 0.8));
  const auto before = world.snapshot();
  world.set_head(2.0, Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(before->head_in_world.value, Eigen::Vector3d(0.1, 0.2, 0.8));
  EXPECT_EQ(before->sequence, 1u);
  const auto after = world.snapshot();
  EXPECT_EQ(after->head_in_world.timestamp_s, 2.0);
  EXPECT_EQ(after->sequence, 2u);
}

TEST(WorldState, EntriesStartInvalidAndCanBeInvalidated) {
  WorldState world;
  EXPECT_FALSE(world.snapshot()->gaze.valid);
  world.set_gaze(1.0, Gaze{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -2)});
  EXPECT_TRUE(world.snapshot()->gaze.valid);
  EXPECT_NEAR(world.snapshot()->gaze.value.direction_in_world.norm(), 1.0, 1e-12);  // normalised
  world.invalidate("gaze", 2.0);
  EXPECT_FALSE(world.snapshot()->gaze.valid);
  EXPECT_EQ(world.snapshot()->gaze.timestamp_s, 2.0);
  EXPECT_THROW(world.invalidate("nonsense", 3.0), InvalidArgument);
}

TEST(WorldState, HistoriesAreBoundedAndPerObjectId) {
  WorldStateOptions options;
  options.object_history_length = 5;
  options.skeleton_history_length = 3;
  WorldState world(options);
  for (int i = 0; i < 10; ++i) {
    world.set_objects(i, {{1, Eigen::Vector3d(i, 0, 0)}, {2, Eigen::Vector3d(0, i, 0)}});
    Skeleton k;
    k.tracked = true;
    world.set_skeleton(i, k);
  }
  const auto s = world.snapshot();
  ASSERT_NE(s->history_of(1), nullptr);
  EXPECT_EQ(s->history_of(1)->samples.size(), 5u);
  EXPECT_EQ(s->history_of(1)->samples.front().timestamp_s, 5.0);
  EXPECT_EQ(s->history_of(2)->samples.back().position_in_world.y(), 9.0);
  EXPECT_EQ(s->history_of(3), nullptr);
  EXPECT_EQ(s->skeleton_history.size(), 3u);
  EXPECT_TRUE(s->hands.valid);  // the skeleton's hand joints also set V12
}

TEST(WorldState, TheChildsHeadIsItsSkeletonsWhileSeenElseWherePeopleLastSawIt) {
  WorldState world;
  EXPECT_FALSE(world.snapshot()->child_head_in_world(0.0));  // nothing known
  Person child, adult;
  child.id = 1, child.is_child = true, child.unseen_s = 0.4;
  adult.id = 2;
  for (auto& joint : child.skeleton_in_world.joints) joint = Eigen::Vector3d(0.1, 0.2, 0.9);
  for (auto& joint : adult.skeleton_in_world.joints) joint = Eigen::Vector3d(-0.6, 0.3, 1.0);
  world.set_people(10.0, {adult, child});
  // V20 absent (no sensor sees the child): where the tracker last saw it, the child not the adult
  ASSERT_TRUE(world.snapshot()->child_head_in_world(10.2));
  EXPECT_EQ(*world.snapshot()->child_head_in_world(10.2), Eigen::Vector3d(0.1, 0.2, 0.9));
  EXPECT_FALSE(world.snapshot()->child_head_in_world(10.6));  // people older than 0.5 s
  EXPECT_TRUE(world.snapshot()->child_head_in_world(10.6, 1.0));
  Skeleton seen;
  seen.tracked = true;
  for (auto& joint : seen.joints) joint = Eigen::Vector3d(0.12, 0.25, 0.95);
  world.set_skeleton(10.1, seen);  // a sensor sees the child: its skeleton comes first
  EXPECT_EQ(*world.snapshot()->child_head_in_world(10.2), Eigen::Vector3d(0.12, 0.25, 0.95));
  world.set_people(10.3, {adult});  // nobody is the child, and V20 is stale at 10.7
  EXPECT_FALSE(world.snapshot()->child_head_in_world(10.7));
}

TEST(WorldState, RejectsBadInput) {
  WorldState world;
  EXPECT_THROW(world.set_head(std::nan(""), Eigen::Vector3d::Zero()), InvalidArgument);
  EXPECT_THROW(world.set_head(0, Eigen::Vector3d(1, std::nan(""), 0)), InvalidArgument);
  EXPECT_THROW(world.set_gaze(0, Gaze{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}), InvalidArgument);
  EXPECT_THROW(world.set_table(0, TablePoints{}), InvalidArgument);  // collinear (all zero)
  WorldStateOptions bad;
  bad.skeleton_history_length = 0;
  EXPECT_THROW(WorldState{bad}, InvalidArgument);
}
