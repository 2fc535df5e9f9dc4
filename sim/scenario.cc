#include "sim/scenario.h"

#include <cmath>
#include <string>
#include <utility>

namespace noisevo::sim {

const char* ToString(OutlierKind kind) {
  switch (kind) {
    case OutlierKind::kNone:
      return "none";
    case OutlierKind::kUniform:
      return "uniform";
    case OutlierKind::kNearMiss:
      return "near_miss";
    case OutlierKind::kWrongDisparity:
      return "wrong_disparity";
    case OutlierKind::kCluster:
      return "cluster";
  }
  return "?";
}

std::optional<ScenarioIssue> FindScenarioIssue(const Scenario& s) {
  std::string why;
  if (!s.rig.IsValid(&why)) return ScenarioIssue{"rig", why};
  // Every calibration error is a finite number (found by fuzzing: k1 = .inf was accepted, and the scenario it
  // wrote back was refused).
  const CalibrationBias& b = s.bias;
  const std::pair<const char*, double> shared[] = {
      {"focal_px", b.focal_px}, {"cx_px", b.cx_px},  {"cy_px", b.cy_px},   {"baseline_m", b.baseline_m},
      {"k1", b.k1},             {"k2", b.k2},        {"right_rotation_deg", b.right_rotation_deg.x()},
      {"right_rotation_deg", b.right_rotation_deg.y()}, {"right_rotation_deg", b.right_rotation_deg.z()}};
  for (const auto& [key, value] : shared)
    if (!std::isfinite(value)) return ScenarioIssue{std::string("calibration_bias.") + key, "must be a finite number"};
  for (const auto& [camera, c] : {std::pair<const char*, const CameraBias*>{"left", &b.left}, {"right", &b.right}}) {
    const std::pair<const char*, double> own[] = {
        {"focal_px", c->focal_px}, {"cx_px", c->cx_px}, {"cy_px", c->cy_px}, {"k1", c->k1}, {"k2", c->k2}};
    for (const auto& [key, value] : own)
      if (!std::isfinite(value))
        return ScenarioIssue{std::string("calibration_bias.") + camera + "." + key, "must be a finite number"};
  }
  if (!(s.rig.f + s.bias.focal_px > 0))
    return ScenarioIssue{"calibration_bias.focal_px", "leaves a non-positive true focal length"};
  if (!(s.rig.f + s.bias.focal_px + s.bias.left.focal_px > 0))
    return ScenarioIssue{"calibration_bias.left.focal_px", "leaves a non-positive true left focal length"};
  if (!(s.rig.f + s.bias.focal_px + s.bias.right.focal_px > 0))
    return ScenarioIssue{"calibration_bias.right.focal_px", "leaves a non-positive true right focal length"};
  if (!std::isfinite(s.bias.border_disparity_px) || std::abs(s.bias.border_disparity_px) > 100)
    return ScenarioIssue{"calibration_bias.border_disparity_px", "must be a number of px within [-100, 100]"};
  if (!(s.rig.baseline + s.bias.baseline_m > 0))
    return ScenarioIssue{"calibration_bias.baseline_m", "leaves a non-positive true baseline"};
  const auto& t = s.trajectory;
  if (t.type != TrajectoryType::kReplay && t.frames < 2)
    return ScenarioIssue{"trajectory.frames", "must be >= 2"};
  if (!(t.frame_rate_hz > 0)) return ScenarioIssue{"trajectory.frame_rate_hz", "must be > 0"};
  if (!(t.yaw_period_s > 0)) return ScenarioIssue{"trajectory.yaw_period_s", "must be > 0"};
  if (!(t.speed_mps >= 0)) return ScenarioIssue{"trajectory.speed_mps", "must be >= 0"};
  if (!(t.step_m >= 0)) return ScenarioIssue{"trajectory.step_m", "must be >= 0"};
  if (!(t.pitch_jitter_deg >= 0 && t.roll_jitter_deg >= 0))
    return ScenarioIssue{"trajectory.pitch_jitter_deg", "(and roll_jitter_deg) must be >= 0"};
  const auto& sc = s.scene;
  if (sc.points_per_pair < 1 || sc.points_per_pair > 1000000)
    return ScenarioIssue{"scene.points_per_pair", "must be in [1, 1000000]"};
  if (!(sc.min_depth_m > 0)) return ScenarioIssue{"scene.min_depth_m", "must be > 0"};
  if (!(sc.max_depth_m > sc.min_depth_m))
    return ScenarioIssue{"scene.max_depth_m", "must be > scene.min_depth_m"};
  if (!(sc.camera_height_m > 0)) return ScenarioIssue{"scene.camera_height_m", "must be > 0"};
  if (!(sc.left_facade_m > 0 && sc.right_facade_m > 0))
    return ScenarioIssue{"scene.left_facade_m", "and right_facade_m distances must be > 0"};
  if (sc.type == SceneType::kPoints) {
    // The file's own lines are checked by its reader (tools/io/points_csv.cc); here what needs the trajectory.
    if (sc.points.empty()) return ScenarioIssue{"scene.points_file", "a points scene needs its points (none were loaded)"};
    const int frames = t.frames;  // a replay's, as its loader counted them (the simulator checks again)
    for (size_t i = 0; i < sc.points.size(); ++i) {
      const ScenePoint& p = sc.points[i];
      if (p.pair < 1 || p.pair >= frames)
        return ScenarioIssue{"scene.points_file", "row " + std::to_string(i + 1) + ": pair " + std::to_string(p.pair) +
                                                      " is outside the trajectory's pairs 1.." + std::to_string(frames - 1)};
      if (!p.world.allFinite()) return ScenarioIssue{"scene.points_file", "row " + std::to_string(i + 1) + ": a coordinate is not finite"};
      if (p.kind == OutlierKind::kCluster)
        return ScenarioIssue{"scene.points_file", "row " + std::to_string(i + 1) + ": kind cluster needs a moving object, which a points scene has not"};
    }
  }
  const auto& n = s.noise;
  if (!(n.sigma_px >= 0)) return ScenarioIssue{"noise.sigma_px", "must be >= 0"};
  if (n.covariance_px2) {
    const Eigen::Matrix3d& C = *n.covariance_px2;
    if (!C.allFinite() || (C - C.transpose()).cwiseAbs().maxCoeff() > 1e-12)
      return ScenarioIssue{"noise.covariance_px2", "must be symmetric"};
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues().minCoeff() < 0)
      return ScenarioIssue{"noise.covariance_px2", "must be positive semi-definite"};
  }
  if (!(n.student_t_dof > 2)) return ScenarioIssue{"noise.student_t_dof", "must be > 2 (finite variance)"};
  if (!(n.mixture_fraction >= 0 && n.mixture_fraction <= 1))
    return ScenarioIssue{"noise.mixture_fraction", "must be in [0, 1]"};
  if (!(n.mixture_factor > 0 && n.mixture_factor <= 1000))
    return ScenarioIssue{"noise.mixture_factor", "must be in (0, 1000]"};
  if (!(n.radial_gain >= 0)) return ScenarioIssue{"noise.radial_gain", "must be >= 0"};
  if (!(n.episode_probability >= 0 && n.episode_probability <= 1))
    return ScenarioIssue{"noise.episode_probability", "must be in [0, 1]"};
  if (!(n.episode_factor > 0)) return ScenarioIssue{"noise.episode_factor", "must be > 0"};
  const auto& o = s.outliers;
  if (!(o.rate >= 0 && o.rate <= 1)) return ScenarioIssue{"outliers.rate", "must be in [0, 1]"};
  const double w = o.weight_uniform + o.weight_near_miss + o.weight_wrong_disparity + o.weight_cluster;
  if (!(o.weight_uniform >= 0 && o.weight_near_miss >= 0 && o.weight_wrong_disparity >= 0 &&
        o.weight_cluster >= 0))
    return ScenarioIssue{"outliers.weights", "must be >= 0"};
  if (o.rate > 0 && !(w > 0))
    return ScenarioIssue{"outliers.weights", "need at least one positive weight when rate > 0"};
  if (!(o.near_miss_min_px > 0 && o.near_miss_max_px >= o.near_miss_min_px))
    return ScenarioIssue{"outliers.near_miss_px", "must be 0 < min <= max"};
  if (!(o.wrong_disparity_min_px > 0 && o.wrong_disparity_max_px >= o.wrong_disparity_min_px))
    return ScenarioIssue{"outliers.wrong_disparity_px", "must be 0 < min <= max"};
  if (!(o.cluster_radius_px > 0)) return ScenarioIssue{"outliers.cluster_radius_px", "must be > 0"};
  const auto& d = s.match_distance;
  for (double m : {d.inlier_mean, d.outlier_mean})
    if (!(m >= 0 && m <= 486)) return ScenarioIssue{"match_distance", "means must be in [0, 486] bits"};
  for (double sd : {d.inlier_sd, d.outlier_sd})
    if (!(sd >= 0 && sd <= 486)) return ScenarioIssue{"match_distance", "sds must be in [0, 486] bits"};
  if (s.tracks.enabled && !(s.tracks.mean_length >= 2 && s.tracks.mean_length <= 100))
    return ScenarioIssue{"tracks.mean_length", "must be in [2, 100] frames"};
  // A track's id holds its index within its frame's births in 20 bits (sim/simulator.h): the births per frame,
  // 3 n (1 - rate) / (m - 1) + 1, must stay below 2^20.
  if (s.tracks.enabled &&
      !(3.0 * s.scene.points_per_pair * (1.0 - s.outliers.rate) / (s.tracks.mean_length - 1.0) + 2 < (1 << 20)))
    return ScenarioIssue{"tracks.mean_length", "too short for scene.points_per_pair: more than 2^20 track births a frame"};
  return std::nullopt;
}

std::string CheckScenario(const Scenario& s) {
  const auto issue = FindScenarioIssue(s);
  return issue ? issue->key + " " + issue->what : std::string();
}

}  // namespace noisevo::sim
