// Robust losses for refinement, as plain values: rho(s) of the squared (whitened) residual norm s, with
// rho(0) = 0, rho'(0) = 1 where the model allows, and the cost 1/2 sum rho(s_i) (Ceres' convention).
//
// The outliers of an initialiser enter refinement as the paper says ("Handling outliers"): RANSAC and
// AC-RANSAC drop them and use |e|^2 on the rest; MSAC, MLESAC and ERODE keep their own cost:
//   squared                           rho(s) = s
//   MSAC   truncated quadratic        rho(s) = min(s, T^2)                                (eq. msac_rho)
//   MLESAC Gaussian + uniform         rho(s) = -2 log[(a exp(-s/2) + c) / (a + c)]        (eq. mlesac)
//          on whitened residuals (s = e^T Sigma^-1 e), a = gamma / ((2 pi)^(3/2) |Sigma|^(1/2)), c = (1 -
//          gamma) / nu; rho'(s) = a exp(-s/2) / (a exp(-s/2) + c) is the posterior of being an inlier.
//   ERODE  pseudo-Huber               rho(s) = 2 b^2 (sqrt(1 + s/b^2) - 1)                (eq. pseudo_huber)
//   BA + inlier noise, Cauchy         rho(s) = log(1 + s)                                 (eq. cauchy)
//          and its Student-t generalisation rho(s) = nu log(1 + s/nu) (nu = 1: the Cauchy; rho'(0) = 1)
//   MAGSAC++  sigma-marginalised loss (robust/magsac.h), rho'(0) = 1, rho' = 0 beyond kq sigma_max
//
// One value type, evaluated through a switch, serves both solver back ends: the dedicated Gauss-Newton core
// calls Evaluate per row (no virtual call), and Ceres gets it wrapped in CeresLoss. So the two back ends
// cannot disagree about a loss.
#pragma once

#include <ceres/loss_function.h>

#include <cmath>

#include "estimators/robust/magsac.h"

namespace noisevo {

struct RobustLoss {
  enum class Kind { kSquared, kTruncatedQuadratic, kGaussianUniform, kPseudoHuber, kCauchy, kMagsacPlusPlus };
  Kind kind = Kind::kSquared;
  // kTruncatedQuadratic: p0 = T^2. kGaussianUniform: p0 = a, p1 = c, p2 = log(a + c). kPseudoHuber: p0 = b^2.
  // kCauchy: p0 = nu. kMagsacPlusPlus: magsac.
  double p0 = 0, p1 = 0, p2 = 0;
  MagsacLoss magsac;

  static RobustLoss Of(Kind kind, double p0) {
    RobustLoss l;
    l.kind = kind;
    l.p0 = p0;
    return l;
  }
  static RobustLoss Squared() { return {}; }
  static RobustLoss TruncatedQuadratic(double threshold_px) {
    return Of(Kind::kTruncatedQuadratic, threshold_px * threshold_px);
  }
  // gamma in (0, 1); log_det_sigma = log |Sigma| (px^6); nu the outlier volume.
  static RobustLoss GaussianUniform(double gamma, double log_det_sigma, double nu);
  static RobustLoss PseudoHuber(double b_px) { return Of(Kind::kPseudoHuber, b_px * b_px); }
  static RobustLoss Cauchy(double nu = 1.0) { return Of(Kind::kCauchy, nu); }
  static RobustLoss MagsacPlusPlus(double sigma_max_px) {
    RobustLoss l;
    l.kind = Kind::kMagsacPlusPlus;
    l.magsac = MagsacLoss::For(sigma_max_px);
    return l;
  }

  bool IsSquared() const { return kind == Kind::kSquared; }

  // rho(s), rho'(s), rho''(s).
  void Evaluate(double s, double rho[3]) const {
    switch (kind) {
      case Kind::kSquared:
        rho[0] = s, rho[1] = 1.0, rho[2] = 0.0;
        return;
      case Kind::kTruncatedQuadratic: {
        const bool in = s < p0;
        rho[0] = in ? s : p0, rho[1] = in ? 1.0 : 0.0, rho[2] = 0.0;
        return;
      }
      case Kind::kGaussianUniform: {
        const double g = p0 * std::exp(-0.5 * s);
        const double z = g / (g + p1);  // posterior of being an inlier
        rho[0] = -2.0 * (std::log(g + p1) - p2), rho[1] = z, rho[2] = -0.5 * z * (1.0 - z);
        return;
      }
      case Kind::kPseudoHuber: {
        const double sum = 1.0 + s / p0, root = std::sqrt(sum);
        rho[0] = 2.0 * p0 * (root - 1.0), rho[1] = 1.0 / root, rho[2] = -0.5 / (p0 * sum * root);
        return;
      }
      case Kind::kCauchy: {
        const double inv = 1.0 / (1.0 + s / p0);
        rho[0] = p0 * std::log1p(s / p0), rho[1] = inv, rho[2] = -inv * inv / p0;
        return;
      }
      case Kind::kMagsacPlusPlus:
        magsac.Evaluate(s, rho);
        return;
    }
    rho[0] = s, rho[1] = 1.0, rho[2] = 0.0;  // not reached: every kind returns above
  }
  // rho'(s) alone: the iteratively-reweighted-least-squares weight of a row.
  double Weight(double s) const {
    double rho[3];
    Evaluate(s, rho);
    return rho[1];
  }
};

// A RobustLoss for Ceres (the reference back end).
class CeresLoss final : public ceres::LossFunction {
 public:
  explicit CeresLoss(const RobustLoss& loss) : loss_(loss) {}
  void Evaluate(double s, double rho[3]) const override { loss_.Evaluate(s, rho); }

 private:
  RobustLoss loss_;
};

}  // namespace noisevo
