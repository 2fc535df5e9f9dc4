// The Monte-Carlo runs over sequences, shared by sweeps (unit: sequence) and the twin (noisevo twin): one thread
// pool over independent, indexed jobs, and VO over a simulated trial or over given pairs.
//
// Deterministic: a job writes only its own result, and every random draw inside is seeded from (seed, frame,
// trial), so the order the jobs run in, and the number of threads, change nothing.
#pragma once

#include <functional>
#include <vector>

#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"

namespace noisevo::eval {

struct ParallelOptions {
  int threads = 1;                          // workers (at most the jobs)
  std::function<void(long done)> progress;  // called from the calling thread as jobs complete (may be empty)
  std::function<bool()> stop;               // polled by the workers: true hands out no further job (may be empty)
};

// job(i) for every i in [0, n), on `threads` workers while the calling thread reports progress. After a job
// throws no further job starts; the first exception is rethrown once every worker has returned.
void ParallelFor(long n, const ParallelOptions& options, const std::function<void(long)>& job);

// Pairs 1 .. num_frames - 1 of Monte-Carlo trial `trial` (index 0 empty: pairs[k] is pair k).
std::vector<std::vector<StereoMatch>> SimulateTrialPairs(const sim::SequenceSimulator& simulator, std::uint64_t trial);

// VO over given pairs (pairs[k - 1] is pair k, as a real sequence holds them), each pair's samples seeded from
// (config.seed, k, trial).
VoResult RunVoOnPairs(const std::vector<std::vector<StereoMatch>>& pairs, const StereoRig& rig, const VoConfig& config,
                      std::uint64_t trial = 0);

// VO over Monte-Carlo trial `trial` of a simulator, under its nominal rig; `pairs` (optional) the trial's pairs as
// SimulateTrialPairs gives them, when several configurations run on one draw.
VoResult RunVoOnTrial(const sim::SequenceSimulator& simulator, const VoConfig& config, std::uint64_t trial,
                      const std::vector<std::vector<StereoMatch>>* pairs = nullptr);

}  // namespace noisevo::eval
