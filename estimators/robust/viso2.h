// The LIBVISO2 baseline (Geiger et al. 2011), reimplemented from its published method and the behaviour of
// the library (VisualOdometryStereo::estimateMotion):
//   - RANSAC over samples of 3 correspondences (200 iterations by default), each fitted by Gauss-Newton from
//   zero
//     motion (at most 20 steps, converged when every update is below 1e-6);
//   - a hypothesis's inliers: rows whose 4-vector residual (uL, v, uR, v), left and right image points,
//   unweighted,
//     has squared norm < T^2 (T = 2 px); the hypothesis with more inliers wins;
//   - Gauss-Newton refinement on the inliers from the best hypothesis (at most 100 steps, converged below
//   1e-8);
//     fewer than 6 inliers or no convergence is a failure;
//   - the feature weighting w = (|uL - u0| / u0 + 0.05)^-1 of the observed frame-k uL (paper eq.
//   viso_weight), when on,
//     multiplies the residual and the Jacobian in both Gauss-Newton fits, not the inlier test.
// Where this differs from the library: the motion is updated on SO(3) x R^3 (R <- Exp(w) R, t <- Exp(w) t +
// dt) instead of LIBVISO2's additive Euler angles; samples come from our SampleSequence (size 3) instead of
// its random draw (it also requires the three to be spread out in the image, which we do not); a rectified
// row has one v, so the two v residuals of the 4-vector are the same number; disparities are not clamped at 1
// px (non-positive ones are rejected).
#pragma once

#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/report.h"

namespace noisevo {

struct Viso2Options {
  int iterations = 200;
  double threshold_px = 2.0;
  bool weights = false;
  std::uint64_t seed = 1;
};

InitReport EstimateViso2(const PreparedMatches& m, int rows_total, const Viso2Options& options);

// One row's 4-vector residual e = (uL, v, uR, v) measured minus projected under (R, t), the point fixed at its
// frame k-1 triangulation, and, when J is not null, the Jacobian of the projection (uL, v, uR, v) with respect to
// the motion's left perturbation (w, dt) (R <- Exp(w) R, t <- Exp(w) t + dt), i.e. -de/d(w, dt): the Gauss-Newton
// step is (J^T J)^-1 J^T e. J is scaled by `weight` (the feature weighting; e is not). False when the moved
// point is at or behind the camera.
bool Viso2Residual(const StereoRig& rig, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                   const Eigen::Vector3d& point_prev, const Eigen::Vector3d& z_curr, Eigen::Vector4d* e,
                   Eigen::Matrix<double, 4, 6>* J, double weight = 1.0);

// LIBVISO2's inlier test on that residual: |e|^2 < T^2 over the 4-vector (v counted twice).
inline bool Viso2IsInlier(const Eigen::Vector4d& e, double t2) { return e.squaredNorm() < t2; }

}  // namespace noisevo
