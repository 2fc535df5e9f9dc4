#include "estimators/solvers/absolute_orientation.h"

#include <Eigen/SVD>

namespace noisevo {

void CentredCrossCovariance(const Eigen::Vector3d* points_prev, const Eigen::Vector3d* points_curr, int n,
                            Eigen::Vector3d* c_prev, Eigen::Vector3d* c_curr, Eigen::Matrix3d* S) {
  c_prev->setZero();
  c_curr->setZero();
  for (int i = 0; i < n; ++i) {
    *c_prev += points_prev[i];
    *c_curr += points_curr[i];
  }
  *c_prev /= n;
  *c_curr /= n;
  S->setZero();
  for (int i = 0; i < n; ++i) *S += (points_curr[i] - *c_curr) * (points_prev[i] - *c_prev).transpose();
}

int SolveAbsoluteOrientation(const Eigen::Vector3d* points_prev, const Eigen::Vector3d* points_curr, int n,
                             Rigid3* curr_from_prev) {
  if (n < 3) return 0;
  Eigen::Vector3d c_prev, c_curr;
  Eigen::Matrix3d S;
  CentredCrossCovariance(points_prev, points_curr, n, &c_prev, &c_curr, &S);
  double spread = 0.0;
  for (int i = 0; i < n; ++i) spread += (points_prev[i] - c_prev).squaredNorm();
  if (!S.allFinite() || !(spread > 0)) return 0;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  // Collinear (or coincident) points leave the rotation about their line undetermined: the second singular
  // value vanishes relative to the first.
  if (!(sv(1) > 1e-10 * sv(0))) return 0;
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  *curr_from_prev = Rigid3(R, c_curr - R * c_prev);
  return 1;
}

}  // namespace noisevo
