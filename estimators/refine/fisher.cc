#include "estimators/refine/fisher.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <limits>

#include "estimators/geometry/so3.h"

namespace noisevo {

Matrix6d MotionFisherInformation(const StereoRig& rig, const Rigid3& curr_from_prev,
                                 const std::vector<FisherRow>& rows) {
  const Eigen::Matrix3d R = curr_from_prev.R();
  Matrix6d info = Matrix6d::Zero();
  for (const FisherRow& row : rows) {
    const Eigen::Vector3d& Y = row.point_prev;
    const Eigen::Vector3d Yc = R * Y + curr_from_prev.translation;
    if (!(Y.z() > 1e-9) || !(Yc.z() > 1e-9)) continue;
    const Eigen::Matrix3d P_prev = row.sigma_prev.inverse(), P_curr = row.sigma_curr.inverse();
    const Eigen::Matrix3d Jc = rig.ProjectJacobian(Yc);
    Eigen::Matrix<double, 3, 6> Am;  // d pi(X Y) / d(w, t)
    Am.leftCols<3>() = -Hat(Yc);
    Am.rightCols<3>().setIdentity();
    Am = Jc * Am;
    const Eigen::Matrix3d Ap = Jc * R;                 // d pi(X Y) / dY
    const Eigen::Matrix3d B = rig.ProjectJacobian(Y);  // d pi(Y) / dY
    const Matrix6d Imm = Am.transpose() * P_curr * Am;
    const Eigen::Matrix<double, 6, 3> Imp = Am.transpose() * P_curr * Ap;
    const Eigen::Matrix3d Ipp = Ap.transpose() * P_curr * Ap + B.transpose() * P_prev * B;
    info += Imm - Imp * Ipp.ldlt().solve(Imp.transpose());
  }
  return info;
}

Matrix6d MotionCramerRaoBound(const StereoRig& rig, const Rigid3& curr_from_prev,
                              const std::vector<FisherRow>& rows) {
  const Matrix6d info = MotionFisherInformation(rig, curr_from_prev, rows);
  const Eigen::LDLT<Matrix6d> ldlt(info);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff()))
    return Matrix6d::Constant(std::numeric_limits<double>::quiet_NaN());
  return ldlt.solve(Matrix6d::Identity());
}

}  // namespace noisevo
