// The hand-over from DDS listener threads to a component's loop: a guarded slot per input, and one
// wake-up the loop waits on. Nothing here allocates after construction.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace facetrack::runtime {

// Wakes one loop thread. A generation counter means a notify between two waits is never lost.
class Wakeup {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }
  // Returns after a notify newer than `seen`, or at the timeout; updates `seen`.
  void wait(std::uint64_t& seen, std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, timeout, [&] { return generation_ != seen; });
    seen = generation_;
  }
  std::uint64_t generation() {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

// A bounded FIFO of samples guarded by its own mutex. When full, the oldest sample is dropped and
// counted: a loop that falls behind sees the newest data, never blocks a listener.
template <class T, std::size_t N>
class GuardedQueue {
 public:
  explicit GuardedQueue(Wakeup& wakeup) : wakeup_(wakeup) {}

  void push(const T& sample) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (size_ == N) {
        head_ = (head_ + 1) % N;
        --size_;
        ++dropped_;
      }
      items_[(head_ + size_) % N] = sample;
      ++size_;
    }
    wakeup_.notify();
  }

  bool pop(T& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (size_ == 0) return false;
    out = items_[head_];
    head_ = (head_ + 1) % N;
    --size_;
    return true;
  }

  // Pops everything, keeping only the newest sample.
  bool pop_latest(T& out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (size_ == 0) return false;
    out = items_[(head_ + size_ - 1) % N];
    dropped_ += size_ - 1;
    head_ = 0;
    size_ = 0;
    return true;
  }

  std::uint64_t dropped() {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  Wakeup& wakeup_;
  std::mutex mutex_;
  std::array<T, N> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint64_t dropped_ = 0;
};

// The last N samples of a stamped topic, for looking a state up by capture time. Loop-thread only.
template <class T, std::size_t N>
class History {
 public:
  void push(const T& sample) {
    items_[next_] = sample;
    next_ = (next_ + 1) % N;
    if (size_ < N) ++size_;
  }
  // The sample stamped exactly `stamp_ns`, or nullptr.
  const T* find(std::int64_t stamp_ns) const {
    for (std::size_t i = 0; i < size_; ++i) {
      const T& s = items_[(next_ + N - 1 - i) % N];
      if (s.stamp_ns() == stamp_ns) return &s;
    }
    return nullptr;
  }
  const T* latest() const { return size_ == 0 ? nullptr : &items_[(next_ + N - 1) % N]; }
  // The oldest sample satisfying `pred`, or nullptr.
  template <class Pred>
  const T* find_oldest_if(Pred pred) const {
    for (std::size_t i = size_; i-- > 0;) {
      const T& s = items_[(next_ + N - 1 - i) % N];
      if (pred(s)) return &s;
    }
    return nullptr;
  }
  // The newest sample satisfying `pred`, or nullptr.
  template <class Pred>
  const T* find_if(Pred pred) const {
    for (std::size_t i = 0; i < size_; ++i) {
      const T& s = items_[(next_ + N - 1 - i) % N];
      if (pred(s)) return &s;
    }
    return nullptr;
  }

 private:
  std::array<T, N> items_{};
  std::size_t next_ = 0;
  std::size_t size_ = 0;
};

}  // namespace facetrack::runtime
