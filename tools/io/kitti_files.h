// KITTI Odometry files: calib.txt (rows P0: and P1:, 12 numbers each) and poses files (12 numbers a line,
// row-major [R | t] of T_k = world_from_cam_k; '#' starts a comment line).
#pragma once

#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo::io {

// The rig of a calib.txt: f = P0[0,0], (cx, cy) = (P0[0,2], P0[1,2]), B = -P1[0,3] / P1[0,0]. calib.txt has
// no image size: width and height are taken as round(2 cx) x round(2 cy) unless the caller sets them (e.g.
// --image-size). Throws InputError naming the file and line for a missing row, a row without 12 numbers, fx
// != fy, or B <= 0.
StereoRig ReadCalib(const std::string& path);
std::string FormatCalib(const StereoRig& rig);

// Throws InputError naming the file and line for a line without 12 numbers, a non-finite value, or a rotation
// part that is not a rotation (|R^T R - I| > 1e-3 or det < 0). Rotations are projected onto SO(3).
std::vector<Rigid3> ReadPoses(const std::string& path);
std::string FormatPoses(const std::vector<Rigid3>& world_from_cam);

}  // namespace noisevo::io
