// Speed of the minimal solvers, of one hypothesis (solve + residuals + score) per scorer, of whole
// 1000-iteration initialisations, and of OpenCV's solvePnPRansac on the same data (accuracy reported beside
// time as counters). Data: one KITTI-like simulated pair, N = 1000 putative correspondences, sigma = 0.5 px,
// 30% uniform outliers.
#include <benchmark/benchmark.h>

#include <Eigen/Core>  // before OpenCV's Eigen bridge, which requires it
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/core/utility.hpp>
#ifdef NOISEVO_HAVE_OPENGV
#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>
#include <opengv/sac/Ransac.hpp>
#include <opengv/sac_problems/absolute_pose/AbsolutePoseSacProblem.hpp>
#endif

#include "estimators/robust/hypothesise_and_test.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/magsac.h"
#include "estimators/robust/sampler.h"
#include "sim/simulator.h"

namespace noisevo {
namespace {

struct Data {
  sim::Scenario scenario;
  sim::SimulatedPair pair;
  PreparedMatches prepared;
  PreparedMatches whitened;  // the same rows with the propagated residual noise at the true motion
  SampleSequence samples{1, 4, 4, 1};  // the 1000 samples every per-hypothesis benchmark cycles through
};

const Data& TheData() {
  static const Data data = [] {
    Data d;
    d.scenario.trajectory.frames = 3;
    d.scenario.noise.sigma_px = 0.5;
    d.scenario.outliers.rate = 0.3;
    d.pair = sim::SequenceSimulator(d.scenario).SimulatePair(1);
    d.prepared = PrepareMatches(d.pair.matches, d.scenario.rig, false);
    d.whitened = d.prepared;
    SetPropagatedWhitening(&d.whitened, d.pair.curr_from_prev);
    d.samples = SampleSequence(7, d.prepared.size(), 4, 1000);
    return d;
  }();
  return data;
}

void ReportAccuracy(benchmark::State& state, const Rigid3& estimate) {
  const Data& d = TheData();
  state.counters["rot_err_deg"] = RotationDistance(estimate, d.pair.curr_from_prev) * 180 / M_PI;
  state.counters["trans_err_m"] = TranslationDistance(estimate, d.pair.curr_from_prev);
  // A fast wrong answer is no result: the smoke run in CI (tests/bench/check_bench.py) fails on this error.
  // Every method here is within 3 cm and 0.1 deg of the truth on this pair.
  if (!(state.counters["trans_err_m"] < 0.1 && state.counters["rot_err_deg"] < 1.0))
    state.SkipWithError("the estimate is off the truth (> 0.1 m or > 1 deg)");
}

template <typename Solver>
void BM_MinimalSolve(benchmark::State& state) {
  const Data& d = TheData();
  int it = 0, solved = 0;
  for (auto _ : state) {
    Rigid3 out;
    solved += Solver::Solve(d.prepared, d.samples.sample(it++ % 1000), &out);
    benchmark::DoNotOptimize(out);
  }
  state.counters["solved"] = benchmark::Counter(solved, benchmark::Counter::kAvgIterations);
}
BENCHMARK_TEMPLATE(BM_MinimalSolve, GaoP3PSolver)->Name("solve/gao_p3p+4th");
BENCHMARK_TEMPLATE(BM_MinimalSolve, LambdaTwistSolver)->Name("solve/lambda_twist+4th");
BENCHMARK_TEMPLATE(BM_MinimalSolve, Stereo3DSolver)->Name("solve/stereo3d");

// The scoring loop alone: residuals of 1000 rows and the MSAC sum.
void BM_ResidualsAndMsacScore(benchmark::State& state) {
  const Data& d = TheData();
  ResidualBuffers b(d.prepared.size());
  MsacScorer scorer(2.0);
  for (auto _ : state) {
    Residuals<MsacScorer>(d.prepared, d.pair.curr_from_prev, &b);
    benchmark::DoNotOptimize(scorer.Score(b.View(d.prepared)));
  }
  state.SetItemsProcessed(state.iterations() * d.prepared.size());
}
BENCHMARK(BM_ResidualsAndMsacScore)->Name("score_loop/msac_1000");

// One hypothesis as the loop runs it: solve (Gao + 4th point) + residuals + score, keeping the best (so
// AC-RANSAC's bounds are those of a run in progress). Cycles through the 1000 samples of the sequence.
template <typename Scorer>
void BM_Hypothesis(benchmark::State& state, Scorer scorer, bool propagated = false) {
  const Data& d = TheData();
  const PreparedMatches& m = propagated ? d.whitened : d.prepared;
  ResidualBuffers b(m.size());
  const ResidualView view = b.View(m);
  typename Scorer::Support best;
  int it = 0;
  for (auto _ : state) {
    Rigid3 h;
    if (GaoP3PSolver::Solve(m, d.samples.sample(it++ % 1000), &h)) {
      Residuals<Scorer>(m, h, &b);
      const auto support = scorer.Score(view);
      if (Scorer::IsLeftBetter(support, best)) {
        best = support;
        scorer.OnNewBest(support);
      }
    }
  }
  state.SetItemsProcessed(state.iterations() * d.prepared.size());
}

double Nu() { return OutlierVolume(TheData().scenario.rig, 1.0); }
void BM_HypothesisRansac(benchmark::State& s) { BM_Hypothesis(s, RansacScorer(2.0)); }
void BM_HypothesisMsac(benchmark::State& s) { BM_Hypothesis(s, MsacScorer(2.0)); }
void BM_HypothesisMlesac(benchmark::State& s) {
  BM_Hypothesis(s, MlesacScorer(Eigen::Matrix3d::Identity(), Nu(), 20, TheData().prepared.size()));
}
void BM_HypothesisAmlesac(benchmark::State& s) {
  BM_Hypothesis(s, AmlesacScorer(Eigen::Matrix3d::Identity(), Nu(), 10, 0.05, TheData().prepared.size()));
}
void BM_HypothesisAcRansac(benchmark::State& s) {
  BM_Hypothesis(s, AcRansacScorer(TheData().prepared.size(), 4, 4 * M_PI / (3 * Nu()), kInf));
}
void BM_HypothesisMagsac(benchmark::State& s) { BM_Hypothesis(s, MagsacPlusPlusScorer(8.0)); }
BENCHMARK(BM_HypothesisRansac)->Name("hypothesis/ransac");
BENCHMARK(BM_HypothesisMagsac)->Name("hypothesis/magsacpp");
BENCHMARK(BM_HypothesisMsac)->Name("hypothesis/msac");
// The residual's propagated noise model (robust/residual_noise.h): each row whitened, W e before squaring.
void BM_HypothesisMsacPropagated(benchmark::State& s) { BM_Hypothesis(s, MsacScorer(2.0), true); }
BENCHMARK(BM_HypothesisMsacPropagated)->Name("hypothesis/msac_propagated");
// Whitening every row at a motion (once per pair, and once more at the best hypothesis).
void BM_SetPropagatedWhitening(benchmark::State& state) {
  PreparedMatches m = TheData().prepared;
  for (auto _ : state) {
    SetPropagatedWhitening(&m, TheData().pair.curr_from_prev);
    benchmark::DoNotOptimize(m.w00.data());
  }
  state.SetItemsProcessed(state.iterations() * m.size());
}
BENCHMARK(BM_SetPropagatedWhitening)->Name("whitening/propagated_1000");
BENCHMARK(BM_HypothesisMlesac)->Name("hypothesis/mlesac");
BENCHMARK(BM_HypothesisAmlesac)->Name("hypothesis/amlesac");
BENCHMARK(BM_HypothesisAcRansac)->Name("hypothesis/acransac");

// A whole initialisation: 1000 iterations (ERODE: its whole optimisation), single-threaded.
void BM_Initialise(benchmark::State& state, InitMethod method) {
  const Data& d = TheData();
  InitOptions o;
  o.residual_noise = ResidualNoise::kIsotropic;  // the paper's model unless named
  o.adaptive = false;                            // and its 1000 hypotheses
  o.method = method;
  InitReport r;
  for (auto _ : state) r = Initialise(d.prepared, d.prepared.size(), o);
  ReportAccuracy(state, r.curr_from_prev);
  state.counters["inliers"] = static_cast<double>(r.inliers.size());
  state.counters["iterations"] = r.iterations;
}

// The same with adaptive termination at OpenCV's confidence, for the side-by-side with solvePnPRansac.
void BM_InitialiseAdaptive(benchmark::State& state, InitMethod method) {
  const Data& d = TheData();
  InitOptions o;
  o.residual_noise = ResidualNoise::kIsotropic;  // the paper's model unless named
  o.method = method;
  o.adaptive = true;
  o.confidence = 0.99999;
  InitReport r;
  for (auto _ : state) r = Initialise(d.prepared, d.prepared.size(), o);
  ReportAccuracy(state, r.curr_from_prev);
  state.counters["inliers"] = static_cast<double>(r.inliers.size());
  state.counters["iterations"] = r.iterations;
}
BENCHMARK_CAPTURE(BM_InitialiseAdaptive, ransac, InitMethod::kRansac)
    ->Name("initialise_adaptive/ransac")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseAdaptive, msac, InitMethod::kMsac)
    ->Name("initialise_adaptive/msac")
    ->Unit(benchmark::kMillisecond);
// MSAC's whole 1000-hypothesis loop with the rows whitened (the fused, early-exiting scoring of the real loop),
// against initialise/msac: the prior is the truth, so the rows carry their real propagated covariance.
void BM_InitialisePropagated(benchmark::State& state) {
  const Data& d = TheData();
  InitOptions o;
  o.residual_noise = ResidualNoise::kPropagated;
  o.adaptive = false;  // 1000 hypotheses, as initialise/msac
  o.motion_prior = d.pair.curr_from_prev;
  InitReport r;
  for (auto _ : state) r = Initialise(d.prepared, d.prepared.size(), o);
  ReportAccuracy(state, r.curr_from_prev);
  state.counters["inliers"] = static_cast<double>(r.inliers.size());
}
BENCHMARK(BM_InitialisePropagated)->Name("initialise/msac_propagated")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, ransac, InitMethod::kRansac)
    ->Name("initialise/ransac")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, msac, InitMethod::kMsac)
    ->Name("initialise/msac")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, mlesac, InitMethod::kMlesac)
    ->Name("initialise/mlesac")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, amlesac, InitMethod::kAmlesac)
    ->Name("initialise/amlesac")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, acransac, InitMethod::kAcRansac)
    ->Name("initialise/acransac")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, erode, InitMethod::kErode)
    ->Name("initialise/erode")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Initialise, magsacpp, InitMethod::kMagsacPlusPlus)
    ->Name("initialise/magsacpp")
    ->Unit(benchmark::kMillisecond);

// Beyond the paper, on pairs of their own: `rate` outliers, the scenario's descriptor-distance model on
// (scenarios.md, match_distance), 20 KITTI-like pairs per run; time per pair, mean errors over the 20.
struct PairSet {
  sim::Scenario scenario;
  std::vector<sim::SimulatedPair> pairs;
  std::vector<PreparedMatches> prepared;
};
const PairSet& Pairs(double rate, double sigma) {
  static std::map<std::pair<double, double>, PairSet> cache;
  auto it = cache.find({rate, sigma});
  if (it != cache.end()) return it->second;
  PairSet p;
  p.scenario.trajectory.frames = 21;
  p.scenario.noise.sigma_px = sigma;
  p.scenario.outliers.rate = rate;
  p.scenario.match_distance.enabled = true;
  const sim::SequenceSimulator simulator(p.scenario);
  for (int k = 1; k <= 20; ++k) {
    p.pairs.push_back(simulator.SimulatePair(k));
    p.prepared.push_back(PrepareMatches(p.pairs.back().matches, p.scenario.rig, false));
  }
  return cache.emplace(std::make_pair(rate, sigma), std::move(p)).first->second;
}
void BM_InitialiseOnPairs(benchmark::State& state, InitOptions o, double rate, double sigma) {
  const PairSet& p = Pairs(rate, sigma);
  std::vector<InitReport> reports(p.pairs.size());
  for (auto _ : state)
    for (size_t i = 0; i < p.pairs.size(); ++i) {
      o.seed = i + 1;
      reports[i] = Initialise(p.prepared[i], p.prepared[i].size(), o);
    }
  double rot = 0, trans = 0, iterations = 0;
  for (size_t i = 0; i < p.pairs.size(); ++i) {
    rot += RotationDistance(reports[i].curr_from_prev, p.pairs[i].curr_from_prev) * 180 / M_PI / p.pairs.size();
    trans += TranslationDistance(reports[i].curr_from_prev, p.pairs[i].curr_from_prev) / p.pairs.size();
    iterations += static_cast<double>(reports[i].iterations) / p.pairs.size();
  }
  state.counters["rot_err_deg"] = rot;
  state.counters["trans_err_m"] = trans;
  state.counters["iterations"] = iterations;
  state.counters["pairs"] = static_cast<double>(p.pairs.size());  // the time is for all of them
}
InitOptions Adaptive(InitMethod method, Sampling sampling, bool sprt, bool lo = false) {
  InitOptions o;
  o.residual_noise = ResidualNoise::kIsotropic;  // the paper's model unless named
  o.method = method;
  o.adaptive = true;
  o.sampling = sampling;
  o.sprt = sprt;
  o.local_optimisation = lo;
  return o;
}
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, msac50, Adaptive(InitMethod::kMsac, Sampling::kUniform, false), 0.5, 0.5)
    ->Name("beyond/msac_adaptive@50%")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, sprt50, Adaptive(InitMethod::kMsac, Sampling::kUniform, true), 0.5, 0.5)
    ->Name("beyond/msac_sprt_adaptive@50%")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, prosac50, Adaptive(InitMethod::kMsac, Sampling::kProsac, false), 0.5, 0.5)
    ->Name("beyond/msac_prosac_adaptive@50%")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, prosac_sprt50, Adaptive(InitMethod::kMsac, Sampling::kProsac, true), 0.5,
                  0.5)
    ->Name("beyond/msac_prosac_sprt_adaptive@50%")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, lo50, Adaptive(InitMethod::kMsac, Sampling::kUniform, false, true), 0.5,
                  0.5)
    ->Name("beyond/lo_msac_adaptive@50%")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, magsac1, Adaptive(InitMethod::kMagsacPlusPlus, Sampling::kUniform, false),
                  0.3, 1.0)
    ->Name("beyond/magsacpp_adaptive@sigma1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, msac1, Adaptive(InitMethod::kMsac, Sampling::kUniform, false), 0.3, 1.0)
    ->Name("beyond/msac_adaptive@sigma1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, acransac1, Adaptive(InitMethod::kAcRansac, Sampling::kUniform, false),
                  0.3, 1.0)
    ->Name("beyond/acransac_adaptive@sigma1")->Unit(benchmark::kMillisecond);

// OpenCV on the same rows: 3D points of frame k-1, left image points of frame k, T = 2 px (on its 2D
// left-image error; ours is on the d = 3 stereo error), at most 1000 iterations. OpenCV requires confidence <
// 1 and always stops adaptively, so both sides run at confidence 0.99999 (ours: initialise_adaptive/*).
// OpenCV does not report its iteration count, so it is measured: the same data re-run with a fixed count k
// (OpenCV's RANSAC draws from a fixed seed) gives the adaptive run's inliers from the iteration that found its
// best model on (`best_found_at`, the smallest such k, by bisection); the loop then runs on to its own update
// rule at the final inlier ratio, N_s = 4 (`rule_at_final_ratio`), so `iterations` = the larger of the two.
void BM_OpenCvSolvePnPRansac(benchmark::State& state, int flags) {
  const Data& d = TheData();
  const StereoRig& rig = d.scenario.rig;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < d.prepared.size(); ++i) {
    object.emplace_back(d.prepared.X[i], d.prepared.Y[i], d.prepared.Z[i]);
    image.emplace_back(d.prepared.ul[i], d.prepared.v[i]);
  }
  const cv::Matx33d K(rig.f, 0, rig.cx, 0, rig.f, rig.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  cv::setNumThreads(1);  // single-thread figures, as ours
  for (auto _ : state) {
    cv::setRNGSeed(1);
    cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, 1000, 2.0f, 0.99999, inliers,
                       flags);
  }
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  ReportAccuracy(state,
                 Rigid3(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2))));
  state.counters["inliers"] = static_cast<double>(inliers.size());
  const double w = static_cast<double>(inliers.size()) / d.prepared.size();
  const double rule = std::min(1000.0, std::round(std::log(1e-5) / std::log(1.0 - std::pow(w, 4))));
  int lo = 1, hi = 1000;
  while (lo < hi) {
    const int k = (lo + hi) / 2;
    std::vector<int> fixed;
    cv::Mat rv, tv;
    cv::setRNGSeed(1);
    cv::solvePnPRansac(object, image, K, cv::noArray(), rv, tv, false, k, 2.0f, 0.99999, fixed, flags);
    if (fixed == inliers)
      hi = k;
    else
      lo = k + 1;
  }
  state.counters["best_found_at"] = lo;
  state.counters["rule_at_final_ratio"] = rule;
  state.counters["iterations"] = std::max<double>(lo, rule);
}
// OpenCV's solvePnPRansac P3P on pair k of the same scenario at a given confidence: pair 2 is the one the
// propagated pipeline runs on with pair 1's motion as its prior (refine_bench.cc, pipeline/*propagated*), and
// 0.999 is issue 25's confidence. Timed as above (one thread, T = 2 px, at most 1000 iterations).
void BM_OpenCvP3POnPair(benchmark::State& state, int frame, double confidence) {
  static const auto pairs = [] {
    sim::Scenario s;
    s.trajectory.frames = 3;
    s.noise.sigma_px = 0.5;
    s.outliers.rate = 0.3;
    const sim::SequenceSimulator simulator(s);
    return std::make_pair(s, std::vector<sim::SimulatedPair>{simulator.SimulatePair(1), simulator.SimulatePair(2)});
  }();
  const StereoRig& rig = pairs.first.rig;
  const sim::SimulatedPair& pair = pairs.second[frame - 1];
  const PreparedMatches m = PrepareMatches(pair.matches, rig, false);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < m.size(); ++i) {
    object.emplace_back(m.X[i], m.Y[i], m.Z[i]);
    image.emplace_back(m.ul[i], m.v[i]);
  }
  const cv::Matx33d K(rig.f, 0, rig.cx, 0, rig.f, rig.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  cv::setNumThreads(1);
  for (auto _ : state) {
    cv::setRNGSeed(1);
    cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, 1000, 2.0f, confidence, inliers,
                       cv::SOLVEPNP_P3P);
  }
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  cv::cv2eigen(R, Re);
  const Rigid3 estimate(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  state.counters["inliers"] = static_cast<double>(inliers.size());
  state.counters["trans_err_mm"] = 1e3 * TranslationDistance(estimate, pair.curr_from_prev);
  state.counters["rot_err_deg"] = RotationDistance(estimate, pair.curr_from_prev) * 180 / M_PI;
  if (!(state.counters["trans_err_mm"] < 100.0)) state.SkipWithError("OpenCV's estimate is > 0.1 m off");
}
BENCHMARK_CAPTURE(BM_OpenCvP3POnPair, pair2, 2, 0.99999)
    ->Name("opencv/solvePnPRansac_P3P/pair2")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvP3POnPair, pair2_p999, 2, 0.999)
    ->Name("opencv/solvePnPRansac_P3P/pair2@0.999")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvSolvePnPRansac, p3p, cv::SOLVEPNP_P3P)
    ->Name("opencv/solvePnPRansac_P3P")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvSolvePnPRansac, magsac, cv::USAC_MAGSAC)
    ->Name("opencv/solvePnPRansac_USAC_MAGSAC")
    ->Unit(benchmark::kMillisecond);

// MAGSAC++ beside OpenCV's USAC_MAGSAC on the same 20 pairs (30% outliers, sigma 0.5 / 1 / 2 px), both
// adaptive at confidence 0.99999 with at most 1000 samples, single thread. OpenCV's error is the 2D left-image
// reprojection error and its threshold argument is the largest threshold it considers; it runs at 2 px (the
// value the other OpenCV rows use) and at 8 px (our sigma_max). Ours: --init magsacpp, sigma_max 8 px.
void BM_OpenCvMagsacOnPairs(benchmark::State& state, double sigma, double threshold) {
  const PairSet& p = Pairs(0.3, sigma);
  const StereoRig& rig = p.scenario.rig;
  const cv::Matx33d K(rig.f, 0, rig.cx, 0, rig.f, rig.cy, 0, 0, 1);
  std::vector<std::vector<cv::Point3d>> objects(p.pairs.size());
  std::vector<std::vector<cv::Point2d>> images(p.pairs.size());
  for (size_t k = 0; k < p.pairs.size(); ++k)
    for (int i = 0; i < p.prepared[k].size(); ++i) {
      objects[k].emplace_back(p.prepared[k].X[i], p.prepared[k].Y[i], p.prepared[k].Z[i]);
      images[k].emplace_back(p.prepared[k].ul[i], p.prepared[k].v[i]);
    }
  std::vector<Rigid3> estimates(p.pairs.size());
  cv::setNumThreads(1);
  for (auto _ : state)
    for (size_t k = 0; k < p.pairs.size(); ++k) {
      cv::setRNGSeed(static_cast<int>(k + 1));
      cv::Mat rvec, tvec, R;
      std::vector<int> inliers;
      cv::solvePnPRansac(objects[k], images[k], K, cv::noArray(), rvec, tvec, false, 1000,
                         static_cast<float>(threshold), 0.99999, inliers, cv::USAC_MAGSAC);
      cv::Rodrigues(rvec, R);
      Eigen::Matrix3d Re;
      cv::cv2eigen(R, Re);
      estimates[k] = Rigid3(Re, Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
    }
  double rot = 0, trans = 0;
  for (size_t k = 0; k < p.pairs.size(); ++k) {
    rot += RotationDistance(estimates[k], p.pairs[k].curr_from_prev) * 180 / M_PI / p.pairs.size();
    trans += TranslationDistance(estimates[k], p.pairs[k].curr_from_prev) / p.pairs.size();
  }
  state.counters["rot_err_deg"] = rot;
  state.counters["trans_err_m"] = trans;
  state.counters["pairs"] = static_cast<double>(p.pairs.size());
}
InitOptions MagsacAdaptive() {
  InitOptions o = Adaptive(InitMethod::kMagsacPlusPlus, Sampling::kUniform, false);
  o.confidence = 0.99999;
  return o;
}
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, m05, MagsacAdaptive(), 0.3, 0.5)
    ->Name("magsac/noisevo_magsacpp@sigma0.5")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvMagsacOnPairs, o05a, 0.5, 2.0)
    ->Name("magsac/opencv_usac_magsac(T=2)@sigma0.5")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvMagsacOnPairs, o05b, 0.5, 8.0)
    ->Name("magsac/opencv_usac_magsac(T=8)@sigma0.5")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, m1, MagsacAdaptive(), 0.3, 1.0)
    ->Name("magsac/noisevo_magsacpp@sigma1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvMagsacOnPairs, o1a, 1.0, 2.0)
    ->Name("magsac/opencv_usac_magsac(T=2)@sigma1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvMagsacOnPairs, o1b, 1.0, 8.0)
    ->Name("magsac/opencv_usac_magsac(T=8)@sigma1")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_InitialiseOnPairs, m2, MagsacAdaptive(), 0.3, 2.0)
    ->Name("magsac/noisevo_magsacpp@sigma2")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvMagsacOnPairs, o2a, 2.0, 2.0)
    ->Name("magsac/opencv_usac_magsac(T=2)@sigma2")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvMagsacOnPairs, o2b, 2.0, 8.0)
    ->Name("magsac/opencv_usac_magsac(T=8)@sigma2")->Unit(benchmark::kMillisecond);

#ifdef NOISEVO_HAVE_OPENGV
// OpenGV on the same rows: the unit bearings of frame k's left image and the points triangulated in frame k-1;
// its absolute-pose RANSAC (Kneip's or Gao's P3P), threshold T = 2 px as OpenGV's 1 - cos(atan(T / f)), at
// most 1000 iterations at confidence 0.99999, seeded (randomSeed = false: the same samples every run); then,
// with `refine`, its non-linear refinement of the inliers (optimize_nonlinear, Levenberg-Marquardt on the
// bearing error). OpenGV counts its own iterations (Ransac::iterations_).
using OpenGvProblem = opengv::sac_problems::absolute_pose::AbsolutePoseSacProblem;
void BM_OpenGvRansac(benchmark::State& state, OpenGvProblem::algorithm_t algorithm, bool refine) {
  const Data& d = TheData();
  opengv::bearingVectors_t bearings;
  opengv::points_t points;
  for (int i = 0; i < d.prepared.size(); ++i) {
    bearings.push_back(d.prepared.bearing[i].normalized());
    points.push_back(d.prepared.point_prev[i]);
  }
  opengv::absolute_pose::CentralAbsoluteAdapter adapter(bearings, points);
  opengv::transformation_t T = opengv::transformation_t::Zero();
  int iterations = 0;
  size_t inliers = 0;
  for (auto _ : state) {
    opengv::sac::Ransac<OpenGvProblem> ransac;
    ransac.sac_model_ = std::make_shared<OpenGvProblem>(adapter, algorithm, false);
    ransac.threshold_ = 1.0 - std::cos(std::atan(2.0 / d.scenario.rig.f));
    ransac.max_iterations_ = 1000;
    ransac.probability_ = 0.99999;
    ransac.computeModel();
    T = ransac.model_coefficients_;
    if (refine) {
      adapter.sett(T.col(3));
      adapter.setR(T.leftCols<3>());
      T = opengv::absolute_pose::optimize_nonlinear(adapter, ransac.inliers_);
    }
    iterations = ransac.iterations_;
    inliers = ransac.inliers_.size();
  }
  // T = [R t] is frame k's camera in frame k-1 (points = R bearing depth + t): curr_from_prev is its inverse.
  const Eigen::Matrix3d R = T.leftCols<3>();
  ReportAccuracy(state, Rigid3(Eigen::Matrix3d(R.transpose()), Eigen::Vector3d(-R.transpose() * T.col(3))));
  state.counters["inliers"] = static_cast<double>(inliers);
  state.counters["iterations"] = iterations;
}
BENCHMARK_CAPTURE(BM_OpenGvRansac, kneip, OpenGvProblem::KNEIP, false)
    ->Name("opengv/ransac_kneip_p3p")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenGvRansac, gao, OpenGvProblem::GAO, false)
    ->Name("opengv/ransac_gao_p3p")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenGvRansac, kneip_refined, OpenGvProblem::KNEIP, true)
    ->Name("opengv/ransac_kneip_p3p+optimize_nonlinear")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenGvRansac, gao_refined, OpenGvProblem::GAO, true)
    ->Name("opengv/ransac_gao_p3p+optimize_nonlinear")
    ->Unit(benchmark::kMillisecond);
#endif

}  // namespace
}  // namespace noisevo
