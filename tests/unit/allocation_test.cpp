// The control loop allocates nothing per step: every operator new in this binary is counted, and
// the controller's and the quantizer's steps must not call it.
#include <gtest/gtest.h>

// This file is the allocator: its operator delete frees what its operator new took from malloc.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cstdlib>
#include <new>

#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/tracking_controller/controller.h"

namespace {
std::atomic<bool> counting{false};
std::atomic<std::uint64_t> allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) ++allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace q = facetrack::quantizer_robust_law;
namespace tc = facetrack::tracking_controller;

namespace {

// Allocations made by `f`.
template <class F>
std::uint64_t allocations_of(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

class StepAllocatesNothing : public ::testing::TestWithParam<tc::VelocitySource> {};

TEST_P(StepAllocatesNothing, ControllerThroughEveryMode) {
  tc::TrackingControllerConfig c;
  c.velocity_source = GetParam();
  tc::TrackingController ctl(c);
  tc::ControllerInput in;
  in.detected = true;
  in.x_i << 30.0, -20.0, 35.0;
  ctl.step(in);  // the first step may set up what it keeps
  const std::uint64_t n = allocations_of([&] {
    for (int k = 1; k < 2000; ++k) {
      in.stamp_ns = k * 33333333LL;
      in.detected = k % 500 < 400;  // tracking, then lost: HOLD, SEARCH
      in.x_i.x() = 30.0 * std::cos(k * 0.01);
      in.pose.phi = 0.3 * std::sin(k * 0.003);
      ctl.step(in);
    }
  });
  EXPECT_EQ(n, 0u);
}

INSTANTIATE_TEST_SUITE_P(Sources, StepAllocatesNothing,
                         ::testing::Values(tc::VelocitySource::Zero, tc::VelocitySource::Estimate,
                                           tc::VelocitySource::Truth));

TEST(StepAllocatesNothing, QuantizerInEveryMode) {
  for (const auto mode : {q::QuantizationMode::None, q::QuantizationMode::Round, q::QuantizationMode::Robust}) {
    q::QuantizerConfig c;
    c.mode = mode;
    const q::Quantizer quant(c);
    q::QuantizerInput in;
    in.b = Eigen::Matrix3d::Identity();
    const std::uint64_t n = allocations_of([&] {
      for (int k = 0; k < 2000; ++k) {
        in.u << 0.3 * std::sin(k * 0.1), 0.5 * std::cos(k * 0.07), 0.2;
        in.x_e << std::sin(k * 0.3), -2.0, 1.0;
        quant.step(in);
      }
    });
    EXPECT_EQ(n, 0u) << static_cast<int>(mode);
  }
}

}  // namespace
