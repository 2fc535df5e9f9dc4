// Refinement of an initial motion (paper, section Refinement).
//
//   RefineReport r = Refine(matches, rig, init_report, refine_options);
//
// Strategies: kMotion (6-DoF motion, d = 3 residuals, points fixed at their frame k-1 triangulation), kBundle
// (two-view BA: motion and every point, both views, frame k-1 fixed at identity; points eliminated by the
// Schur complement), kBundleNoise (BA plus a full 3x3 Cauchy inlier covariance, fitted by EM with the points
// marginalised: refine/inlier_noise_em.h). The cost follows the initialiser's fitted noise model, as the
// paper says: RANSAC, AC-RANSAC and the LIBVISO2 baseline refine their inliers with |e|^2; MSAC,
// MLESAC/AMLESAC and ERODE refine every usable row with their own cost (refine/losses.h); kBundleNoise
// always refines the initialiser's inliers with the Cauchy model (itself robust to the outliers still among
// them). Each view is one 3-vector residual with its own rho (so BA's d = 6 residual is two d = 3 blocks,
// and T keeps its meaning). LIBVISO2 weights, when on, scale each block's cost by w_i^2 (mean-normalised):
// the same as weighting the residual and the Jacobian, as LIBVISO2 does.
//
// Two back ends solve the same problems: kLevenbergMarquardt, the dedicated Levenberg-Marquardt core
// (refine/pair_lm.h; the default), and kCeres, Ceres Solver with the same analytic Jacobians (the
// reference; tests show both reach the same minimum).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/geometry/value_range.h"
#include "estimators/refine/pair_lm.h"
#include "estimators/refine/losses.h"
#include "estimators/refine/refinement_cost.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/noise_model.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

// kWindow and kWindowNoise refine each pair as kBundle and kBundleNoise do; the VO loop then refines a sliding
// window of the last K frames over the feature tracks (estimators/vo/sliding_window.h). A single pair has no
// window: there they are kBundle and kBundleNoise.
enum class RefineStrategy { kNone, kMotion, kBundle, kBundleNoise, kWindow, kWindowNoise };

template <>
struct EnumNameTable<RefineStrategy> {
  static constexpr std::pair<RefineStrategy, const char*> kNames[] = {{RefineStrategy::kNone, "none"},
                                                                      {RefineStrategy::kMotion, "motion"},
                                                                      {RefineStrategy::kBundle, "ba"},
                                                                      {RefineStrategy::kBundleNoise, "ba_noise"},
                                                                      {RefineStrategy::kWindow, "window"},
                                                                      {RefineStrategy::kWindowNoise, "window_noise"}};
};
inline bool IsWindow(RefineStrategy s) { return s == RefineStrategy::kWindow || s == RefineStrategy::kWindowNoise; }
// The refinement of each pair: kBundle for kWindow, kBundleNoise for kWindowNoise, the strategy itself otherwise.
inline RefineStrategy PairStrategy(RefineStrategy s) {
  return s == RefineStrategy::kWindow        ? RefineStrategy::kBundle
         : s == RefineStrategy::kWindowNoise ? RefineStrategy::kBundleNoise
                                             : s;
}

// Which rows count as inliers once the motion is being refined, for the threshold kinds (TopHat, AContrario,
// TruncatedQuadratic):
//   kPaper   the initialiser's classification, against the point triangulated in frame k-1 alone (the paper's
//            protocol): under a metre of motion a far point's depth error projects to pixels, so true inliers
//            are dropped and never come back;
//   kTwoView each row against its two-view point (RefinePointTwoView, the best point for both frames)
//            under the current motion, |e_6| < T (with the point fitted, |e_6|^2 has the chi-square_3 law of
//            one view's noise, so T keeps its meaning); the inliers-only costs are refined again on the new
//            set until it stops changing (at most RefineOptions::max_reclassifications rounds, LO-style).
enum class Classification { kPaper, kTwoView };
template <>
struct EnumNameTable<Classification> {
  static constexpr std::pair<Classification, const char*> kNames[] = {{Classification::kPaper, "paper"},
                                                                      {Classification::kTwoView, "two_view"}};
};
// Motion only, beyond the paper, under the residual's propagated noise model (robust/residual_noise.h): each
// row's residual is whitened by its covariance propagated from both frames, evaluated at the current motion, and
// the solve is repeated with the whitening re-evaluated at its result until the motion stops moving (at most
// this many solves). BA and BA + noise model the frame k-1 point themselves: there the model changes nothing.
constexpr int kPropagationRounds = 4;

// Which cost refines an initialiser's result:
//   kFitted   the cost of the noise model the initialiser fitted (CostFor; the paper's section "Handling
//             outliers": MSAC, MLESAC and ERODE refine their own cost, RANSAC and AC-RANSAC least squares on
//             their inliers);
//   kSquared  least squares on the initialiser's inliers, whatever it fitted: the same refinement for every
//             initialiser, so that a comparison after refinement measures the inlier sets and starting
//             motions, not the costs (the sensitivity study, docs/reproduction.md). ba_noise keeps its own
//             Cauchy cost either way.
enum class RefineCostChoice { kFitted, kSquared };
template <>
struct EnumNameTable<RefineCostChoice> {
  static constexpr std::pair<RefineCostChoice, const char*> kNames[] = {{RefineCostChoice::kFitted, "fitted"},
                                                                        {RefineCostChoice::kSquared, "squared"}};
};

// Which solver minimises the refinement cost: gauss_newton (the dedicated Levenberg-Marquardt core of
// refine/pair_lm.h and refine/window_bundle.h, default; the value keeps its first name so that scripts and
// results keep theirs) or ceres (reference).
enum class SolverBackend { kLevenbergMarquardt, kCeres };
template <>
struct EnumNameTable<SolverBackend> {
  static constexpr std::pair<SolverBackend, const char*> kNames[] = {{SolverBackend::kLevenbergMarquardt, "gauss_newton"},
                                                                     {SolverBackend::kCeres, "ceres"}};
};

// The ranges of RefineOptions (Check() tests them; the option table prints them).
constexpr ValueRange kRefineIterationsRange{1, 100000};
constexpr ValueRange kRefineToleranceRange{0, 1, true, true};
constexpr ValueRange kMaxReclassificationsRange{0, 100, false, false, "", "0: none"};
constexpr ValueRange kMaxEmIterationsRange{1, 100000};
constexpr ValueRange kWindowRange{2, 64, false, false, "frames"};
constexpr ValueRange kNoiseDofRange{0, 1000, false, false, "", "0: fitted"};

struct RefineOptions {
  RefineStrategy strategy = RefineStrategy::kMotion;
  Classification classification = Classification::kTwoView;
  int max_reclassifications = 4;  // kTwoView: re-classification rounds, each refitting a changed set (0: none)
  RefineCostChoice cost = RefineCostChoice::kFitted;
  SolverBackend backend = SolverBackend::kLevenbergMarquardt;
  bool viso2_weights = false;
  int max_iterations = 50;  // per solve (kBundleNoise: per BA solve inside its EM)
  double tolerance = 1e-12;  // function, gradient and parameter tolerance of each solve (both back ends)
  // kCeres only: automatic instead of analytic Jacobians (for comparison and benchmarks).
  bool autodiff = false;
  bool estimate_covariance = true;
  // kBundleNoise: the restricted (points integrated out) likelihood. Only a test turns it off, to show the
  // Neyman-Scott bias of the joint one.
  bool restricted_noise = true;
  // kBundleNoise: the t's degrees of freedom: 1, the paper's Cauchy (default); nu > 0 fixed; 0 fitted.
  double noise_dof = 1.0;
  // kBundleNoise: SQUAREM-accelerated EM (refine/inlier_noise_em.h; the same fixed point in about 2.5x fewer
  // iterations). false: the plain EM, the reference a test compares it with.
  bool accelerate_noise = true;
  // kBundleNoise: EM iterations at most (InlierNoiseSettings::max_em_iterations); a fit that reaches it without
  // converging is a failed pair. An option (max_em_iterations); the fuzz harness lowers it, so that its inputs
  // reach every branch at 10^6 executions.
  int max_em_iterations = 1000;
  // kWindow, kWindowNoise: the frames in the sliding window (the oldest is the gauge; K = 2 is two-view BA).
  int window_frames = 5;

  std::string Check() const;
};


struct RefineReport {
  bool success = false;
  std::string failure;
  RefineStrategy strategy = RefineStrategy::kNone;  // typed; named only where JSON is written
  std::string cost;      // none, or RefinementCost::name
  Rigid3 curr_from_prev;
  SolverBackend backend = SolverBackend::kLevenbergMarquardt;
  double initial_cost = 0.0;  // 1/2 sum w^2 rho (of the last solve)
  double final_cost = 0.0;
  int iterations = 0;       // of the last solve, iteration 0 included (Ceres' count)
  std::string termination;  // CONVERGENCE, NO_CONVERGENCE, FAILURE (Ceres' names, both back ends)
  int em_iterations = 0;    // kBundleNoise: EM iterations of Sigma
  // Covariance of the motion in the tangent (w, t) of Rigid3 (left perturbation: R <- Exp(w) R, t <- Exp(w) t
  // + dt), from the Gauss-Newton approximation at the solution (points marginalised for BA), times the
  // residual scale^2.
  Matrix6d motion_covariance = Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
  double residual_scale2 =
      std::numeric_limits<double>::quiet_NaN();  // sum rho' |r|^2 / (m - p); 1 for noise models
  Eigen::Matrix3d sigma =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());  // kBundleNoise, px^2
  double noise_dof = std::numeric_limits<double>::quiet_NaN();            // kBundleNoise: the t's nu
  std::vector<int> rows;  // the input rows refined (in the last round)
  // The inliers after refinement (input row indices, ascending): kTwoView's classification under the refined
  // motion, or the initialiser's (kPaper, or a kind without a threshold).
  std::vector<int> inliers;
  int reclassifications = 0;            // kTwoView: rounds that changed the inlier set and were refined again
  // The divergence test: the usable rows whose two-view residual is below SupportThresholdOf under the
  // initial motion and under the refined one. Fewer than half as many refined is a failure (diverged).
  // support_start is -1 when it was not needed (the refined support is half the usable rows or more).
  int support_start = 0, support_refined = 0;
  bool diverged = false;
  std::vector<Eigen::Vector3d> points;  // kBundle, kBundleNoise: the refined points (frame k-1), one per row
  // kBundleNoise: the model it fitted (CauchySigma{sigma}); otherwise the initialiser's, unchanged.
  FittedNoiseModel noise_model;
};

// Whether this refinement re-classifies the rows from its own motion (the two-view classification), so that its
// motion does not hang on the initialiser's inliers: then the initialiser's adaptive stop may trust the support
// under the whitening at the best (InitOptions::reclassified_after).
inline bool ReclassifiesFromItsOwnMotion(const RefineOptions& o) {
  return o.strategy != RefineStrategy::kNone && o.classification == Classification::kTwoView;
}

// The T of the divergence test: the model's threshold (ThresholdOf), else the initialiser's threshold_px (ERODE's
// inlier test, MLESAC's posterior-0.5 radius), else the paper's 2 px.
double SupportThresholdOf(const FittedNoiseModel& model, double threshold_px);

// The dedicated solver's settings of the options (iterations and the one tolerance).
SolverSettings SettingsOf(const RefineOptions& options);

// The cost that refines an initialiser's fitted model under `options` (its cost choice and classification):
// CostFor, or least squares on the inliers for kSquared and for MSAC under the two-view classification.
RefinementCost RefinementCostOf(const FittedNoiseModel& model, const RefineOptions& options);

// The cost comes from init.noise_model alone (no method name, no InitOptions), and the residual's noise model
// from init.residual_noise (the model the initialiser scored: one setting, InitOptions::residual_noise, with
// auto resolved once, by InitOptions::EffectiveResidualNoise). The second form takes the rows as Initialise
// prepared them, so the pipeline triangulates each row once.
RefineReport Refine(const std::vector<StereoMatch>& matches, const StereoRig& rig, const InitReport& init,
                    const RefineOptions& options);
RefineReport Refine(const std::vector<StereoMatch>& matches, const PreparedMatches& prepared,
                    const InitReport& init, const RefineOptions& options);

}  // namespace noisevo
