// Shared by the refinement tests (refine_test, bundle_noise_test, refine_backends_test): the pipeline on a
// simulated pair, the tangent error, the method lists.
#pragma once

#include <cstdint>

#include "estimators/geometry/so3.h"
#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo::refine_testing {


inline constexpr double kDeg = 180.0 / M_PI;
// Every initialiser, from its name table (the eight: the paper's six, LIBVISO2 and MAGSAC++).
inline const std::vector<InitMethod> kAllInit = EnumValues<InitMethod>();
inline const RefineStrategy kStrategies[] = {RefineStrategy::kMotion, RefineStrategy::kBundle,
                                      RefineStrategy::kBundleNoise};

using testing::KittiLike;
using testing::TrueInliers;
using testing::TsukubaLike;

// Error of an estimate in the (w, t) tangent of Rigid3: R = Exp(w) R_true, t = Exp(w) t_true + dt.
inline Vector6d TangentError(const Rigid3& estimate, const Rigid3& truth) {
  const Eigen::Quaterniond dq = estimate.rotation * truth.rotation.conjugate();
  Vector6d e;
  e << LogQuaternion(dq), estimate.translation - dq * truth.translation;
  return e;
}

struct Estimate {
  InitReport init;
  RefineReport refine;
};

inline Estimate RunPipeline(const sim::SimulatedPair& p, const StereoRig& rig, InitMethod method,
                     RefineStrategy strategy, std::uint64_t seed, bool weights = false) {
  InitOptions io;
  io.method = method;
  io.seed = seed;
  io.viso2_weights = weights;
  if (method == InitMethod::kViso2) io.iterations = 200;
  Estimate e;
  e.init = Initialise(p.matches, rig, io);
  RefineOptions ro;
  ro.strategy = strategy;
  ro.viso2_weights = weights;
  e.refine = Refine(p.matches, rig, e.init, ro);
  return e;
}

}  // namespace noisevo::refine_testing
