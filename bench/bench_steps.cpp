// One controller step (image model (3), law (11), SI (10)) and one quantizer step, in ns, with the
// heap allocations they make (goal: none). Baseline, measured in the same run: one 3x3 LU solve,
// the irreducible core of (11). Results go in docs/performance.md.
#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include <array>
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "facetrack/quantizer_robust_law/quantizer.h"
#include "facetrack/tracking_controller/controller.h"
#include "facetrack/tracking_controller/estimator.h"

// Every heap allocation in the process is counted, so a step that allocates shows it.
static std::atomic<std::uint64_t> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// GCC cannot see that operator new above is malloc, and flags the free below as mismatched.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace tc = facetrack::tracking_controller;
namespace q = facetrack::quantizer_robust_law;

namespace {

constexpr std::size_t kCases = 1024;  // cycled, so branch prediction cannot memorise one input

std::array<tc::ControllerInput, kCases> controller_inputs() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<tc::ControllerInput, kCases> in{};
  for (auto& c : in) {
    c.detected = true;
    c.x_i << 80 * u(rng), 60 * u(rng), 40 + 15 * u(rng);
    c.pose.phi = 0.4 * u(rng);
    c.pose.theta = M_PI * u(rng);
    c.v_head << 0.1 * u(rng), 0.0, 0.1 * u(rng);
  }
  return in;
}

void report_allocations(benchmark::State& state, std::uint64_t before) {
  state.counters["allocs_per_step"] =
      benchmark::Counter(static_cast<double>(g_allocations.load() - before) / static_cast<double>(state.iterations()));
}

void BM_Baseline_Lu3Solve(benchmark::State& state) {
  const auto inputs = controller_inputs();
  std::array<Eigen::Matrix3d, kCases> b{};
  tc::TrackingControllerConfig cfg;
  for (std::size_t i = 0; i < kCases; ++i)
    b[i] = facetrack::model::image_model(inputs[i].x_i, inputs[i].pose.phi, 0.0, Eigen::Vector3d::Zero(), cfg.model).b;
  const Eigen::Vector3d rhs(1.0, 2.0, 3.0);
  std::size_t i = 0;
  const std::uint64_t before = g_allocations.load();
  for (auto _ : state) {
    Eigen::Vector3d x = Eigen::PartialPivLU<Eigen::Matrix3d>(b[i]).solve(rhs);
    benchmark::DoNotOptimize(x);
    i = (i + 1) % kCases;
  }
  report_allocations(state, before);
}
BENCHMARK(BM_Baseline_Lu3Solve);

void BM_ControllerStep(benchmark::State& state) {
  tc::TrackingControllerConfig cfg;
  cfg.velocity_source = tc::VelocitySource::Truth;  // full law (11): A_i and C_i too
  tc::TrackingController ctl(cfg);
  auto inputs = controller_inputs();
  std::size_t i = 0;
  std::int64_t stamp = 0;
  const std::uint64_t before = g_allocations.load();
  for (auto _ : state) {
    inputs[i].stamp_ns = stamp += 33333333;
    tc::ControllerOutput out = ctl.step(inputs[i]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kCases;
  }
  report_allocations(state, before);
}
BENCHMARK(BM_ControllerStep);

std::array<q::QuantizerInput, kCases> quantizer_inputs(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<q::QuantizerInput, kCases> inputs{};
  for (auto& in : inputs) {
    in.u << 0.3 * u(rng), 0.8 * u(rng), 0.5 * u(rng);
    in.b = Eigen::Matrix3d::Random() * 300.0;
    in.x_e = Eigen::Vector3d::Random() * 30.0;
  }
  return inputs;
}

void quantizer_loop(benchmark::State& state, q::QuantizationMode mode) {
  q::QuantizerConfig cfg;
  cfg.mode = mode;
  const q::Quantizer quant(cfg);
  const auto inputs = quantizer_inputs(43);
  std::size_t i = 0;
  const std::uint64_t before = g_allocations.load();
  for (auto _ : state) {
    q::QuantizerOutput out = quant.step(inputs[i]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kCases;
  }
  report_allocations(state, before);
}

void BM_QuantizerStep(benchmark::State& state) { quantizer_loop(state, q::QuantizationMode::Round); }
BENCHMARK(BM_QuantizerStep);

// The robust law (18) on top of rounding.
void BM_QuantizerRobustStep(benchmark::State& state) { quantizer_loop(state, q::QuantizationMode::Robust); }
BENCHMARK(BM_QuantizerRobustStep);

// One Kalman update of the head-velocity estimator (back-projection, predict, update).
void BM_EstimatorStep(benchmark::State& state) {
  tc::HeadVelocityEstimator est({}, {}, {});
  const auto inputs = controller_inputs();
  std::size_t i = 0;
  double t = 0.0;
  const std::uint64_t before = g_allocations.load();
  for (auto _ : state) {
    est.update(t += 1.0 / 30.0, inputs[i].x_i, inputs[i].pose);
    benchmark::DoNotOptimize(est);
    i = (i + 1) % kCases;
  }
  report_allocations(state, before);
}
BENCHMARK(BM_EstimatorStep);

// The counter's control: a step that allocates once must read allocs_per_step = 1.
void BM_Control_OneAllocationPerStep(benchmark::State& state) {
  const std::uint64_t before = g_allocations.load();
  for (auto _ : state) {
    auto* p = new double(1.0);
    benchmark::DoNotOptimize(p);
    delete p;
  }
  report_allocations(state, before);
}
BENCHMARK(BM_Control_OneAllocationPerStep);

}  // namespace

BENCHMARK_MAIN();
