#include "estimators/refine/losses.h"

#include <cmath>

namespace noisevo {

GaussianUniformLoss::GaussianUniformLoss(double gamma, double log_det_sigma, double nu) {
  a_ = gamma * std::exp(-1.5 * std::log(2.0 * M_PI) - 0.5 * log_det_sigma);
  c_ = (1.0 - gamma) / nu;
  log_norm_ = std::log(a_ + c_);
}

void GaussianUniformLoss::Evaluate(double s, double rho[3]) const {
  const double g = a_ * std::exp(-0.5 * s);
  const double z = g / (g + c_);  // posterior of being an inlier
  rho[0] = -2.0 * (std::log(g + c_) - log_norm_);
  rho[1] = z;
  rho[2] = -0.5 * z * (1.0 - z);
}

}  // namespace noisevo
