#include "estimators/geometry/so3.h"

#include <Eigen/SVD>
#include <cmath>

namespace noisevo {

Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return W;
}

Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  const double half = 0.5 * theta;
  // sin(theta/2)/theta, with its Taylor series where theta is tiny.
  const double k = theta < 1e-8 ? 0.5 - theta * theta / 48.0 : std::sin(half) / theta;
  Eigen::Quaterniond q(std::cos(half), k * w.x(), k * w.y(), k * w.z());
  return q.normalized();
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) { return ExpQuaternion(w).toRotationMatrix(); }

Eigen::Vector3d LogQuaternion(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // q and -q are the same rotation; take the one with angle <= pi
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();
  // angle = 2 atan2(n, w); the rotation vector is angle * v / n, and 2 / w near the identity.
  const double k =
      n < 1e-10 ? 2.0 / q.w() * (1.0 - n * n / (3.0 * q.w() * q.w())) : 2.0 * std::atan2(n, q.w()) / n;
  return k * v;
}

Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R) { return LogQuaternion(Eigen::Quaterniond(R)); }

double RotationAngle(const Eigen::Matrix3d& R) { return LogSO3(R).norm(); }

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace noisevo
