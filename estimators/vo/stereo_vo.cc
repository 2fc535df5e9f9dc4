#include "estimators/vo/stereo_vo.h"

#include <chrono>
#include <optional>

#include "estimators/geometry/random.h"

namespace noisevo {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PairEstimate EstimatePair(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                          const VoConfig& config, int frame, std::uint64_t trial, const Rigid3* motion_prior) {
  PairEstimate p;
  InitOptions init = config.init;
  if (motion_prior && init.EffectiveResidualNoise() == ResidualNoise::kPropagated) init.motion_prior = *motion_prior;
  init.reclassified_after = ReclassifiesFromItsOwnMotion(config.refine);
  init.seed = HashKey(config.seed, static_cast<std::uint64_t>(frame), trial,
                      static_cast<std::uint64_t>(RngPurpose::kSampler));
  auto start = std::chrono::steady_clock::now();
  // The rows are prepared (triangulated) once, for the initialiser and the refinement, into this thread's
  // buffers, kept from pair to pair so that steady-state calls allocate none (issue 38). Nothing returned
  // refers to them, and EstimatePair never calls itself.
  thread_local PreparedMatches prepared;
  PrepareMatchesInto(matches, rig, init.viso2_weights, &prepared);
  p.init = Initialise(prepared, static_cast<int>(matches.size()), init);
  p.init_ms = MsSince(start);
  if (!p.init.success) {
    p.failure = p.init.failure;
    return p;
  }
  start = std::chrono::steady_clock::now();
  p.refine = Refine(matches, prepared, p.init, config.refine);
  p.refine_ms = MsSince(start);
  if (!p.refine.success) {
    p.failure = p.refine.failure;
    return p;
  }
  p.curr_from_prev = p.refine.curr_from_prev;
  p.success = true;
  return p;
}

VoResult RunVo(int num_frames, const std::function<std::vector<StereoMatch>(int)>& load, const StereoRig& rig,
               const VoConfig& config, const std::function<void(int)>& progress, std::uint64_t trial) {
  VoResult result;
  result.world_from_cam.push_back(Rigid3::Identity());
  std::vector<Rigid3>& poses = result.world_from_cam;
  Rigid3 previous_motion = Rigid3::Identity();
  std::optional<SlidingWindow> window;
  if (IsWindow(config.refine.strategy)) window.emplace(rig, config.refine);
  for (int k = 1; k < num_frames; ++k) {
    const std::vector<StereoMatch> matches = load(k);
    PairEstimate p = EstimatePair(matches, rig, config, k, trial, k > 1 ? &previous_motion : nullptr);
    if (!p.success) {
      ++result.failed_pairs;
      p.curr_from_prev = previous_motion;  // constant velocity
    }
    poses.push_back(poses.back() * p.curr_from_prev.Inverse());
    if (window) {
      p.window = window->Add(k, matches, p.refine, p.success, &poses);
      p.curr_from_prev = poses[k].Inverse() * poses[k - 1];  // the prior of the next pair
    }
    previous_motion = p.curr_from_prev;
    result.pairs.push_back(std::move(p));
    if (progress) progress(k);
  }
  if (window) {  // the trajectory is the chain of each pair's output motion (the window where it sat in the middle)
    window->Finish(&poses);
    for (int k = 1; k < num_frames; ++k) result.pairs[k - 1].curr_from_prev = poses[k].Inverse() * poses[k - 1];
  }
  return result;
}

}  // namespace noisevo
