// The noise model an initialiser fitted, as a value that travels from scoring to refinement.
//
// Each scorer fills InitReport::noise_model with the kind it stands for and the parameters it used or found;
// the refinement (estimators/refine/refine.h) switches on the kind with std::visit over an overload set, so a
// kind added here and not handled there does not compile. Refinement needs nothing else from the initialiser:
// no method names, no InitOptions.
//
// The kinds, who fits them, and their refinement cost (paper):
//   TopHat: RANSAC, LIBVISO2; least squares on the inliers (eq. ransac_rho).
//   TruncatedQuadratic: MSAC; min(|e|^2, T^2) on every row (eq. msac_rho).
//   GaussianUniform: MLESAC, AMLESAC; -log(gamma N(e; 0, Sigma) + (1 - gamma)/nu), every row (eq. mlesac).
//   AContrario: AC-RANSAC; least squares on the inliers within the threshold it found.
//   PseudoHuber: ERODE; 2 b^2 (sqrt(1 + |e|^2 / b^2) - 1) on every row (eq. pseudo_huber).
//   CauchySigma: BA + inlier noise; log(1 + e^T Sigma^-1 e) on the inliers (eq. cauchy).
//   MagsacPlusPlus: MAGSAC++ (beyond the paper); its sigma-marginalised loss on every row (robust/magsac.h).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <variant>

namespace noisevo {

struct TopHat {
  double threshold_px = std::numeric_limits<double>::quiet_NaN();  // T on |e| (d = 3)
};
struct TruncatedQuadratic {
  double threshold_px = std::numeric_limits<double>::quiet_NaN();
};
struct GaussianUniform {
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Identity();      // inlier covariance over (uL, uR, v), px^2
  double gamma = std::numeric_limits<double>::quiet_NaN();  // inlier ratio
  double outlier_volume = std::numeric_limits<double>::quiet_NaN();  // nu = W H D, px^3
};
struct AContrario {
  double threshold_px = std::numeric_limits<double>::quiet_NaN();  // the threshold of the minimal NFA
  double log10_nfa = std::numeric_limits<double>::quiet_NaN();
};
struct PseudoHuber {
  double b_px = std::numeric_limits<double>::quiet_NaN();
};
struct CauchySigma {
  Eigen::Matrix3d sigma =
      Eigen::Matrix3d::Identity();  // scale matrix of the Cauchy (Student-t, nu = 1), px^2
  double nu = 1.0;                  // its degrees of freedom: 1 (the paper's Cauchy), or fitted (--noise-dof 0)
};

struct MagsacPlusPlus {
  double sigma_max_px = std::numeric_limits<double>::quiet_NaN();  // the noise scale marginalised over [0, it]
};

using FittedNoiseModel = std::variant<TopHat, TruncatedQuadratic, GaussianUniform, AContrario, PseudoHuber,
                                      CauchySigma, MagsacPlusPlus>;

// top_hat, truncated_quadratic, gaussian_uniform, a_contrario, pseudo_huber, cauchy_sigma, magsac_plus_plus.
const char* KindName(const FittedNoiseModel& model);

// std::visit(Overloaded{[](const TopHat&) {...}, ...}, model): every kind needs its own case.
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace noisevo
