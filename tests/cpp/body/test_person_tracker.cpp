// PersonTracker against CLEAR MOT (tracking/clear_mot.hpp, Bernardin & Stiefelhagen 2008: an
// independent scorer of identities) on scripted rooms with known truth, and ChildSelector's rules.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rigsense/body/child_selector.hpp"
#include "rigsense/body/person_tracker.hpp"
#include "rigsense/tracking/clear_mot.hpp"

using namespace rigsense;
using namespace rigsense::body;

namespace {

/// An upper body standing with its shoulder centre at `torso` (y up, metres).
Skeleton person_at(const Eigen::Vector3d& torso, double t = 0) {
  Skeleton s(JointSet::upper_body, t);
  s.set(0, torso);
  s.set(1, torso + Eigen::Vector3d(0, 0.25, 0));
  s.set(2, torso + Eigen::Vector3d(-0.18, 0, 0));
  s.set(6, torso + Eigen::Vector3d(0.18, 0, 0));
  s.set(3, torso + Eigen::Vector3d(-0.2, -0.28, 0));
  s.set(7, torso + Eigen::Vector3d(0.2, -0.28, 0));
  return s;
}

using Points = tracking::ClearMotAccumulator::Points;

}  // namespace

TEST(PersonTracker, TwoPeopleWhoPassCloseAndOneWhoIsHiddenKeepTheirIds) {
  // Child seated at x = 0, z = 1.5, swaying; therapist walks from x = -1.2 to 1.2 behind the child
  // (z = 2.1: 0.6 m behind at the closest), then back; the child is hidden for 0.6 s (occluded).
  // 30 Hz, detections with 1.5 cm noise, one in 20 of the therapist's missed.
  PersonTracker tracker;
  tracking::ClearMotAccumulator mot(0.3);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.015);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 600; ++k) {
    const double t = k / 30.0;
    const Eigen::Vector3d child(0.05 * std::sin(t), 1.0, 1.5);
    const Eigen::Vector3d therapist(-1.2 + 2.4 * std::abs(std::fmod(t / 10.0, 2.0) - 1.0), 1.3, 2.1);
    std::vector<std::int64_t> truth_ids;
    Points truth(0, 3);
    std::vector<Skeleton> seen;
    const auto add_truth = [&](std::int64_t id, const Eigen::Vector3d& p) {
      truth_ids.push_back(id);
      truth.conservativeResize(truth.rows() + 1, 3);
      truth.row(truth.rows() - 1) = p.transpose();
    };
    add_truth(1, child);
    add_truth(2, therapist);
    const bool child_hidden = t > 8 && t < 8.6;
    if (!child_hidden)
      seen.push_back(person_at(child + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)), t));
    if (u(rng) > 0.05)
      seen.push_back(person_at(therapist + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)), t));
    std::shuffle(seen.begin(), seen.end(), rng);  // the input order carries no identity
    const auto people = tracker.update(t, seen);
    std::vector<std::int64_t> ids;
    Points tracks(0, 3);
    for (const auto& p : people) {
      ids.push_back(p.id);
      tracks.conservativeResize(tracks.rows() + 1, 3);
      tracks.row(tracks.rows() - 1) = p.torso_in_world.transpose();
    }
    mot.add_frame(truth_ids, truth, ids, tracks);
  }
  const auto r = mot.result();
  EXPECT_EQ(r.id_switches, 0);
  EXPECT_EQ(r.false_positives, 0);
  // misses: the child's 0.6 s behind the therapist (18 sets) and the therapist's dropped detections
  EXPECT_LT(r.misses, 18 + 60);
  EXPECT_GT(r.mota(), 0.9);
  EXPECT_LT(r.motp(), 0.03);
  // two ids in all: nobody was born twice
  int max_id = 0;
  for (const auto& t : tracker.tracks()) max_id = std::max(max_id, t.id);
  EXPECT_EQ(max_id, 2);
}

TEST(PersonTracker, BirthsNeedConfirmationDeathsComeAfterTheForgetTime) {
  PersonTrackerOptions o;
  o.confirm_hits = 3;
  o.forget_after_s = 1.0;
  PersonTracker tracker(o);
  const Eigen::Vector3d a(0, 1, 2), b(1.5, 1, 2);
  EXPECT_TRUE(tracker.update(0.0, {person_at(a)}).empty());
  EXPECT_TRUE(tracker.update(0.1, {person_at(a)}).empty());
  auto people = tracker.update(0.2, {person_at(a)});
  ASSERT_EQ(people.size(), 1u);
  EXPECT_EQ(people[0].id, 1);
  // a flicker (one frame) is never reported and leaves no track behind
  tracker.update(0.3, {person_at(a), person_at(b)});
  people = tracker.update(0.4, {person_at(a)});
  ASSERT_EQ(people.size(), 1u);
  EXPECT_EQ(tracker.tracks().size(), 1u);
  // unseen for 0.9 s: still there, same id when it returns; after 1.0 s it ends
  tracker.update(1.3, {});
  people = tracker.update(1.3, {person_at(a + Eigen::Vector3d(0.3, 0, 0))});
  ASSERT_EQ(people.size(), 1u);
  EXPECT_EQ(people[0].id, 1);
  tracker.update(2.4, {});
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_THROW(tracker.update(1.0, {}), InvalidArgument);  // time went backwards
  PersonTrackerOptions bad;
  bad.gate_m = -1;
  EXPECT_THROW(PersonTracker{bad}, InvalidArgument);
}

TEST(PersonTracker, TorsoIsTheShouldersMeanElseTheHead) {
  Skeleton s(JointSet::upper_body);
  EXPECT_FALSE(torso_point(s).allFinite());
  s.set(1, {0, 2, 0});
  EXPECT_TRUE(torso_point(s).isApprox(Eigen::Vector3d(0, 2, 0)));
  s.set(2, {-0.2, 1.5, 0});
  s.set(6, {0.2, 1.5, 0});
  EXPECT_TRUE(torso_point(s).isApprox(Eigen::Vector3d(0, 1.5, 0)));
}

namespace {
TrackedPerson tracked(int id, const Eigen::Vector3d& torso) {
  TrackedPerson p;
  p.id = id;
  p.torso_in_world = torso;
  p.confirmed = p.seen = true;
  return p;
}
}  // namespace

TEST(ChildSelector, SeatThenTableThenOriginAndNoFlappingBetweenTwoNearlyEqualChoices) {
  const auto child = tracked(4, {0.0, 0.7, 1.2}), therapist = tracked(9, {0.7, 1.2, 1.3});
  {
    ChildSelectorOptions o;
    o.seat_in_world = Eigen::AlignedBox3d(Eigen::Vector3d(-0.3, 0.2, 0.9), Eigen::Vector3d(0.3, 1.0, 1.5));
    ChildSelector s(o);
    const auto c = s.update(0, {therapist, child});
    EXPECT_EQ(c.child_id, 4);
    EXPECT_EQ(c.rule, "seat");
  }
  {
    ChildSelector s;  // no seat: the table's centre, horizontally
    const auto c = s.update(0, {child, therapist}, Eigen::Vector3d(0.75, 0.6, 1.0));
    EXPECT_EQ(c.child_id, 9);
    EXPECT_EQ(c.rule, "table");
    // without a table the origin's choice (the child) must wait its turn: the therapist stays for now
    const auto origin = s.update(0, {child, therapist});
    EXPECT_EQ(origin.child_id, 9);
    EXPECT_EQ(origin.rule.rfind("origin", 0), 0u) << origin.rule;
    // a face identity overrides the rest at once
    EXPECT_EQ(s.update(0.1, {child, therapist}, Eigen::Vector3d(0.75, 0.6, 1.0), 4).child_id, 4);
  }
  {
    ChildSelectorOptions o;
    o.switch_after_s = 1.0;
    ChildSelector s(o);
    const Eigen::Vector3d table(0.35, 0.7, 1.25);  // nearly between them
    EXPECT_EQ(s.update(0.0, {child, therapist}, table + Eigen::Vector3d(-0.01, 0, 0)).child_id, 4);
    // the therapist is a hair nearer for 0.9 s: the child stays
    for (double t = 0.1; t < 0.95; t += 0.1)
      EXPECT_EQ(s.update(t, {child, therapist}, table + Eigen::Vector3d(0.01, 0, 0)).child_id, 4);
    EXPECT_EQ(s.update(1.2, {child, therapist}, table + Eigen::Vector3d(0.01, 0, 0)).child_id, 9);
    // the chosen one leaves: the other is the child at once
    EXPECT_EQ(s.update(1.3, {child}, table).child_id, 4);
  }
}

TEST(ChildSelector, AFaceIsThePersonWhoseHeadIsThere) {
  auto a = tracked(1, {0, 1.0, 2}), b = tracked(2, {0.7, 1.2, 2});
  a.skeleton_in_world = person_at(a.torso_in_world);
  b.skeleton_in_world = person_at(b.torso_in_world);
  EXPECT_EQ(person_with_face({a, b}, Eigen::Vector3d(0.02, 1.27, 1.95)),
            1);  // a's head is 25 cm above its torso
  EXPECT_EQ(person_with_face({a, b}, Eigen::Vector3d(0.68, 1.44, 2.0)), 2);
  EXPECT_EQ(person_with_face({a, b}, Eigen::Vector3d(0.25, 1.3, 2.0)),
            1);  // 0.26 m from a's head, 0.47 from b's
  EXPECT_EQ(person_with_face({a, b}, Eigen::Vector3d(2.0, 1.3, 2.0)), -1);  // nobody's head within 0.3 m
  EXPECT_THROW(person_with_face({a}, Eigen::Vector3d::Constant(NAN)), InvalidArgument);
}

TEST(ChildSelector, AHiddenChildStaysTheChildAndAnEmptySeatGivesNoChild) {
  const auto child = tracked(4, {0.0, 0.7, 1.2}), therapist = tracked(9, {0.7, 1.2, 1.3});
  ChildSelectorOptions o;
  o.seat_in_world = Eigen::AlignedBox3d(Eigen::Vector3d(-0.3, 0.2, 0.9), Eigen::Vector3d(0.3, 1.0, 1.5));
  ChildSelector s(o);
  EXPECT_EQ(s.update(0.0, {therapist}).child_id, -1);  // the seat is empty: no adult becomes the child
  EXPECT_EQ(s.update(0.1, {therapist, child}).child_id, 4);
  // hidden behind the therapist for 2 s: its track lives (tracks() still lists it), it stays the child
  for (double t = 0.2; t < 2.2; t += 0.1) {
    const auto c = s.update(t, {therapist}, std::nullopt, -1, {4, 9});
    EXPECT_EQ(c.child_id, 4) << c.rule;
  }
  EXPECT_EQ(s.update(2.3, {therapist, child}, std::nullopt, -1, {4, 9}).child_id, 4);  // back at once
  // the child leaves its seat: still the child (nobody else is in the seat)
  auto walking = child;
  walking.torso_in_world = {1.5, 1.2, 2.0};
  EXPECT_EQ(s.update(2.4, {therapist, walking}, std::nullopt, -1, {4, 9}).child_id, 4);
  // its track ends: nobody in the seat, so no child
  EXPECT_EQ(s.update(5.0, {therapist}, std::nullopt, -1, {9}).child_id, -1);
}
