// Heap allocations and page faults of the library's pair estimate in steady state (issue 38, item 3): the 2nd to
// the 100th call of the same estimate on the benchmark pair (N = 1000 rows, sigma 0.5 px, 30% outliers), per
// call; 0 is the target. A binary of its own, because it replaces malloc: this executable's malloc, calloc and
// realloc count each call (glibc's __libc_* do the work), which every allocation of the process goes through
// (operator new, std::vector, Eigen's dynamic matrices, Ceres). getrusage's minor faults count the pages the calls
// fault in (the "slow mode" of issue 38: glibc returning the heap between calls). Timings here mean nothing;
// the counters are the result.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <atomic>
#include <cstddef>

#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
}

namespace {
std::atomic<long long> g_allocations{0};
}

extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t count, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, n);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}

namespace noisevo {
namespace {

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Calls 2..100 of one configuration on the benchmark pair: allocations and minor page faults per call.
void BM_SteadyStateAllocations(benchmark::State& state, RefineStrategy strategy, bool adaptive) {
  sim::Scenario scenario;
  scenario.trajectory.frames = 3;
  const sim::SimulatedPair pair = sim::SequenceSimulator(scenario).SimulatePair(1);
  VoConfig config;  // the library's defaults (propagated residual noise, MSAC) unless named
  config.refine.strategy = strategy;
  config.init.adaptive = adaptive;
  constexpr int kCalls = 99;
  long long allocations = 0, faults = 0, calls = 0;
  for (auto _ : state) {
    if (!EstimatePair(pair.matches, scenario.rig, config, 1).refine.success)  // the first call: warm
      state.SkipWithError("the benchmark pair failed");
    const long long a0 = g_allocations.load(std::memory_order_relaxed);
    const long f0 = MinorFaults();
    for (int i = 0; i < kCalls; ++i) benchmark::DoNotOptimize(EstimatePair(pair.matches, scenario.rig, config, 1));
    allocations += g_allocations.load(std::memory_order_relaxed) - a0;
    faults += MinorFaults() - f0;
    calls += kCalls;
  }
  state.counters["allocations_per_call"] = static_cast<double>(allocations) / static_cast<double>(calls);
  state.counters["minor_faults_per_call"] = static_cast<double>(faults) / static_cast<double>(calls);
}
BENCHMARK_CAPTURE(BM_SteadyStateAllocations, motion_fixed, RefineStrategy::kMotion, false)
    ->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_SteadyStateAllocations, motion_adaptive, RefineStrategy::kMotion, true)
    ->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_SteadyStateAllocations, ba_adaptive, RefineStrategy::kBundle, true)
    ->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_SteadyStateAllocations, ba_noise_adaptive, RefineStrategy::kBundleNoise, true)
    ->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace noisevo
