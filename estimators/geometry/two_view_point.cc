#include "estimators/geometry/two_view_point.h"

#include <Eigen/Cholesky>

namespace noisevo {

TwoViewPoint RefinePointTwoView(const StereoRig& rig, const Rigid3& curr_from_prev, const StereoMatch& match,
                                int iterations) {
  TwoViewPoint out;
  Eigen::Vector3d Y;
  if (!rig.Triangulate(match.prev, &Y)) return out;
  const Eigen::Matrix3d R = curr_from_prev.R();
  for (int it = 0; it <= iterations; ++it) {
    const Eigen::Vector3d Yc = curr_from_prev * Y;
    if (!(Y.z() > 0) || !(Yc.z() > 0)) return out;
    out.residual << match.prev - rig.Project(Y), match.curr - rig.Project(Yc);
    if (it == iterations) break;
    Eigen::Matrix<double, 6, 3> J;
    J << rig.ProjectJacobian(Y), rig.ProjectJacobian(Yc) * R;
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(J.transpose() * out.residual);
    Y += step;
    if (step.norm() < 1e-12 * Y.norm()) {
      out.residual << match.prev - rig.Project(Y), match.curr - rig.Project(curr_from_prev * Y);
      break;
    }
  }
  out.point = Y;
  out.ok = out.residual.allFinite();
  return out;
}

}  // namespace noisevo
