#pragma once
// The bounded queue between a source thread and the processing thread. Its drop policy is stated
// per source because the right choice differs:
//  - drop_oldest (live sensors, the default): a slow pipeline sees the freshest frames and the
//    latency stays bounded; the dropped frames are counted and shown in status;
//  - drop_newest: keep what is queued, refuse the new frame (for streams where order matters
//    more than freshness);
//  - block (replay as fast as possible): the producer waits, so no recorded frame is lost.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

#include "rigsense/core/errors.hpp"

namespace rigsense::rig {

enum class DropPolicy { drop_oldest, drop_newest, block };

template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity, DropPolicy policy = DropPolicy::drop_oldest)
      : capacity_(capacity), policy_(policy) {
    require(capacity > 0, "capacity", "must be at least 1, got ", capacity);
  }

  /// Adds `item`; returns false when an item was dropped (the oldest or this one, by policy) or
  /// when the queue was closed while blocking.
  bool push(T item) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (closed_) return false;
    bool kept_everything = true;
    if (items_.size() >= capacity_) {
      switch (policy_) {
        case DropPolicy::drop_oldest:
          items_.pop_front();
          ++dropped_;
          kept_everything = false;
          break;
        case DropPolicy::drop_newest:
          ++dropped_;
          return false;
        case DropPolicy::block:
          not_full_.wait(lock, [&] { return items_.size() < capacity_ || closed_; });
          if (closed_) return false;
          break;
      }
    }
    items_.push_back(std::move(item));
    lock.unlock();
    not_empty_.notify_one();
    return kept_everything;
  }

  /// The oldest item, waiting at most `timeout`; nullopt on timeout or once closed and empty.
  std::optional<T> pop(std::chrono::duration<double> timeout = std::chrono::duration<double>(0)) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!not_empty_.wait_for(lock, timeout, [&] { return !items_.empty() || closed_; })) return std::nullopt;
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    lock.unlock();
    not_full_.notify_one();
    return item;
  }

  /// Wakes every waiter; later pushes are refused, pops drain what is left.
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }
  std::size_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }
  bool closed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }
  std::size_t capacity() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return capacity_;
  }
  /// A new capacity (at least 1); a larger one wakes a blocked producer. Items already queued stay.
  void set_capacity(std::size_t capacity) {
    require(capacity > 0, "capacity", "must be at least 1, got ", capacity);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      capacity_ = capacity;
    }
    not_full_.notify_all();
  }
  DropPolicy policy() const { return policy_; }

 private:
  std::size_t capacity_;
  const DropPolicy policy_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  std::size_t dropped_ = 0;
  bool closed_ = false;
};

inline const char* drop_policy_name(DropPolicy policy) {
  switch (policy) {
    case DropPolicy::drop_oldest:
      return "drop_oldest";
    case DropPolicy::drop_newest:
      return "drop_newest";
    case DropPolicy::block:
      return "block";
  }
  return "unknown";
}

}  // namespace rigsense::rig
