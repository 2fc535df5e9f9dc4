#include "estimators/refine/losses.h"

#include <cmath>

namespace noisevo {

RobustLoss RobustLoss::GaussianUniform(double gamma, double log_det_sigma, double nu) {
  RobustLoss l;
  l.kind = Kind::kGaussianUniform;
  l.p0 = gamma * std::exp(-1.5 * std::log(2.0 * M_PI) - 0.5 * log_det_sigma);
  l.p1 = (1.0 - gamma) / nu;
  l.p2 = std::log(l.p0 + l.p1);
  return l;
}

}  // namespace noisevo
