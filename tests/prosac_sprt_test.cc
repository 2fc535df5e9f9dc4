// PROSAC sampling (robust/prosac.h) and SPRT early rejection (robust/sprt.h): hand-computed growth, the
// samples' ranks, exact answers on exact data, fewer samples where the ranking is informative, and SPRT
// accepting the true motion while rejecting a wrong one within a few rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "estimators/robust/hypothesise_and_test.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/prosac.h"
#include "estimators/robust/residuals.h"
#include "estimators/robust/sprt.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

using testing::KittiLike;
using testing::TrueInliers;

sim::Scenario WithDistances(double sigma, double rate) {
  sim::Scenario s = KittiLike(sigma, rate);
  s.match_distance.enabled = true;
  return s;
}

TEST(Prosac, GrowthFunctionHandComputed) {
  // N = 10, m = 4: T_4 = 200000 * 4! / (10 9 8 7) = 952.38, T_5 = 5 T_4 = 4761.9, T'_5 = 1 + ceil(3809.5) = 3811.
  const std::vector<double> g = ProsacGrowth(10, 4);
  EXPECT_EQ(g[4], 1);
  EXPECT_EQ(g[5], 3811);
  for (int n = 5; n <= 10; ++n) EXPECT_GT(g[n], g[n - 1]);
  // T'_N = 1 + (T_N - T_m) + the rounding up of six steps, each under 1.
  EXPECT_GE(g[10], 1 + 200000 - 200000.0 * 24 / 5040);
  EXPECT_LE(g[10], 1 + 200000 - 200000.0 * 24 / 5040 + 6);
}

// The stopping rule min_n max(k_n, T'_n): a set U_n can be the answer only once the sequence has reached it (the
// growth budget T'_n), however likely a clean sample from it. N = 10, every row an inlier: U_5 is the first set
// past the chance test (5 >= 4 + 0.05 + 1.645 sqrt(0.0475) = 4.41) with P = 1, so k_5 = done, and the answer is
// T'_5 = 3811 (GrowthFunctionHandComputed), capped by the budget; with a larger done, done.
TEST(Prosac, TheStoppingRuleWaitsForTheGrowthBudgetOfTheSetItTrusts) {
  const std::vector<double> g = ProsacGrowth(10, 4);
  const std::vector<char> all(10, 1);
  EXPECT_EQ(ProsacIterations(all, g, 4, 0.99, 1, 100000), 3811);
  EXPECT_EQ(ProsacIterations(all, g, 4, 0.99, 1, 2000), 2000);
  EXPECT_EQ(ProsacIterations(all, g, 4, 0.99, 5000, 100000), 5000);
  // No set passes the chance test (4 inliers of 10 at the top, then none): the budget.
  std::vector<char> few(10, 0);
  for (int j = 0; j < 4; ++j) few[j] = 1;
  EXPECT_EQ(ProsacIterations(few, g, 4, 0.99, 1, 777), 777);
}

TEST(Prosac, SamplesComeFromTheBestRankedRowsFirst) {
  const int n = 1000;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = n - 1 - i;  // rank j is row n - 1 - j
  const SampleSequence samples = ProsacSequence(5, order, 4, 1000);
  const std::vector<double> growth = ProsacGrowth(n, 4);
  // The first sample is the four best rows; sample t uses only the best n_t rows, with n_t = the set size at t.
  std::vector<int> first(samples.sample(0), samples.sample(0) + 4);
  std::sort(first.begin(), first.end());
  EXPECT_EQ(first, (std::vector<int>{996, 997, 998, 999}));
  int set = 4;
  for (int t = 1; t <= 1000; ++t) {
    if (t > growth[set] && set < n) ++set;
    const int* s = samples.sample(t - 1);
    for (int j = 0; j < 4; ++j) EXPECT_GE(s[j], n - set) << "t " << t;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < j; ++i) EXPECT_NE(s[i], s[j]);
  }
  EXPECT_LT(set, 300);  // after 1000 samples PROSAC still draws from the best 30% (measured: 257 rows)
}

TEST(Prosac, ExactDataExactAnswerAndFewerSamplesWhenTheRankingIsInformative) {
  // Exact rows, 50% outliers, the default distance model (inliers 33 +- 18 bits, outliers 71 +- 30): adaptive
  // MSAC needs ~110 samples; PROSAC stops once a top-ranked set is explained (measured 20-40).
  const sim::Scenario s = WithDistances(0.0, 0.5);
  const sim::SequenceSimulator simulator(s);
  double uniform_iterations = 0, prosac_iterations = 0;
  for (int k = 1; k <= 5; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    for (bool sprt : {false, true}) {
      InitOptions o;
      o.adaptive = true;
      o.seed = k;
      o.sprt = sprt;
      const InitReport uniform = Initialise(p.matches, s.rig, o);
      o.sampling = Sampling::kProsac;
      const InitReport prosac = Initialise(p.matches, s.rig, o);
      SCOPED_TRACE("pair " + std::to_string(k) + (sprt ? " sprt" : ""));
      ASSERT_TRUE(uniform.success && prosac.success) << prosac.failure;
      EXPECT_LT(TranslationDistance(prosac.curr_from_prev, p.curr_from_prev), 1e-6);
      EXPECT_LT(RotationDistance(prosac.curr_from_prev, p.curr_from_prev), 1e-8);
      EXPECT_EQ(prosac.inliers, TrueInliers(p));
      EXPECT_LT(TranslationDistance(uniform.curr_from_prev, p.curr_from_prev), 1e-6);
      if (sprt) {
        EXPECT_GT(uniform.sprt_rejections, uniform.hypotheses / 3);  // most samples hold an outlier
      }
      uniform_iterations += uniform.iterations;
      prosac_iterations += prosac.iterations;
    }
  }
  EXPECT_LT(prosac_iterations, 0.5 * uniform_iterations);
}

TEST(Prosac, WithoutDistancesItIsAFailedReportAndBadCombinationsAreRefused) {
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  InitOptions o;
  o.sampling = Sampling::kProsac;
  const InitReport r = Initialise(p.matches, s.rig, o);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure.find("prosac needs a descriptor distance on every row"), std::string::npos);
  o.method = InitMethod::kErode;
  EXPECT_NE(Initialise(p.matches, s.rig, o).failure.find("applies to init hypothesise-and-test; not to init"), std::string::npos);
  Sampling sampling;
  EXPECT_TRUE(ParseEnum("prosac", &sampling));
  EXPECT_FALSE(ParseEnum("guided", &sampling));
}

TEST(Sprt, AcceptsTheTrueMotionRejectsAWrongOneEarlyAndFillsTheSameResiduals) {
  const sim::Scenario s = KittiLike(0.5, 0.5);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  const PreparedMatches m = PrepareMatches(p.matches, s.rig, false);
  Sprt sprt(m, 2.0, 1);
  sprt.OnNewBest(0.45);  // about the fraction of rows within 2 px of the truth here
  std::vector<double> sq(m.size()), reference(m.size());
  EXPECT_TRUE(sprt.Accept(p.curr_from_prev, sq.data()));
  // An accepted hypothesis has every squared residual, bit for bit those of the vectorised kernel.
  ComputeSquaredResiduals(m, p.curr_from_prev, reference.data());
  for (int i = 0; i < m.size(); ++i) ASSERT_EQ(sq[i], reference[i]) << i;
  // A motion 0.5 m off explains nothing: rejected, and early. Each inconsistent row multiplies lambda by
  // (1 - delta) / (1 - eps) = 0.99 / 0.55, so log A / log 1.8 = 7.6 rows suffice: the first block of 16 rows
  // rejects it, and only those 16 residuals are written.
  Rigid3 wrong = p.curr_from_prev;
  wrong.translation += Eigen::Vector3d(0.5, 0, 0);
  std::fill(sq.begin(), sq.end(), std::nan(""));
  EXPECT_FALSE(sprt.Accept(wrong, sq.data()));
  EXPECT_EQ(sprt.rejections(), 1);
  EXPECT_EQ(std::count_if(sq.begin(), sq.end(), [](double v) { return !std::isnan(v); }), Sprt::kBlock);
  // A is the root of A = t_M C + 1 + log A (Chum & Matas eq. 9) for eps = 0.45, delta = 0.01, t_M = 150 rows:
  // C = 0.99 log(0.99 / 0.55) + 0.01 log(0.01 / 0.45) = 0.543843, found here by bisection, A = 87.04; a good
  // model survives with probability 1 - 1/A.
  const double c = 0.99 * std::log(0.99 / 0.55) + 0.01 * std::log(0.01 / 0.45);
  EXPECT_NEAR(c, 0.543843, 1e-6);
  double lo = 2, hi = 1e4;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mid - Sprt::kModelCostInRows * c - 1 - std::log(mid) < 0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, 87.04, 0.01);
  EXPECT_NEAR(sprt.GoodModelSurvival(), 1.0 - 1.0 / lo, 1e-9);
}

}  // namespace
}  // namespace noisevo
