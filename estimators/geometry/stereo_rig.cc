#include "estimators/geometry/stereo_rig.h"

#include <cmath>

namespace noisevo {

bool StereoRig::IsValid(std::string* why) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (!(std::isfinite(f) && f > 0)) return fail("focal length must be a positive number");
  if (!(std::isfinite(baseline) && baseline > 0)) return fail("baseline must be a positive number");
  if (!(std::isfinite(cx) && std::isfinite(cy))) return fail("principal point must be finite");
  if (width <= 0 || height <= 0) return fail("image size must be positive");
  return true;
}

Eigen::Matrix3d StereoRig::ProjectJacobian(const Eigen::Vector3d& Y) const {
  const double iz = 1.0 / Y.z();
  const double iz2 = iz * iz;
  Eigen::Matrix3d J;
  J << f * iz, 0, -f * Y.x() * iz2,              //
      f * iz, 0, -f * (Y.x() - baseline) * iz2,  //
      0, f * iz, -f * Y.y() * iz2;
  return J;
}

bool StereoRig::Triangulate(const Eigen::Vector3d& z, Eigen::Vector3d* Y) const {
  const double disparity = z.x() - z.y();
  if (!(disparity > 0) || !z.allFinite()) return false;
  const double depth = f * baseline / disparity;
  *Y = {(z.x() - cx) * depth / f, (z.z() - cy) * depth / f, depth};
  return true;
}

Eigen::Matrix3d StereoRig::TriangulateJacobian(const Eigen::Vector3d& z) const {
  const double d = z.x() - z.y();
  const double Z = f * baseline / d;
  // dZ/duL = -f B / d^2, dZ/duR = +f B / d^2.
  const double dZ_duL = -Z / d;
  const double dZ_duR = Z / d;
  const double xn = (z.x() - cx) / f;
  const double yn = (z.z() - cy) / f;
  Eigen::Matrix3d J;
  J << Z / f + xn * dZ_duL, xn * dZ_duR, 0,  //
      yn * dZ_duL, yn * dZ_duR, Z / f,       //
      dZ_duL, dZ_duR, 0;
  return J;
}

StereoRig KittiRig() {
  StereoRig rig;  // the defaults are KITTI 00-02: P0 = [718.856 0 607.1928; 0 718.856 185.2157], P1[0,3] =
                  // -386.1448
  rig.baseline = 386.1448 / 718.856;
  return rig;
}

StereoRig TsukubaRig() {
  StereoRig rig;
  rig.f = 615.0;
  rig.cx = 320.0;
  rig.cy = 240.0;
  rig.baseline = 0.10;
  rig.width = 640;
  rig.height = 480;
  return rig;
}

}  // namespace noisevo
