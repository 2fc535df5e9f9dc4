// A renderer of rectified stereo images with exact truth: a textured, piecewise-planar street (a road plane
// and facade quads following the trajectory) seen along any simulator trajectory, through the TRUE rig of a
// scenario (its calibration bias included), written in the KITTI Odometry layout with the NOMINAL
// calibration.
//
// Scene (world = frame 0, camera axes: x right, y down, z forward): the road y = camera_height_m; every
// `facade_spacing_m` of path, two vertical facade quads at +-left/right_facade_m from the path, up to
// facade_height_m above the road, joined into a continuous wall. Rays that hit nothing within max_depth are
// sky (flat gray). Texture: a real image (by default KITTI sequence 07's first frame from ../shared/data)
// tiled over each surface at `texture_px_per_m`, or procedural value noise. Each pixel is one ray through its
// centre; the texture is mip-mapped (the pyramid level follows the ray's footprint on the surface) and read
// bilinearly, so that distant texture blurs instead of aliasing into noise that no detector could localise.
// Camera: pixel -> normalised coordinates through the true intrinsics, radial distortion removed by
// fixed-point iteration, the right camera rotated by the true rectification error and offset by the true
// baseline.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "sim/scenario.h"

namespace noisevo::frontend {

struct RenderOptions {
  double sensor_noise = 1.0;     // Gaussian noise on each pixel, gray levels (0-255)
  double blur_sigma_px = 0.0;    // Gaussian blur before the noise (0: none)
  double exposure_jitter = 0.0;  // per-frame gain 1 + exposure_jitter * N(0, 1), both images alike
  double texture_px_per_m = 100.0;
  double facade_spacing_m = 10.0;
  std::string texture_path;  // empty: procedural texture
  std::string Check() const;
};

struct RenderedFrame {
  cv::Mat left, right;  // 8-bit gray
  cv::Mat
      depth_left;  // 32-bit float: depth Z (m) of each left pixel's hit in the frame's left camera, 0 for sky
};

class StreetRenderer {
 public:
  // Throws std::invalid_argument for an unusable texture or options.
  StreetRenderer(const sim::Scenario& scenario, std::vector<Rigid3> world_from_cam,
                 const RenderOptions& options);
  RenderedFrame Render(int frame) const;
  int num_frames() const { return static_cast<int>(world_from_cam_.size()); }

 private:
  struct Quad {
    Eigen::Vector3d a, b;  // bottom corners on the road (world)
    double along0;         // texture coordinate along the wall at a (m)
  };
  // Gray value and depth (along the camera's z) of a ray from `origin` with direction `dir` (world).
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* gray, double* t) const;
  // Bilinear lookup at (s, t) metres in the pyramid level that matches a footprint of `footprint_px` texture
  // pixels per image pixel (mip-mapping: distant, grazing surfaces read a blurred level instead of aliasing).
  double Texture(double s, double t, double footprint_px) const;
  Eigen::Vector3d PixelRay(double u, double v, bool right) const;  // in that camera's frame, z = 1

  sim::Scenario s_;
  std::vector<Rigid3> world_from_cam_;
  RenderOptions o_;
  StereoRig true_rig_;
  Eigen::Matrix3d right_from_left_;
  std::vector<Quad> quads_;
  std::vector<cv::Mat> texture_;  // CV_32F pyramid, level 0 = full resolution
};

}  // namespace noisevo::frontend
