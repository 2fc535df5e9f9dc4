// The camera that actually takes the pictures: the nominal rig plus a calibration bias (sim/scenario.h).
//
// Left image:  x = X/Z, y = Y/Z, g = 1 + k1 r^2 + k2 r^4 (r^2 = x^2 + y^2), (uL, vL) = (f' x g + cx', f' y g
// + cy'). Right image: Y_r = R_r (Y - (B', 0, 0)), then the same distortion and intrinsics: uR = f' x_r g_r +
// cx'. The measurement is (uL, uR, vL): a rectified matcher reports the left row; a rectification error
// therefore shows in uR (and so in the disparity and the depth), not as a second row coordinate. With a zero
// bias this is exactly StereoRig::Project of the nominal rig.
#pragma once

#include <Eigen/Core>

#include "estimators/geometry/stereo_rig.h"
#include "sim/scenario.h"

namespace noisevo::sim {

class TrueStereoCamera {
 public:
  TrueStereoCamera(const StereoRig& nominal, const CalibrationBias& bias);

  Eigen::Vector3d Project(const Eigen::Vector3d& Y) const;
  // (uL, uR, vL, vR): with the right image's row too, which the measurement drops (for predicting what a
  // calibration error does to vL - vR on real images: docs/real-data.md).
  Eigen::Vector4d ProjectBoth(const Eigen::Vector3d& Y) const;
  // Point in front of both cameras and its (uL, v) and (uR, v) inside the image.
  bool Sees(const Eigen::Vector3d& Y, Eigen::Vector3d* z) const;

  const StereoRig& true_rig() const { return true_rig_; }
  const StereoRig& nominal_rig() const { return nominal_; }

 private:
  double Distortion(double x, double y) const;

  StereoRig nominal_;
  StereoRig true_rig_;
  double k1_, k2_;
  Eigen::Matrix3d right_from_left_rotation_;
  bool exact_;
};

}  // namespace noisevo::sim
