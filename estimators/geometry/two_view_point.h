// The best 3D point for one correspondence given a known motion: the structure half of two-view bundle
// adjustment.
//
// Minimises |z_prev - pi(Y)|^2 + |z_curr - pi(curr_from_prev * Y)|^2 over Y (d = 6 residuals, 3 unknowns) by
// Gauss-Newton from the triangulation of z_prev. With the true motion and Gaussian noise of covariance
// sigma^2 I, the squared residual at the optimum is sigma^2 chi^2 with 6 - 3 = 3 degrees of freedom (to first
// order) wherever the point is in the image, so any growth of the residual toward the image borders is
// calibration bias, not noise.
#pragma once

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo {

struct TwoViewPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // in frame k-1
  Vector6d residual = Vector6d::Zero();             // (z_prev - pi(Y), z_curr - pi(X Y))
  bool ok = false;  // false: z_prev not triangulable or the point left the cameras
};

TwoViewPoint RefinePointTwoView(const StereoRig& rig, const Rigid3& curr_from_prev, const StereoMatch& match,
                                int iterations = 5);

// The same from a given start (the frame k-1 triangulation) with the motion as R, t: for loops over many rows
// under one motion (no quaternion per row, no second triangulation). Identical numbers to the form above.
TwoViewPoint RefinePointTwoView(const StereoRig& rig, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                const StereoMatch& match, const Eigen::Vector3d& start, int iterations = 5);

}  // namespace noisevo
