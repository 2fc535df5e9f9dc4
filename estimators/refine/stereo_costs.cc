#include "estimators/refine/stereo_costs.h"

#include <Eigen/Geometry>

#include "estimators/geometry/so3.h"

namespace noisevo {

Eigen::Matrix<double, 3, 4> RotatePointQuaternionJacobian(const double* q, const Eigen::Vector3d& Y) {
  const Eigen::Vector3d v(q[0], q[1], q[2]);
  const double w = q[3];
  Eigen::Matrix<double, 3, 4> J;
  J.leftCols<3>() = -2.0 * w * Hat(Y) - 2.0 * Hat(v.cross(Y)) - 2.0 * Hat(v) * Hat(Y);
  J.col(3) = 2.0 * v.cross(Y);
  return J;
}

namespace {

// r = W (z - pi(Yc)); on success also -W J_pi(Yc) into *minus_WJ.
bool Residual(const StereoRig& rig, const Eigen::Vector3d& z, const Eigen::Matrix3d& W,
              const Eigen::Vector3d& Yc, double* residuals, Eigen::Matrix3d* minus_WJ) {
  if (!(Yc.z() > 1e-9)) return false;
  Eigen::Map<Eigen::Vector3d>{residuals} = W * (z - rig.Project(Yc));
  if (minus_WJ) *minus_WJ = -W * rig.ProjectJacobian(Yc);
  return true;
}

using RowMajor34 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
using RowMajor33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

}  // namespace

bool MotionCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* q = parameters[0];
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  const Eigen::Vector3d Yc = quat * point_ + Eigen::Map<const Eigen::Vector3d>(parameters[1]);
  Eigen::Matrix3d A;
  if (!Residual(rig_, z_, W_, Yc, residuals, jacobians ? &A : nullptr)) return false;
  if (jacobians) {
    if (jacobians[0]) Eigen::Map<RowMajor34>{jacobians[0]} = A * RotatePointQuaternionJacobian(q, point_);
    if (jacobians[1]) Eigen::Map<RowMajor33>{jacobians[1]} = A;
  }
  return true;
}

bool PrevViewCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Vector3d Y = Eigen::Map<const Eigen::Vector3d>(parameters[0]);
  Eigen::Matrix3d A;
  if (!Residual(rig_, z_, W_, Y, residuals, jacobians ? &A : nullptr)) return false;
  if (jacobians && jacobians[0]) Eigen::Map<RowMajor33>{jacobians[0]} = A;
  return true;
}

bool CurrViewCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* q = parameters[0];
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  const Eigen::Vector3d Y = Eigen::Map<const Eigen::Vector3d>(parameters[2]);
  const Eigen::Vector3d Yc = quat * Y + Eigen::Map<const Eigen::Vector3d>(parameters[1]);
  Eigen::Matrix3d A;
  if (!Residual(rig_, z_, W_, Yc, residuals, jacobians ? &A : nullptr)) return false;
  if (jacobians) {
    if (jacobians[0]) Eigen::Map<RowMajor34>{jacobians[0]} = A * RotatePointQuaternionJacobian(q, Y);
    if (jacobians[1]) Eigen::Map<RowMajor33>{jacobians[1]} = A;
    if (jacobians[2]) Eigen::Map<RowMajor33>{jacobians[2]} = A * quat.toRotationMatrix();
  }
  return true;
}

}  // namespace noisevo
