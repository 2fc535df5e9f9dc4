// Robust initialisation of the frame-to-frame motion: the six initialisers of the paper behind one call.
//
//   InitReport report = Initialise(matches, rig, options);
//
// kViso2 is the LIBVISO2 baseline (robust/viso2.h): samples of 3, Gauss-Newton fits, its own final
// refinement. RANSAC, MSAC, MLESAC, AMLESAC and AC-RANSAC are hypothesise-and-test on minimal samples of N_s
// = 4 rows (Gao P3P with a fourth point, or Lambda Twist, or the stereo 3D-3D solver), all drawn from one
// SampleSequence seeded by options.seed, so that every scorer sees the same samples. ERODE minimises the
// pseudo-Huber cost from the identity. Rows that are not finite or have a non-positive disparity are dropped
// and counted (report.rows_rejected). A failure (too few rows, no hypothesis, no meaningful model) is a
// report with success = false and a reason, never an exception.
//
// Beyond the paper: kMagsacPlusPlus (MAGSAC++, robust/magsac.h), local optimisation of the threshold scorers
// (LO-RANSAC, robust/local_optimisation.h) and the exact stopping rule (robust/hypothesise_and_test.h).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "estimators/geometry/stereo_rig.h"
#include "estimators/geometry/value_range.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/report.h"
#include "estimators/robust/init_method.h"
#include "estimators/robust/residual_noise.h"
#include "estimators/robust/sampler.h"
#include "estimators/solvers/minimal_solvers.h"

namespace noisevo {

// The paper's two RANSAC/MSAC thresholds: T = 2 px, and T = 2.79 px, the chi-square 95% value for sigma = 1
// px (Hartley & Zisserman: sqrt(chi2_3(0.95)) = sqrt(7.81) = 2.79).
constexpr double kThresholdPaperPx = 2.0;
constexpr double kThresholdChiSquare95Px = 2.79;
// The documented upper ends of the pixel scales (docs/noise-models.md#ranges). Past ~100 px a reprojection
// error says nothing about a row: every row of a KITTI-sized image is an inlier and the fit is least squares on
// the outliers too, a wrong answer reported as a success. MAGSAC++ cuts at kq sigma_max = 3.37 sigma_max.
constexpr double kMaxThresholdPx = 100.0;
constexpr double kMaxMagsacSigmaPx = 30.0;
constexpr ValueRange kThresholdRange{0, kMaxThresholdPx, true, false, "px"};
constexpr ValueRange kSigmaMaxRange{0, kMaxMagsacSigmaPx, true, false, "px"};
// MLESAC's sigma: past 10 px its Gaussian explains outliers too (measured on kitti_like at 30% outliers: the same
// motion up to 20 px, 4 cm off at 30 px). ERODE's pseudo-Huber b: below 0.01 px b^2 underflows the IRLS weights, and
// past 5 px the cost is least squares over the outliers' residuals (at 30% outliers: 2 cm off at b = 1, 5 cm at
// 5 px, 8 cm at 10 px, a wrong motion reported as a success).
constexpr ValueRange kMlesacSigmaRange{0, 10.0, true, false, "px"};
// AMLESAC's floor of its Sigma's eigenvalues, as a sigma: MLESAC's sigma's range, for the same reason (it was
// 100 px, and a floor of 100 px put the motion 0.34 m off, reported as a success: found once the property test
// read the option under AMLESAC, where it applies, instead of MSAC, which ignored it).
constexpr ValueRange kAmlesacMinSigmaRange = kMlesacSigmaRange;
constexpr ValueRange kErodeBRange{0.01, 5.0, false, false, "px"};
// The nearest depth of the outlier volume (m): D = f B / min_depth px, a finite positive number of px.
constexpr ValueRange kMinDepthRange{0.01, 1000.0, false, false, "m"};
// The other ranges of InitOptions (the option table prints them all; docs/command-line.md#estimator-options).
constexpr ValueRange kIterationsRange{1, 10000000};
constexpr ValueRange kErodeIterationsRange{1, 100000};  // ERODE's optimiser cap, whichever option sets it
constexpr ValueRange kConfidenceRange{0, 1, true, true};
constexpr ValueRange kEmIterationsRange{1, 10000};
constexpr ValueRange kAcransacMaxThresholdRange{0, INFINITY, true, false, "px", "inf: no limit"};
constexpr ValueRange kMagsacIrlsIterationsRange{0, 10000, false, false, "", "0: none"};

struct InitOptions {
  InitMethod method = InitMethod::kMsac;
  MinimalSolver solver = MinimalSolver::kGaoP3P;
  // Samples drawn; unset: the method's own default, 1000 (the paper) or 200 for kViso2 (LIBVISO2's).
  std::optional<int> iterations;
  int Iterations() const { return iterations ? *iterations : method == InitMethod::kViso2 ? 200 : 1000; }
  // Stop early once `confidence` is reached for the best inlier ratio (the default, at p = 0.999: 117 samples
  // instead of 1000 at 30% outliers, at the same efficiency; docs/performance.md#the-defaults-adaptive-stop).
  // The paper's fixed 1000 hypotheses are adaptive = false (the protocols paper and paper_noise). ERODE and
  // LIBVISO2 draw no adaptive samples: they ignore it.
  // With the propagated residual noise, no prior, no LO and a re-classifying refinement after it
  // (reclassified_after), RANSAC's and MSAC's stop counts the best's inliers under the whitening at the best, on a
  // probe of 128 rows (robust/initialise.cc): half the samples, the same refined motion
  // (docs/performance.md#the-stopping-rules-trusted-support).
  bool adaptive = true;
  StoppingRule stopping = StoppingRule::kStandard;  // the adaptive rule: standard (w^Ns) or exact
  double confidence = 0.999;
  // Beyond the paper: PROSAC sampling by descriptor distance (robust/prosac.h; needs StereoMatch::distance on
  // every row), and SPRT early rejection of hypotheses (robust/sprt.h; rows consistent within threshold_px).
  Sampling sampling = Sampling::kUniform;
  bool sprt = false;
  // RANSAC, MSAC, AC-RANSAC: locally optimise each new best model (LO-RANSAC, robust/local_optimisation.h).
  bool local_optimisation = false;
  // MAGSAC++: the largest inlier sigma marginalised over (px; rows beyond kq sigma_max = 3.37 sigma_max have
  // no weight), and the IRLS polish's rounds. 8 px: chosen once for the bench's noise range (sigma up to 3 px,
  // whose residuals against a point triangulated in frame k-1 alone reach 2-3 sigma for far points), not per
  // experiment; docs/noise-models.md shows the sensitivity (3 px, the 10-px maximum threshold of the MAGSAC++
  // reference code, loses at sigma >= 2 px).
  double magsac_sigma_max_px = 8.0;
  int magsac_irls_iterations = 10;
  double threshold_px = kThresholdPaperPx;  // RANSAC, MSAC, ERODE: inlier threshold T on |e| (d = 3)
  double mlesac_sigma_px = 1.0;  // MLESAC: isotropic inlier sigma (Sigma = sigma^2 I), and AMLESAC's start
  std::optional<Eigen::Matrix3d> mlesac_covariance;  // MLESAC: a full Sigma instead (px^2)
  int mlesac_em_iterations = 20;                     // MLESAC: EM steps for gamma
  int amlesac_em_iterations = 10;                    // AMLESAC: EM steps for (gamma, Sigma)
  double amlesac_min_sigma_px = 0.05;                // AMLESAC: floor of Sigma's eigenvalues (as a sigma)
  double min_depth_m =
      1.0;  // D = f B / min_depth, the disparity range of nu = W H D and alpha0 = 4 pi / (3 W H D)
  double acransac_max_threshold_px =
      std::numeric_limits<double>::infinity();  // AC-RANSAC: ignore residuals above this (OpenMVG's
                                                // "precision")
  bool orsa = false;                            // AC-RANSAC: ORSA's last 10% of samples from the best inliers
  double erode_b_px =
      1.0;  // ERODE: pseudo-Huber b (docs/noise-models.md: b = 1 halves the outlier bias of 2)
  int erode_max_iterations = 100;
  bool viso2_weights = false;  // LIBVISO2 weights in scoring (eq. viso_weight)
  std::uint64_t seed = 1;      // the sample sequence's stream
  // Beyond the paper: the residual's noise model (robust/residual_noise.h). kPropagated whitens each row by
  // its covariance propagated from both frames, evaluated at motion_prior (the identity when unset, where it
  // is the isotropic model) for the hypothesis loop and re-evaluated at the best hypothesis for the final
  // score, the classification and the fitted noise model. The hypothesise-and-test scorers only. kAuto, the
  // default: propagated for them, isotropic for ERODE and LIBVISO2 (the paper's protocol is kIsotropic).
  ResidualNoise residual_noise = ResidualNoise::kAuto;
  std::optional<Rigid3> motion_prior;
  // Set by EstimatePair, not an option: a refinement follows that re-classifies the rows from its own motion (the
  // two-view classification), so the refined motion does not hang on the initial inliers. Only then does the
  // adaptive stop trust the support under the whitening at the best (robust/initialise.cc): with the initial
  // inliers kept, the best of fewer samples keeps fewer of them (the propagated covariance's Monte-Carlo check
  // went 0.88 -> 0.76 with it), and the raw initialiser is less accurate.
  bool reclassified_after = false;

  // The model scored: residual_noise with kAuto resolved for the method.
  ResidualNoise EffectiveResidualNoise() const {
    if (residual_noise != ResidualNoise::kAuto) return residual_noise;
    return IsOneOf(method, kSamplingMethods) ? ResidualNoise::kPropagated : ResidualNoise::kIsotropic;
  }

  // Empty when usable, else "key: what is wrong", the key being the option's name (docs/command-line.md#ranges).
  std::string Check() const;
};

InitReport Initialise(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                      const InitOptions& options);
// On rows already prepared (e.g. to run several scorers on the same rows). The rig is m.rig; weights are as
// prepared.
InitReport Initialise(const PreparedMatches& m, int rows_total, const InitOptions& options);

// nu = W H D and alpha0 = 4 pi / (3 W H D) for a rig and options.
double OutlierVolume(const StereoRig& rig, double min_depth_m);

}  // namespace noisevo
