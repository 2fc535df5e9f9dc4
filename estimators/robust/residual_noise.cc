#include "estimators/robust/residual_noise.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>


namespace noisevo {
namespace {

// M = d pi(R tri(z) + t) / dz at the row; false where it is not defined (a point at or behind a camera).
bool PropagationJacobian(const StereoRig& rig, const Eigen::Vector3d& point_prev, const Rigid3& curr_from_prev,
                         Eigen::Matrix3d* M) {
  const Eigen::Matrix3d R = curr_from_prev.R();
  const Eigen::Vector3d moved = R * point_prev + curr_from_prev.translation;
  if (!(moved.z() > 1e-9) || !(point_prev.z() > 1e-9) || !moved.allFinite()) return false;
  // d tri(z) / dz = J_pi(Y)^-1: the stereo projection is invertible where the disparity is positive.
  *M = rig.ProjectJacobian(moved) * R * rig.ProjectJacobian(point_prev).inverse();
  return M->allFinite();
}

// U upper triangular with U^T U = 2 (I + N N^T)^-1.
Eigen::Matrix3d WhiteningOfSpread(const Eigen::Matrix3d& N) {
  const Eigen::Matrix3d information = 2.0 * (Eigen::Matrix3d::Identity() + N * N.transpose()).inverse();
  const Eigen::LLT<Eigen::Matrix3d> llt(information);
  if (llt.info() != Eigen::Success || !information.allFinite()) return Eigen::Matrix3d::Identity();
  return llt.matrixL().transpose();  // upper: U^T U = L L^T
}

}  // namespace

Eigen::Matrix3d PropagatedResidualCovariance(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                             const Rigid3& curr_from_prev) {
  Eigen::Matrix3d M;
  if (!PropagationJacobian(rig, point_prev, curr_from_prev, &M)) return 2.0 * Eigen::Matrix3d::Identity();
  return Eigen::Matrix3d::Identity() + M * M.transpose();
}

Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev) {
  Eigen::Matrix3d M;
  if (!PropagationJacobian(rig, point_prev, curr_from_prev, &M)) return Eigen::Matrix3d::Identity();
  return WhiteningOfSpread(M);
}

Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev, const Eigen::Matrix3d& model_whitening,
                                    const Eigen::Matrix3d& model_whitening_inverse) {
  Eigen::Matrix3d M;
  if (!PropagationJacobian(rig, point_prev, curr_from_prev, &M)) return Eigen::Matrix3d::Identity();
  return WhiteningOfSpread(model_whitening * M * model_whitening_inverse);
}

void SetPropagatedWhitening(PreparedMatches* m, const Rigid3& curr_from_prev) {
  const int n = m->size();
  for (auto* w : {&m->w00, &m->w01, &m->w02, &m->w11, &m->w12, &m->w22}) w->resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d W = PropagatedWhitening(m->rig, m->point_prev[i], curr_from_prev);
    m->w00[i] = W(0, 0), m->w01[i] = W(0, 1), m->w02[i] = W(0, 2);
    m->w11[i] = W(1, 1), m->w12[i] = W(1, 2), m->w22[i] = W(2, 2);
  }
  m->whitened = true;
}

}  // namespace noisevo
