#include "sim/true_camera.h"

#include "estimators/geometry/so3.h"

namespace noisevo::sim {

TrueStereoCamera::TrueStereoCamera(const StereoRig& nominal, const CalibrationBias& bias)
    : nominal_(nominal), true_rig_(nominal), exact_(bias.IsZero()),
      border_disparity_px_(bias.border_disparity_px) {
  true_rig_.f += bias.focal_px;
  true_rig_.cx += bias.cx_px;
  true_rig_.cy += bias.cy_px;
  true_rig_.baseline += bias.baseline_m;
  right_from_left_rotation_ = ExpSO3(bias.right_rotation_deg * (M_PI / 180.0));
  const auto camera = [&](const CameraBias& own) {
    return Camera{true_rig_.f + own.focal_px, true_rig_.cx + own.cx_px, true_rig_.cy + own.cy_px, bias.k1 + own.k1,
                  bias.k2 + own.k2};
  };
  left_ = camera(bias.left);
  right_ = camera(bias.right);
}

Eigen::Vector3d TrueStereoCamera::Project(const Eigen::Vector3d& Y) const {
  if (exact_) return nominal_.Project(Y);
  const Eigen::Vector4d z = ProjectBoth(Y);
  return {z[0], z[1], z[2]};
}

Eigen::Vector4d TrueStereoCamera::ProjectBoth(const Eigen::Vector3d& Y) const {
  const double xl = Y.x() / Y.z(), yl = Y.y() / Y.z();
  const double gl = left_.Distortion(xl, yl);
  const Eigen::Vector3d Yr = right_from_left_rotation_ * (Y - Eigen::Vector3d(true_rig_.baseline, 0, 0));
  const double xr = Yr.x() / Yr.z(), yr = Yr.y() / Yr.z();
  const double gr = right_.Distortion(xr, yr);
  const double ul = left_.f * xl * gl + left_.cx;
  const double border = (ul - nominal_.cx) / nominal_.cx;
  return {ul, right_.f * xr * gr + right_.cx + border_disparity_px_ * border * border, left_.f * yl * gl + left_.cy,
          right_.f * yr * gr + right_.cy};
}

bool TrueStereoCamera::Sees(const Eigen::Vector3d& Y, Eigen::Vector3d* z) const {
  if (!(Y.z() > 0.1)) return false;
  *z = Project(Y);
  return nominal_.InBothImages(*z) && z->x() > z->y();
}

}  // namespace noisevo::sim
