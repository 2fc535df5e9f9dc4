// The noisevo::testing kit (sim/testing/known_answers.h) on estimators whose answers are known: a fake
// estimator with a chosen bias and covariance, and noisevo's own MSAC + BA.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "sim/eval/pair_metrics.h"
#include "sim/testing/known_answers.h"

namespace noisevo::testing {
namespace {

sim::Scenario Kitti(double sigma, double rate, int frames = 21) {
  sim::Scenario s;
  s.trajectory.frames = frames;
  s.noise.sigma_px = sigma;
  s.outliers.rate = rate;
  return s;
}

TEST(TestingKit, TheBiasCiUsesTheTwoSidedStudentQuantileOfATable) {
  // Ten cases of true motion identity and an estimator that is off by i mm along x in case i: mean 4.5 mm,
  // sample sd sqrt(82.5 / 9) = 3.02765 mm, 95% half-width t(0.975, 9) sd / sqrt(10) with the table value
  // t(0.975, 9) = 2.262 (a one-sided 1.833, or the normal 1.960, is another number).
  std::vector<KnownAnswerCase> cases(10);
  for (int i = 0; i < 10; ++i) cases[i].trial = i, cases[i].truth.resize(1);
  const Statistics s = Evaluate(cases, [](const KnownAnswerCase& c) {
    TrialResult r;
    r.success = true;
    r.curr_from_prev = Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1e-3 * c.trial, 0, 0));
    return r;
  });
  ASSERT_EQ(s.successes, 10);
  EXPECT_NEAR(s.bias(3), 4.5e-3, 1e-15);
  const double sd = std::sqrt(82.5 / 9) * 1e-3;
  EXPECT_NEAR(s.bias_ci95(3), 2.262 * sd / std::sqrt(10.0), 0.0005 * sd / std::sqrt(10.0));
  EXPECT_EQ(s.bias_ci95(4), 0.0);
  // 4.5 mm is 2.08 half-widths from 0, beyond the Bonferroni-widened 1.5 (t(1 - 0.05/12, 9) / 2.262): a bias.
  EXPECT_FALSE(BiasCiContainsZero(s));
}

TEST(TestingKit, CasesAreTheSweepsTrialsWithTheirTruth) {
  const sim::Scenario s = Kitti(0.5, 0.3, 5);
  const std::vector<KnownAnswerCase> cases = Cases(s, 9);
  ASSERT_EQ(cases.size(), 9u);
  for (int t = 0; t < 9; ++t) {
    EXPECT_EQ(cases[t].trial, t);
    EXPECT_EQ(cases[t].frame, 1 + t % 4);  // pair k = 1 + t mod (frames - 1), as a sweep's trial t
    const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(cases[t].frame, t);
    ASSERT_EQ(cases[t].matches.size(), p.matches.size());
    EXPECT_EQ(cases[t].matches[7].curr, p.matches[7].curr);
    EXPECT_THAT(cases[t].curr_from_prev, PoseExact(p.curr_from_prev));
    EXPECT_GT(cases[t].crlb.trace(), 0);
    EXPECT_NEAR(static_cast<double>(cases[t].TrueInliers().size()) / p.matches.size(), 0.7, 0.06);
  }
  EXPECT_NE(cases[0].sample_seed, cases[1].sample_seed);
  sim::Scenario bad = s;
  bad.noise.sigma_px = -1;
  EXPECT_THROW(Cases(bad, 3), std::invalid_argument);
}

TEST(TestingKit, MatchersSayHowFarAPoseIs) {
  const Rigid3 truth = Cases(Kitti(0, 0, 3), 1)[0].curr_from_prev;
  Rigid3 off = truth;
  off.translation.x() += 0.01;
  EXPECT_THAT(truth, PoseExact(truth));
  EXPECT_THAT(off, PoseNear(truth, 0.1, 0.011));
  EXPECT_THAT(off, ::testing::Not(PoseNear(truth, 0.1, 0.009)));
  EXPECT_THAT(off, ::testing::Not(PoseExact(truth)));
  ::testing::StringMatchResultListener listener;
  EXPECT_FALSE(PoseNear(truth, 0.1, 0.009).MatchAndExplain(off, &listener));
  EXPECT_NE(listener.str().find("0.01 m from the truth"), std::string::npos) << listener.str();
}

// A fake estimator: the truth perturbed by N(bias, CRLB) in the tangent, so its efficiency is 1 and its bias
// known. 300 cases: tr(cov) of 3 components is estimated within about +-12% (1 sd), bounds [0.7, 1.4].
TrialResult Perturbed(const KnownAnswerCase& c, const Vector6d& bias) {
  Rng rng = Rng::For(c.sample_seed, 0, 0, RngPurpose::kTest);
  Vector6d z;
  for (int i = 0; i < 6; ++i) z(i) = rng.Normal();
  const Vector6d e = bias + Matrix6d(Eigen::LLT<Matrix6d>(c.crlb).matrixL()) * z;
  const Eigen::Quaterniond dq = ExpQuaternion(e.head<3>());
  TrialResult r;
  r.success = true;
  r.curr_from_prev = Rigid3(dq * c.curr_from_prev.rotation, dq * c.curr_from_prev.translation + e.tail<3>());
  r.inliers = c.TrueInliers();
  return r;
}

TEST(TestingKit, StatisticsMeasureAKnownBiasAndAKnownCovariance) {
  const std::vector<KnownAnswerCase> cases = Cases(Kitti(0.5, 0.3), 300);
  const Statistics unbiased = Evaluate(cases, [](const KnownAnswerCase& c) { return Perturbed(c, Vector6d::Zero()); });
  EXPECT_EQ(unbiased.successes, 300);
  EXPECT_TRUE(BiasCiContainsZero(unbiased));
  EXPECT_GT(unbiased.efficiency_rot, 0.7);
  EXPECT_LT(unbiased.efficiency_rot, 1.4);
  EXPECT_GT(unbiased.efficiency_trans, 0.7);
  EXPECT_LT(unbiased.efficiency_trans, 1.4);
  EXPECT_TRUE(EfficiencyAtLeast(unbiased, 0.7));
  EXPECT_FALSE(EfficiencyAtLeast(unbiased, 2.0));
  EXPECT_DOUBLE_EQ(unbiased.f1, 1.0);
  // A bias of 1 mm in t_x (the CRLB's sd of t_x is about 1.7 mm here, its 300-trial mean's about 0.1 mm).
  Vector6d b = Vector6d::Zero();
  b(3) = 1e-3;
  const Statistics biased = Evaluate(cases, [&](const KnownAnswerCase& c) { return Perturbed(c, b); });
  EXPECT_FALSE(BiasCiContainsZero(biased));
  EXPECT_NEAR(biased.bias(3), 1e-3, 5 * biased.bias_ci95(3));
  // Failures are counted, not averaged in.
  const Statistics none = Evaluate(cases, [](const KnownAnswerCase&) { return TrialResult{}; });
  EXPECT_EQ(none.successes, 0);
  EXPECT_FALSE(SuccessRateAtLeast(none, 0.5));
  EXPECT_FALSE(BiasCiContainsZero(none));
}

TEST(TestingKit, NoisevosOwnMsacAndBundleAdjustmentPassItsChecks) {
  auto msac_ba = [](const KnownAnswerCase& c) {
    InitOptions io;
    io.seed = c.sample_seed;
    const InitReport init = Initialise(c.matches, c.rig, io);
    TrialResult r;
    if (!init.success) return r;
    RefineOptions ro;
    ro.strategy = RefineStrategy::kBundle;
    const RefineReport ref = Refine(c.matches, c.rig, init, ro);
    r.success = ref.success;
    r.curr_from_prev = ref.curr_from_prev;
    r.inliers = ref.inliers;
    return r;
  };
  // Exact data: the exact motion and the true inliers.
  for (const KnownAnswerCase& c : Cases(Kitti(0.0, 0.3), 3)) {
    const TrialResult r = msac_ba(c);
    ASSERT_TRUE(r.success);
    EXPECT_THAT(r.curr_from_prev, PoseNear(c.curr_from_prev, 1e-7, 1e-7));
    EXPECT_EQ(r.inliers, c.TrueInliers());
  }
  // sigma = 0.5 px, 30% outliers, 100 cases: MSAC + BA measured efficiency 1.02 (200 cases, docs/noise-models.md);
  // bound 0.8 for 100. F1 measured 0.999.
  const Statistics s = Evaluate(Cases(Kitti(0.5, 0.3), 100), msac_ba);
  EXPECT_TRUE(SuccessRateAtLeast(s, 1.0));
  EXPECT_TRUE(BiasCiContainsZero(s));
  EXPECT_TRUE(EfficiencyAtLeast(s, 0.8));
  EXPECT_TRUE(F1AtLeast(s, 0.98));
}

}  // namespace
}  // namespace noisevo::testing
