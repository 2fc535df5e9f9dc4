// How each fitted noise model enters refinement (refine/refinement_cost.h).
#include "estimators/refine/refinement_cost.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "estimators/robust/magsac.h"

namespace noisevo {

// The refinement cost of each fitted noise model (estimators/robust/noise_model.h). std::visit over an
// overload set: a kind without its case here does not compile.
RefinementCost CostFor(const FittedNoiseModel& model) {
  return std::visit(
      Overloaded{
          [](const TopHat&) {
            RefinementCost c;  // least squares on the inliers
            return c;
          },
          [](const AContrario&) {
            RefinementCost c;  // least squares on the inliers within the threshold found
            return c;
          },
          [](const TruncatedQuadratic& m) {
            RefinementCost c;
            c.name = "truncated_quadratic";
            c.inliers_only = false;
            c.loss = RobustLoss::TruncatedQuadratic(m.threshold_px);
            return c;
          },
          [](const GaussianUniform& m) {
            RefinementCost c;
            c.name = "gaussian_uniform";
            c.inliers_only = false;
            c.known_scale = true;
            // r = L^-1 e with Sigma = L L^T, so |r|^2 = e^T Sigma^-1 e.
            c.whitening = Eigen::Matrix3d(Eigen::LLT<Eigen::Matrix3d>(m.sigma).matrixL()).inverse();
            c.loss = RobustLoss::GaussianUniform(m.gamma, std::log(m.sigma.determinant()), m.outlier_volume);
            return c;
          },
          [](const PseudoHuber& m) {
            RefinementCost c;
            c.name = "pseudo_huber";
            c.inliers_only = false;
            c.loss = RobustLoss::PseudoHuber(m.b_px);
            return c;
          },
          [](const CauchySigma& m) {
            RefinementCost c;
            c.name = "cauchy";
            c.known_scale = true;
            // log(1 + e^T Sigma^-1 e): whitened by Sigma.
            c.whitening = Eigen::Matrix3d(Eigen::LLT<Eigen::Matrix3d>(m.sigma).matrixL()).inverse();
            c.loss = RobustLoss::Cauchy(m.nu);
            return c;
          },
          [](const MagsacPlusPlus& m) {
            RefinementCost c;
            c.name = "magsac_plus_plus";
            c.inliers_only = false;
            c.loss = RobustLoss::MagsacPlusPlus(m.sigma_max_px);
            return c;
          },
      },
      model);
}

// The threshold of a threshold kind, NaN for the others.
double ThresholdOf(const FittedNoiseModel& model) {
  return std::visit(
      Overloaded{[](const TopHat& m) { return m.threshold_px; },
                 [](const AContrario& m) { return m.threshold_px; },
                 [](const TruncatedQuadratic& m) { return m.threshold_px; },
                 [](const GaussianUniform&) { return std::numeric_limits<double>::quiet_NaN(); },
                 [](const PseudoHuber&) { return std::numeric_limits<double>::quiet_NaN(); },
                 [](const CauchySigma&) { return std::numeric_limits<double>::quiet_NaN(); },
                 // the cut kq sigma_max, beyond which a row has no weight
                 [](const MagsacPlusPlus& m) { return MagsacLoss::SigmaQuantile() * m.sigma_max_px; }},
      model);
}

}  // namespace noisevo
