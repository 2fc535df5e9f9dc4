#include "estimators/robust/residual_noise.h"

#include <Eigen/LU>
#include <cmath>

namespace noisevo {
namespace {

// M = d pi(R tri(z) + t) / dz = J_pi(R Y + t) R J_pi(Y)^-1 at the row, in closed form; false where it is not
// defined (a point at or behind a camera). With c = Z / f and q = R Y, the triangulation's Jacobian
// J_pi(Y)^-1 = c [[1 - X/B, X/B, 0], [-Y/B, Y/B, 1], [-Z/B, Z/B, 0]] (rows X, Y, Z; columns uL, uR, v) makes
// P = R J_pi(Y)^-1 = c [R_0 - q/B | q/B | R_1] (R_j: R's columns), and J_pi(Y_c) then gives M's rows:
// uL = f/z_c (P_0 - x_c/z_c P_2), uR = uL + f B/z_c^2 P_2, v = f/z_c (P_1 - y_c/z_c P_2) (P_i: P's rows).
bool PropagationJacobian(const StereoRig& rig, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                         const Eigen::Vector3d& point_prev, Eigen::Matrix3d* M) {
  const Eigen::Vector3d q = R * point_prev;
  const Eigen::Vector3d moved = q + t;
  if (!(moved.z() > 1e-9) || !(point_prev.z() > 1e-9) || !moved.allFinite()) return false;
  const double c = point_prev.z() / rig.f;
  const double inv_b = 1.0 / rig.baseline;
  Eigen::Matrix3d P;
  P.col(0) = c * (R.col(0) - inv_b * q);
  P.col(1) = (c * inv_b) * q;
  P.col(2) = c * R.col(1);
  const double iz = 1.0 / moved.z();
  const double fiz = rig.f * iz;
  M->row(0) = fiz * (P.row(0) - (moved.x() * iz) * P.row(2));
  M->row(1) = M->row(0) + (rig.f * rig.baseline * iz * iz) * P.row(2);
  M->row(2) = fiz * (P.row(1) - (moved.y() * iz) * P.row(2));
  return M->allFinite();
}

// The upper-triangular U with U^T U = 2 (I + N N^T)^-1, in closed form: S = I + N N^T = V V^T with V upper
// triangular (the Cholesky factorisation taken from the last row up), so S^-1 = V^-T V^-1 and U = sqrt(2) V^-1.
// U is upper triangular with a positive diagonal, so it is the one such factor (the Cholesky factor of
// 2 S^-1). S >= I is always positive definite; the identity when N is not finite.
Eigen::Matrix3d WhiteningOfSpread(const Eigen::Matrix3d& N) {
  const double s00 = 1.0 + N.row(0).squaredNorm(), s11 = 1.0 + N.row(1).squaredNorm(),
               s22 = 1.0 + N.row(2).squaredNorm();
  const double s01 = N.row(0).dot(N.row(1)), s02 = N.row(0).dot(N.row(2)), s12 = N.row(1).dot(N.row(2));
  const double v22 = std::sqrt(s22);
  const double v12 = s12 / v22, v02 = s02 / v22;
  const double v11 = std::sqrt(s11 - v12 * v12);
  const double v01 = (s01 - v02 * v12) / v11;
  const double v00 = std::sqrt(s00 - v01 * v01 - v02 * v02);
  // V^-1, scaled by sqrt(2).
  const double u00 = M_SQRT2 / v00, u11 = M_SQRT2 / v11, u22 = M_SQRT2 / v22;
  const double u12 = -v12 * u22 / v11;
  const double u01 = -v01 * u11 / v00;
  const double u02 = -(v01 * u12 + v02 * u22) / v00;
  Eigen::Matrix3d U;
  U << u00, u01, u02, 0, u11, u12, 0, 0, u22;
  return U.allFinite() ? U : Eigen::Matrix3d::Identity();
}

}  // namespace

PropagatedWhitener::PropagatedWhitener(const StereoRig& rig, const Rigid3& curr_from_prev)
    : rig_(rig), R_(curr_from_prev.R()), t_(curr_from_prev.translation) {}

PropagatedWhitener::PropagatedWhitener(const StereoRig& rig, const Rigid3& curr_from_prev,
                                       const Eigen::Matrix3d& model_whitening)
    : PropagatedWhitener(rig, curr_from_prev) {
  if (!model_whitening.isIdentity(0.0)) {
    model_ = model_whitening;
    model_inverse_ = model_whitening.inverse();
    has_model_ = true;
  }
}

Eigen::Matrix3d PropagatedWhitener::operator()(const Eigen::Vector3d& point_prev) const {
  Eigen::Matrix3d M;
  if (!PropagationJacobian(rig_, R_, t_, point_prev, &M)) return Eigen::Matrix3d::Identity();
  return WhiteningOfSpread(has_model_ ? Eigen::Matrix3d(model_ * M * model_inverse_) : M);
}

Eigen::Matrix3d PropagatedResidualCovariance(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                             const Rigid3& curr_from_prev) {
  // The definition's form (J_pi(Y)^-1 by a general inverse), independent of the closed forms above: the
  // tests hold the whitening against it.
  const Eigen::Matrix3d R = curr_from_prev.R();
  const Eigen::Vector3d moved = R * point_prev + curr_from_prev.translation;
  if (!(moved.z() > 1e-9) || !(point_prev.z() > 1e-9) || !moved.allFinite()) return 2.0 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d M = rig.ProjectJacobian(moved) * R * rig.ProjectJacobian(point_prev).inverse();
  if (!M.allFinite()) return 2.0 * Eigen::Matrix3d::Identity();
  return Eigen::Matrix3d::Identity() + M * M.transpose();
}

Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev) {
  return PropagatedWhitener(rig, curr_from_prev)(point_prev);
}

Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev, const Eigen::Matrix3d& model_whitening) {
  return PropagatedWhitener(rig, curr_from_prev, model_whitening)(point_prev);
}

void SetPropagatedWhitening(PreparedMatches* m, const Rigid3& curr_from_prev) {
  const int n = m->size();
  for (auto* w : {&m->w00, &m->w01, &m->w02, &m->w11, &m->w12, &m->w22}) w->resize(n);
  const PropagatedWhitener whitening(m->rig, curr_from_prev);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix3d W = whitening(m->point_prev[i]);
    m->w00[i] = W(0, 0), m->w01[i] = W(0, 1), m->w02[i] = W(0, 2);
    m->w11[i] = W(1, 1), m->w12[i] = W(1, 2), m->w22[i] = W(2, 2);
  }
  m->whitened = true;
}

}  // namespace noisevo
