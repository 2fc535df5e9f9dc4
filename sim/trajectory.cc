#include "sim/trajectory.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"

namespace noisevo::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::vector<Rigid3> CarTrajectory(const TrajectoryOptions& o, std::uint64_t seed) {
  std::vector<Rigid3> poses;
  poses.reserve(o.frames);
  const double dt = 1.0 / o.frame_rate_hz;
  double heading = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  for (int k = 0; k < o.frames; ++k) {
    const double t = k * dt;
    if (k > 0) {
      // Integrate the heading at mid-step, then move along it.
      const double t_mid = t - 0.5 * dt;
      const double yaw_rate =
          o.yaw_rate_mean_deg_s + o.yaw_rate_amplitude_deg_s * std::sin(2.0 * M_PI * t_mid / o.yaw_period_s);
      heading += yaw_rate * kDeg * dt;
      position += o.speed_mps * dt * Eigen::Vector3d(std::sin(heading), 0.0, std::cos(heading));
    }
    Rng rng = Rng::For(seed, k, 0, RngPurpose::kTrajectory);
    const double pitch = k == 0 ? 0.0 : o.pitch_jitter_deg * kDeg * rng.Normal();
    const double roll = k == 0 ? 0.0 : o.roll_jitter_deg * kDeg * rng.Normal();
    // Yaw about the camera's y axis (down), pitch about x, roll about z.
    const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0, heading, 0)) * ExpSO3(Eigen::Vector3d(pitch, 0, 0)) *
                              ExpSO3(Eigen::Vector3d(0, 0, roll));
    poses.emplace_back(R, position);
  }
  return poses;
}

std::vector<Rigid3> HandheldTrajectory(const TrajectoryOptions& o, std::uint64_t seed) {
  std::vector<Rigid3> poses;
  poses.reserve(o.frames);
  poses.push_back(Rigid3::Identity());
  Eigen::Vector3d direction(0.3, 0.0, 1.0);
  Eigen::Vector3d spin(0.0, 1.0, 0.2);
  direction.normalize();
  spin.normalize();
  for (int k = 1; k < o.frames; ++k) {
    Rng rng = Rng::For(seed, k, 0, RngPurpose::kTrajectory);
    // Directions wander slowly: a smooth hand-held motion, not white noise.
    // One draw a statement: the order of a call's arguments is unspecified (GCC draws the last first, clang the
    // first), so draws inside one call gave each compiler other numbers. This is GCC's order, the one every
    // result shipped so far was made with.
    const auto wander = [&rng] {
      const double z = rng.Normal();
      const double y = rng.Normal();
      const double x = rng.Normal();
      return Eigen::Vector3d(x, y, z);
    };
    direction = (direction + 0.25 * wander()).normalized();
    spin = (spin + 0.25 * wander()).normalized();
    const Rigid3 prev_from_curr(ExpSO3(o.rot_step_deg * kDeg * spin), o.step_m * direction);
    poses.push_back(poses.back() * prev_from_curr);
  }
  return poses;
}

std::vector<Rigid3> ReplayTrajectory(const TrajectoryOptions& o) {
  const int n = static_cast<int>(o.replay_world_from_cam.size());
  if (n == 0) throw std::invalid_argument("trajectory.poses_file: no poses were loaded");
  const int last = o.last_frame < 0 ? n - 1 : o.last_frame;
  if (o.first_frame < 0 || o.first_frame >= n || last >= n || last <= o.first_frame) {
    throw std::invalid_argument("trajectory: frame range [" + std::to_string(o.first_frame) + ", " +
                                std::to_string(last) + "] is outside the " + std::to_string(n) +
                                " poses of trajectory.poses_file (or has fewer than 2 frames)");
  }
  const Rigid3 first_inv = o.replay_world_from_cam[o.first_frame].Inverse();
  std::vector<Rigid3> poses;
  for (int k = o.first_frame; k <= last; ++k) poses.push_back(first_inv * o.replay_world_from_cam[k]);
  return poses;
}

}  // namespace

std::vector<Rigid3> MakeTrajectory(const TrajectoryOptions& options, std::uint64_t seed) {
  switch (options.type) {
    case TrajectoryType::kCar:
      return CarTrajectory(options, seed);
    case TrajectoryType::kHandheld:
      return HandheldTrajectory(options, seed);
    case TrajectoryType::kReplay:
      return ReplayTrajectory(options);
  }
  throw std::invalid_argument("trajectory.type: unknown");
}

}  // namespace noisevo::sim
