// Camera trajectories: world_from_cam poses T_k (KITTI convention: T_0 = identity, camera x right, y down, z
// forward).
#pragma once

#include <vector>

#include "estimators/geometry/rigid3.h"
#include "sim/scenario.h"

namespace noisevo::sim {

// The poses T_0 .. T_{frames-1} of the trajectory the options describe. Random parts (jitter, the hand-held
// walk) are drawn from the stream (seed, frame, 0, kTrajectory). Throws std::invalid_argument when a replay
// has no poses or its frame range is outside the file.
std::vector<Rigid3> MakeTrajectory(const TrajectoryOptions& options, std::uint64_t seed);

// curr_from_prev = T_k^-1 T_{k-1}: the motion of pair k (k >= 1).
inline Rigid3 CurrFromPrev(const std::vector<Rigid3>& world_from_cam, int k) {
  return world_from_cam[k].Inverse() * world_from_cam[k - 1];
}

}  // namespace noisevo::sim
