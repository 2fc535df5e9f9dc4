// EuRoC MAV (ASL layout): ROOT/mav0/cam0, cam1 with data/<timestamp_ns>.png, data.csv ("#timestamp [ns],filename")
// and sensor.yaml (pinhole intrinsics [fu, fv, cu, cv], radial-tangential distortion [k1, k2, p1, p2], T_BS the
// camera-to-body transform, resolution). The raw images are not rectified: EurocRectifier rectifies them with
// OpenCV (stereoRectify with zero disparity at infinity, alpha 0, then remap), from the calibration as given or
// with a known error injected into it. Missing or malformed files are io::InputError naming the file.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim/calibration_error.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo::frontend {

struct EurocCamera {
  double fu = 0, fv = 0, cu = 0, cv = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  Eigen::Matrix4d body_from_camera = Eigen::Matrix4d::Identity();  // T_BS
  int width = 0, height = 0;
};

struct EurocSequence {
  std::string root;  // the folder holding mav0/
  EurocCamera cam0, cam1;
  std::vector<std::string> left, right;  // image paths of the frames both cameras have, in time order
  std::vector<std::int64_t> times_ns;
};

// One camera's DIR/sensor.yaml (pinhole, radial-tangential): io::InputError naming the file and key otherwise.
EurocCamera ReadEurocCamera(const std::string& dir);
// root: the folder holding mav0/, or mav0/ itself.
EurocSequence OpenEurocSequence(const std::string& root);

// A known error put into the calibration that the images are rectified with (the images stay as recorded):
// k1 added to both cameras' k1; the right camera's extrinsic rotation turned by (pitch, yaw, roll) degrees about
// its own x, y, z axes; the baseline scaled by (1 + baseline_rel); the right camera's principal point moved by
// (cx_px, cy_px).
// An injected calibration error (sim/calibration_error.h: its fields, keys and the simulator's equivalent).
using CalibrationError = sim::CalibrationError;
// "k1=0.01,roll_deg=0.05": sim::kCalibrationErrorKeys; io::InputError naming the key otherwise.
CalibrationError ParseCalibrationError(const std::string& text);

class EurocRectifier {
 public:
  // `intrinsics_of`, if given, fixes the rectified f, cx, cy to that rectifier's (the error then changes only
  // the geometry, not the rectified camera that stereoRectify would choose for it).
  EurocRectifier(const EurocSequence& sequence, const CalibrationError& error = {},
                 const EurocRectifier* intrinsics_of = nullptr);
  // The rectified rig: f, cx, cy of the common rectified camera, baseline = -P2(0,3) / P2(0,0), image size.
  const StereoRig& rig() const { return rig_; }
  void Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right, cv::Mat* left, cv::Mat* right) const;
  // The raw pixel behind a rectified one (bilinear in the rectification maps), and a raw pixel's rectified
  // position (cv::undistortPoints with this rectification). left = true for cam0.
  cv::Point2d RawFromRectified(const cv::Point2d& p, bool left) const;
  cv::Point2d RectifiedFromRaw(const cv::Point2d& p, bool left) const;

 private:
  StereoRig rig_;
  cv::Mat K_[2], D_[2], R_[2], P_[2], map_x_[2], map_y_[2];
};

}  // namespace noisevo::frontend
