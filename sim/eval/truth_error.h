// The ground truth's own error, estimated from the images (issue 36; docs/real-sequences.md#the-ground-truths-error).
//
// A real sequence's ground truth (GPS/INS, motion capture) has errors of its own. Per pair k, the estimate's
// tangent error against the ground truth, d_k = (w, t) with R_est = Exp(w) R_gt and t_est = Exp(w) t_gt + t
// (eval::TangentError), is modelled as
//     d_k = b + e_k + g_k,   e_k ~ N(0, S_k),   g_k ~ N(0, G),
// with b a bias common to the pairs (a calibration's), e_k the estimator's own error with its covariance S_k (the
// refinement's Gauss-Newton covariance, points marginalised, at its fitted residual scale) and g_k the ground
// truth's per-pair error, G = diag(s_w^2 I, s_t^2 I). The method of moments per block gives
//     s_t^2 = ( sum_k |t_k - mean t|^2 n / (n - 1) - sum_k tr S_k,tt ) / (3 n)      (and s_w^2 the same),
// clamped at 0, with a percentile bootstrap CI over the pairs. Whatever else makes the spread of d exceed the
// covariance (a calibration error that varies from pair to pair, a covariance that is too small) is counted in
// it too: it is the excess spread, an upper bound on the ground truth's error under this model.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "estimators/geometry/rigid3.h"

namespace noisevo::eval {

struct TruthErrorEstimate {
  int pairs = 0;    // used: a finite estimate and covariance
  int skipped = 0;  // not used
  // The per-pair standard deviation of the ground truth's error per axis (mm; deg), with its 95% bootstrap CI.
  double trans_sd_mm = 0, rot_sd_deg = 0;
  std::array<double, 2> trans_sd_ci_mm{0, 0}, rot_sd_ci_deg{0, 0};
  // The spread of d against what the covariances explain: sum |t_k - mean|^2 n / (n - 1) / sum tr S_k,tt (1: none
  // beyond them).
  double trans_spread_ratio = 0, rot_spread_ratio = 0;
  Eigen::Vector3d trans_bias_mm = Eigen::Vector3d::Zero();  // mean t_k
  // Lag-1 autocorrelation of the centred translation errors: a ground truth whose pose errors are independent
  // frame to frame makes consecutive pairs' errors anticorrelated (-1/2); one independent per pair, 0. (Shared
  // detections along tracks anticorrelate the estimates too, so this alone does not decide.)
  double trans_lag1 = 0;
};

// truth[k] and estimate[k] are pair k's curr_from_prev; covariance[k] its 6x6 tangent covariance (w, t), in
// rad and m. Pairs whose estimate or covariance is not finite are skipped. `bootstrap` resamples, seeded.
TruthErrorEstimate EstimateTruthError(const std::vector<Rigid3>& truth, const std::vector<Rigid3>& estimate,
                                      const std::vector<Matrix6d>& covariance, std::uint64_t seed,
                                      int bootstrap = 2000);

// The same model with the estimator's own error measured by a twin (noisevo twin) instead of by covariances:
// the twin simulates the estimator on these pairs' geometry, noise and calibration against its exact truth, so
// the spread of its errors is the estimator's own, systematic parts included. real[k] is pair k's tangent error
// against the ground truth; twin[t][k] that of the twin's trial t against the exact truth. Per block,
//     s_t^2 = ( V(real) - mean_t V(twin[t]) ) / 3,   V(x) = sum_k |x_k,t - mean|^2 / (n - 1),
// clamped at 0, with a paired percentile bootstrap over the pairs (the same pairs drawn for the real and every
// trial). The spread ratios are V(real) / mean V(twin).
TruthErrorEstimate EstimateTruthErrorAgainstTwin(const std::vector<Vector6d>& real,
                                                 const std::vector<std::vector<Vector6d>>& twin, std::uint64_t seed,
                                                 int bootstrap = 2000);

// One draw of the modelled ground-truth error on a motion: Exp(g_w) applied on the left, g ~ N(0, G) per axis, from
// the stream (seed, pair, trial). A ground truth drawn around the exact one, for the twin's prediction of errors
// against a real ground truth.
Rigid3 PerturbMotion(const Rigid3& curr_from_prev, double trans_sd_m, double rot_sd_rad, std::uint64_t seed,
                     int pair, std::uint64_t trial);

}  // namespace noisevo::eval
