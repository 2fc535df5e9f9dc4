// Each scorer on a hand-made residual vector against its own formula, written out here independently of
// estimators/robust (the paper's eqs. ransac_rho, msac_rho, mlesac, ac_ransac_cost): a change of any constant,
// threshold or normalisation in a scorer changes a number below.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "estimators/robust/magsac.h"
#include "estimators/robust/scorers.h"

namespace noisevo {
namespace {

// Six residuals (components, px) around T = 2: |e|^2 = 0.25, 1, 3.9, 4.1, 9, 100.
struct HandResiduals {
  std::vector<double> eu = {0.5, 0.6, 1.9, 2.0, 0.0, 6.0};
  std::vector<double> er = {0.0, 0.8, 0.3, 0.3, 3.0, 8.0};
  std::vector<double> ev = {0.0, 0.0, std::sqrt(3.9 - 1.9 * 1.9 - 0.09), std::sqrt(4.1 - 4.0 - 0.09), 0.0, 0.0};
  std::vector<double> sq, w = {1.0, 0.5, 2.0, 1.5, 0.25, 0.75};
  HandResiduals() {
    for (size_t i = 0; i < eu.size(); ++i) sq.push_back(eu[i] * eu[i] + er[i] * er[i] + ev[i] * ev[i]);
  }
  ResidualView View(bool weighted) const {
    ResidualView v;
    v.sq = sq.data(), v.eu = eu.data(), v.er = er.data(), v.ev = ev.data();
    v.w = weighted ? w.data() : nullptr;
    v.n = static_cast<int>(sq.size());
    return v;
  }
};

TEST(ScorerFormulas, TheHandResidualsAreWhatTheyClaim) {
  const HandResiduals h;
  const double expected[] = {0.25, 1.0, 3.9, 4.1, 9.0, 100.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(h.sq[i], expected[i], 1e-12) << i;
}

TEST(ScorerFormulas, RansacCountsTheRowsAtOrBeyondTheThreshold) {
  const HandResiduals h;
  RansacScorer ransac(2.0);
  // rho = 0 if |e|^2 < T^2, else 1: three rows (4.1, 9, 100) are outliers.
  const RansacScorer::Support s = ransac.Score(h.View(false));
  EXPECT_EQ(s.cost, 3.0);
  EXPECT_EQ(s.num_inliers, 3);
  // Weighted: the outliers' weights, 1.5 + 0.25 + 0.75.
  EXPECT_DOUBLE_EQ(ransac.Score(h.View(true)).cost, 2.5);
  std::vector<char> mask;
  EXPECT_EQ(ransac.Classify(h.View(false), s, &mask), 2.0);
  EXPECT_EQ(mask, (std::vector<char>{1, 1, 1, 0, 0, 0}));
  // A residual of exactly T^2 is an outlier (|e| < T is the inlier test).
  const double at[] = {4.0};
  ResidualView v;
  v.sq = at, v.n = 1;
  EXPECT_EQ(ransac.Score(v).num_inliers, 0);
}

TEST(ScorerFormulas, MsacSumsTheTruncatedQuadratic) {
  const HandResiduals h;
  MsacScorer msac(2.0);
  // sum min(|e|^2, T^2) = 0.25 + 1 + 3.9 + 3 * 4 = 17.15.
  const MsacScorer::Support s = msac.Score(h.View(false));
  EXPECT_NEAR(s.cost, 17.15, 1e-12);
  EXPECT_EQ(s.num_inliers, 3);
  // Weighted: 0.25 * 1 + 1 * 0.5 + 3.9 * 2 + 4 * (1.5 + 0.25 + 0.75) = 18.55.
  EXPECT_NEAR(msac.Score(h.View(true)).cost, 18.55, 1e-12);
  // T = 2.79 (the chi-square 95% value): T^2 = 7.7841, so 4.1 is an inlier now.
  MsacScorer wide(2.79);
  EXPECT_NEAR(wide.Score(h.View(false)).cost, 0.25 + 1 + 3.9 + 4.1 + 2 * 2.79 * 2.79, 1e-12);
  EXPECT_EQ(wide.Score(h.View(false)).num_inliers, 4);
}

TEST(ScorerFormulas, MlesacIsTheMixtureLikelihoodAtItsEmFixedPoint) {
  const HandResiduals h;
  const double sigma = 1.0, nu = 1241.0 * 376.0 * 386.0;  // KITTI's W H D at 1 m
  MlesacScorer mlesac(sigma * sigma * Eigen::Matrix3d::Identity(), nu, 50, 6);
  const MlesacScorer::Support s = mlesac.Score(h.View(false));
  // Written out: p_in(e) = exp(-|e|^2 / 2 sigma^2) / ((2 pi)^(3/2) sigma^3), p_out = 1 / nu; gamma from 0.5 by
  // gamma <- mean_i gamma p_in / (gamma p_in + (1 - gamma) p_out) until it moves by < 1e-4.
  std::vector<double> p_in;
  for (double q : h.sq) p_in.push_back(std::exp(-q / 2) / std::pow(2 * M_PI, 1.5));
  double gamma = 0.5;
  for (int it = 0; it < 50; ++it) {
    double z = 0;
    for (double p : p_in) z += gamma * p / (gamma * p + (1 - gamma) / nu);
    const double next = std::min(std::max(z / 6, 1e-6), 1 - 1e-6);
    const bool done = std::abs(next - gamma) < 1e-4;
    gamma = next;
    if (done) break;
  }
  double cost = 0;
  int inliers = 0;
  for (double p : p_in) {
    cost += -std::log(gamma * p + (1 - gamma) / nu);
    inliers += gamma * p > (1 - gamma) / nu;  // posterior > 1/2
  }
  EXPECT_NEAR(s.gamma, gamma, 1e-12);
  EXPECT_NEAR(s.cost, cost, 1e-9 * std::abs(cost));
  EXPECT_EQ(s.num_inliers, inliers);
  // The three small residuals and 4.1 are explained by the Gaussian against a uniform over ~1.8e8 px^3; 9 is
  // too: exp(-4.5) / 15.75 = 7e-4 against 5.6e-9 x (1 - gamma) / gamma; only 100 is an outlier.
  EXPECT_EQ(inliers, 5);
  EXPECT_NEAR(gamma, 5.0 / 6.0, 1e-3);
}

TEST(ScorerFormulas, AcRansacNfaIsTheCombinatorialFormula) {
  // N = 10 rows, Ns = 4, alpha0 = 4 pi / (3 W H D) for W H D = 1e6 px^3, d = 3:
  //   log10 NFA(q) = log10(N - Ns) + log10 C(N, q) + log10 C(q, Ns) + (q - Ns)(log10 alpha0 + 3 log10 e_(q)).
  const int n = 10, ns = 4;
  const double alpha0 = 4 * M_PI / (3 * 1e6);
  AcRansacScorer acransac(n, ns, alpha0, kInf);
  const auto log10_choose = [](int a, int b) {
    return (std::lgamma(a + 1.0) - std::lgamma(b + 1.0) - std::lgamma(a - b + 1.0)) / std::log(10.0);
  };
  const std::vector<double> radii = {0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 40.0, 60.0, 90.0};
  double best = kInf;
  int best_q = 0;
  for (int q = ns + 1; q <= n; ++q) {
    const double r = radii[q - 1];
    const double expected = std::log10(n - ns) + log10_choose(n, q) + log10_choose(q, ns) +
                            (q - ns) * (std::log10(alpha0) + 3 * std::log10(r + DBL_EPSILON));
    EXPECT_NEAR(acransac.Log10Nfa(q, r), expected, 1e-9) << q;
    if (expected < best) best = expected, best_q = q;
  }
  const AcRansacScorer::Support s = acransac.Evaluate(radii.data(), n);
  EXPECT_NEAR(s.log10_nfa, best, 1e-9);
  EXPECT_EQ(s.num_inliers, best_q);
  EXPECT_EQ(best_q, 7);  // the seven small radii; 40 px is not worth its (q - Ns) factor
  EXPECT_EQ(s.threshold, 1.5);
}

TEST(ScorerFormulas, MagsacLossIsTheIntegralOfItsWeight) {
  // rho'(s) = d rho / d s is the IRLS weight; rho(0) = 0, rho'(0) = 1, and beyond the cut (kq sigma_max)^2 the
  // loss is constant (the row has no weight). Checked by finite differences on the loss the scorer sums.
  const MagsacLoss loss = MagsacLoss::For(3.0);
  EXPECT_NEAR(loss.s_cut, std::pow(3.37 * 3.0, 2), 0.05 * loss.s_cut);
  EXPECT_EQ(loss.Rho(0.0), 0.0);
  const double h = 1e-6;
  EXPECT_NEAR((loss.Rho(h) - loss.Rho(0.0)) / h, 1.0, 1e-4);
  for (double s : {0.5, 4.0, 20.0, 60.0}) {
    const double numeric = (loss.Rho(s + h) - loss.Rho(s - h)) / (2 * h);
    EXPECT_NEAR(numeric, loss.Weight(s), 1e-5) << s;
    EXPECT_GT(loss.Weight(s), 0.0) << s;
  }
  EXPECT_EQ(loss.Rho(loss.s_cut * 1.5), loss.Rho(loss.s_cut * 3));
  EXPECT_EQ(loss.Weight(loss.s_cut * 1.5), 0.0);
}

TEST(ScorerFormulas, AmlesacIsTheMixtureLikelihoodAtItsJointEmFixedPoint) {
  // AMLESAC: gamma and a full Sigma by EM (Konouchine et al. 2005): z_i = gamma N(e_i; 0, Sigma) / (gamma N +
  // (1 - gamma) / nu), gamma <- mean z, Sigma <- sum z e e^T / sum z, eigenvalues floored at min_sigma^2.
  // Written out on the hand residuals with Eigen for the 3x3 algebra only.
  const HandResiduals h;
  const double nu = 1241.0 * 376.0 * 386.0, min_sigma = 0.05;
  AmlesacScorer amlesac(Eigen::Matrix3d::Identity(), nu, 200, min_sigma, 6);
  const AmlesacScorer::Support s = amlesac.Score(h.View(true));
  const auto density = [&](const Eigen::Matrix3d& S, int i) {
    const Eigen::Vector3d e(h.eu[i], h.er[i], h.ev[i]);
    return std::exp(-0.5 * e.dot(S.inverse() * e)) / (std::pow(2 * M_PI, 1.5) * std::sqrt(S.determinant()));
  };
  double gamma = 0.5;
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  for (int it = 0; it < 200; ++it) {
    double sz = 0;
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 6; ++i) {
      const double p = gamma * density(S, i), z = p / (p + (1 - gamma) / nu);
      const Eigen::Vector3d e(h.eu[i], h.er[i], h.ev[i]);
      sz += z;
      M += z * e * e.transpose();
    }
    M /= sz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
    M = eig.eigenvectors() * eig.eigenvalues().cwiseMax(min_sigma * min_sigma).asDiagonal() *
        eig.eigenvectors().transpose();
    const double next = std::min(std::max(sz / 6, 1e-6), 1 - 1e-6);
    const bool done = std::abs(next - gamma) < 1e-4 && (M - S).norm() < 1e-4 * S.norm();
    gamma = next;
    S = M;
    if (done) break;
  }
  double cost = 0;
  for (int i = 0; i < 6; ++i) cost += -h.w[i] * std::log(gamma * density(S, i) + (1 - gamma) / nu);
  EXPECT_NEAR(s.gamma, gamma, 1e-9);
  EXPECT_LT((s.sigma - S).norm(), 1e-8);
  // The support's cost is the negative log-likelihood, each row weighted by its LIBVISO2 weight.
  EXPECT_NEAR(s.cost, cost, 1e-9 * std::abs(cost));
  // Sigma is a covariance: symmetric, every eigenvalue at least min_sigma^2.
  EXPECT_LT((s.sigma - s.sigma.transpose()).norm(), 1e-15);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s.sigma).eigenvalues().minCoeff(),
            min_sigma * min_sigma * (1 - 1e-12));
}

TEST(ScorerFormulas, AmlesacsStoppingRatioIsNeverMoreThanItsSupportAtTheNominalNoise) {
  // The adaptive stopping rule's w (InlierRatio): the fitted gamma, capped by the rows with posterior > 1/2
  // under sigma0 and gamma = 1/2, i.e. N(e; 0, sigma0) > 1 / nu. On the hand residuals (sigma0 = I, nu as
  // above): N(e) = exp(-|e|^2 / 2) / (2 pi)^1.5 > 1 / nu for |e|^2 < 2 ln(nu / (2 pi)^1.5) = 30.2: five rows.
  const HandResiduals h;
  const double nu = 1241.0 * 376.0 * 386.0;
  AmlesacScorer amlesac(Eigen::Matrix3d::Identity(), nu, 200, 0.05, 6);
  const AmlesacScorer::Support s = amlesac.Score(h.View(false));
  EXPECT_EQ(s.nominal_inliers, 5);
  EXPECT_DOUBLE_EQ(amlesac.InlierRatio(s, 6), std::min(s.gamma, 5.0 / 6));
  // A wrong hypothesis that fits itself a wide sigma: 10 rows near 0 and 90 spread over +-20 px. EM widens
  // Sigma until most rows are "inliers" (gamma near 1), but only the 10 (and the few of the 90 within ~5.5 px)
  // are inliers at the nominal 1 px: the stopping rule must see those, not gamma.
  std::vector<double> eu, er, ev, sq;
  for (int i = 0; i < 100; ++i) {
    const double a = i < 10 ? 0.1 * (i % 3) : -20.0 + 40.0 * (i - 10) / 89.0;
    const double b = i < 10 ? 0.0 : 20.0 - 40.0 * ((i * 37) % 89) / 88.0, c = i < 10 ? 0.0 : 3.0;
    eu.push_back(a), er.push_back(b), ev.push_back(c), sq.push_back(a * a + b * b + c * c);
  }
  ResidualView v;
  v.sq = sq.data(), v.eu = eu.data(), v.er = er.data(), v.ev = ev.data(), v.n = 100;
  const AmlesacScorer::Support wide = AmlesacScorer(Eigen::Matrix3d::Identity(), nu, 200, 0.05, 100).Score(v);
  int within = 0;  // |e|^2 < 30.2, the nominal posterior-1/2 radius
  for (double q : sq) within += q < 2 * std::log(nu / std::pow(2 * M_PI, 1.5));
  EXPECT_GT(wide.gamma, 0.8);
  EXPECT_EQ(wide.nominal_inliers, within);
  EXPECT_LT(within, 25);
  EXPECT_DOUBLE_EQ(AmlesacScorer(Eigen::Matrix3d::Identity(), nu, 200, 0.05, 100).InlierRatio(wide, 100), within / 100.0);
}

TEST(ScorerFormulas, MagsacPlusPlusSumsItsLossOverTheRows) {
  // The support is sum_i w_i rho(|e_i|^2) of the marginalised loss (robust/magsac.h), from a table (relative
  // error < 1e-5); num_inliers the rows below the cut (kq sigma_max)^2.
  const HandResiduals h;
  for (double sigma_max : {1.0, 3.0, 8.0}) {
    const MagsacLoss loss = MagsacLoss::For(sigma_max);
    MagsacPlusPlusScorer magsac(sigma_max);
    for (bool weighted : {false, true}) {
      double cost = 0;
      int inliers = 0;
      for (int i = 0; i < 6; ++i) {
        cost += (weighted ? h.w[i] : 1.0) * loss.Rho(h.sq[i]);
        inliers += h.sq[i] < loss.s_cut;
      }
      const MagsacPlusPlusScorer::Support s = magsac.Score(h.View(weighted));
      EXPECT_NEAR(s.cost, cost, 1e-5 * cost) << sigma_max;
      EXPECT_EQ(s.num_inliers, inliers) << sigma_max;
    }
  }
  // sigma_max = 1 px: the cut is 3.37^2 = 11.3 px^2, so 100 is beyond it and 9 within.
  MagsacPlusPlusScorer narrow(1.0);
  EXPECT_EQ(narrow.Score(h.View(false)).num_inliers, 5);
}

}  // namespace
}  // namespace noisevo
