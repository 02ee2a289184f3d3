// The source thread: bounded queue policies, rates, reconnect with backoff after a device drops
// out, corrupt frames counted, and a missing driver reported as "device not found".
#include <gtest/gtest.h>

#include <thread>

#include "rigsense/rig/bounded_queue.hpp"
#include "rigsense/rig/clock.hpp"
#include "rigsense/rig/source_worker.hpp"
#include "rigsense/rig/sources.hpp"

using namespace rigsense::rig;

TEST(BoundedQueue, DropOldestKeepsTheFreshestAndCounts) {
  BoundedQueue<int> queue(3, DropPolicy::drop_oldest);
  for (int i = 0; i < 10; ++i) queue.push(i);
  EXPECT_EQ(queue.size(), 3u);
  EXPECT_EQ(queue.dropped(), 7u);
  EXPECT_EQ(*queue.pop(), 7);
  EXPECT_EQ(*queue.pop(), 8);
  EXPECT_EQ(*queue.pop(), 9);
  EXPECT_FALSE(queue.pop(std::chrono::milliseconds(1)).has_value());
}

TEST(BoundedQueue, DropNewestRefusesTheNewItem) {
  BoundedQueue<int> queue(2, DropPolicy::drop_newest);
  EXPECT_TRUE(queue.push(1));
  EXPECT_TRUE(queue.push(2));
  EXPECT_FALSE(queue.push(3));
  EXPECT_EQ(*queue.pop(), 1);
  EXPECT_EQ(queue.dropped(), 1u);
}

TEST(BoundedQueue, BlockLosesNothingAndCloseWakesTheProducer) {
  BoundedQueue<int> queue(2, DropPolicy::block);
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) queue.push(i);
  });
  int expected = 0;
  while (expected < 100) {
    auto item = queue.pop(std::chrono::seconds(2));
    ASSERT_TRUE(item.has_value());
    EXPECT_EQ(*item, expected++);
  }
  producer.join();
  EXPECT_EQ(queue.dropped(), 0u);
  queue.push(1);
  queue.push(2);
  std::thread blocked([&] { EXPECT_FALSE(queue.push(3)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  queue.close();
  blocked.join();
}

TEST(BoundedQueue, RejectsZeroCapacity) { EXPECT_THROW(BoundedQueue<int>(0), rigsense::InvalidArgument); }

TEST(BoundedQueue, ALargerCapacityWakesABlockedProducer) {
  BoundedQueue<int> q(1, DropPolicy::block);
  ASSERT_TRUE(q.push(1));
  std::thread producer([&] { EXPECT_TRUE(q.push(2)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(q.size(), 1u);  // still blocked
  q.set_capacity(2);
  producer.join();
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.capacity(), 2u);
  EXPECT_THROW(q.set_capacity(0), rigsense::InvalidArgument);
}

namespace {
SourceConfig synthetic(const std::string& id) {
  SourceConfig config;
  config.id = id;
  config.kind = "synthetic";
  config.streams = {"colour"};
  config.fps = 200;
  config.width = 64;
  config.height = 48;
  return config;
}

template <typename Predicate>
bool wait_for(Predicate predicate, double seconds) {
  const double until = monotonic_time_s() + seconds;
  while (monotonic_time_s() < until) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return predicate();
}
}  // namespace

TEST(SourceWorker, DeliversFramesInOrderAtTheSourceRate) {
  SourceConfig config = synthetic("camera0");
  config.duration_s = 0.5;
  config.worker.drop_policy = DropPolicy::block;
  SourceWorker worker(make_source(config), config.worker);
  worker.start();
  std::int64_t expected = 0;
  while (!worker.finished()) {
    if (auto frame = worker.queue().pop(std::chrono::milliseconds(50))) {
      EXPECT_EQ(frame->sequence, expected++);
      EXPECT_EQ(frame->image.size(), cv::Size(64, 48));
    }
  }
  worker.stop();
  EXPECT_EQ(expected, 100);  // 0.5 s at 200 fps, nothing dropped under block
  const auto stats = worker.stats();
  EXPECT_EQ(stats.state, SourceState::ended);
  EXPECT_EQ(stats.streams.at("camera0/colour").frames, 100);
  EXPECT_EQ(stats.streams.at("camera0/colour").dropped, 0);
}

TEST(SourceWorker, ReconnectsWithBackoffAfterTheDeviceDropsOut) {
  SourceConfig config = synthetic("camera1");
  config.fail_after_frames = 20;
  config.worker.reconnect_initial_s = 0.02;
  config.worker.reconnect_max_s = 0.05;
  SourceWorker worker(make_source(config), config.worker);
  worker.start();
  std::int64_t received = 0;
  bool saw_reconnecting = false;
  const double until = monotonic_time_s() + 3.0;
  while (received < 70 && monotonic_time_s() < until) {
    if (worker.queue().pop(std::chrono::milliseconds(5))) ++received;
    const auto stats = worker.stats();
    if (stats.state == SourceState::reconnecting) {
      saw_reconnecting = true;
      EXPECT_NE(stats.last_error.find("unplugged"), std::string::npos);
    }
  }
  const auto stats = worker.stats();
  worker.stop();
  EXPECT_GE(received, 70);  // it came back three times
  EXPECT_TRUE(saw_reconnecting);
  EXPECT_GE(stats.reconnects, 3);
}

TEST(SourceWorker, GivesUpAfterMaxReconnectsAndSaysWhy) {
  SourceConfig config;
  config.id = "kinect0";
  config.kind = "freenect";  // no Kinect attached here (or no driver in this build)
  config.worker.reconnect_initial_s = 0.01;
  config.worker.max_reconnects = 2;
  SourceWorker worker(make_source(config), config.worker);
  worker.start();
  ASSERT_TRUE(wait_for([&] { return worker.stats().state == SourceState::failed; }, 10.0));
  const auto stats = worker.stats();
  worker.stop();
  EXPECT_NE(stats.last_error.find("device not found"), std::string::npos) << stats.last_error;
  EXPECT_NE(stats.last_error.find("kinect0"), std::string::npos) << stats.last_error;
  EXPECT_EQ(stats.reconnects, 2);
}

TEST(SourceWorker, OpenNI2WithoutADeviceReportsDeviceNotFound) {
  SourceConfig config;
  config.id = "kinect1";
  config.kind = "openni2";
  auto source = make_source(config);
  try {
    source->open();
    FAIL() << "an OpenNI2 device opened on a machine without one";
  } catch (const SourceError& e) {
    EXPECT_NE(std::string(e.what()).find("device not found"), std::string::npos) << e.what();
  }
}

TEST(SourceWorker, CorruptFramesAreCountedAndDelivered) {
  SourceConfig config = synthetic("camera2");
  config.duration_s = 0.25;
  config.corrupt_every = 5;
  config.worker.drop_policy = DropPolicy::block;
  SourceWorker worker(make_source(config), config.worker);
  worker.start();
  int corrupt = 0, total = 0;
  while (!worker.finished()) {
    if (auto frame = worker.queue().pop(std::chrono::milliseconds(50))) {
      ++total;
      if (frame->corrupt) {
        ++corrupt;
        EXPECT_TRUE(frame->image.empty());
      }
    }
  }
  worker.stop();
  EXPECT_EQ(total, 50);
  EXPECT_EQ(corrupt, 10);
  EXPECT_EQ(worker.stats().streams.at("camera2/colour").corrupt, 10);
}

TEST(SourceWorker, DropOldestUnderASlowConsumerCountsDrops) {
  SourceConfig config = synthetic("camera0");
  config.duration_s = 0.3;
  config.worker.queue_capacity = 2;
  SourceWorker worker(make_source(config), config.worker);
  worker.start();
  int received = 0;
  while (!worker.finished()) {
    if (worker.queue().pop(std::chrono::milliseconds(50))) {
      ++received;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // 50 fps consumer, 200 fps source
    }
  }
  worker.stop();
  const auto stream = worker.stats().streams.at("camera0/colour");
  EXPECT_EQ(stream.frames, 60);
  EXPECT_GT(stream.dropped, 20);
  EXPECT_EQ(received + stream.dropped, 60);
}

// The queue holds queue_capacity frames per stream: a Kinect's three streams get three times a
// camera's room, so one stream's frames do not push out the others' (a set needs them all).
TEST(SourceWorker, TheQueueHoldsItsCapacityPerStream) {
  SourceConfig config = synthetic("kinect0");
  config.streams = {"colour", "depth", "skeleton"};
  config.duration_s = 0.1;
  config.worker.queue_capacity = 2;
  config.worker.drop_policy = DropPolicy::block;
  SourceWorker worker(make_source(config), config.worker);
  worker.start();
  while (worker.queue().size() < 6 && !worker.finished())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(worker.queue().capacity(), 6u);
  EXPECT_EQ(worker.queue().size(), 6u);  // blocked at 2 frames of each stream
  while (!worker.finished()) worker.queue().pop(std::chrono::milliseconds(10));
  worker.stop();
}

TEST(SourceConfig, RejectsUnknownKindNamingIt) {
  SourceConfig config;
  config.id = "camera0";
  config.kind = "webcam";
  try {
    config.check();
    FAIL();
  } catch (const rigsense::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("webcam"), std::string::npos);
  }
}
