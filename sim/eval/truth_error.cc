#include "sim/eval/truth_error.h"

#include <algorithm>
#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "sim/eval/pair_metrics.h"

namespace noisevo::eval {
namespace {

struct Moments {
  double t_sd2 = 0, w_sd2 = 0, t_ratio = 0, w_ratio = 0;
  Eigen::Vector3d t_mean = Eigen::Vector3d::Zero();
};

// The method of moments (truth_error.h) on the pairs `use` (indices into d and S; repeats allowed).
Moments MomentsOf(const std::vector<Vector6d>& d, const std::vector<Matrix6d>& S, const std::vector<int>& use) {
  Moments m;
  const double n = static_cast<double>(use.size());
  Eigen::Vector3d w_mean = Eigen::Vector3d::Zero();
  for (int k : use) w_mean += d[k].head<3>() / n, m.t_mean += d[k].tail<3>() / n;
  double t_spread = 0, w_spread = 0, t_cov = 0, w_cov = 0;
  for (int k : use) {
    t_spread += (d[k].tail<3>() - m.t_mean).squaredNorm();
    w_spread += (d[k].head<3>() - w_mean).squaredNorm();
    t_cov += S[k].bottomRightCorner<3, 3>().trace();
    w_cov += S[k].topLeftCorner<3, 3>().trace();
  }
  t_spread *= n / (n - 1), w_spread *= n / (n - 1);
  m.t_sd2 = std::max(0.0, (t_spread - t_cov) / (3 * n));
  m.w_sd2 = std::max(0.0, (w_spread - w_cov) / (3 * n));
  m.t_ratio = t_spread / t_cov;
  m.w_ratio = w_spread / w_cov;
  return m;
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

double Percentile(std::vector<double> v, double q) {  // linear between order statistics, numpy's default
  std::sort(v.begin(), v.end());
  const double at = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - lo) * (v[hi] - v[lo]);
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
  const Moments m = MomentsOf(d, S, all);
  constexpr double kDeg = 180.0 / M_PI;
  r.trans_sd_mm = 1e3 * std::sqrt(m.t_sd2);
  r.rot_sd_deg = kDeg * std::sqrt(m.w_sd2);
  r.trans_spread_ratio = m.t_ratio;
  r.rot_spread_ratio = m.w_ratio;
  r.trans_bias_mm = 1e3 * m.t_mean;
  r.trans_lag1 = TranslationLag1(d, all);
  // The percentile bootstrap over the pairs, one seeded stream.
  Rng rng = Rng::For(seed, 0, 0, RngPurpose::kBootstrap);
  std::vector<double> t_sd, w_sd;
  std::vector<int> use(d.size());
  for (int b = 0; b < bootstrap; ++b) {
    for (int& k : use) k = static_cast<int>(rng.UniformInt(d.size()));
    const Moments mb = MomentsOf(d, S, use);
    t_sd.push_back(1e3 * std::sqrt(mb.t_sd2));
    w_sd.push_back(kDeg * std::sqrt(mb.w_sd2));
  }
  if (bootstrap > 1) {
    r.trans_sd_ci_mm = {Percentile(t_sd, 0.025), Percentile(t_sd, 0.975)};
    r.rot_sd_ci_deg = {Percentile(w_sd, 0.025), Percentile(w_sd, 0.975)};
  }
  return r;
}

namespace {

// V per block (rotation, translation) of the pairs `use` of x.
std::array<double, 2> SpreadOf(const std::vector<Vector6d>& x, const std::vector<int>& use) {
  const double n = static_cast<double>(use.size());
  Vector6d mean = Vector6d::Zero();
  for (int k : use) mean += x[k] / n;
  double w = 0, t = 0;
  for (int k : use) w += (x[k] - mean).head<3>().squaredNorm(), t += (x[k] - mean).tail<3>().squaredNorm();
  return {w / (n - 1), t / (n - 1)};
}

}  // namespace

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
  constexpr double kDeg = 180.0 / M_PI;
  const auto estimate = [&](const std::vector<int>& use, double* w_sd2, double* t_sd2, double* w_ratio,
                            double* t_ratio) {
    const std::array<double, 2> v = SpreadOf(real, use);
    std::array<double, 2> s{0, 0};
    for (const std::vector<Vector6d>& trial : twin) {
      const std::array<double, 2> vt = SpreadOf(trial, use);
      s[0] += vt[0] / twin.size(), s[1] += vt[1] / twin.size();
    }
    *w_sd2 = std::max(0.0, (v[0] - s[0]) / 3), *t_sd2 = std::max(0.0, (v[1] - s[1]) / 3);
    if (w_ratio) *w_ratio = v[0] / s[0], *t_ratio = v[1] / s[1];
  };
  double w2, t2;
  estimate(all, &w2, &t2, &r.rot_spread_ratio, &r.trans_spread_ratio);
  r.trans_sd_mm = 1e3 * std::sqrt(t2);
  r.rot_sd_deg = kDeg * std::sqrt(w2);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int k : all) mean += real[k].tail<3>() / r.pairs;
  r.trans_bias_mm = 1e3 * mean;
  r.trans_lag1 = TranslationLag1(real, all);
  Rng rng = Rng::For(seed, 0, 1, RngPurpose::kBootstrap);
  std::vector<double> t_sd, w_sd;
  std::vector<int> use(all.size());
  for (int b = 0; b < bootstrap; ++b) {
    for (int& k : use) k = all[rng.UniformInt(all.size())];
    estimate(use, &w2, &t2, nullptr, nullptr);
    t_sd.push_back(1e3 * std::sqrt(t2));
    w_sd.push_back(kDeg * std::sqrt(w2));
  }
  if (bootstrap > 1) {
    r.trans_sd_ci_mm = {Percentile(t_sd, 0.025), Percentile(t_sd, 0.975)};
    r.rot_sd_ci_deg = {Percentile(w_sd, 0.025), Percentile(w_sd, 0.975)};
  }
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
