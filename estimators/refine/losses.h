// Robust losses for refinement, in Ceres' convention: rho(s) of the squared (whitened) residual norm s, with
// rho(0) = 0, rho'(0) = 1 where the model allows, and Ceres minimising 1/2 sum rho(s_i).
//
// The outliers of an initialiser enter refinement as the paper says ("Handling outliers"): RANSAC and
// AC-RANSAC drop them and use |e|^2 on the rest; MSAC, MLESAC and ERODE keep their own cost:
//   MSAC   truncated quadratic      rho(s) = min(s, T^2)                                (eq. msac_rho)
//   MLESAC Gaussian + uniform       rho(s) = -2 log[(a exp(-s/2) + c) / (a + c)]        (eq. mlesac)
//          on whitened residuals (s = e^T Sigma^-1 e), a = gamma / ((2 pi)^(3/2) |Sigma|^(1/2)), c = (1 -
//          gamma) / nu; rho'(s) = a exp(-s/2) / (a exp(-s/2) + c) is the posterior of being an inlier.
//   ERODE  pseudo-Huber             ceres::SoftLOneLoss(b): rho(s) = 2 b^2 (sqrt(1 + s/b^2) - 1)   (eq.
//   pseudo_huber)
#pragma once

#include <ceres/loss_function.h>

namespace noisevo {

class TruncatedQuadraticLoss final : public ceres::LossFunction {
 public:
  explicit TruncatedQuadraticLoss(double threshold_px) : t2_(threshold_px * threshold_px) {}
  void Evaluate(double s, double rho[3]) const override {
    const bool in = s < t2_;
    rho[0] = in ? s : t2_;
    rho[1] = in ? 1.0 : 0.0;
    rho[2] = 0.0;
  }

 private:
  double t2_;
};

class GaussianUniformLoss final : public ceres::LossFunction {
 public:
  // gamma in (0, 1); log_det_sigma = log |Sigma| (px^6); nu the outlier volume.
  GaussianUniformLoss(double gamma, double log_det_sigma, double nu);
  void Evaluate(double s, double rho[3]) const override;

 private:
  double a_, c_, log_norm_;
};

}  // namespace noisevo
