#include "sim/true_camera.h"

#include "estimators/geometry/so3.h"

namespace noisevo::sim {

TrueStereoCamera::TrueStereoCamera(const StereoRig& nominal, const CalibrationBias& bias)
    : nominal_(nominal), true_rig_(nominal), k1_(bias.k1), k2_(bias.k2), exact_(bias.IsZero()) {
  true_rig_.f += bias.focal_px;
  true_rig_.cx += bias.cx_px;
  true_rig_.cy += bias.cy_px;
  true_rig_.baseline += bias.baseline_m;
  right_from_left_rotation_ = ExpSO3(bias.right_rotation_deg * (M_PI / 180.0));
}

double TrueStereoCamera::Distortion(double x, double y) const {
  const double r2 = x * x + y * y;
  return 1.0 + r2 * (k1_ + k2_ * r2);
}

Eigen::Vector3d TrueStereoCamera::Project(const Eigen::Vector3d& Y) const {
  if (exact_) return nominal_.Project(Y);
  const Eigen::Vector4d z = ProjectBoth(Y);
  return {z[0], z[1], z[2]};
}

Eigen::Vector4d TrueStereoCamera::ProjectBoth(const Eigen::Vector3d& Y) const {
  const StereoRig& r = true_rig_;
  const double xl = Y.x() / Y.z(), yl = Y.y() / Y.z();
  const double gl = Distortion(xl, yl);
  const Eigen::Vector3d Yr = right_from_left_rotation_ * (Y - Eigen::Vector3d(r.baseline, 0, 0));
  const double xr = Yr.x() / Yr.z(), yr = Yr.y() / Yr.z();
  const double gr = Distortion(xr, yr);
  return {r.f * xl * gl + r.cx, r.f * xr * gr + r.cx, r.f * yl * gl + r.cy, r.f * yr * gr + r.cy};
}

bool TrueStereoCamera::Sees(const Eigen::Vector3d& Y, Eigen::Vector3d* z) const {
  if (!(Y.z() > 0.1)) return false;
  *z = Project(Y);
  return nominal_.InBothImages(*z) && z->x() > z->y();
}

}  // namespace noisevo::sim
