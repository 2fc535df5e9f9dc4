#include "estimators/refine/noise_costs.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

namespace noisevo {

Eigen::Matrix3d InverseCovarianceFromParameters(const double* s) {
  Eigen::Matrix3d L;
  L << std::exp(s[0]), 0, 0, s[3], std::exp(s[1]), 0, s[4], s[5], std::exp(s[2]);
  return L * L.transpose();
}

void ParametersFromCovariance(const Eigen::Matrix3d& sigma, double* s) {
  const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(sigma.inverse()).matrixL();
  s[0] = std::log(L(0, 0));
  s[1] = std::log(L(1, 1));
  s[2] = std::log(L(2, 2));
  s[3] = L(1, 0);
  s[4] = L(2, 0);
  s[5] = L(2, 1);
}

bool LogDetNormaliserCost::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const double* s = parameters[0];
  const double value = 2.0 * (c_ - a_ * (s[0] + s[1] + s[2]));
  if (!(value > 0)) return false;  // Sigma^-1 grew by e^50: far outside any real noise; reject the step
  const double r = std::sqrt(value);
  residuals[0] = r;
  if (jacobians && jacobians[0]) {
    for (int i = 0; i < 3; ++i) jacobians[0][i] = -a_ / r;
    for (int i = 3; i < kNoiseParameters; ++i) jacobians[0][i] = 0.0;
  }
  return true;
}

}  // namespace noisevo
