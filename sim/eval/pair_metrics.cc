#include "sim/eval/pair_metrics.h"

#include <cmath>

#include "estimators/geometry/so3.h"
#include "estimators/refine/fisher.h"

namespace noisevo::eval {

Vector6d TangentError(const Rigid3& estimate, const Rigid3& truth) {
  const Eigen::Quaterniond dq = estimate.rotation * truth.rotation.conjugate();
  Vector6d e;
  e << LogQuaternion(dq), estimate.translation - dq * truth.translation;
  return e;
}

PairMetrics EvaluatePair(const sim::SimulatedPair& pair, const PairEstimate& estimate) {
  PairMetrics m;
  m.success = estimate.success;
  const Rigid3& X = estimate.curr_from_prev;
  m.rot_err_deg = RotationDistance(X, pair.curr_from_prev) * 180.0 / M_PI;
  m.trans_err_m = TranslationDistance(X, pair.curr_from_prev);
  const double step = pair.curr_from_prev.translation.norm();
  m.trans_err_percent = step > 0 ? 100.0 * m.trans_err_m / step : 0.0;
  m.signed_error = TangentError(X, pair.curr_from_prev);
  // The final classification: the refinement's (two-view, under the refined motion) when it made one.
  const std::vector<int>& found = estimate.refine.success && !estimate.refine.inliers.empty()
                                      ? estimate.refine.inliers
                                      : estimate.init.inliers;
  m.inliers_found = static_cast<int>(found.size());
  int true_positive = 0, positives = 0;
  for (int i : found) true_positive += pair.truth[i].inlier;
  for (const auto& t : pair.truth) positives += t.inlier;
  m.precision = found.empty() ? 0.0 : static_cast<double>(true_positive) / found.size();
  m.recall = positives == 0 ? 0.0 : static_cast<double>(true_positive) / positives;
  m.f1 = m.precision + m.recall > 0 ? 2 * m.precision * m.recall / (m.precision + m.recall) : 0.0;
  m.threshold_px = estimate.init.threshold_px;
  m.iterations = estimate.init.iterations;
  m.init_ms = estimate.init_ms;
  m.refine_ms = estimate.refine_ms;
  return m;
}

Matrix6d PairCramerRaoBound(const sim::Scenario& s, const sim::SimulatedPair& pair) {
  const sim::InlierNoise noise(s.noise, s.rig);  // the sampler's own statement of its information
  auto inverse_information = [&](const Eigen::Vector3d& clean, bool episode) {
    // A tiny floor keeps the information finite for exact (zero-noise) data.
    return Eigen::Matrix3d(noise.InverseInformation(clean, episode ? s.noise.episode_factor : 1.0) +
                           1e-12 * Eigen::Matrix3d::Identity());
  };
  std::vector<FisherRow> rows;
  for (size_t i = 0; i < pair.truth.size(); ++i) {
    const sim::MatchTruth& t = pair.truth[i];
    if (!t.inlier) continue;
    rows.push_back({t.point_prev, inverse_information(t.clean_prev, pair.episode_prev),
                    inverse_information(t.clean_curr, pair.episode_curr)});
  }
  return MotionCramerRaoBound(s.rig, pair.curr_from_prev, rows);
}

std::string CramerRaoBoundName(const sim::Scenario& s) {
  return sim::InlierNoise(s.noise, s.rig).BoundName();
}

}  // namespace noisevo::eval
