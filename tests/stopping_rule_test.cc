// The exact stopping rule (robust/hypothesise_and_test.h): the all-inlier probability of a sample drawn
// without replacement, hand-computed, by Monte-Carlo on the project's own sampler, and the confidence it
// delivers where the standard rule falls short.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "estimators/robust/hypothesise_and_test.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/sampler.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

TEST(StoppingRule, HandComputedValues) {
  // I = 7 of N = 10, Ns = 4: C(7,4) / C(10,4) = 35 / 210 = 1/6, against w^4 = 0.7^4 = 0.2401.
  EXPECT_NEAR(ExactAllInlierProbability(7, 10, 4), 1.0 / 6.0, 1e-15);
  // p = 0.999: ceil(log(0.001) / log(5/6)) = ceil(37.89) = 38; the standard rule: ceil(25.16) = 26.
  EXPECT_EQ(ExactAdaptiveIterations(7, 10, 4, 0.999, 1, 1000), 38);
  EXPECT_EQ(AdaptiveIterations(0.7, 4, 0.999, 1, 1000), 26);
  // Fewer inliers than a sample: no all-inlier sample exists, keep the budget. All inliers: stop.
  EXPECT_EQ(ExactAdaptiveIterations(3, 10, 4, 0.999, 1, 1000), 1000);
  EXPECT_EQ(ExactAdaptiveIterations(0, 10, 4, 0.999, 1, 1000), 1000);
  EXPECT_EQ(ExactAdaptiveIterations(10, 10, 4, 0.999, 5, 1000), 5);
  // Large N: the two rules agree (0.7^4 against 700000 * ... / 1000000 * ...).
  EXPECT_NEAR(ExactAdaptiveIterations(700000, 1000000, 4, 0.999, 1, 1000),
              AdaptiveIterations(0.7, 4, 0.999, 1, 1000), 1);
  // The exact rule never stops before the standard one (C(I,Ns)/C(N,Ns) <= w^Ns).
  for (int n : {8, 20, 100, 1000})
    for (int i = 4; i <= n; i += std::max(1, n / 10))
      EXPECT_GE(ExactAdaptiveIterations(i, n, 4, 0.99, 1, 100000),
                AdaptiveIterations(static_cast<double>(i) / n, 4, 0.99, 1, 100000))
          << i << "/" << n;
}

TEST(StoppingRule, TheExactProbabilityIsWhatTheSamplerDraws) {
  // N = 12 rows, the first 8 inliers: C(8,4) / C(12,4) = 70 / 495 = 0.1414 (w^4 = 0.1975). 200000 samples
  // from SampleSequence: binomial sd 0.00078; bound 5 sd.
  const int draws = 200000;
  const SampleSequence samples(3, 12, 4, draws);
  int clean = 0;
  for (int it = 0; it < draws; ++it) {
    bool all = true;
    for (int j = 0; j < 4; ++j) all &= samples.sample(it)[j] < 8;
    clean += all;
  }
  const double p = ExactAllInlierProbability(8, 12, 4);
  EXPECT_NEAR(p, 70.0 / 495.0, 1e-15);
  EXPECT_NEAR(static_cast<double>(clean) / draws, p, 5 * std::sqrt(p * (1 - p) / draws));
}

TEST(StoppingRule, TheExactRuleDeliversItsConfidenceWhereTheStandardOneDoesNot) {
  // N = 20, I = 10, p = 0.99. Standard: k = ceil(log(0.01) / log(1 - 0.5^4)) = 72 samples, which miss every
  // all-inlier sample with probability (1 - 210/4845)^72 = 0.041, four times the 0.01 promised. Exact: k =
  // 104, miss probability 0.0099. Checked over 3000 runs of the sampler (binomial sd 0.0036 and 0.0018).
  const int standard = AdaptiveIterations(0.5, 4, 0.99, 1, 100000);
  const int exact = ExactAdaptiveIterations(10, 20, 4, 0.99, 1, 100000);
  EXPECT_EQ(standard, 72);
  EXPECT_EQ(exact, 104);
  const double q = 1.0 - ExactAllInlierProbability(10, 20, 4);
  EXPECT_NEAR(std::pow(q, standard), 0.041, 0.001);
  EXPECT_LE(std::pow(q, exact), 0.01);
  int missed_standard = 0, missed_exact = 0;
  const int runs = 3000;
  for (int run = 0; run < runs; ++run) {
    const SampleSequence samples(100 + run, 20, 4, exact);
    int first_clean = exact;
    for (int it = 0; it < exact && first_clean == exact; ++it) {
      bool all = true;
      for (int j = 0; j < 4; ++j) all &= samples.sample(it)[j] < 10;
      if (all) first_clean = it;
    }
    missed_standard += first_clean >= standard;
    missed_exact += first_clean >= exact;
  }
  EXPECT_GT(static_cast<double>(missed_standard) / runs, 0.025);
  EXPECT_LT(static_cast<double>(missed_exact) / runs, 0.017);
}

TEST(StoppingRule, InTheLoopTheExactRuleSetsTheIterationCount) {
  // N = 20 exact rows of which the last 10 are moved 40 px in frame k: I = 10 of N = 20, p = 0.99. Once a
  // clean sample is drawn (index c) the best model is the true one with support exactly 10, so the loop runs
  // max(c + 1, k) samples: k = 104 for the exact rule, 72 for the standard w^4 (the hand values above).
  sim::Scenario s = testing::KittiLike(0.0, 0.0, 20);
  const sim::SequenceSimulator simulator(s);
  int checked = 0;
  for (int k = 1; k <= 10; ++k) {
    sim::SimulatedPair p = simulator.SimulatePair(k);
    ASSERT_EQ(p.matches.size(), 20u);
    for (int i = 10; i < 20; ++i) p.matches[i].curr += Eigen::Vector3d(40, 40, 0);
    InitOptions o;
    o.method = InitMethod::kMsac;
    o.adaptive = true;
    o.confidence = 0.99;
    o.seed = 100 + k;
    // The first sample of rows 0..9 only, on the sequence Initialise draws from.
    const SampleSequence samples(o.seed, 20, 4, o.Iterations());
    int clean = -1;
    for (int it = 0; it < o.Iterations() && clean < 0; ++it) {
      bool all = true;
      for (int j = 0; j < 4; ++j) all &= samples.sample(it)[j] < 10;
      if (all) clean = it;
    }
    if (clean < 0 || clean + 1 >= 72) continue;  // the rules would agree: not this test's case
    const InitReport standard = Initialise(p.matches, s.rig, o);
    o.stopping = StoppingRule::kExact;
    const InitReport exact = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(standard.success && exact.success);
    EXPECT_EQ(exact.inliers.size(), 10u);
    EXPECT_EQ(standard.iterations, 72) << "pair " << k << ", first clean sample " << clean;
    EXPECT_EQ(exact.iterations, 104) << "pair " << k << ", first clean sample " << clean;
    EXPECT_LT(TranslationDistance(exact.curr_from_prev, p.curr_from_prev), 1e-7);  // P3P round-off
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

TEST(StoppingRule, InTheLoopItDrawsAtLeastAsManyAndStaysExact) {
  const sim::Scenario s = testing::KittiLike(0.0, 0.5, 60);  // few rows: where the rules differ most
  const sim::SequenceSimulator simulator(s);
  for (int k = 1; k <= 5; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    InitOptions o;
    o.method = InitMethod::kMsac;
    o.adaptive = true;
    o.seed = k;
    const InitReport standard = Initialise(p.matches, s.rig, o);
    o.stopping = StoppingRule::kExact;
    const InitReport exact = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(standard.success && exact.success);
    EXPECT_GE(exact.iterations, standard.iterations);
    EXPECT_LT(exact.iterations, 1000);
    EXPECT_LT(TranslationDistance(exact.curr_from_prev, p.curr_from_prev), 1e-6);
  }
  StoppingRule rule;
  EXPECT_TRUE(ParseEnum("exact", &rule));
  EXPECT_EQ(rule, StoppingRule::kExact);
  EXPECT_FALSE(ParseEnum("soon", &rule));
  EXPECT_EQ(EnumNames<StoppingRule>(), "standard, exact");
}

// The trusted support (robust/initialise.cc, docs/performance.md#the-stopping-rules-trusted-support): without a
// prior, MSAC's adaptive stop counts the best's inliers under the propagated whitening at the best, on a probe of
// 128 rows. On 5 kitti_like pairs (1000 rows, 30% outliers) it stops within 120 samples (measured 43-104; the
// loop's own support, counted at the identity's whitening, gave 185 on pair 1, the benchmark pair), and
// motion-only refinement from its best reaches the motion of the 1000 fixed hypotheses to 1e-7 m and 1e-8 rad
// (the refinement's own tolerance: the errors are about 1.5 mm).
TEST(StoppingRule, TheTrustedSupportStopsSoonerAtTheSameRefinedMotion) {
  sim::Scenario s;
  s.trajectory.frames = 6;
  const sim::SequenceSimulator simulator(s);
  for (int k = 1; k <= 5; ++k) {
    const sim::SimulatedPair pair = simulator.SimulatePair(k);
    VoConfig adaptive;  // the defaults: MSAC, propagated, adaptive at 0.999, motion-only
    VoConfig fixed = adaptive;
    fixed.init.adaptive = false;
    const PairEstimate a = EstimatePair(pair.matches, s.rig, adaptive, k);
    const PairEstimate f = EstimatePair(pair.matches, s.rig, fixed, k);
    ASSERT_TRUE(a.success && f.success) << k;
    EXPECT_LT(a.init.iterations, 120) << k;
    std::cout << "pair " << k << ": " << a.init.iterations << " samples\n";
    EXPECT_EQ(f.init.iterations, 1000);
    EXPECT_LT(TranslationDistance(a.curr_from_prev, f.curr_from_prev), 1e-7) << k;
    EXPECT_LT(RotationDistance(a.curr_from_prev, f.curr_from_prev), 1e-8) << k;
  }
}

}  // namespace
}  // namespace noisevo
