// noisevo::testing: a kit for testing any stereo-VO estimator, noisevo's or not, against known answers.
//
//   #include "sim/testing/known_answers.h"
//   const auto cases = noisevo::testing::Cases(scenario, 100);           // rows, exact truth, true motion, CRLB
//   EXPECT_THAT(my_estimate, noisevo::testing::PoseNear(cases[0].truth, 0.01, 0.005));  // deg, m
//   const auto stats = noisevo::testing::Evaluate(cases, [](const KnownAnswerCase& c) { ... return TrialResult; });
//   EXPECT_TRUE(noisevo::testing::BiasCiContainsZero(stats));
//   EXPECT_TRUE(noisevo::testing::EfficiencyAtLeast(stats, 0.9));
//   EXPECT_TRUE(noisevo::testing::F1AtLeast(stats, 0.95));
//
// Case t of a scenario is what a sweep's trial t is (docs/sweeps.md): pair k = 1 + t mod (frames - 1) of
// Monte-Carlo draw t, so a failing case is reproduced by `noisevo simulate` with the same scenario and seed.
// The statistics are derived as the bench derives them (docs/evaluation.md): the signed error in the tangent
// of Rigid3 (R_est = Exp(w) R_true, t_est = Exp(w) t_true + dt), the 95% CI of its mean from the Student-t
// quantile (Boost.Math), efficiency tr(mean CRLB) / tr(covariance) for rotation and translation, and F1 of
// the reported inliers against the simulator's truth. Exported by find_package(noisevo) as noisevo::testing
// (it links GoogleTest).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace noisevo::testing {

struct KnownAnswerCase {
  int trial = 0;
  int frame = 0;                    // k: the pair k-1 -> k
  StereoRig rig;                    // the nominal rig (what an estimator is given)
  std::vector<StereoMatch> matches;  // the rows (CONVENTIONS.md), as a matches file holds them
  std::vector<sim::MatchTruth> truth;  // per row: inlier flag, kind, clean measurements, the true point
  Rigid3 curr_from_prev;            // the true motion
  Matrix6d crlb = Matrix6d::Zero();  // the pair's Cramer-Rao bound on (w, t) given its true inliers
  std::uint64_t sample_seed = 0;    // a seed for the estimator's own random draws, from (seed, frame, trial)
  std::vector<int> TrueInliers() const;
};

// `count` cases of a scenario (trials 0 .. count - 1). Throws std::invalid_argument when the scenario is invalid.
std::vector<KnownAnswerCase> Cases(const sim::Scenario& scenario, int count);
// One case: pair `frame` of draw `trial`.
KnownAnswerCase CaseAt(const sim::Scenario& scenario, int frame, int trial);

// What an estimator under test returns for one case.
struct TrialResult {
  bool success = false;
  Rigid3 curr_from_prev;
  std::vector<int> inliers;  // indices into the case's rows; empty if the estimator does not classify
};

struct Statistics {
  int trials = 0, successes = 0;
  Vector6d bias = Vector6d::Zero();       // mean signed error (w: rad, t: m), over the successes
  Vector6d bias_ci95 = Vector6d::Zero();  // half-width of its 95% CI, per component
  double efficiency_rot = 0, efficiency_trans = 0;
  double precision = 0, recall = 0, f1 = 0;  // means over the successes that reported inliers
  double rot_err_deg_mean = 0, trans_err_m_mean = 0;
  std::string Describe() const;  // one line, for failure messages
};

Statistics Evaluate(const std::vector<KnownAnswerCase>& cases,
                    const std::function<TrialResult(const KnownAnswerCase&)>& estimator);

// Every component's CI contains 0. Each component is tested at 1 - 0.05/6 (Bonferroni), so that an unbiased
// estimator passes all six together with probability >= 95% (six tests at 95% would fail one in four runs).
::testing::AssertionResult BiasCiContainsZero(const Statistics& s);
::testing::AssertionResult EfficiencyAtLeast(const Statistics& s, double minimum);  // rotation and translation
::testing::AssertionResult F1AtLeast(const Statistics& s, double minimum);
::testing::AssertionResult SuccessRateAtLeast(const Statistics& s, double minimum);

// Rotation within rot_tol_deg (angle of R_est R_true^T) and translation within trans_tol_m of `truth`.
::testing::Matcher<const Rigid3&> PoseNear(const Rigid3& truth, double rot_tol_deg, double trans_tol_m);
// Exact data, exact answer: 1e-9 deg and 1e-9 m (round-off of a few solver steps).
::testing::Matcher<const Rigid3&> PoseExact(const Rigid3& truth);

}  // namespace noisevo::testing
