// Speed of each refinement strategy at 1000 putative correspondences (the paper's timing figure), analytic
// against automatic Jacobians, and of the whole pipeline per pair (initialisation + refinement),
// single-threaded.
#include <benchmark/benchmark.h>

#include "estimators/refine/refine.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"

namespace noisevo {
namespace {

struct RefineData {
  sim::Scenario scenario;
  sim::SimulatedPair pair;
  InitOptions init_options;
  InitReport init[2];  // RANSAC (inliers + |e|^2) and MSAC (truncated quadratic on all rows)
};

const RefineData& TheRefineData() {
  static const RefineData data = [] {
    RefineData d;
    d.scenario.trajectory.frames = 3;
    d.pair = sim::SequenceSimulator(d.scenario).SimulatePair(1);  // 1000 rows, sigma 0.5 px, 30% outliers
    d.init_options.method = InitMethod::kRansac;
    d.init[0] = Initialise(d.pair.matches, d.scenario.rig, d.init_options);
    d.init_options.method = InitMethod::kMsac;
    d.init[1] = Initialise(d.pair.matches, d.scenario.rig, d.init_options);
    return d;
  }();
  return data;
}

void BM_Refine(benchmark::State& state, RefineStrategy strategy, int init_index, bool autodiff) {
  const RefineData& d = TheRefineData();
  RefineOptions o;
  o.strategy = strategy;
  o.autodiff = autodiff;
  RefineReport r;
  for (auto _ : state) r = Refine(d.pair.matches, d.scenario.rig, d.init[init_index], o);
  state.counters["rows"] = static_cast<double>(r.rows.size());
  state.counters["ceres_iterations"] = r.iterations;
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(r.curr_from_prev, d.pair.curr_from_prev);
  // Refined motions here are within 7 mm of the truth; a fast wrong one fails the CI smoke run.
  if (!(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the refined motion is > 20 mm off the truth");
}
BENCHMARK_CAPTURE(BM_Refine, motion_ransac, RefineStrategy::kMotion, 0, false)
    ->Name("refine/motion/ransac_inliers")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Refine, motion_msac, RefineStrategy::kMotion, 1, false)
    ->Name("refine/motion/msac_all_rows")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Refine, motion_msac_auto, RefineStrategy::kMotion, 1, true)
    ->Name("refine/motion/msac_all_rows_autodiff")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Refine, ba_ransac, RefineStrategy::kBundle, 0, false)
    ->Name("refine/ba/ransac_inliers")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Refine, ba_msac, RefineStrategy::kBundle, 1, false)
    ->Name("refine/ba/msac_all_rows")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Refine, ba_msac_auto, RefineStrategy::kBundle, 1, true)
    ->Name("refine/ba/msac_all_rows_autodiff")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Refine, ba_noise, RefineStrategy::kBundleNoise, 1, false)
    ->Name("refine/ba_noise/msac_inliers")
    ->Unit(benchmark::kMillisecond);

// The whole pipeline for one pair: MSAC (1000 iterations) + refinement.
void BM_Pipeline(benchmark::State& state, RefineStrategy strategy) {
  const RefineData& d = TheRefineData();
  VoConfig config;
  config.refine.strategy = strategy;
  for (auto _ : state) benchmark::DoNotOptimize(EstimatePair(d.pair.matches, d.scenario.rig, config, 1));
}
BENCHMARK_CAPTURE(BM_Pipeline, motion, RefineStrategy::kMotion)
    ->Name("pipeline/msac+motion")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Pipeline, ba, RefineStrategy::kBundle)
    ->Name("pipeline/msac+ba")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Pipeline, ba_noise, RefineStrategy::kBundleNoise)
    ->Name("pipeline/msac+ba_noise")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace noisevo
