// Ceres cost functions of the stereo reprojection residual, with analytic Jacobians (the hot path of
// refinement).
//
// Parameters: the motion as an Eigen quaternion q (x, y, z, w; on ceres::EigenQuaternionManifold) and a
// translation t; a point Y (3, frame k-1 coordinates) for bundle adjustment. Residual r = W e with e = z -
// pi(Y_view) and W a fixed 3x3 weighting (the LIBVISO2 weight times the whitening Sigma^-1/2, or the
// identity).
//
// Jacobians: with Y_c = R(q) Y + t and J_pi = d pi / d Y_c (StereoRig::ProjectJacobian),
//   dr/dt = -W J_pi,   dr/dY = -W J_pi R,   dr/dq = -W J_pi d(R(q) Y)/dq,
// and for a unit quaternion q = (v, w): R(q) Y = Y + 2 w (v x Y) + 2 v x (v x Y), so
//   d/dw = 2 v x Y,   d/dv = -2 w [Y]x - 2 [v x Y]x - 2 [v]x [Y]x
// (in ambient coordinates; Ceres maps them to the manifold's tangent space). Tested against Ceres' automatic
// differentiation. A point that lands at or behind the camera makes the evaluation fail, so Ceres rejects the
// step.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "estimators/geometry/stereo_rig.h"

namespace noisevo {

// d(R(q) Y)/dq for Eigen's storage order (x, y, z, w).
Eigen::Matrix<double, 3, 4> RotatePointQuaternionJacobian(const double* q, const Eigen::Vector3d& Y);

// Frame k, point fixed (motion-only refinement): parameters q, t.
class MotionCost final : public ceres::SizedCostFunction<3, 4, 3> {
 public:
  MotionCost(const StereoRig& rig, const Eigen::Vector3d& point, const Eigen::Vector3d& z,
             const Eigen::Matrix3d& W)
      : rig_(rig), point_(point), z_(z), W_(W) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  StereoRig rig_;
  Eigen::Vector3d point_, z_;
  Eigen::Matrix3d W_;
};

// Frame k-1 (the identity pose), the point a variable: parameter Y.
class PrevViewCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  PrevViewCost(const StereoRig& rig, const Eigen::Vector3d& z, const Eigen::Matrix3d& W)
      : rig_(rig), z_(z), W_(W) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  StereoRig rig_;
  Eigen::Vector3d z_;
  Eigen::Matrix3d W_;
};

// Frame k, motion and point variables: parameters q, t, Y.
class CurrViewCost final : public ceres::SizedCostFunction<3, 4, 3, 3> {
 public:
  CurrViewCost(const StereoRig& rig, const Eigen::Vector3d& z, const Eigen::Matrix3d& W)
      : rig_(rig), z_(z), W_(W) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  StereoRig rig_;
  Eigen::Vector3d z_;
  Eigen::Matrix3d W_;
};

// Both views of a row as one d = 6 residual (r_prev, r_curr), motion and point variables: parameters q, t,
// Y. One robust loss on the pair (BA + inlier noise's Cauchy).
class TwoViewCost final : public ceres::SizedCostFunction<6, 4, 3, 3> {
 public:
  TwoViewCost(const StereoRig& rig, const Eigen::Vector3d& z_prev, const Eigen::Vector3d& z_curr,
              const Eigen::Matrix3d& W)
      : prev_(rig, z_prev, W), curr_(rig, z_curr, W) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  PrevViewCost prev_;
  CurrViewCost curr_;
};

// The same residuals as templated functors, for ceres::AutoDiffCostFunction: the reference the analytic
// Jacobians are tested against, and the autodiff side of the benchmark.
struct MotionResidualAutoDiff {
  StereoRig rig;
  Eigen::Vector3d point, z;
  Eigen::Matrix3d W;
  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const;
};
struct CurrViewResidualAutoDiff {
  StereoRig rig;
  Eigen::Vector3d z;
  Eigen::Matrix3d W;
  template <typename T>
  bool operator()(const T* q, const T* t, const T* Y, T* r) const;
};

// Stereo projection of a templated point, and the whitened residual r = W (z - pi(Y)).
template <typename T>
bool WhitenedStereoResidual(const StereoRig& rig, const Eigen::Vector3d& z, const Eigen::Matrix3d& W,
                            const T* Yc, T* r) {
  if (!(Yc[2] > T(1e-9))) return false;
  const T iz = T(1.0) / Yc[2];
  const T ul = T(rig.f) * Yc[0] * iz + T(rig.cx);
  const T e[3] = {T(z(0)) - ul, T(z(1)) - (ul - T(rig.f * rig.baseline) * iz),
                  T(z(2)) - (T(rig.f) * Yc[1] * iz + T(rig.cy))};
  for (int i = 0; i < 3; ++i) r[i] = T(W(i, 0)) * e[0] + T(W(i, 1)) * e[1] + T(W(i, 2)) * e[2];
  return true;
}

// Rotates p by the Eigen-ordered quaternion q (x, y, z, w): p + 2 w (v x p) + 2 v x (v x p).
template <typename T>
void RotateByEigenQuaternion(const T* q, const T* p, T* out) {
  const T vx = q[0], vy = q[1], vz = q[2], w = q[3];
  const T a[3] = {vy * p[2] - vz * p[1], vz * p[0] - vx * p[2], vx * p[1] - vy * p[0]};
  const T b[3] = {vy * a[2] - vz * a[1], vz * a[0] - vx * a[2], vx * a[1] - vy * a[0]};
  for (int i = 0; i < 3; ++i) out[i] = p[i] + T(2.0) * (w * a[i] + b[i]);
}

template <typename T>
bool MotionResidualAutoDiff::operator()(const T* q, const T* t, T* r) const {
  const T Y[3] = {T(point(0)), T(point(1)), T(point(2))};
  T Yc[3];
  RotateByEigenQuaternion(q, Y, Yc);
  for (int i = 0; i < 3; ++i) Yc[i] += t[i];
  return WhitenedStereoResidual(rig, z, W, Yc, r);
}

template <typename T>
bool CurrViewResidualAutoDiff::operator()(const T* q, const T* t, const T* Y, T* r) const {
  T Yc[3];
  RotateByEigenQuaternion(q, Y, Yc);
  for (int i = 0; i < 3; ++i) Yc[i] += t[i];
  return WhitenedStereoResidual(rig, z, W, Yc, r);
}

}  // namespace noisevo
