// Two writer threads and one reader at 1 kHz on one WorldState: every snapshot the reader takes
// must be internally consistent (no torn reads) and sequences must never go back. Run under
// ThreadSanitizer (scripts/test) it also checks for data races. Default 2.5 s; the full run:
// RIGSENSE_STRESS_SECONDS=10.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "rigsense/world/state.hpp"

using namespace rigsense::world;

namespace {
double stress_seconds() {
  const char* text = std::getenv("RIGSENSE_STRESS_SECONDS");
  return text && *text ? std::atof(text) : 2.5;
}
}  // namespace

TEST(WorldStateConcurrency, TwoWritersOneReaderSeeConsistentSnapshots) {
  WorldState world;
  std::atomic<bool> stop{false};
  std::atomic<long> head_writes{0}, skeleton_writes{0};

  // Writer 1 (the face module): head, eyes and gaze from the same "frame" k in one update.
  std::thread face_writer([&] {
    for (long k = 1; !stop.load(); ++k) {
      const double t = double(k);
      world.update([&](WorldSnapshot& s) {
        const Eigen::Vector3d head(t, 2 * t, 3 * t);
        s.head_in_world = {head, t, true};
        s.eyes = {Eyes{head + Eigen::Vector3d(-0.03, 0, 0), head + Eigen::Vector3d(0.03, 0, 0)}, t, true};
        s.gaze = {Gaze{head, Eigen::Vector3d(0, 0, -1)}, t, true};
      });
      head_writes.fetch_add(1);
    }
  });
  // Writer 2 (the skeleton module): every joint at (m, m, m), through the typed writer.
  std::thread skeleton_writer([&] {
    for (long m = 1; !stop.load(); ++m) {
      Skeleton k;
      k.tracked = true;
      for (auto& j : k.joints) j = Eigen::Vector3d::Constant(double(m));
      world.set_skeleton(double(m), k);
      skeleton_writes.fetch_add(1);
    }
  });

  long reads = 0, torn = 0, backwards = 0;
  std::uint64_t last_sequence = 0;
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::microseconds(1000);
  auto next = start;
  while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(stress_seconds())) {
    const auto s = world.snapshot();
    ++reads;
    if (s->sequence < last_sequence) ++backwards;
    last_sequence = s->sequence;
    if (s->head_in_world.valid) {
      const double t = s->head_in_world.timestamp_s;
      const Eigen::Vector3d& head = s->head_in_world.value;
      const bool consistent = head == Eigen::Vector3d(t, 2 * t, 3 * t) && s->eyes.timestamp_s == t &&
                              s->eyes.value.left_in_world.x() == t - 0.03 && s->gaze.timestamp_s == t &&
                              s->gaze.value.origin_in_world == head;
      torn += !consistent;
    }
    if (s->skeleton.valid) {
      const double m = s->skeleton.timestamp_s;
      bool consistent = s->hands.timestamp_s == m && !s->skeleton_history.empty() &&
                        s->skeleton_history.back().timestamp_s == m;
      for (const auto& j : s->skeleton.value.joints)
        consistent = consistent && j == Eigen::Vector3d::Constant(m);
      for (std::size_t i = 1; i < s->skeleton_history.size(); ++i) {
        consistent =
            consistent && s->skeleton_history[i].timestamp_s == s->skeleton_history[i - 1].timestamp_s + 1;
      }
      torn += !consistent;
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  stop = true;
  face_writer.join();
  skeleton_writer.join();

  EXPECT_EQ(torn, 0) << "torn snapshots out of " << reads;
  EXPECT_EQ(backwards, 0);
  // 1 kHz on a loaded machine: at least half the nominal reads, and both writers made progress.
  EXPECT_GE(reads, long(0.5 * 1000 * stress_seconds()));
  EXPECT_GT(head_writes.load(), 100);
  EXPECT_GT(skeleton_writes.load(), 100);
  const auto last = world.snapshot();
  EXPECT_EQ(last->sequence, std::uint64_t(head_writes.load() + skeleton_writes.load()));
  EXPECT_EQ(last->skeleton_history.size(), world.options().skeleton_history_length);
}
