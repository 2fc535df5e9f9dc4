// Scenarios shared by the estimator tests: KITTI-like (the default rig, car at 1 m/frame through a street)
// and Tsukuba-like (its rig, hand-held 1 cm/frame, a room-sized random scene), with a given noise and outlier
// rate.
#pragma once

#include <vector>

#include "sim/simulator.h"

namespace noisevo::testing {

inline sim::Scenario KittiLike(double sigma, double rate, int points = 1000, int frames = 11) {
  sim::Scenario s;
  s.trajectory.frames = frames;
  s.noise.sigma_px = sigma;
  s.outliers.rate = rate;
  s.scene.points_per_pair = points;
  return s;
}

inline sim::Scenario TsukubaLike(double sigma, double rate, int points = 1000, int frames = 11) {
  sim::Scenario s = KittiLike(sigma, rate, points, frames);
  s.rig = TsukubaRig();
  s.trajectory.type = sim::TrajectoryType::kHandheld;
  s.scene.type = sim::SceneType::kRandom;
  s.scene.min_depth_m = 1;
  s.scene.max_depth_m = 8;
  return s;
}

// The row indices the simulator marked as inliers.
inline std::vector<int> TrueInliers(const sim::SimulatedPair& p) {
  std::vector<int> in;
  for (size_t i = 0; i < p.truth.size(); ++i)
    if (p.truth[i].inlier) in.push_back(static_cast<int>(i));
  return in;
}

}  // namespace noisevo::testing
