// Readers for the datasets' own layouts (CONVENTIONS.md):
//   KITTI Odometry: ROOT/sequences/NN/{image_0/, image_1/, calib.txt, times.txt}, ROOT/poses/NN.txt where it
//   exists. New Tsukuba: camera_track.txt, one line a frame "X, Y, Z, A, B, C": the left camera's centre in cm
//   (not the baseline's midpoint the dataset's README states: a photometric check decides it, docs/real-data.md)
//   and Euler angles in degrees.
// Missing or malformed files are io::InputError naming the file.
#pragma once

#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo::frontend {

struct KittiSequence {
  std::string directory;                 // ROOT/sequences/NN
  StereoRig rig;                         // from calib.txt, image size from the first image
  std::vector<std::string> left, right;  // image paths, frame order
  std::vector<double> times;             // empty when times.txt is absent
  std::vector<Rigid3> ground_truth;      // empty when poses/NN.txt is absent
};

KittiSequence OpenKittiSequence(const std::string& root, const std::string& seq);

// New Tsukuba: ROOT/illumination/ILLUM/{left,right}/*.png (sorted by name; the dataset names them
// tsukuba_ILLUM_L_00001.png, ...) and ROOT/groundtruth/camera_track.txt; the rig is the dataset's (640 x 480,
// f = 615, (320, 240), B = 0.10 m). Returned in the same struct (times empty).
KittiSequence OpenTsukubaSequence(const std::string& root, const std::string& illumination);

// Where camera_track.txt's position is taken to be. kLeftCamera is what the images say (tests/
// tsukuba_convention_test.cc warps the exact disparity maps by the track); kBaselineMidpoint is the dataset
// README's wording, kept so that the test can show it is the worse model.
enum class TsukubaTrackOrigin { kLeftCamera, kBaselineMidpoint };

// world_from_cam of the LEFT camera per frame, in the KITTI camera convention (x right, y down, z forward),
// frame 0 rebased to the identity. Under kBaselineMidpoint the left camera sits half of `baseline_m` along
// the camera's -x from the track's position.
std::vector<Rigid3> ReadTsukubaCameraTrack(const std::string& path,
                                           TsukubaTrackOrigin origin = TsukubaTrackOrigin::kLeftCamera,
                                           double baseline_m = 0.10);

}  // namespace noisevo::frontend
