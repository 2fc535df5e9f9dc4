#include "estimators/geometry/two_view_point.h"

#include <Eigen/Cholesky>

namespace noisevo {

TwoViewPoint RefinePointTwoView(const StereoRig& rig, const Rigid3& curr_from_prev, const StereoMatch& match,
                                int iterations) {
  Eigen::Vector3d Y;
  if (!rig.Triangulate(match.prev, &Y)) return TwoViewPoint{};
  return RefinePointTwoView(rig, curr_from_prev.R(), curr_from_prev.translation, match, Y, iterations);
}

TwoViewPoint RefinePointTwoView(const StereoRig& rig, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                const StereoMatch& match, const Eigen::Vector3d& start, int iterations) {
  TwoViewPoint out;
  Eigen::Vector3d Y = start;
  for (int it = 0; it <= iterations; ++it) {
    const Eigen::Vector3d Yc = R * Y + t;
    if (!(Y.z() > 0) || !(Yc.z() > 0)) return out;
    out.residual << match.prev - rig.Project(Y), match.curr - rig.Project(Yc);
    if (it == iterations) break;
    Eigen::Matrix<double, 6, 3> J;
    J << rig.ProjectJacobian(Y), rig.ProjectJacobian(Yc) * R;
    const Eigen::Vector3d step = (J.transpose() * J).llt().solve(J.transpose() * out.residual);
    Y += step;
    if (step.norm() < 1e-12 * Y.norm()) {
      out.residual << match.prev - rig.Project(Y), match.curr - rig.Project(R * Y + t);
      break;
    }
  }
  out.point = Y;
  out.ok = out.residual.allFinite();
  return out;
}

}  // namespace noisevo
