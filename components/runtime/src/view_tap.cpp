#include "facetrack/runtime/view_tap.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <thread>
#include <vector>

namespace facetrack::runtime {

namespace {

struct TapThread {
  std::mutex mutex;  // held while the thread flushes: remove() waits for it
  std::condition_variable changed;
  std::vector<ViewTap::Entry*> entries;
  double rate = 0.0;
  // The running thread's number: a thread whose number is no longer this one ends.
  std::uint64_t generation = 0;
  std::thread thread;

  ~TapThread() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++generation;
    }
    changed.notify_all();
    if (thread.joinable()) thread.join();
  }

  void run(std::uint64_t mine) {
    // The robot's threads preempt an idle-policy thread at once; any user may take this policy.
    const sched_param idle{};
    (void)pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);
    std::unique_lock<std::mutex> lock(mutex);
    auto next = std::chrono::steady_clock::now();
    const auto ended = [this, mine] { return generation != mine; };
    while (!ended()) {
      next += std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate));
      const auto now = std::chrono::steady_clock::now();
      if (next < now) next = now;  // behind (the machine was busy): no burst to catch up
      if (changed.wait_until(lock, next, ended)) break;
      for (ViewTap::Entry* e : entries) {
        try {
          e->flush();
        } catch (...) {
          // A viewer's copy is never worth a thread: the next period tries again.
        }
      }
    }
  }
};

TapThread& tap_thread() {
  static TapThread t;
  return t;
}

}  // namespace

void ViewTap::add(Entry* e, double rate) {
  TapThread& t = tap_thread();
  std::lock_guard<std::mutex> lock(t.mutex);
  t.entries.push_back(e);
  t.rate = std::max(t.rate, rate);
  if (t.thread.joinable()) return;
  const std::uint64_t mine = ++t.generation;
  t.thread = std::thread([&t, mine] { t.run(mine); });
}

void ViewTap::remove(Entry* e) {
  TapThread& t = tap_thread();
  std::thread done;
  {
    std::lock_guard<std::mutex> lock(t.mutex);
    t.entries.erase(std::remove(t.entries.begin(), t.entries.end(), e), t.entries.end());
    if (!t.entries.empty()) return;
    ++t.generation;  // the thread ends; a later add() starts another
    t.rate = 0.0;
    done = std::move(t.thread);
  }
  t.changed.notify_all();
  if (done.joinable()) done.join();
}

}  // namespace facetrack::runtime
