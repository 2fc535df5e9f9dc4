// The options of one simulated experiment: rig, calibration bias, trajectory, scene, inlier noise and
// outliers.
//
// Every field maps one-to-one onto a scenario YAML key (docs/scenarios.md); the file is parsed in one place
// (tools/io/scenario_yaml.cc), and this library never sees YAML. Defaults are the KITTI-like scenario.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "estimators/geometry/enum_names.h"
#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo::sim {

// One camera's own calibration error, on top of the errors both cameras share (each camera of a real rig is
// calibrated on its own: an error in one camera's distortion is what breaks the epipolar rows at the borders).
struct CameraBias {
  double focal_px = 0.0, cx_px = 0.0, cy_px = 0.0, k1 = 0.0, k2 = 0.0;
  bool IsZero() const { return focal_px == 0 && cx_px == 0 && cy_px == 0 && k1 == 0 && k2 == 0; }
};

// The true rig differs from the nominal (published) one by these amounts: the measurements are made with the
// true rig, the estimators are given the nominal one. All zero = no bias. Camera c's error is the shared one
// plus its own (left, right).
struct CalibrationBias {
  double focal_px = 0.0;    // true f - nominal f
  double cx_px = 0.0;       // true cx - nominal cx
  double cy_px = 0.0;       // true cy - nominal cy
  double baseline_m = 0.0;  // true B - nominal B
  double k1 = 0.0;  // radial distortion left in the images (both cameras): x_d = x (1 + k1 r^2 + k2 r^4)
  double k2 = 0.0;
  // An even, disparity-only error at the image borders (what the real KITTI sequences show; docs/simulator.md):
  // the measured uR is larger by b ((uL - cx) / cx)^2 px, so the disparity is short by that much at the borders
  // and exact at the centre column. Not a lens parameter: the twin of a real sequence fits it (noisevo twin).
  double border_disparity_px = 0.0;
  Eigen::Vector3d right_rotation_deg =
      Eigen::Vector3d::Zero();  // rectification error: rotation vector of the right camera
  CameraBias left, right;       // each camera's own errors, added to the shared ones

  bool IsZero() const {
    return focal_px == 0 && cx_px == 0 && cy_px == 0 && baseline_m == 0 && k1 == 0 && k2 == 0 &&
           border_disparity_px == 0 && right_rotation_deg.isZero() && left.IsZero() && right.IsZero();
  }
};

enum class TrajectoryType { kCar, kHandheld, kReplay };

struct TrajectoryOptions {
  TrajectoryType type = TrajectoryType::kCar;
  int frames = 50;  // number of frames (poses); pairs = frames - 1
  double frame_rate_hz = 10.0;
  // car: forward along the camera z axis at speed_mps, yawing about the (downward) camera y axis at
  // yaw_rate = yaw_rate_mean + yaw_rate_amplitude * sin(2 pi t / yaw_period), plus small pitch and roll
  // jitter.
  double speed_mps = 10.0;
  double yaw_rate_mean_deg_s = 0.0;
  double yaw_rate_amplitude_deg_s = 15.0;
  double yaw_period_s = 8.0;
  double pitch_jitter_deg = 0.05;  // standard deviation per frame
  double roll_jitter_deg = 0.05;
  // handheld: a smooth random walk of about step_m metres and rot_step_deg degrees per frame.
  double step_m = 0.01;
  double rot_step_deg = 0.2;
  // replay: the poses of a KITTI poses file (filled in by the loader), frames [first_frame, last_frame],
  // rebased so that the first one is the identity.
  std::string poses_file;
  int first_frame = 0;
  int last_frame = -1;  // -1: to the end
  std::vector<Rigid3> replay_world_from_cam;
};

enum class SceneType { kRandom, kStreet, kPoints };
enum class OutlierKind { kNone = 0, kUniform, kNearMiss, kWrongDisparity, kCluster };

// One row of a points scene (the twin of a real sequence, noisevo twin; docs/file-formats.md#points): pair k's
// row of a point given in the trajectory's world frame (frame 0's camera), its feature track (-1: a row of
// this pair alone; rows of one track share the point and their frame-k measurement), and its status: an
// inlier (kNone), or an outlier of that kind made from the point's clean measurements.
struct ScenePoint {
  int pair = 1;
  std::int64_t track = -1;
  Eigen::Vector3d world = Eigen::Vector3d::Zero();
  OutlierKind kind = OutlierKind::kNone;
};
enum class DepthDistribution { kUniform, kInverseUniform, kLogUniform };

struct SceneOptions {
  SceneType type = SceneType::kStreet;
  int points_per_pair = 1000;  // putative correspondences per pair, inliers and outliers together
  double min_depth_m = 2.0;    // points outside [min, max] depth in either frame are not kept
  double max_depth_m = 60.0;
  DepthDistribution depth_distribution = DepthDistribution::kInverseUniform;  // random scene only
  // street scene, in the previous camera's frame (y down): road plane y = camera_height_m, facades x = -left,
  // x = +right up to facade_height_m above the road; rays that hit nothing within max_depth are dropped
  // (sky).
  double camera_height_m = 1.65;
  double left_facade_m = 8.0;
  double right_facade_m = 8.0;
  double facade_height_m = 12.0;
  // points: every pair's rows are given, one a row of scene.points_file (filled in by the loader); the
  // file's rows set each pair's row count and status, so points_per_pair and outliers.rate are not used.
  std::string points_file;
  std::vector<ScenePoint> points;
};

enum class NoiseDistribution { kGaussian, kStudentT, kLaplace, kGaussianMixture };

// Inlier noise on each measured (uL, uR, v), drawn independently for frame k-1 and frame k:
//   e = s(u, v) * s_frame * L * w,   L L^T = Sigma (covariance_px2, or sigma_px^2 I),
// w with unit covariance per component for Gaussian and Laplace; for Student-t w = g / sqrt(chi2_nu / nu)
// (Sigma is then the scale matrix, covariance nu/(nu-2) Sigma). s(u, v) = 1 + radial_gain (r / r_max)^2 with
// r the distance from the principal point and r_max the half diagonal; s_frame = episode_factor in the frames
// of an episode, else 1.
struct NoiseOptions {
  NoiseDistribution distribution = NoiseDistribution::kGaussian;
  double sigma_px = 0.5;
  std::optional<Eigen::Matrix3d> covariance_px2;  // full covariance over (uL, uR, v); overrides sigma_px
  double student_t_dof = 3.0;
  // gaussian_mixture: each measurement is N(0, Sigma) with probability 1 - mixture_fraction, else
  // N(0, mixture_factor^2 Sigma) (mixed-scale noise: a detector's coarse octaves).
  double mixture_fraction = 0.25;
  double mixture_factor = 5.0;
  double radial_gain = 0.0;
  double episode_probability = 0.0;  // probability that a frame is an episode (e.g. motion blur)
  double episode_factor = 4.0;

  Eigen::Matrix3d Covariance() const {
    return covariance_px2 ? *covariance_px2
                          : Eigen::Matrix3d(sigma_px * sigma_px * Eigen::Matrix3d::Identity());
  }
};

// Each row is an outlier with probability `rate`; its kind is drawn with the given weights.
struct OutlierOptions {
  double rate = 0.3;
  double weight_uniform = 1.0;          // current measurement uniform over the image and the disparity range
  double weight_near_miss = 0.0;        // current measurement a few px off (repeated texture)
  double weight_wrong_disparity = 0.0;  // a wrong stereo match in one of the two frames
  double weight_cluster = 0.0;          // a coherent object that moves on its own (a car)
  double near_miss_min_px = 2.0;
  double near_miss_max_px = 6.0;
  double wrong_disparity_min_px = 2.0;
  double wrong_disparity_max_px = 20.0;
  Eigen::Vector3d cluster_translation_m =
      Eigen::Vector3d(0.5, 0.0, 1.0);  // the object's own motion per frame
  double cluster_rotation_deg = 2.0;   // about the vertical axis
  double cluster_radius_px = 80.0;     // image extent of the object
};

// A descriptor distance for every row (beyond the paper: PROSAC orders the rows by it; the estimators read
// nothing else of it). Off by default. Hamming distances of A-KAZE's 486-bit MLDB descriptors, drawn
// N(mean, sd) per row, rounded and clipped to [0, 486]; the defaults are what the front end measured on 12
// rendered KITTI-sized frames (docs/real-data.md): temporal matches within 3 px of their exact projections
// 33 +- 18 bits, gross errors (> 10 px) 71 +- 30.
struct MatchDistanceOptions {
  bool enabled = false;
  double inlier_mean = 33.0, inlier_sd = 18.0;
  double outlier_mean = 71.0, outlier_sd = 30.0;
};

// Feature tracks across frames (beyond the paper): the static inlier points of consecutive pairs are shared, as a
// real front end tracks a feature through several frames. A track is born in frame b with a geometric length
// L >= 2 of mean `mean_length` frames (capped at 4 x mean_length), lives while the point stays in view and in
// the depth range, and each of its observations is drawn once: its frame-k measurement is the curr of pair k and
// the prev of pair k + 1. Off unless the block is present (docs/simulator.md).
struct TrackOptions {
  bool enabled = false;
  double mean_length = 5.2;  // frames a tracked feature is seen in, on average: A-KAZE on real KITTI 07 (5.23)
};

struct Scenario {
  std::string name = "kitti_like";
  std::string description;
  std::uint64_t seed = 1;
  StereoRig rig = KittiRig();  // the nominal rig: written to calib.txt, given to the estimators
  CalibrationBias bias;
  TrajectoryOptions trajectory;
  SceneOptions scene;
  NoiseOptions noise;
  OutlierOptions outliers;
  MatchDistanceOptions match_distance;
  TrackOptions tracks;
};

struct ScenarioIssue {
  std::string key;   // the scenario key at fault, dotted (e.g. "noise.sigma_px")
  std::string what;  // what it must be
};
// The first field outside its allowed range, if any.
std::optional<ScenarioIssue> FindScenarioIssue(const Scenario& s);
// Checks the ranges a scenario's fields must be in. Returns an empty string when valid, else what is wrong,
// naming the scenario key (e.g. "noise.sigma_px must be >= 0").
std::string CheckScenario(const Scenario& s);

const char* ToString(OutlierKind kind);

}  // namespace noisevo::sim

namespace noisevo {

// The scenario file's names of the simulator's enums (tools/io/scenario_yaml.cc reads and writes them).
template <>
struct EnumNameTable<sim::TrajectoryType> {
  static constexpr std::pair<sim::TrajectoryType, const char*> kNames[] = {
      {sim::TrajectoryType::kCar, "car"}, {sim::TrajectoryType::kHandheld, "handheld"},
      {sim::TrajectoryType::kReplay, "replay"}};
};
template <>
struct EnumNameTable<sim::SceneType> {
  static constexpr std::pair<sim::SceneType, const char*> kNames[] = {{sim::SceneType::kRandom, "random"},
                                                                      {sim::SceneType::kStreet, "street"},
                                                                      {sim::SceneType::kPoints, "points"}};
};
template <>
struct EnumNameTable<sim::DepthDistribution> {
  static constexpr std::pair<sim::DepthDistribution, const char*> kNames[] = {
      {sim::DepthDistribution::kUniform, "uniform"}, {sim::DepthDistribution::kInverseUniform, "inverse_uniform"},
      {sim::DepthDistribution::kLogUniform, "log_uniform"}};
};
template <>
struct EnumNameTable<sim::NoiseDistribution> {
  static constexpr std::pair<sim::NoiseDistribution, const char*> kNames[] = {
      {sim::NoiseDistribution::kGaussian, "gaussian"}, {sim::NoiseDistribution::kStudentT, "student_t"},
      {sim::NoiseDistribution::kLaplace, "laplace"}, {sim::NoiseDistribution::kGaussianMixture, "gaussian_mixture"}};
};

}  // namespace noisevo

