#include "estimators/robust/weighted_fit.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <vector>

#include "estimators/geometry/so3.h"

namespace noisevo {

MotionRowsSoA MotionRowsOfPrepared(const PreparedMatches& m) {
  MotionRowsSoA rows;
  rows.n = m.size();
  rows.padded = (rows.n + 3) / 4 * 4;
  rows.X = m.X, rows.Y = m.Y, rows.Z = m.Z, rows.ul = m.ul, rows.ur = m.ur, rows.v = m.v;
  rows.w2.assign(rows.n, 1.0);
  for (std::vector<double>* v : {&rows.X, &rows.Y, &rows.Z, &rows.ul, &rows.ur, &rows.v, &rows.w2})
    v->resize(rows.padded, 0.0);
  rows.whitened = m.whitened;
  if (m.whitened) {
    // Row-major W, upper triangular.
    const std::vector<double>* entries[9] = {&m.w00, &m.w01, &m.w02, nullptr, &m.w11, &m.w12, nullptr, nullptr, &m.w22};
    for (int k = 0; k < 9; ++k) {
      rows.row_w[k].assign(rows.padded, 0.0);
      if (entries[k]) std::copy(entries[k]->begin(), entries[k]->end(), rows.row_w[k].begin());
    }
  }
  return rows;
}

WeightedFit FitMotionWeighted(const MotionRowsSoA& rows, const StereoRig& rig, const Rigid3& start,
                              const double* weights, const std::vector<int>& active, int max_iterations) {
  WeightedFit fit;
  fit.curr_from_prev = start;
  if (active.size() < 3) return fit;  // six parameters, three residuals per row
  const int num_active = static_cast<int>(active.size());
  const auto params = [&](const Rigid3& X) {
    return MakeMotionKernelParams(X.R(), X.translation, Eigen::Matrix3d::Identity(), rig);
  };
  const auto cost_of = [&](const Rigid3& X) {
    return MotionWeightedCost(rows, params(X), weights, active.data(), num_active);
  };
  double cost = cost_of(start);
  if (!std::isfinite(cost)) return fit;
  double mu = 1e-4;
  for (int it = 0; it < max_iterations; ++it) {
    fit.iterations = it + 1;
    // The kernel's A is d r / d delta = -(the linearisation e(delta) ~ e - A delta's A), so g = -out[21..27).
    double out[27];
    MotionNormalEquations(rows, params(fit.curr_from_prev), weights, active.data(), num_active, out);
    Matrix6d H;
    Vector6d g;
    for (int u = 0, e = 0; u < 6; ++u)
      for (int w = u; w < 6; ++w, ++e) H(u, w) = H(w, u) = out[e];
    for (int u = 0; u < 6; ++u) g(u) = -out[21 + u];
    bool converged = false;
    const bool improved = DampedStep(H, g, cost_of, &fit.curr_from_prev, &cost, &mu, &converged);
    if (!improved || converged) break;  // a minimum (no descent left), or no further gain
  }
  fit.cost = cost;
  fit.ok = true;
  return fit;
}

WeightedFit FitMotionWeighted(const PreparedMatches& m, const Rigid3& start, const double* weights,
                              int max_iterations) {
  std::vector<int> active;
  for (int i = 0; i < m.size(); ++i)
    if (weights[i] > 0 && std::isfinite(weights[i])) active.push_back(i);
  if (active.size() < 3) {
    WeightedFit fit;
    fit.curr_from_prev = start;
    return fit;
  }
  return FitMotionWeighted(MotionRowsOfPrepared(m), m.rig, start, weights, active, max_iterations);
}

}  // namespace noisevo
