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

bool TwoViewCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  // Rows 0-2: the frame k-1 view (depends on Y only); rows 3-5: the frame k view.
  double J_prev[9], J_q[12], J_t[9], J_Y[9];
  double* prev_jac[] = {J_prev};
  double* curr_jac[] = {J_q, J_t, J_Y};
  const double* y[] = {parameters[2]};
  if (!prev_.Evaluate(y, residuals, jacobians ? prev_jac : nullptr)) return false;
  if (!curr_.Evaluate(parameters, residuals + 3, jacobians ? curr_jac : nullptr)) return false;
  if (jacobians) {
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>> J{jacobians[0]};
      J.topRows<3>().setZero();
      J.bottomRows<3>() = Eigen::Map<RowMajor34>{J_q};
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>> J{jacobians[1]};
      J.topRows<3>().setZero();
      J.bottomRows<3>() = Eigen::Map<RowMajor33>{J_t};
    }
    if (jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>> J{jacobians[2]};
      J.topRows<3>() = Eigen::Map<RowMajor33>{J_prev};
      J.bottomRows<3>() = Eigen::Map<RowMajor33>{J_Y};
    }
  }
  return true;
}

}  // namespace noisevo
