// A small thread-safe bounded FIFO with a drop count, and an activity signal. The DDS listener
// threads push into these (never blocking beyond a short critical section, never allocating:
// the ring is allocated once); one worker thread pops.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace tonus::dds {

// Wakes one consumer when anything arrived on any of the queues that notify it.
class Activity {
 public:
  void Notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
    cv_.notify_all();
  }
  // Returns true when Notify() was called since the previous WaitFor() returned true (auto-reset),
  // false on timeout.
  bool WaitFor(std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool got = cv_.wait_for(lock, timeout, [this] { return pending_; });
    pending_ = false;
    return got;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool pending_ = false;
};

// What a full queue does with a new element.
enum class Overflow : uint8_t {
  kDropOldest = 0,    // keep the newest samples (streams: the latest value matters)
  kDropNewest = 1,    // keep what is queued, refuse the new one
  kBackpressure = 2,  // subscribers: never drop; the middleware leaves samples in its own
                      // (reliable keep-all) history until there is room, which paces the
                      // writer (lossless replay). A Push on a full queue acts as kDropNewest.
};

template <class T>
class BoundedQueue {
 public:
  // capacity: elements, >= 1. activity: optional, notified after every push (not owned).
  explicit BoundedQueue(std::size_t capacity, Overflow overflow = Overflow::kDropOldest,
                        Activity* activity = nullptr)
      : ring_(capacity), overflow_(overflow), activity_(activity) {
    if (capacity == 0) throw std::invalid_argument("BoundedQueue capacity = 0 must be >= 1");
  }

  // Never blocks on the consumer, never allocates. Returns false when an element was dropped
  // (the oldest queued one, or this one, by the overflow policy); dropped() counts them.
  bool Push(const T& value) noexcept {
    bool kept_all = true;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (size_ == ring_.size()) {
        kept_all = false;
        dropped_.fetch_add(1, std::memory_order_relaxed);
        if (overflow_ != Overflow::kDropOldest) return false;
        head_ = (head_ + 1) % ring_.size();  // drop the oldest
        --size_;
      }
      ring_[(head_ + size_) % ring_.size()] = value;
      ++size_;
      pushed_.fetch_add(1, std::memory_order_relaxed);
    }
    cv_.notify_one();
    if (activity_ != nullptr) activity_->Notify();
    return kept_all;
  }

  // Pops the oldest element into *out; false when empty.
  bool TryPop(T* out) {
    std::lock_guard<std::mutex> lock(mutex_);
    return PopLocked(out);
  }

  // Waits up to timeout for an element.
  bool WaitPop(T* out, std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [this] { return size_ > 0; })) return false;
    return PopLocked(out);
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return size_;
  }
  bool full() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return size_ == ring_.size();
  }
  std::size_t capacity() const { return ring_.size(); }
  Overflow overflow() const { return overflow_; }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  uint64_t pushed() const { return pushed_.load(std::memory_order_relaxed); }

 private:
  bool PopLocked(T* out) {
    if (size_ == 0) return false;
    *out = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --size_;
    return true;
  }

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  Overflow overflow_;
  Activity* activity_;
  std::atomic<uint64_t> dropped_{0};
  std::atomic<uint64_t> pushed_{0};
};

}  // namespace tonus::dds
