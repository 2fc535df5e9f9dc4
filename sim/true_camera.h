// The camera that actually takes the pictures: the nominal rig plus a calibration bias (sim/scenario.h).
//
// Left image:  x = X/Z, y = Y/Z, g = 1 + k1_L r^2 + k2_L r^4 (r^2 = x^2 + y^2), (uL, vL) = (f_L x g + cx_L,
// f_L y g + cy_L). Right image: Y_r = R_r (Y - (B', 0, 0)), then its own distortion and intrinsics: uR = f_R
// x_r g_r + cx_R. Each camera's (f, cx, cy, k1, k2) is the nominal plus the shared error plus its own. The measurement is (uL, uR, vL): a rectified matcher reports the left row; a rectification error
// therefore shows in uR (and so in the disparity and the depth), not as a second row coordinate. A border disparity error b adds b ((uL - cx) / cx)^2 to uR
// (cx nominal). With a zero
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
  // One camera's true intrinsics and distortion.
  struct Camera {
    double f, cx, cy, k1, k2;
    double Distortion(double x, double y) const {
      const double r2 = x * x + y * y;
      return 1.0 + r2 * (k1 + k2 * r2);
    }
  };

  StereoRig nominal_;
  StereoRig true_rig_;  // the shared errors (the left camera's intrinsics without its own)
  Camera left_, right_;
  Eigen::Matrix3d right_from_left_rotation_;
  bool exact_;
  double border_disparity_px_;
};

}  // namespace noisevo::sim
