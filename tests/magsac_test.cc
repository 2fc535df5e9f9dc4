// MAGSAC++ (estimators/robust/magsac.h): its loss against the integral that defines it, its scorer on exact
// and noisy data with exact truth, and its fitted noise model in refinement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "estimators/refine/losses.h"
#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/magsac.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

using testing::KittiLike;
using testing::TrueInliers;

// The paper's weight (eq. 6), by quadrature of its definition: (1 / sigma_max) int_0^sigma_max g(r | sigma)
// d sigma, g the chi density with k = 3 degrees of freedom scaled by sigma, zero beyond kq sigma.
double MarginalDensityByQuadrature(double r, double sigma_max) {
  const double kq = MagsacLoss::SigmaQuantile();
  const double lo = r / kq;  // g(r | sigma) = 0 for sigma < r / kq (truncation)
  if (lo >= sigma_max) return 0.0;
  const double c3 = 1.0 / (std::pow(2.0, 1.5) * std::tgamma(1.5));
  // In u = log sigma (d sigma = sigma du): smooth where the integrand peaks, at sigma ~ r.
  auto g = [&](double u) {
    const double s = std::exp(u);
    return s * 2.0 * c3 * std::pow(s, -3) * r * r * std::exp(-r * r / (2 * s * s));
  };
  const int n = 20000;  // Simpson on [log lo, log sigma_max]
  const double a = std::log(lo), h = (std::log(sigma_max) - a) / n;
  double sum = g(a) + g(a + n * h);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * g(a + i * h);
  return sum * h / 3.0 / sigma_max;
}

TEST(MagsacLoss, IsTheIntegralOfTheMarginalDensityOfTheTruncatedChiModel) {
  // kq^2 = chi2_3(0.99) = 11.3449 (tables).
  EXPECT_NEAR(std::pow(MagsacLoss::SigmaQuantile(), 2), 11.3449, 1e-4);
  const double sigma_max = 8.0;
  const MagsacLoss loss = MagsacLoss::For(sigma_max);
  // rho'(s) is the paper's weight w(r) up to one constant: the closed form of the integral, checked here by
  // quadrature at residuals across the range (w(r) = C(3) 2 / sigma_max (exp(-x) - G0)).
  const double constant = MarginalDensityByQuadrature(1.0, sigma_max) / loss.Weight(1.0);
  for (double r : {0.01, 0.5, 2.0, 5.0, 10.0, 17.0, 25.0, 26.9}) {
    EXPECT_NEAR(MarginalDensityByQuadrature(r, sigma_max) / loss.Weight(r * r), constant, 1e-7 * constant)
        << "r = " << r;
  }
  // rho is the integral of rho' (trapezoid in s), continuous at the cut, constant beyond; rho'' its slope.
  double integral = 0;
  const double ds = loss.s_cut / 200000;
  for (int i = 0; i < 200000; ++i)
    integral += 0.5 * ds * (loss.Weight(i * ds) + loss.Weight((i + 1) * ds));
  EXPECT_NEAR(loss.Rho(loss.s_cut * (1 - 1e-12)), integral, 1e-6 * integral);
  EXPECT_NEAR(loss.Rho(loss.s_cut * (1 - 1e-12)), loss.outlier, 1e-9 * loss.outlier);
  EXPECT_EQ(loss.Rho(2 * loss.s_cut), loss.outlier);
  EXPECT_EQ(loss.Rho(std::nan("")), loss.outlier);  // a NaN row is an outlier, never a NaN score
  for (double s : {0.3, 7.0, 90.0, 600.0}) {
    double rho[3], up[3], down[3];
    loss.Evaluate(s, rho);
    loss.Evaluate(s + 1e-5, up);
    loss.Evaluate(s - 1e-5, down);
    EXPECT_NEAR(rho[1], (up[0] - down[0]) / 2e-5, 1e-6);
    EXPECT_NEAR(rho[2], (up[1] - down[1]) / 2e-5, 1e-8);
  }
  double rho0[3];
  loss.Evaluate(0.0, rho0);
  EXPECT_EQ(rho0[0], 0.0);
  EXPECT_NEAR(rho0[1], 1.0, 1e-15);  // rho'(0) = 1, the project's convention for every loss
}

TEST(MagsacScorer, TheTableScoresAsTheClosedForm) {
  MagsacPlusPlusScorer scorer(3.0);
  std::vector<double> sq;
  for (int i = 0; i < 5000; ++i) sq.push_back(std::pow(1.013, i % 700) - 1.0);  // 0 .. beyond the cut
  const ResidualView view{sq.data(), nullptr, nullptr, nullptr, nullptr, static_cast<int>(sq.size())};
  double exact = 0;
  int below = 0;
  for (double s : sq) exact += scorer.loss().Rho(s), below += s < scorer.loss().s_cut;
  const auto support = scorer.Score(view);
  EXPECT_NEAR(support.cost, exact, 1e-6 * exact);
  EXPECT_EQ(support.num_inliers, below);
}

TEST(Magsac, ExactDataGivesTheExactMotionAndTheTrueInliers) {
  for (double rate : {0.0, 0.3, 0.6}) {
    const sim::Scenario s = KittiLike(0.0, rate);
    const sim::SequenceSimulator simulator(s);
    for (int k : {1, 5}) {
      const sim::SimulatedPair p = simulator.SimulatePair(k);
      InitOptions o;
      o.method = InitMethod::kMagsacPlusPlus;
      o.seed = k;
      const InitReport r = Initialise(p.matches, s.rig, o);
      SCOPED_TRACE("rate " + std::to_string(rate) + " pair " + std::to_string(k));
      ASSERT_TRUE(r.success) << r.failure;
      EXPECT_EQ(r.method, InitMethod::kMagsacPlusPlus);
      // Every true inlier is below the cut (27 px); an outlier there is one that happens to fit within 27 px
      // (uniform outliers: a few in a thousand of them).
      const std::vector<int> truth = TrueInliers(p);
      EXPECT_TRUE(std::includes(r.inliers.begin(), r.inliers.end(), truth.begin(), truth.end()));
      EXPECT_LE(r.inliers.size(), truth.size() + 3);
      // Exact when no outlier is within the cut. One that is keeps a small weight (rho' > 0 below the cut: the
      // model, not round-off), and the polished motion is the weighted minimum with it: measured 0.23 mm and
      // 2e-5 rad off on one such pair; bounded at 1 mm and 1e-4 rad.
      const bool clean = r.inliers == truth;
      EXPECT_LT(RotationDistance(r.curr_from_prev, p.curr_from_prev), clean ? 1e-8 : 1e-4);
      EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), clean ? 1e-8 : 1e-3);
      ASSERT_TRUE(std::holds_alternative<MagsacPlusPlus>(r.noise_model));
      EXPECT_EQ(std::get<MagsacPlusPlus>(r.noise_model).sigma_max_px, 8.0);
      EXPECT_NEAR(r.threshold_px, 8.0 * MagsacLoss::SigmaQuantile(), 1e-12);
    }
  }
}

TEST(Magsac, WithoutTuningItBeatsMsacsFixedThresholdAtLargeNoise) {
  // sigma = 2 px, 30% outliers, 10 KITTI-like pairs, no refinement: MSAC's T = 2 px cuts most inliers (its
  // raw hypothesis measured 81 mm mean error over 40 pairs), MAGSAC++ with its default sigma_max keeps them
  // all and polishes (11 mm). Bound: half of MSAC's error, and under 25 mm.
  const sim::Scenario s = KittiLike(2.0, 0.3);
  const sim::SequenceSimulator simulator(s);
  double magsac = 0, msac = 0;
  for (int k = 1; k <= 10; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    InitOptions o;
    o.seed = k;
    o.method = InitMethod::kMagsacPlusPlus;
    const InitReport r = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(r.success) << r.failure;
    magsac += TranslationDistance(r.curr_from_prev, p.curr_from_prev) / 10;
    o.method = InitMethod::kMsac;
    msac += TranslationDistance(Initialise(p.matches, s.rig, o).curr_from_prev, p.curr_from_prev) / 10;
  }
  EXPECT_LT(magsac, 0.5 * msac);
  EXPECT_LT(magsac, 0.025);
}

TEST(Magsac, ThePolishNeverRaisesTheScoreAndItsModelDrivesRefinement) {
  const sim::Scenario s = KittiLike(1.0, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(3);
  InitOptions o;
  o.method = InitMethod::kMagsacPlusPlus;
  o.magsac_irls_iterations = 0;
  const InitReport raw = Initialise(p.matches, s.rig, o);
  o.magsac_irls_iterations = 10;
  const InitReport polished = Initialise(p.matches, s.rig, o);
  ASSERT_TRUE(raw.success && polished.success);
  EXPECT_LE(polished.score, raw.score);
  EXPECT_LT(TranslationDistance(polished.curr_from_prev, p.curr_from_prev),
            TranslationDistance(raw.curr_from_prev, p.curr_from_prev));
  RefineOptions ro;
  ro.strategy = RefineStrategy::kMotion;
  const RefineReport r = Refine(p.matches, s.rig, polished, ro);
  ASSERT_TRUE(r.success) << r.failure;
  EXPECT_EQ(r.cost, "magsac_plus_plus");
  EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 0.02);
  // Bad options are a failed report naming the option.
  o.magsac_sigma_max_px = -1;
  EXPECT_NE(Initialise(p.matches, s.rig, o).failure.find("sigma_max"), std::string::npos);
}

}  // namespace
}  // namespace noisevo
