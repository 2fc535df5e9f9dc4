#include "estimators/robust/magsac.h"

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

#include "estimators/robust/residuals.h"
#include "estimators/robust/weighted_fit.h"

namespace noisevo {

double MagsacLoss::SigmaQuantile() {
  static const double kq = std::sqrt(boost::math::quantile(boost::math::chi_squared(3.0), 0.99));
  return kq;
}

MagsacLoss MagsacLoss::For(double sigma_max_px) {
  MagsacLoss l;
  const double kq = SigmaQuantile();
  l.sigma2 = sigma_max_px * sigma_max_px;
  l.g0 = std::exp(-0.5 * kq * kq);
  l.s_cut = kq * kq * l.sigma2;
  l.scale = 4.0 / (1.0 - l.g0);
  const double xc = 0.5 * kq * kq;  // x at the cut: rho there, where the s-term vanishes (exp(-xc) = g0)
  l.outlier = l.scale * 0.5 * l.sigma2 * (1.0 - l.g0 * (1.0 + xc));
  return l;
}

MagsacPlusPlusScorer::MagsacPlusPlusScorer(double sigma_max_px)
    : loss_(MagsacLoss::For(sigma_max_px)), sigma_max_(sigma_max_px), table_(kTableSize + 2) {
  to_index_ = kTableSize / loss_.s_cut;
  for (int j = 0; j <= kTableSize; ++j) table_[j] = loss_.Rho(loss_.s_cut * j / kTableSize);
  table_[kTableSize] = table_[kTableSize + 1] = loss_.outlier;  // continuous at the cut
}

MagsacPlusPlusScorer::Support MagsacPlusPlusScorer::Score(const ResidualView& r) {
  Support s;
  double cost = 0;
  int inliers = 0;
  for (int i = 0; i < r.n; ++i) {
    const double q = r.sq[i];
    double rho = loss_.outlier;
    if (q < loss_.s_cut) {  // false for NaN and behind-camera rows
      const double t = q * to_index_;
      const int j = static_cast<int>(t);  // t in [0, kTableSize): the cast is defined
      rho = table_[j] + (t - j) * (table_[j + 1] - table_[j]);
    }
    cost += r.w ? r.w[i] * rho : rho;
    inliers += q < loss_.s_cut;
    if (cost > best_cost_) return Support{cost, inliers};  // already worse than the best: not a winner
  }
  s.cost = cost;
  s.num_inliers = inliers;
  return s;
}

double MagsacPlusPlusScorer::Classify(const ResidualView& r, const Support&, std::vector<char>* inlier) const {
  inlier->assign(r.n, 0);
  for (int i = 0; i < r.n; ++i) (*inlier)[i] = r.sq[i] < loss_.s_cut;
  return std::sqrt(loss_.s_cut);
}

void PolishMagsac(const PreparedMatches& m, MagsacPlusPlusScorer& scorer, int iterations, Rigid3* best,
                  MagsacPlusPlusScorer::Support* score) {
  const int n = m.size();
  std::vector<double> sq(n), w(n);
  const ResidualView view{sq.data(), nullptr, nullptr, nullptr, m.weighted ? m.weight.data() : nullptr, n};
  for (int it = 0; it < iterations; ++it) {
    ComputeResiduals<false>(m, *best, sq.data());
    for (int i = 0; i < n; ++i) w[i] = m.weight[i] * scorer.loss().Weight(sq[i]);
    // IRLS: one weighted Gauss-Newton step per reweighting (two, for the damping to settle), repeated.
    const WeightedFit fit = FitMotionWeighted(m, *best, w.data(), 2);
    if (!fit.ok) return;
    ComputeResiduals<false>(m, fit.curr_from_prev, sq.data());
    const MagsacPlusPlusScorer::Support s = scorer.Score(view);
    if (!MagsacPlusPlusScorer::IsLeftBetter(s, *score)) return;  // no gain: the IRLS has settled
    const bool settled = score->cost - s.cost < 1e-6 * score->cost;  // a millionth of the score: done
    *best = fit.curr_from_prev;
    *score = s;
    scorer.OnNewBest(s);
    if (settled) return;
  }
}

}  // namespace noisevo
