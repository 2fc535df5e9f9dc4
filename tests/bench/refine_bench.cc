// Speed of each refinement strategy at 1000 putative correspondences (the paper's timing figure): the
// dedicated Gauss-Newton core against Ceres (analytic and automatic Jacobians), and of the whole pipeline per
// pair (initialisation + refinement), single-threaded.
#include <benchmark/benchmark.h>

#include <map>

#include "estimators/refine/pair_lm.h"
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
    d.init_options.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
    d.init_options.adaptive = false;                           // and its 1000 hypotheses
    d.init_options.method = InitMethod::kRansac;
    d.init[0] = Initialise(d.pair.matches, d.scenario.rig, d.init_options);
    d.init_options.method = InitMethod::kMsac;
    d.init[1] = Initialise(d.pair.matches, d.scenario.rig, d.init_options);
    return d;
  }();
  return data;
}

// One refinement of the benchmark pair. `paper`: the initialiser's inliers kept (one solve: the solver's own
// cost); otherwise the default two-view re-classification (a solve per round that changes the inliers).
void BM_Refine(benchmark::State& state, RefineStrategy strategy, int init_index, SolverBackend backend,
               bool autodiff, bool paper) {
  const RefineData& d = TheRefineData();
  RefineOptions o;
  o.strategy = strategy;
  o.backend = backend;
  o.autodiff = autodiff;
  if (paper) o.classification = Classification::kPaper;
  RefineReport r;
  for (auto _ : state) r = Refine(d.pair.matches, d.scenario.rig, d.init[init_index], o);
  state.counters["rows"] = static_cast<double>(r.rows.size());
  state.counters["iterations"] = r.iterations;
  state.counters["rounds"] = 1 + r.reclassifications;
  if (strategy == RefineStrategy::kBundleNoise) state.counters["em_iterations"] = r.em_iterations;
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(r.curr_from_prev, d.pair.curr_from_prev);
  // Refined motions here are within 7 mm of the truth; a fast wrong one fails the CI smoke run.
  if (!r.success) state.SkipWithError(("refinement failed: " + r.failure).c_str());
  if (!(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the refined motion is > 20 mm off the truth");
}

constexpr SolverBackend kGn = SolverBackend::kLevenbergMarquardt;
constexpr SolverBackend kCeres = SolverBackend::kCeres;

#define NOISEVO_REFINE_BENCH(name, strategy, init, backend, autodiff, paper)   \
  BENCHMARK_CAPTURE(BM_Refine, name, strategy, init, backend, autodiff, paper) \
      ->Name("refine/" #name)                                                  \
      ->Unit(benchmark::kMillisecond)

// The solver alone (one solve, the paper's classification), both back ends.
NOISEVO_REFINE_BENCH(motion / ransac_inliers / gauss_newton, RefineStrategy::kMotion, 0, kGn, false, true);
NOISEVO_REFINE_BENCH(motion / ransac_inliers / ceres, RefineStrategy::kMotion, 0, kCeres, false, true);
NOISEVO_REFINE_BENCH(motion / msac_all_rows / gauss_newton, RefineStrategy::kMotion, 1, kGn, false, true);
NOISEVO_REFINE_BENCH(motion / msac_all_rows / ceres, RefineStrategy::kMotion, 1, kCeres, false, true);
NOISEVO_REFINE_BENCH(motion / msac_all_rows / ceres_autodiff, RefineStrategy::kMotion, 1, kCeres, true, true);
NOISEVO_REFINE_BENCH(ba / ransac_inliers / gauss_newton, RefineStrategy::kBundle, 0, kGn, false, true);
NOISEVO_REFINE_BENCH(ba / ransac_inliers / ceres, RefineStrategy::kBundle, 0, kCeres, false, true);
NOISEVO_REFINE_BENCH(ba / msac_all_rows / gauss_newton, RefineStrategy::kBundle, 1, kGn, false, true);
NOISEVO_REFINE_BENCH(ba / msac_all_rows / ceres, RefineStrategy::kBundle, 1, kCeres, false, true);
NOISEVO_REFINE_BENCH(ba / msac_all_rows / ceres_autodiff, RefineStrategy::kBundle, 1, kCeres, true, true);
NOISEVO_REFINE_BENCH(ba_noise / msac_inliers / gauss_newton, RefineStrategy::kBundleNoise, 1, kGn, false,
                     true);
NOISEVO_REFINE_BENCH(ba_noise / msac_inliers / ceres, RefineStrategy::kBundleNoise, 1, kCeres, false, true);
// The default: two-view re-classification after the solve.
NOISEVO_REFINE_BENCH(motion / ransac_inliers / two_view, RefineStrategy::kMotion, 0, kGn, false, false);
NOISEVO_REFINE_BENCH(ba / ransac_inliers / two_view, RefineStrategy::kBundle, 0, kGn, false, false);

// The dedicated core alone on the benchmark pair's rows (MSAC's truncated quadratic on all 1000 rows, from
// MSAC's motion): what Refine adds around it (row preparation and selection, the covariance) is left out.
void BM_CoreMotion(benchmark::State& state, bool bundle) {
  const RefineData& d = TheRefineData();
  const PreparedMatches m = PrepareMatches(d.pair.matches, d.scenario.rig, false);
  std::vector<RefineRow> rows;
  for (int j = 0; j < m.size(); ++j)
    rows.push_back(RefineRow{m.row[j], d.pair.matches[m.row[j]].prev, d.pair.matches[m.row[j]].curr,
                             m.point_prev[j], 1.0});
  const RobustLoss loss = RobustLoss::TruncatedQuadratic(2.0);
  SolverSummary summary;
  Rigid3 motion;
  BundleWorkspace workspace;
  std::vector<Eigen::Vector3d> points;
  for (auto _ : state) {
    motion = d.init[1].curr_from_prev;
    points.clear();
    summary = bundle ? SolveBundleLevenbergMarquardt(rows, d.scenario.rig, Eigen::Matrix3d::Identity(), loss, false,
                                              SolverSettings{}, &motion, &points, &workspace)
                     : SolveMotionLevenbergMarquardt(rows, d.scenario.rig, Eigen::Matrix3d::Identity(), loss,
                                              SolverSettings{}, &motion);
  }
  state.counters["iterations"] = summary.iterations;
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(motion, d.pair.curr_from_prev);
  if (!summary.usable || !(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the core's motion is unusable or > 20 mm off the truth");
}
BENCHMARK_CAPTURE(BM_CoreMotion, motion, false)
    ->Name("core/motion/msac_all_rows")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CoreMotion, ba, true)->Name("core/ba/msac_all_rows")->Unit(benchmark::kMillisecond);

// Cost against size: N = 250, 1000, 4000 putative rows (sigma 0.5 px, 30% outliers), MSAC's fitted model on
// every row, one solve; the dedicated core and Ceres. Should be linear in N.
const RefineData& SizedRefineData(int rows) {
  static std::map<int, RefineData> cache;
  auto it = cache.find(rows);
  if (it != cache.end()) return it->second;
  RefineData& d = cache[rows];
  d.scenario.trajectory.frames = 3;
  d.scenario.scene.points_per_pair = rows;
  d.pair = sim::SequenceSimulator(d.scenario).SimulatePair(1);
  d.init_options.adaptive = false;
  d.init_options.method = InitMethod::kMsac;
  d.init[1] = Initialise(d.pair.matches, d.scenario.rig, d.init_options);
  return d;
}

// The mean iteration count of one solve over 8 pairs of `rows` rows (frames 1-8): one pair's count is set by
// its start, so only a mean says whether the count grows with N.
double MeanIterations(int rows, const RefineOptions& o) {
  sim::Scenario scenario;
  scenario.trajectory.frames = 9;
  scenario.scene.points_per_pair = rows;
  const sim::SequenceSimulator simulator(scenario);
  InitOptions io;
  io.adaptive = false;
  double sum = 0.0;
  for (int frame = 1; frame <= 8; ++frame) {
    const sim::SimulatedPair pair = simulator.SimulatePair(frame);
    sum += Refine(pair.matches, scenario.rig, Initialise(pair.matches, scenario.rig, io), o).iterations;
  }
  return sum / 8.0;
}

void BM_RefineSize(benchmark::State& state, RefineStrategy strategy, SolverBackend backend) {
  const RefineData& d = SizedRefineData(static_cast<int>(state.range(0)));
  RefineOptions o;
  o.strategy = strategy;
  o.backend = backend;
  o.classification = Classification::kPaper;
  RefineReport r;
  for (auto _ : state) r = Refine(d.pair.matches, d.scenario.rig, d.init[1], o);
  state.counters["iterations"] = r.iterations;
  state.counters["mean_iterations_8_pairs"] = MeanIterations(static_cast<int>(state.range(0)), o);
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(r.curr_from_prev, d.pair.curr_from_prev);
  // Time per row per solver iteration: flat in N when the solve is linear in its rows. (The total is not: the
  // pairs of each size need different iteration counts to reach the 1e-12 tolerance, Ceres alike.)
  state.counters["time_per_row_iteration"] =
      benchmark::Counter(static_cast<double>(r.rows.size()) * r.iterations,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  if (!r.success) state.SkipWithError(("refinement failed: " + r.failure).c_str());
  if (!(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the refined motion is > 20 mm off the truth");
}
BENCHMARK_CAPTURE(BM_RefineSize, motion_gn, RefineStrategy::kMotion, kGn)
    ->Name("refine_size/motion/gauss_newton")
    ->Arg(250)
    ->Arg(1000)
    ->Arg(4000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefineSize, motion_ceres, RefineStrategy::kMotion, kCeres)
    ->Name("refine_size/motion/ceres")
    ->Arg(250)
    ->Arg(1000)
    ->Arg(4000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefineSize, ba_gn, RefineStrategy::kBundle, kGn)
    ->Name("refine_size/ba/gauss_newton")
    ->Arg(250)
    ->Arg(1000)
    ->Arg(4000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RefineSize, ba_ceres, RefineStrategy::kBundle, kCeres)
    ->Name("refine_size/ba/ceres")
    ->Arg(250)
    ->Arg(1000)
    ->Arg(4000)
    ->Unit(benchmark::kMillisecond);

// The whole pipeline for one pair: MSAC (1000 fixed hypotheses, the paper's isotropic model) + refinement.
void BM_Pipeline(benchmark::State& state, RefineStrategy strategy) {
  const RefineData& d = TheRefineData();
  VoConfig config;
  config.init.residual_noise = ResidualNoise::kIsotropic;  // unless named
  config.init.adaptive = false;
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

// The pipeline a user gets: VoConfig{} untouched (MSAC, the propagated residual noise, the adaptive stop at
// 0.999, motion-only refinement with the two-view classification), on the benchmark pair without a prior.
void BM_PipelineDefault(benchmark::State& state, RefineStrategy strategy) {
  const RefineData& d = TheRefineData();
  VoConfig config;
  config.refine.strategy = strategy;
  PairEstimate e;
  for (auto _ : state) e = EstimatePair(d.pair.matches, d.scenario.rig, config, 1);
  state.counters["iterations"] = e.init.iterations;
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(e.curr_from_prev, d.pair.curr_from_prev);
  if (!e.success || !(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the pipeline failed or is > 20 mm off");
}
BENCHMARK_CAPTURE(BM_PipelineDefault, motion, RefineStrategy::kMotion)
    ->Name("pipeline/default")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineDefault, ba, RefineStrategy::kBundle)
    ->Name("pipeline/default+ba")
    ->Unit(benchmark::kMillisecond);

// Adaptive MSAC (confidence 0.99999) + motion-only refinement, one timed EstimatePair per iteration, and the
// estimate's counters; the config's other options are the caller's.
void TimePipeline(benchmark::State& state, VoConfig config, const sim::SimulatedPair& pair,
                  const StereoRig& rig, int frame, const Rigid3* prior, double confidence = 0.99999) {
  config.init.method = InitMethod::kMsac;
  config.init.adaptive = true;
  config.init.confidence = confidence;
  config.refine.strategy = RefineStrategy::kMotion;
  PairEstimate e;
  for (auto _ : state) e = EstimatePair(pair.matches, rig, config, frame, 0, prior);
  state.counters["iterations"] = e.init.iterations;
  state.counters["inliers"] = static_cast<double>(e.refine.inliers.size());
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(e.curr_from_prev, pair.curr_from_prev);
  state.counters["rot_err_deg"] = RotationDistance(e.curr_from_prev, pair.curr_from_prev) * 180.0 / M_PI;
  if (!e.success || !(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the pipeline failed or is > 20 mm off");
}

// The pipeline issue 12 sets against OpenCV's solvePnPRansac P3P (robust_bench.cc: the same pair, T = 2 px,
// confidence 0.99999), under the default two-view classification and the paper's (the initialiser's inliers
// kept).
void BM_PipelineAdaptive(benchmark::State& state, bool paper, bool sprt = false) {
  const RefineData& d = TheRefineData();
  VoConfig config;
  config.init.residual_noise = ResidualNoise::kIsotropic;  // unless named
  config.init.sprt = sprt;
  if (paper) config.refine.classification = Classification::kPaper;
  TimePipeline(state, config, d.pair, d.scenario.rig, 1, nullptr);
}
BENCHMARK_CAPTURE(BM_PipelineAdaptive, two_view, false)
    ->Name("pipeline/adaptive_msac+motion")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptive, paper, true)
    ->Name("pipeline/adaptive_msac+motion/paper")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptive, sprt, false, true)
    ->Name("pipeline/adaptive_msac+motion/sprt")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptive, paper_sprt, true, true)
    ->Name("pipeline/adaptive_msac+motion/paper+sprt")
    ->Unit(benchmark::kMillisecond);

// The same pipeline with local optimisation and the residual's propagated noise model, as `vo` runs it: the
// pair is frame 1 -> 2 and the prior the previous pair's true motion (the VO's constant velocity would be its
// estimate). Beside it the isotropic LO pipeline on the same pair.
void BM_PipelineAdaptiveLo(benchmark::State& state, bool propagated, bool lo = true, double confidence = 0.99999) {
  static const auto data = [] {
    sim::Scenario s;
    s.trajectory.frames = 3;
    const sim::SequenceSimulator simulator(s);
    return std::make_tuple(s, simulator.SimulatePair(1).curr_from_prev, simulator.SimulatePair(2));
  }();
  const auto& [scenario, prior, pair] = data;
  VoConfig config;
  config.init.residual_noise = ResidualNoise::kIsotropic;  // unless named
  config.init.local_optimisation = lo;
  if (propagated) config.init.residual_noise = ResidualNoise::kPropagated;
  TimePipeline(state, config, pair, scenario.rig, 2, &prior, confidence);
}
BENCHMARK_CAPTURE(BM_PipelineAdaptiveLo, isotropic, false)
    ->Name("pipeline/adaptive_lo_msac+motion")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptiveLo, propagated, true)
    ->Name("pipeline/adaptive_lo_msac+motion/propagated")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptiveLo, propagated_no_lo, true, false)
    ->Name("pipeline/adaptive_msac+motion/propagated_prior")
    ->Unit(benchmark::kMillisecond);
// At issue 25's confidence, beside opencv/solvePnPRansac_P3P/pair2@0.999 (robust_bench.cc).
BENCHMARK_CAPTURE(BM_PipelineAdaptiveLo, propagated_no_lo_p999, true, false, 0.999)
    ->Name("pipeline/adaptive_msac+motion/propagated_prior@0.999")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptiveLo, isotropic_no_lo_p999, false, false, 0.999)
    ->Name("pipeline/adaptive_msac+motion/pair2@0.999")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PipelineAdaptiveLo, isotropic_no_lo, false, false)
    ->Name("pipeline/adaptive_msac+motion/pair2")
    ->Unit(benchmark::kMillisecond);

// The sliding window (vo --refine window, K = 5) after one new frame, with ~300 inlier tracks a frame (430
// putative rows a pair at 30% outliers, tracks on): SlidingWindow::Add for pair 8, the window of frames 3..7
// built from the same pairs' two-view BA each time (untimed). Includes the re-classification rounds. The
// dedicated core against the Ceres reference on the same window.
struct WindowBenchData {
  sim::Scenario scenario;
  std::vector<std::vector<StereoMatch>> matches;
  std::vector<PairEstimate> pairs;  // pairs[k - 1]: pair k's two-view BA
  std::vector<Rigid3> truth;
};

const WindowBenchData& TheWindowBenchData() {
  static const WindowBenchData data = [] {
    WindowBenchData d;
    d.scenario.trajectory.frames = 9;
    d.scenario.scene.points_per_pair = 430;
    d.scenario.tracks.enabled = true;
    const sim::SequenceSimulator simulator(d.scenario);
    VoConfig config;
    config.init.residual_noise = ResidualNoise::kIsotropic;  // unless named
    config.init.adaptive = false;
    config.refine.strategy = RefineStrategy::kBundle;
    d.matches.resize(simulator.num_frames());
    for (int k = 1; k < simulator.num_frames(); ++k) {
      d.matches[k] = simulator.SimulatePair(k).matches;
      d.pairs.push_back(EstimatePair(d.matches[k], d.scenario.rig, config, k));
    }
    d.truth = simulator.world_from_cam();
    return d;
  }();
  return data;
}

void BM_WindowAdd(benchmark::State& state, SolverBackend backend) {
  const WindowBenchData& d = TheWindowBenchData();
  RefineOptions o;
  o.strategy = RefineStrategy::kWindow;
  o.window_frames = 5;
  o.backend = backend;
  const int last = static_cast<int>(d.pairs.size());
  WindowReport report;
  std::vector<Rigid3> poses;
  for (auto _ : state) {
    state.PauseTiming();
    SlidingWindow window(d.scenario.rig, o);
    poses.assign(1, Rigid3::Identity());
    for (int k = 1; k < last; ++k) {
      poses.push_back(poses.back() * d.pairs[k - 1].curr_from_prev.Inverse());
      window.Add(k, d.matches[k], d.pairs[k - 1].refine, d.pairs[k - 1].success, &poses);
    }
    poses.push_back(poses.back() * d.pairs[last - 1].curr_from_prev.Inverse());
    state.ResumeTiming();
    report = window.Add(last, d.matches[last], d.pairs[last - 1].refine, d.pairs[last - 1].success, &poses);
  }
  state.counters["frames"] = report.frames;
  state.counters["points"] = report.points;
  state.counters["observations"] = report.observations;
  state.counters["inliers_per_frame"] = static_cast<double>(report.inliers) / report.frames;
  state.counters["iterations"] = report.iterations;
  state.counters["rounds"] = 1 + report.reclassifications;
  const Rigid3 motion = poses[last].Inverse() * poses[last - 1];
  state.counters["trans_err_mm"] =
      1e3 * TranslationDistance(motion, d.truth[last].Inverse() * d.truth[last - 1]);
  if (!report.solved) state.SkipWithError(("the window failed: " + report.failure).c_str());
  if (!(state.counters["trans_err_mm"] < 20.0))
    state.SkipWithError("the window's newest motion is > 20 mm off");
}
BENCHMARK_CAPTURE(BM_WindowAdd, gauss_newton, kGn)
    ->Name("window/add/gauss_newton")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WindowAdd, ceres, kCeres)->Name("window/add/ceres")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace noisevo
