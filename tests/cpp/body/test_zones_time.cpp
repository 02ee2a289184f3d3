// Zones (polygons, the thesis's midpoint split) and time per category with the 2 s gap rule.
#include <gtest/gtest.h>

#include <random>

#include "rigsense/body/time_accounting.hpp"
#include "rigsense/body/zones.hpp"

using namespace rigsense::body;

TEST(Zones, MidpointSplitSendsEachPointToTheNearerSensor) {
  // Thesis: Kinect 0 at x = 0, Kinect 1 at x = -2.26 (the world is Kinect 0's frame, y up).
  const Eigen::Vector3d k0(0, 0, 0), k1(-2.26, 0.1, 0.4);
  const ZoneMap map = ZoneMap::split_between("zone0", k0, "zone1", k1);
  std::mt19937 random(11);
  std::uniform_real_distribution<double> u(-6, 6);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(u(random), u(random), u(random));
    // Oracle: the nearer sensor on the floor (x, z), which for sensors on the x axis is x > -1.13.
    const Eigen::Vector2d f(p.x(), p.z()), a(k0.x(), k0.z()), b(k1.x(), k1.z());
    const std::string expected = (f - a).norm() < (f - b).norm() ? "zone0" : "zone1";
    if (std::abs((f - a).norm() - (f - b).norm()) < 1e-9) continue;
    EXPECT_EQ(map.zone_name(p), expected) << p.transpose();
  }
  EXPECT_EQ(map.zone_name({1e4, 0, 0}), "outside");
  EXPECT_FALSE(map.zone_of({std::nan(""), 0, 0}).has_value());
}

TEST(Zones, PolygonsIncludingConcaveOnes) {
  ZoneMap map;
  // An L-shaped room: [0,4]x[0,2] plus [0,2]x[2,4] on the floor (x, z).
  map.add({"living", {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}});
  map.add({"hall", {{4, 0}, {6, 0}, {6, 2}, {4, 2}}});
  EXPECT_EQ(map.zone_name({1, 1.7, 1}), "living");
  EXPECT_EQ(map.zone_name({1, 0.2, 3}), "living");
  EXPECT_EQ(map.zone_name({3, 1.0, 3}), "outside");  // the notch of the L
  EXPECT_EQ(map.zone_name({5, 1.0, 1}), "hall");
  EXPECT_THROW(map.add({"hall", {{0, 0}, {1, 0}, {1, 1}}}), rigsense::InvalidArgument);
  EXPECT_THROW(map.add({"tiny", {{0, 0}, {1, 0}}}), rigsense::InvalidArgument);
}

TEST(TimeAccounting, AddsIntervalsToTheCategoryAtTheirStartAndDropsGapsOverTwoSeconds) {
  TimeAccounting time;
  // standing 0..1.5 (three frames), 3 s gap, sitting 4.5..5.5, then standing at 6.
  time.add(0.0, "standing");
  time.add(0.5, "standing");
  time.add(1.5, "standing");
  time.add(4.5, "sitting");  // 3 s after the last frame: not counted
  time.add(5.0, "sitting");
  time.add(5.5, "sitting");
  EXPECT_FALSE(time.add(5.2, "sitting"));  // clock backwards: skipped, counted
  time.add(7.0, "standing");               // 1.5 s: counted to sitting
  EXPECT_NEAR(time.seconds_in("standing"), 1.5, 1e-12);
  EXPECT_NEAR(time.seconds_in("sitting"), 2.5, 1e-12);
  EXPECT_EQ(time.gaps_dropped(), 1);
  EXPECT_NEAR(time.dropped_s(), 3.0, 1e-12);
  EXPECT_EQ(time.out_of_order_frames(), 1);
  EXPECT_NEAR(time.fractions().at("sitting"), 2.5 / 4.0, 1e-12);
  // A gap of exactly 2 s counts (the thesis drops only gaps greater than 2 s).
  TimeAccounting edge;
  edge.add(0, "a");
  edge.add(2.0, "a");
  EXPECT_NEAR(edge.seconds_in("a"), 2.0, 1e-12);
  // An empty category (no person) ends the interval without counting it.
  TimeAccounting away;
  away.add(0, "a");
  away.add(1, "");
  away.add(1.5, "a");
  EXPECT_NEAR(away.seconds_in("a"), 1.0, 1e-12);
  TimeAccountingOptions bad;
  bad.max_gap_s = 0;
  EXPECT_THROW(TimeAccounting{bad}, rigsense::InvalidArgument);
}
