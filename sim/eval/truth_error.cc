#include "sim/eval/truth_error.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/statistics.h"

namespace noisevo::eval {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// V per block (rotation, translation): the spread sum |x_k - mean|^2 / (n - 1) of the pairs `use` of x (indices;
// repeats allowed, as a bootstrap draws them).
std::array<double, 2> SpreadOf(const std::vector<Vector6d>& x, const std::vector<int>& use) {
  const double n = static_cast<double>(use.size());
  Vector6d mean = Vector6d::Zero();
  for (int k : use) mean += x[k] / n;
  double w = 0, t = 0;
  for (int k : use) w += (x[k] - mean).head<3>().squaredNorm(), t += (x[k] - mean).tail<3>().squaredNorm();
  return {w / (n - 1), t / (n - 1)};
}

// The lag-1 autocorrelation of the centred translation errors of the pairs `use`, in their order.
double TranslationLag1(const std::vector<Vector6d>& d, const std::vector<int>& use) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k : use) mean += d[k].tail<3>() / static_cast<double>(use.size());
  double lag = 0, var = 0;
  for (size_t j = 0; j < use.size(); ++j) {
    const Eigen::Vector3d a = d[use[j]].tail<3>() - mean;
    var += a.squaredNorm();
    if (j + 1 < use.size()) lag += a.dot(d[use[j + 1]].tail<3>() - mean);
  }
  return var > 0 ? lag / var : 0.0;
}

// The per-axis excess variances (s_w^2, s_t^2) of the pairs `use`, and the spread ratios, from the spread V and
// the spread its model explains per block (truth_error.h), clamped at 0.
struct Excess {
  double w_sd2 = 0, t_sd2 = 0, w_ratio = 0, t_ratio = 0;
};
Excess ExcessOf(const std::array<double, 2>& spread, const std::array<double, 2>& explained) {
  return {std::max(0.0, (spread[0] - explained[0]) / 3), std::max(0.0, (spread[1] - explained[1]) / 3),
          spread[0] / explained[0], spread[1] / explained[1]};
}

// The estimate on every pair `all` into r, and its percentile bootstrap CIs: `bootstrap` resamples of `all`, from
// the stream (seed, trial). excess(use) is the estimator on the pairs `use`.
template <typename F>
void EstimateWithBootstrap(const std::vector<int>& all, const std::vector<Vector6d>& d, std::uint64_t seed,
                           std::uint64_t trial, int bootstrap, F excess, TruthErrorEstimate* r) {
  const Excess e = excess(all);
  r->trans_sd_mm = 1e3 * std::sqrt(e.t_sd2);
  r->rot_sd_deg = kDeg * std::sqrt(e.w_sd2);
  r->trans_spread_ratio = e.t_ratio;
  r->rot_spread_ratio = e.w_ratio;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k : all) mean += d[k].tail<3>() / static_cast<double>(all.size());
  r->trans_bias_mm = 1e3 * mean;
  r->trans_lag1 = TranslationLag1(d, all);
  if (bootstrap < 2) return;
  Rng rng = Rng::For(seed, 0, trial, RngPurpose::kBootstrap);
  std::vector<double> t_sd, w_sd;
  std::vector<int> use(all.size());
  for (int b = 0; b < bootstrap; ++b) {
    for (int& k : use) k = all[rng.UniformInt(all.size())];
    const Excess eb = excess(use);
    t_sd.push_back(1e3 * std::sqrt(eb.t_sd2));
    w_sd.push_back(kDeg * std::sqrt(eb.w_sd2));
  }
  std::sort(t_sd.begin(), t_sd.end());
  std::sort(w_sd.begin(), w_sd.end());
  r->trans_sd_ci_mm = {SortedQuantile(t_sd, 0.025), SortedQuantile(t_sd, 0.975)};
  r->rot_sd_ci_deg = {SortedQuantile(w_sd, 0.025), SortedQuantile(w_sd, 0.975)};
}

}  // namespace

TruthErrorEstimate EstimateTruthError(const std::vector<Rigid3>& truth, const std::vector<Rigid3>& estimate,
                                      const std::vector<Matrix6d>& covariance, std::uint64_t seed, int bootstrap) {
  TruthErrorEstimate r;
  std::vector<Vector6d> d;
  std::vector<Matrix6d> S;
  const size_t n = std::min({truth.size(), estimate.size(), covariance.size()});
  r.skipped = static_cast<int>(std::max({truth.size(), estimate.size(), covariance.size()}) - n);
  for (size_t k = 0; k < n; ++k) {
    const Vector6d e = TangentError(estimate[k], truth[k]);
    if (!e.allFinite() || !covariance[k].allFinite()) {
      ++r.skipped;
      continue;
    }
    d.push_back(e);
    S.push_back(covariance[k]);
  }
  r.pairs = static_cast<int>(d.size());
  if (r.pairs < 3) return r;  // no spread to speak of: zeros and a count that says why
  std::vector<int> all(d.size());
  for (size_t k = 0; k < d.size(); ++k) all[k] = static_cast<int>(k);
  // The spread the covariances explain: the mean of tr S_k per block.
  EstimateWithBootstrap(all, d, seed, 0, bootstrap, [&](const std::vector<int>& use) {
    std::array<double, 2> explained{0, 0};
    for (int k : use)
      explained[0] += S[k].topLeftCorner<3, 3>().trace() / static_cast<double>(use.size()),
      explained[1] += S[k].bottomRightCorner<3, 3>().trace() / static_cast<double>(use.size());
    return ExcessOf(SpreadOf(d, use), explained);
  }, &r);
  return r;
}

TruthErrorEstimate EstimateTruthErrorAgainstTwin(const std::vector<Vector6d>& real,
                                                 const std::vector<std::vector<Vector6d>>& twin, std::uint64_t seed,
                                                 int bootstrap) {
  TruthErrorEstimate r;
  // The pairs every input has finite (a failed pair on the real frames or in any trial is left out of all).
  std::vector<int> all;
  for (size_t k = 0; k < real.size(); ++k) {
    bool finite = real[k].allFinite();
    for (const std::vector<Vector6d>& trial : twin) finite = finite && k < trial.size() && trial[k].allFinite();
    if (finite)
      all.push_back(static_cast<int>(k));
    else
      ++r.skipped;
  }
  r.pairs = static_cast<int>(all.size());
  if (r.pairs < 3 || twin.empty()) return r;
  // The spread the twin explains: the mean over its trials of their spread on the same pairs (a paired bootstrap).
  EstimateWithBootstrap(all, real, seed, 1, bootstrap, [&](const std::vector<int>& use) {
    std::array<double, 2> explained{0, 0};
    for (const std::vector<Vector6d>& trial : twin) {
      const std::array<double, 2> v = SpreadOf(trial, use);
      explained[0] += v[0] / twin.size(), explained[1] += v[1] / twin.size();
    }
    return ExcessOf(SpreadOf(real, use), explained);
  }, &r);
  return r;
}

Rigid3 PerturbMotion(const Rigid3& curr_from_prev, double trans_sd_m, double rot_sd_rad, std::uint64_t seed,
                     int pair, std::uint64_t trial) {
  Rng rng = Rng::For(seed, static_cast<std::uint64_t>(pair), trial, RngPurpose::kTruthError);
  Eigen::Vector3d w, t;
  for (int i = 0; i < 3; ++i) w(i) = rot_sd_rad * rng.Normal();
  for (int i = 0; i < 3; ++i) t(i) = trans_sd_m * rng.Normal();
  const Eigen::Quaterniond dq = ExpQuaternion(w);
  return Rigid3((dq * curr_from_prev.rotation).normalized(), dq * curr_from_prev.translation + t);
}

}  // namespace noisevo::eval
