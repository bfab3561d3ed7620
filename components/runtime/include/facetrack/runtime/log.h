// One spdlog logger per component, named after it, and throttling of repeated warnings.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

namespace facetrack::runtime {

// The logger called `name`, created on first use with facetrack's pattern.
std::shared_ptr<spdlog::logger> component_logger(const std::string& name);

// Lets a repeated message through at most once per `period`, and says how many were held back.
class Throttle {
 public:
  explicit Throttle(std::chrono::steady_clock::duration period = std::chrono::seconds(1)) : period_(period) {}

  // True when this occurrence should be logged; `suppressed` is how many were skipped before it.
  bool allow(std::uint64_t& suppressed) {
    const auto now = std::chrono::steady_clock::now();
    ++count_;
    if (logged_once_ && now - last_ < period_) return false;
    suppressed = count_ - 1;
    count_ = 0;
    last_ = now;
    logged_once_ = true;
    return true;
  }

 private:
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point last_{};
  std::uint64_t count_ = 0;
  bool logged_once_ = false;
};

}  // namespace facetrack::runtime
