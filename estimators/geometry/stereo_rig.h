// The rectified stereo rig of CONVENTIONS.md: left camera = reference, fx = fy = f, principal point (cx, cy),
// baseline B > 0 m along the left camera's x axis, images W x H px.
//
//   pi(X, Y, Z) = (uL, uR, v) = (f X/Z + cx,  f (X - B)/Z + cx,  f Y/Z + cy),   disparity uL - uR = f B / Z
//   triangulation: Z = f B / (uL - uR),  X = (uL - cx) Z / f,  Y = (v - cy) Z / f
//
// Non-positive disparity cannot be triangulated: Triangulate() returns false and leaves the output alone.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>

namespace noisevo {

// One putative stereo correspondence between frames k-1 and k: z = [uL_prev, uR_prev, v_prev, uL, uR, v]
// (px).
struct StereoMatch {
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();  // (uL, uR, v) in frame k-1
  Eigen::Vector3d curr = Eigen::Vector3d::Zero();  // (uL, uR, v) in frame k
  // The match's descriptor distance (lower = more alike; the front end's Hamming distance of the temporal
  // match, or the simulator's model of it), NaN when unknown. Only PROSAC reads it, to order the rows.
  double distance = std::numeric_limits<double>::quiet_NaN();
  // The feature track the match belongs to (the same id in every pair the feature is matched in; -1: none).
  // Only the sliding-window refinement reads it, to join a feature's observations across pairs.
  std::int64_t track = -1;
};

struct StereoRig {
  double f = 718.856;  // focal length, px
  double cx = 607.1928;
  double cy = 185.2157;
  double baseline = 0.537;  // m
  int width = 1241;
  int height = 376;

  // The rig's parameters are usable: f, B > 0, image non-empty, all finite. Returns a reason when not.
  bool IsValid(std::string* why = nullptr) const;

  // (uL, uR, v) of a point in left-camera coordinates. Z must be non-zero.
  Eigen::Vector3d Project(const Eigen::Vector3d& Y) const {
    const double inv_z = 1.0 / Y.z();
    const double x = f * Y.x() * inv_z + cx;
    return {x, x - f * baseline * inv_z, f * Y.y() * inv_z + cy};
  }

  // d pi / d Y (3 x 3): rows uL, uR, v; columns X, Y, Z.
  Eigen::Matrix3d ProjectJacobian(const Eigen::Vector3d& Y) const;

  // The point seen at z = (uL, uR, v). False (output untouched) when the disparity is not positive or z is
  // not finite.
  bool Triangulate(const Eigen::Vector3d& z, Eigen::Vector3d* Y) const;

  // d Y / d z (3 x 3) of the triangulation at z (disparity must be positive).
  Eigen::Matrix3d TriangulateJacobian(const Eigen::Vector3d& z) const;

  // The disparity of a point at depth Z, and the disparity range D = f B / min_depth used for outlier
  // volumes.
  double DisparityAtDepth(double depth) const { return f * baseline / depth; }

  bool InImage(double u, double v) const { return u >= 0 && u < width && v >= 0 && v < height; }
  // Both the left (uL, v) and the right (uR, v) image points lie inside the image.
  bool InBothImages(const Eigen::Vector3d& z) const { return InImage(z.x(), z.z()) && InImage(z.y(), z.z()); }
};

// The two published presets: KITTI Odometry sequences 00-02 (calib_00-02.txt) and New Tsukuba.
StereoRig KittiRig();
StereoRig TsukubaRig();

}  // namespace noisevo
