// Local optimisation (LO-RANSAC, estimators/robust/local_optimisation.h) of the threshold scorers: exact on
// exact data, never a worse score than without it, closer to the truth on noisy data, deterministic.
#include <gtest/gtest.h>

#include "estimators/options/estimator_options.h"
#include "estimators/robust/initialise.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

using testing::KittiLike;
using testing::TrueInliers;

const InitMethod kThresholdScorers[] = {InitMethod::kRansac, InitMethod::kMsac, InitMethod::kAcRansac};

TEST(LocalOptimisation, ExactDataGivesTheExactMotionAndExactlyTheTrueInliers) {
  for (double rate : {0.0, 0.3, 0.6}) {
    const sim::Scenario s = KittiLike(0.0, rate);
    const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
    for (InitMethod method : kThresholdScorers) {
      InitOptions o;
      o.method = method;
      o.local_optimisation = true;
      const InitReport r = Initialise(p.matches, s.rig, o);
      SCOPED_TRACE(std::string(ToString(method)) + " rate " + std::to_string(rate));
      ASSERT_TRUE(r.success) << r.failure;
      EXPECT_GE(r.lo_runs, 1);
      EXPECT_LT(RotationDistance(r.curr_from_prev, p.curr_from_prev), 1e-8);
      EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-8);
      EXPECT_EQ(r.inliers, TrueInliers(p));
    }
  }
}

TEST(LocalOptimisation, NeverAWorseScoreAndCloserToTheTruthOnNoisyData) {
  // The same samples with and without LO: every raw hypothesis is compared against a best that is at least
  // as good, so the final score can only be lower (or equal). sigma = 1 px, 30% outliers, 10 pairs: without
  // refinement, LO-MSAC's motion measured 10.9 mm against MSAC's 29.6 mm (40 pairs); bound 0.6x.
  const sim::Scenario s = KittiLike(1.0, 0.3);
  const sim::SequenceSimulator simulator(s);
  for (InitMethod method : kThresholdScorers) {
    double with = 0, without = 0;
    for (int k = 1; k <= 10; ++k) {
      const sim::SimulatedPair p = simulator.SimulatePair(k);
      InitOptions o;
      o.method = method;
      o.seed = k;
      o.adaptive = false;  // the same samples with and without LO (with the adaptive stop LO ends sooner)
      const InitReport plain = Initialise(p.matches, s.rig, o);
      o.local_optimisation = true;
      const InitReport lo = Initialise(p.matches, s.rig, o);
      ASSERT_TRUE(plain.success && lo.success);
      EXPECT_LE(lo.score, plain.score) << ToString(method) << " pair " << k;
      EXPECT_EQ(lo.sample_hash, plain.sample_hash);  // the same minimal samples
      EXPECT_LE(lo.lo_runs, lo.hypotheses);
      without += TranslationDistance(plain.curr_from_prev, p.curr_from_prev);
      with += TranslationDistance(lo.curr_from_prev, p.curr_from_prev);
      // Deterministic: the inner samples come from the seed.
      const InitReport again = Initialise(p.matches, s.rig, o);
      EXPECT_EQ(again.curr_from_prev.translation, lo.curr_from_prev.translation);
    }
    if (method == InitMethod::kMsac) {
      EXPECT_LT(with, 0.6 * without);
    }
    EXPECT_LT(with, without) << ToString(method);
  }
}

// LO applies to the threshold scorers (robust/init_method.h's set, the option table's applicability): given with
// any other, the front ends refuse it naming it, and the library's Initialise is a failed report with the same
// words (it would otherwise run LO around a scorer it was not made for).
TEST(LocalOptimisation, OnlyForThresholdScorers) {
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  for (InitMethod method : {InitMethod::kMlesac, InitMethod::kAmlesac, InitMethod::kErode, InitMethod::kViso2,
                            InitMethod::kMagsacPlusPlus}) {
    const std::string words = std::string("lo: applies to init ransac msac acransac; not to init ") + ToString(method);
    EstimatorOptions given;
    given.init.method = method;
    given.init.local_optimisation = true;
    EXPECT_EQ(CheckApplicability(given, {"init", "lo"}), words);
    const InitReport r = Initialise(p.matches, s.rig, given.init);
    EXPECT_FALSE(r.success) << ToString(method);
    EXPECT_NE(r.failure.find(words), std::string::npos) << r.failure;
  }
}

}  // namespace
}  // namespace noisevo
