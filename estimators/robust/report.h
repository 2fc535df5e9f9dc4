// What every robust initialiser returns (one struct for all of them).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/robust/init_method.h"
#include "estimators/robust/noise_model.h"
#include "estimators/robust/residual_noise.h"

namespace noisevo {

struct InitReport {
  bool success = false;
  std::string failure;       // why not, when !success ("too few points: ...", "no meaningful model", ...)
  // Typed; named (ToString) only where JSON is written.
  InitMethod method = InitMethod::kMsac;
  ResidualNoise residual_noise = ResidualNoise::kIsotropic;  // the model scored: isotropic or propagated
  std::string solver;        // gao, lambdatwist, stereo3d (none for erode)
  Rigid3 curr_from_prev;     // identity when !success
  std::vector<int> inliers;  // indices into the caller's rows, ascending
  double threshold_px =
      std::numeric_limits<double>::quiet_NaN();  // used (RANSAC, MSAC, ERODE) or found (AC-RANSAC,
                                                 // and the MLESAC posterior-0.5 radius)
  double score =
      std::numeric_limits<double>::quiet_NaN();  // the scorer's cost of the best hypothesis (lower = better):
                                                 // outlier count, truncated quadratic, negative
                                                 // log-likelihood, log10 NFA or pseudo-Huber cost
  int iterations = 0;                            // samples drawn (ERODE: optimiser iterations)
  int hypotheses = 0;                            // motions scored
  int lo_runs = 0;                               // local optimisations (one per new best model)
  int sprt_rejections = 0;                       // hypotheses SPRT rejected before scoring them
  int early_exits = 0;  // RANSAC, MSAC: hypotheses whose scoring stopped once they could not beat the best
  int rows_used = 0;                             // usable rows
  int rows_rejected = 0;  // rows dropped for a non-finite value or a non-positive disparity
  double gamma = std::numeric_limits<double>::quiet_NaN();  // inlier ratio (MLESAC, AMLESAC)
  Eigen::Matrix3d sigma =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());  // inlier covariance,
                                                                            // px^2 (AMLESAC)
  double log10_nfa = std::numeric_limits<double>::quiet_NaN();              // AC-RANSAC
  std::uint64_t sample_hash =
      0;  // hash of the minimal samples used (equal for every scorer on the same seed)
  // The noise model the scorer fitted (its kind and parameters): what refinement uses, and all it uses.
  FittedNoiseModel noise_model;
};

}  // namespace noisevo
