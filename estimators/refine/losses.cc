#include "estimators/refine/losses.h"

#include <cmath>

namespace noisevo {

RobustLoss RobustLoss::GaussianUniform(double gamma, double log_det_sigma, double nu) {
  RobustLoss l;
  l.kind = Kind::kGaussianUniform;
  // log(2 pi) as a literal: a compiler folds std::log(2 pi) at -O3 but not at -O0, and the two may differ in
  // the last bit (the determinism test compares such builds).
  constexpr double kLog2Pi = 1.8378770664093454836;
  l.p0 = gamma * std::exp(-1.5 * kLog2Pi - 0.5 * log_det_sigma);
  l.p1 = (1.0 - gamma) / nu;
  l.p2 = std::log(l.p0 + l.p1);
  return l;
}

}  // namespace noisevo
