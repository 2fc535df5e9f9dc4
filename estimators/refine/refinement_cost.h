// How a fitted noise model (estimators/robust/noise_model.h) enters refinement: the paper's section "Handling
// outliers" as a value. CostFor is exhaustive over the kinds of FittedNoiseModel (std::visit: a kind without its
// case does not compile).
#pragma once

#include <Eigen/Core>
#include <string>

#include "estimators/refine/losses.h"
#include "estimators/robust/noise_model.h"

namespace noisevo {

// How a fitted noise model enters refinement: which rows, the whitening W of the residual (r = W e) and the
// loss rho(|r|^2). CostFor is exhaustive over the kinds of FittedNoiseModel.
struct RefinementCost {
  // squared, truncated_quadratic, gaussian_uniform, pseudo_huber, cauchy, magsac_plus_plus
  std::string name = "squared";
  bool inliers_only = true;      // refine the initialiser's inliers only (else every usable row)
  bool known_scale = false;      // the whitened residuals have unit scale (a noise model): no residual scale
  Eigen::Matrix3d whitening = Eigen::Matrix3d::Identity();
  RobustLoss loss;
};
RefinementCost CostFor(const FittedNoiseModel& model);

// The threshold of a threshold kind (TopHat, AContrario, TruncatedQuadratic; MAGSAC++'s cut k_q sigma_max), NaN
// for the others: the two-view classification's T.
double ThresholdOf(const FittedNoiseModel& model);

}  // namespace noisevo
