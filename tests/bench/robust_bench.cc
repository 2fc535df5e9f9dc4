// Speed of the minimal solvers, of one hypothesis (solve + residuals + score) per scorer, of whole
// 1000-iteration initialisations, and of OpenCV's solvePnPRansac on the same data (accuracy reported beside
// time as counters). Data: one KITTI-like simulated pair, N = 1000 putative correspondences, sigma = 0.5 px,
// 30% uniform outliers.
#include <benchmark/benchmark.h>

#include <Eigen/Core>  // before OpenCV's Eigen bridge, which requires it
#include <cmath>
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
#include "estimators/robust/sampler.h"
#include "sim/simulator.h"

namespace noisevo {
namespace {

struct Data {
  sim::Scenario scenario;
  sim::SimulatedPair pair;
  PreparedMatches prepared;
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
void BM_Hypothesis(benchmark::State& state, Scorer scorer) {
  const Data& d = TheData();
  ResidualBuffers b(d.prepared.size());
  const ResidualView view = b.View(d.prepared);
  typename Scorer::Support best;
  int it = 0;
  for (auto _ : state) {
    Rigid3 h;
    if (GaoP3PSolver::Solve(d.prepared, d.samples.sample(it++ % 1000), &h)) {
      Residuals<Scorer>(d.prepared, h, &b);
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
BENCHMARK(BM_HypothesisRansac)->Name("hypothesis/ransac");
BENCHMARK(BM_HypothesisMsac)->Name("hypothesis/msac");
BENCHMARK(BM_HypothesisMlesac)->Name("hypothesis/mlesac");
BENCHMARK(BM_HypothesisAmlesac)->Name("hypothesis/amlesac");
BENCHMARK(BM_HypothesisAcRansac)->Name("hypothesis/acransac");

// A whole initialisation: 1000 iterations (ERODE: its whole optimisation), single-threaded.
void BM_Initialise(benchmark::State& state, InitMethod method) {
  const Data& d = TheData();
  InitOptions o;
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

// OpenCV on the same rows: 3D points of frame k-1, left image points of frame k, T = 2 px (on its 2D
// left-image error; ours is on the d = 3 stereo error), at most 1000 iterations. OpenCV requires confidence <
// 1 and always stops adaptively, so both sides run at confidence 0.99999 (ours: initialise_adaptive/*).
// OpenCV does not report its iteration count: `iterations` is its own update rule (RANSACUpdateNumIters) at
// its final inlier ratio, N_s = 4.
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
  state.counters["iterations"] =
      std::min(1000.0, std::round(std::log(1e-5) / std::log(1.0 - std::pow(w, 4))));
}
BENCHMARK_CAPTURE(BM_OpenCvSolvePnPRansac, p3p, cv::SOLVEPNP_P3P)
    ->Name("opencv/solvePnPRansac_P3P")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OpenCvSolvePnPRansac, magsac, cv::USAC_MAGSAC)
    ->Name("opencv/solvePnPRansac_USAC_MAGSAC")
    ->Unit(benchmark::kMillisecond);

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
