// Frame-to-frame stereo visual odometry: one configuration (solver, initialiser and its parameters,
// refinement, weights, seed) run pair by pair, the motions chained into poses.
//
// Pair k (frames k-1 -> k) gets the sample seed HashKey(config.seed, k, trial, kSampler), so every pair's
// samples are fixed by (seed, frame, trial) whatever order pairs run in. A pair whose estimate fails (too few
// rows, no meaningful model, a failed refinement) is reported and replaced by the previous pair's motion
// (constant velocity; the identity for the first pair), and the run goes on.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "estimators/vo/sliding_window.h"

namespace noisevo {

struct VoConfig {
  InitOptions init;
  RefineOptions refine;
  std::uint64_t seed = 1;
};

struct PairEstimate {
  bool success = false;
  std::string failure;
  Rigid3 curr_from_prev;  // the estimate, or the constant-velocity stand-in when !success
  InitReport init;
  RefineReport refine;
  double init_ms = 0, refine_ms = 0;
  WindowReport window;  // RunVo with a window strategy: the window refined after this pair
};

// `motion_prior`: the motion the residual's propagated noise model is first evaluated at (InitOptions::
// motion_prior); RunVo passes the previous pair's (constant velocity). Unused with the isotropic model.
PairEstimate EstimatePair(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                          const VoConfig& config, int frame, std::uint64_t trial = 0,
                          const Rigid3* motion_prior = nullptr);

// With a window strategy (kWindow, kWindowNoise) each pair's estimate is refined by the sliding window
// (vo/sliding_window.h) as frames arrive: each pair's curr_from_prev is its motion in the window where it sat
// in the middle (a fixed-lag smoother), world_from_cam their chain (refine.curr_from_prev keeps the pair's own
// two-view estimate).
struct VoResult {
  std::vector<Rigid3> world_from_cam;  // T_0 = I, T_k = T_{k-1} X_k^-1
  std::vector<PairEstimate> pairs;     // pairs[k - 1] is pair k
  int failed_pairs = 0;
};

// Runs pairs 1 .. num_frames-1; `load(k)` gives pair k's matches (it may throw, e.g. on a bad file);
// `progress(k)` is called after each pair. Pair k's samples are seeded from (config.seed, k, trial).
VoResult RunVo(int num_frames, const std::function<std::vector<StereoMatch>(int)>& load, const StereoRig& rig,
               const VoConfig& config, const std::function<void(int)>& progress = {}, std::uint64_t trial = 0);

}  // namespace noisevo
