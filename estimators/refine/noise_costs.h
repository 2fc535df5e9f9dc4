// Costs of "motion, structure and inlier noise" refinement (paper, Refinement 3).
//
// The inlier noise of a correspondence's two-view residual e = (e_prev, e_curr) (d = 6, the paper's BA
// residual) is a Cauchy distribution with full covariance Sigma_6 = blockdiag(Sigma, Sigma): the same 3x3
// Sigma over (uL, uR, v) in both frames. The cost to minimise per row is log(1 + e^T Sigma_6^-1 e) (the paper
// writes rho(e) = -log(1 + e^T Sigma^-1 e) as a log-likelihood; minimised, the sign is +). Sigma^-1 = L L^T
// with L lower-triangular, its diagonal kept positive in log space: parameters s = (d0, d1, d2, l10, l20,
// l21), L = [e^d0 0 0; l10 e^d1 0; l20 l21 e^d2]. The whitened residual is r = (L^T e_prev, L^T e_curr) and
// ceres::CauchyLoss(1) gives rho(|r|^2) = log(1 + |r|^2).
//
// Because Sigma changes, the density's normalisation is part of the cost (eq. cost's "noise model" term): for
// the multivariate Cauchy (Student-t, nu = 1) in d = 6 the negative log-likelihood of a row is
// ((d + 1)/2) log(1 + m) + (1/2) log|Sigma_6|; scaled by 2/(d + 1) it is log(1 + m) + log|Sigma_6| / (d + 1).
// Over N rows the term is N/(d + 1) log|Sigma_6| = -(2N/7) log|Sigma^-1| = -(4N/7)(d0 + d1 + d2): linear in
// the parameters. Ceres minimises (1/2) sum rho + (1/2) sum r^2, so the term is one residual r_n = sqrt(2 (C
// - a (d0 + d1 + d2))) with a = 2N/7, half of 4N/7 as Ceres halves the Cauchy rows too: (1/2) r_n^2 = C - a
// sum d_i exactly, whose gradient is exactly -a per d_i (dr_n/dd_i = -a / r_n). C is a constant chosen so
// that r_n stays real (C = a (sum d_i at the start + 50)); it does not move the minimum; its only side effect
// is a Gauss-Newton curvature a^2 / r_n^2 = a / (2 (50 + ...)), under 1% of the Cauchy rows' own curvature in
// the d_i. With LIBVISO2 weights, N is the sum of the rows' w^2.
//
// Why one d = 6 block per row and not two d = 3 blocks (one per view): the point, free in BA, can fit the
// frame k-1 view exactly; a d = 3 block for that view then stays at log(1 + 0) however small Sigma becomes,
// while its share of the normalisation term keeps rewarding a smaller Sigma: the objective is unbounded below
// (slope -N/2 per unit of log-scale) and Sigma collapses to 0. With the d = 6 row the slope is +N/7: the
// minimum exists. Without the normalisation term the optimum is Sigma -> infinity (every log(1 + m) -> 0):
// the test `BundleNoise.LogDetTermIsNeeded` shows it explode. docs/refinement.md has the derivation.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/stereo_costs.h"

namespace noisevo {

constexpr int kNoiseParameters = 6;

// Sigma^-1 = L L^T and Sigma from the parameters, and the parameters of a given Sigma.
Eigen::Matrix3d InverseCovarianceFromParameters(const double* s);
void ParametersFromCovariance(const Eigen::Matrix3d& sigma, double* s);

// r = (L^T e_prev, L^T e_curr) of one row: parameters q, t, Y, s. Automatic differentiation.
struct CauchyTwoViewResidual {
  StereoRig rig;
  Eigen::Vector3d z_prev, z_curr;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* Y, const T* s, T* r) const {
    T Yc[3];
    RotateByEigenQuaternion(q, Y, Yc);
    for (int i = 0; i < 3; ++i) Yc[i] += t[i];
    T e_prev[3], e_curr[3];
    if (!WhitenedStereoResidual(rig, z_prev, Eigen::Matrix3d::Identity(), Y, e_prev)) return false;
    if (!WhitenedStereoResidual(rig, z_curr, Eigen::Matrix3d::Identity(), Yc, e_curr)) return false;
    Whiten(s, e_prev, r);
    Whiten(s, e_curr, r + 3);
    return true;
  }
  // r = L^T e.
  template <typename T>
  static void Whiten(const T* s, const T* e, T* r) {
    using std::exp;
    r[0] = exp(s[0]) * e[0] + s[3] * e[1] + s[4] * e[2];
    r[1] = exp(s[1]) * e[1] + s[5] * e[2];
    r[2] = exp(s[2]) * e[2];
  }
};

// The normalisation term as one residual (see above), analytic Jacobian.
class LogDetNormaliserCost final : public ceres::SizedCostFunction<1, kNoiseParameters> {
 public:
  // a = 2N / (d + 1) with d = 6; C = a (d0 + d1 + d2 at the start + margin).
  LogDetNormaliserCost(double a, double C) : a_(a), c_(C) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double a_, c_;
};

}  // namespace noisevo
