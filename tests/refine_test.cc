// Refinement: exact answers on exact data, accuracy gains under noise, the Gauss-Newton covariance against
// Monte-Carlo, the cost each fitted noise model refines, the two-view classification, the LIBVISO2 weights, and VO.
// BA + inlier noise: bundle_noise_test.cc; the back ends, kernels and Jacobians: refine_backends_test.cc.
#include "estimators/refine/refine.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <boost/math/distributions/chi_squared.hpp>

#include <Eigen/SVD>

#include <cmath>
#include <iostream>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/refine/bundle_kernel.h"
#include "estimators/refine/pair_lm.h"
#include "estimators/kernels/motion_kernel.h"
#include "estimators/refine/inlier_noise_em.h"
#include "estimators/refine/stereo_costs.h"
#include "estimators/refine/two_view_kernel.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/geometry/two_view_point.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"
#include "tests/refine_fixtures.h"

namespace noisevo {
namespace {

using namespace refine_testing;

TEST(FittedNoiseModel, EveryKindMapsToItsRefinementCost) {
  // A known answer per kind: the rows it refines, its whitening and rho(s) at hand-computed points.
  auto rho = [](const RefinementCost& c, double q) {
    double r[3];
    c.loss.Evaluate(q, r);
    return r[0];
  };
  // Top-hat (RANSAC, LIBVISO2) and a-contrario (AC-RANSAC): least squares on the inliers.
  for (const FittedNoiseModel& m :
       {FittedNoiseModel{TopHat{2.0}}, FittedNoiseModel{AContrario{1.7, -40.0}}}) {
    const RefinementCost c = CostFor(m);
    EXPECT_EQ(c.name, "squared") << KindName(m);
    EXPECT_TRUE(c.inliers_only);
    EXPECT_FALSE(c.known_scale);
    EXPECT_TRUE(c.loss.IsSquared());
    EXPECT_EQ(c.whitening, Eigen::Matrix3d::Identity());
  }
  // Truncated quadratic (MSAC): every row, rho = min(s, T^2).
  const RefinementCost msac = CostFor(TruncatedQuadratic{2.0});
  EXPECT_EQ(msac.name, "truncated_quadratic");
  EXPECT_FALSE(msac.inliers_only);
  EXPECT_DOUBLE_EQ(rho(msac, 1.5), 1.5);
  EXPECT_DOUBLE_EQ(rho(msac, 9.0), 4.0);
  // Gaussian-uniform (MLESAC, AMLESAC): whitened by Sigma, rho(s) = -2 log[(a exp(-s/2) + c) / (a + c)] with
  // a = gamma / ((2 pi)^(3/2) |Sigma|^(1/2)), c = (1 - gamma) / nu; unit scale.
  Eigen::Matrix3d sigma;
  sigma << 0.09, 0.02, 0, 0.02, 0.16, 0.01, 0, 0.01, 0.36;
  const double gamma = 0.7, nu = 1241.0 * 376 * 200;
  const RefinementCost mlesac = CostFor(GaussianUniform{sigma, gamma, nu});
  EXPECT_EQ(mlesac.name, "gaussian_uniform");
  EXPECT_FALSE(mlesac.inliers_only);
  EXPECT_TRUE(mlesac.known_scale);
  EXPECT_LT((mlesac.whitening * sigma * mlesac.whitening.transpose() - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
  const double a = gamma / (std::pow(2 * M_PI, 1.5) * std::sqrt(sigma.determinant())), c = (1 - gamma) / nu;
  for (double q : {0.0, 1.0, 7.8, 40.0})
    EXPECT_NEAR(rho(mlesac, q), -2 * std::log((a * std::exp(-q / 2) + c) / (a + c)), 1e-9) << q;
  // Pseudo-Huber (ERODE): every row, rho = 2 b^2 (sqrt(1 + s/b^2) - 1).
  const RefinementCost erode = CostFor(PseudoHuber{1.5});
  EXPECT_EQ(erode.name, "pseudo_huber");
  EXPECT_FALSE(erode.inliers_only);
  EXPECT_NEAR(rho(erode, 4.0), 2 * 2.25 * (std::sqrt(1 + 4.0 / 2.25) - 1), 1e-12);
  // Cauchy with Sigma (BA + inlier noise's own): the inliers, whitened by Sigma, rho = log(1 + s), unit
  // scale.
  const RefinementCost cauchy = CostFor(CauchySigma{sigma});
  EXPECT_EQ(cauchy.name, "cauchy");
  EXPECT_TRUE(cauchy.inliers_only);
  EXPECT_TRUE(cauchy.known_scale);
  EXPECT_LT((cauchy.whitening * sigma * cauchy.whitening.transpose() - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
  EXPECT_NEAR(rho(cauchy, 3.0), std::log(4.0), 1e-12);
}

TEST(FittedNoiseModel, RefinementFollowsTheModelNotTheMethodName) {
  // Every initialiser reports the kind it stands for, and the refinement uses that kind and nothing else: a
  // report that says "ransac" but carries a truncated quadratic is refined as MSAC would be, on every row.
  const sim::Scenario s = KittiLike(0.0, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  const std::pair<InitMethod, const char*> expected[] = {{InitMethod::kRansac, "top_hat"},
                                                         {InitMethod::kMsac, "truncated_quadratic"},
                                                         {InitMethod::kMlesac, "gaussian_uniform"},
                                                         {InitMethod::kAmlesac, "gaussian_uniform"},
                                                         {InitMethod::kAcRansac, "a_contrario"},
                                                         {InitMethod::kErode, "pseudo_huber"},
                                                         {InitMethod::kViso2, "top_hat"}};
  for (const auto& [method, kind] : expected) {
    InitOptions io;
    io.method = method;
    const InitReport init = Initialise(p.matches, s.rig, io);
    ASSERT_TRUE(init.success) << ToString(method);
    EXPECT_STREQ(KindName(init.noise_model), kind) << ToString(method);
  }
  InitOptions io;
  io.method = InitMethod::kRansac;
  InitReport init = Initialise(p.matches, s.rig, io);
  init.noise_model = TruncatedQuadratic{2.0};
  RefineOptions ro;
  ro.strategy = RefineStrategy::kMotion;
  ro.classification = Classification::kPaper;  // the paper's protocol: MSAC's cost on every row
  const RefineReport r = Refine(p.matches, s.rig, init, ro);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.cost, "truncated_quadratic");
  EXPECT_EQ(r.rows.size(), p.matches.size());  // every row, not RANSAC's inliers
  EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6);
  // Under the two-view classification the truncated quadratic's minimum: least squares on the rows below T
  // by their two-view residual, which on exact data are exactly the true inliers.
  ro.classification = Classification::kTwoView;
  const RefineReport two_view = Refine(p.matches, s.rig, init, ro);
  ASSERT_TRUE(two_view.success);
  EXPECT_EQ(two_view.cost, "truncated_quadratic");
  EXPECT_EQ(two_view.rows, TrueInliers(p));
  EXPECT_LT(TranslationDistance(two_view.curr_from_prev, p.curr_from_prev), 1e-6);
  // BA + inlier noise reports the Cauchy model it fitted.
  ro.strategy = RefineStrategy::kBundleNoise;
  const RefineReport bn = Refine(p.matches, s.rig, Initialise(p.matches, s.rig, io), ro);
  ASSERT_TRUE(bn.success);
  EXPECT_STREQ(KindName(bn.noise_model), "cauchy_sigma");
}

TEST(RefineCost, SquaredRefinesEveryKindAsLeastSquaresOnItsInliers) {
  // --refine-cost squared: the same refinement whatever the initialiser fitted. ERODE's result refined that way
  // is exactly the result of a top-hat model (least squares on the inliers) with the same inliers and start;
  // with the default (fitted) it is its pseudo-Huber on every usable row.
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  InitOptions io;
  io.method = InitMethod::kErode;
  const InitReport erode = Initialise(p.matches, s.rig, io);
  ASSERT_TRUE(erode.success);
  ASSERT_GE(erode.inliers.size(), 100u);
  InitReport top_hat = erode;
  top_hat.noise_model = TopHat{2.0};
  for (RefineStrategy strategy : {RefineStrategy::kMotion, RefineStrategy::kBundle}) {
    RefineOptions ro;
    ro.strategy = strategy;
    ro.classification = Classification::kPaper;
    const RefineReport fitted = Refine(p.matches, s.rig, erode, ro);
    ro.cost = RefineCostChoice::kSquared;
    const RefineReport squared = Refine(p.matches, s.rig, erode, ro);
    ro.cost = RefineCostChoice::kFitted;
    const RefineReport reference = Refine(p.matches, s.rig, top_hat, ro);
    ASSERT_TRUE(fitted.success && squared.success && reference.success);
    EXPECT_EQ(fitted.cost, "pseudo_huber");
    EXPECT_GT(fitted.rows.size(), erode.inliers.size());
    EXPECT_EQ(squared.cost, "squared");
    EXPECT_EQ(squared.rows.size(), erode.inliers.size());
    EXPECT_EQ(squared.rows, reference.rows);
    EXPECT_EQ(squared.curr_from_prev.translation, reference.curr_from_prev.translation);
    EXPECT_EQ(squared.curr_from_prev.rotation.coeffs(), reference.curr_from_prev.rotation.coeffs());
    EXPECT_GT(TranslationDistance(squared.curr_from_prev, fitted.curr_from_prev), 1e-9);
  }
  RefineCostChoice c;
  EXPECT_TRUE(ParseEnum("squared", &c) && c == RefineCostChoice::kSquared);
  EXPECT_FALSE(ParseEnum("huber", &c));
  EXPECT_EQ(EnumNames<RefineCostChoice>(), "fitted, squared");
}

TEST(Classification, TwoViewRecallIsTheChiSquareProbabilityOfTheThreshold) {
  // A true inlier's two-view residual (6 measurements, its point refitted: 3 dof left) has |r|^2 ~ sigma^2 chi2_3
  // under Gaussian noise of sigma per coordinate, so the two-view classification at T keeps a fraction
  // P(chi2_3 < T^2 / sigma^2) of the true inliers: at sigma = 1 px and T = 2.79 px, 0.9494 (at T^2 = 2.79, as a
  // threshold on |r| instead of |r|^2 would give, 0.575). 10 pairs of ~900 true inliers: binomial SE 0.0023;
  // bounded at 0.012 (5 SE, and the refined motion absorbs 6 of ~5400 residual dof).
  const sim::Scenario s = KittiLike(1.0, 0.1);
  const sim::SequenceSimulator simulator(s);
  const double expected = boost::math::cdf(boost::math::chi_squared(3.0), 2.79 * 2.79);
  EXPECT_NEAR(expected, 0.9494, 1e-4);
  int kept = 0, total = 0;
  for (int k = 1; k <= 10; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    InitOptions io;
    io.method = InitMethod::kRansac;
    io.threshold_px = 2.79;
    io.seed = k;
    const InitReport init = Initialise(p.matches, s.rig, io);
    ASSERT_TRUE(init.success);
    RefineOptions ro;
    ro.strategy = RefineStrategy::kBundle;
    ro.classification = Classification::kTwoView;
    const RefineReport r = Refine(p.matches, s.rig, init, ro);
    ASSERT_TRUE(r.success) << r.failure;
    for (int i : r.inliers) kept += p.truth[i].inlier;
    total += static_cast<int>(TrueInliers(p).size());
  }
  EXPECT_NEAR(static_cast<double>(kept) / total, expected, 0.012) << kept << " of " << total;
}

TEST(Classification, TwoViewReclassificationRecoversTheInliersThePaperProtocolDrops) {
  // Measured on main before: RANSAC and MSAC at sigma = 0.5 px and T = 2 px reached F1 = 0.87, a fifth of the
  // true inliers dropped because far points triangulated in frame k-1 alone project pixels off under a metre
  // of motion. Classified by the two-view residual under the refined motion, recall must reach 0.95 at
  // precision >= 0.98, and the refit on the recovered rows must not be less accurate. 10 pairs, RANSAC +
  // motion-only and + BA.
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SequenceSimulator simulator(s);
  for (RefineStrategy strategy : {RefineStrategy::kMotion, RefineStrategy::kBundle}) {
    double recall[2] = {0, 0}, precision[2] = {0, 0}, error[2] = {0, 0};
    int rounds = 0;
    for (int k = 1; k <= 10; ++k) {
      const sim::SimulatedPair p = simulator.SimulatePair(k);
      InitOptions io;
      io.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
      io.method = InitMethod::kRansac;
      io.seed = k;
      const InitReport init = Initialise(p.matches, s.rig, io);
      ASSERT_TRUE(init.success);
      for (int c = 0; c < 2; ++c) {
        RefineOptions ro;
        ro.strategy = strategy;
        ro.classification = c == 0 ? Classification::kPaper : Classification::kTwoView;
        const RefineReport r = Refine(p.matches, s.rig, init, ro);
        ASSERT_TRUE(r.success) << r.failure;
        int tp = 0;
        for (int i : r.inliers) tp += p.truth[i].inlier;
        recall[c] += static_cast<double>(tp) / TrueInliers(p).size() / 10;
        precision[c] += static_cast<double>(tp) / r.inliers.size() / 10;
        error[c] += TranslationDistance(r.curr_from_prev, p.curr_from_prev) / 10;
        if (c == 0) {
          EXPECT_EQ(r.inliers, init.inliers);  // the paper's protocol keeps the initialiser's rows
        }
        if (c == 1) rounds += r.reclassifications;
      }
    }
    std::printf("%s: recall %.3f -> %.3f, precision %.4f -> %.4f, error %.2f -> %.2f mm, %d refits\n",
                ToString(strategy), recall[0], recall[1], precision[0], precision[1], 1e3 * error[0],
                1e3 * error[1], rounds);
    EXPECT_LT(recall[0], 0.9);  // the effect is there to be fixed
    EXPECT_GT(recall[1], 0.95);
    EXPECT_GT(precision[1], 0.98);
    EXPECT_LE(error[1], 1.05 * error[0]);
    EXPECT_GT(rounds, 0);
  }
  // Exact data: exactly the true inliers, whatever the initialiser kept.
  const sim::Scenario exact = KittiLike(0.0, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(exact).SimulatePair(3);
  InitOptions io;
  io.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
  io.method = InitMethod::kRansac;
  const RefineReport r = Refine(p.matches, exact.rig, Initialise(p.matches, exact.rig, io), RefineOptions{});
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.inliers, TrueInliers(p));
}

TEST(Refine, ExactDataGivesTheExactMotionAndPointsForEveryStrategy) {
  // 30% outliers, except for ERODE: its pseudo-Huber never ignores an outlier, so with outliers its minimum
  // is not the true motion even on exact data (that is the model, docs/noise-models.md); it is tested without
  // them.
  for (double rate : {0.3, 0.0})
    for (const sim::Scenario& s : {KittiLike(0.0, rate, 300), TsukubaLike(0.0, rate, 300)}) {
      const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
      for (InitMethod method : kAllInit) {
        if ((method == InitMethod::kErode) != (rate == 0.0)) continue;
        for (RefineStrategy strategy : kStrategies) {
          SCOPED_TRACE(std::string(ToString(method)) + " + " + ToString(strategy));
          const Estimate e = RunPipeline(p, s.rig, method, strategy, 3);
          ASSERT_TRUE(e.init.success) << e.init.failure;
          ASSERT_TRUE(e.refine.success) << e.refine.failure;
          EXPECT_LT(RotationDistance(e.refine.curr_from_prev, p.curr_from_prev) * kDeg, 1e-6);
          EXPECT_LT(TranslationDistance(e.refine.curr_from_prev, p.curr_from_prev), 1e-6);
          if (strategy == RefineStrategy::kBundle) {
            ASSERT_EQ(e.refine.points.size(), e.refine.rows.size());
            for (size_t i = 0; i < e.refine.rows.size(); ++i) {
              const int row = e.refine.rows[i];
              if (!p.truth[row].inlier) continue;
              EXPECT_LT((e.refine.points[i] - p.truth[row].point_prev).norm(),
                        1e-6 * p.truth[row].point_prev.norm());
            }
          }
        }
      }
    }
}

// The divergence test (docs/refinement.md#divergence), as on real KITTI 01 (ERODE's cost on every row, few
// inliers): a start at the exact motion, 40 exact rows and 160 uniform outliers, refined on every row. A
// pseudo-Huber of b = 1000 px is least squares for any residual here, so the outliers pull the motion away from
// what the 40 rows support: a failed refinement that says why, for motion-only and BA alike, never a success.
// The same rows under MSAC's truncated quadratic (T = 2 px), which ignores the outliers, stay at the exact
// motion: a success. (Under ERODE's b = 2 px they too pull a pseudo-Huber 17.7 m away: also caught.)
TEST(Refine, ARefinementThatLeavesItsStartsSupportIsAFailure) {
  sim::Scenario s = KittiLike(0.0, 0.8, 200);
  s.outliers.weight_near_miss = s.outliers.weight_wrong_disparity = s.outliers.weight_cluster = 0;
  s.outliers.weight_uniform = 1;
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  int inliers = 0;
  for (const auto& t : p.truth) inliers += t.inlier;
  ASSERT_GE(inliers, 30);
  InitReport init;
  init.success = true;
  init.method = InitMethod::kErode;
  init.curr_from_prev = p.curr_from_prev;
  init.threshold_px = 2.0;
  init.inliers = TrueInliers(p);
  for (RefineStrategy strategy : {RefineStrategy::kMotion, RefineStrategy::kBundle}) {
    for (SolverBackend backend : {SolverBackend::kLevenbergMarquardt, SolverBackend::kCeres}) {
      SCOPED_TRACE(std::string(ToString(strategy)) + " " + ToString(backend));
      RefineOptions o;
      o.strategy = strategy;
      o.backend = backend;
      init.noise_model = PseudoHuber{1000.0};
      const RefineReport diverged = Refine(p.matches, s.rig, init, o);
      EXPECT_FALSE(diverged.success);
      EXPECT_TRUE(diverged.diverged);
      EXPECT_NE(diverged.failure.find("refinement diverged"), std::string::npos) << diverged.failure;
      // Every exact row supports the start (residual 0); under the pulled motion fewer than half of them do.
      EXPECT_GE(diverged.support_start, inliers);
      EXPECT_LT(2 * diverged.support_refined, diverged.support_start);
      // The report keeps the initial motion, as for any failure.
      EXPECT_LT(TranslationDistance(diverged.curr_from_prev, p.curr_from_prev), 1e-12);
      init.noise_model = TruncatedQuadratic{2.0};
      const RefineReport kept = Refine(p.matches, s.rig, init, o);
      ASSERT_TRUE(kept.success) << kept.failure;
      EXPECT_FALSE(kept.diverged);
      EXPECT_GE(kept.support_refined, inliers);  // every exact row, at the exact motion
      EXPECT_LT(TranslationDistance(kept.curr_from_prev, p.curr_from_prev), 1e-6);
    }
  }
}

TEST(Refine, MotionOnlyBeatsInitialisationAndBundleAdjustmentBeatsMotionOnly) {
  // sigma = 0.5 px, 500 correspondences, no outliers, 200 trials of one KITTI-like pair, MSAC initialisation.
  // Measured (mean over trials): init 0.0443 deg / 10.87 mm; motion-only 0.0122 deg / 3.59 mm (ratios to init
  // 0.28, 0.33); BA 0.0115 deg / 3.03 mm (ratios to motion-only 0.94, 0.84).
  const sim::Scenario s = KittiLike(0.5, 0.0, 500);
  const sim::SequenceSimulator simulator(s);
  double err[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  for (int trial = 0; trial < 200; ++trial) {
    const sim::SimulatedPair p = simulator.SimulatePair(1, trial);
    InitOptions io;
    io.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
    io.seed = trial;
    const InitReport init = Initialise(p.matches, s.rig, io);
    ASSERT_TRUE(init.success);
    RefineOptions ro;
    ro.estimate_covariance = false;
    ro.strategy = RefineStrategy::kMotion;
    const RefineReport motion = Refine(p.matches, s.rig, init, ro);
    ro.strategy = RefineStrategy::kBundle;
    const RefineReport ba = Refine(p.matches, s.rig, init, ro);
    ASSERT_TRUE(motion.success && ba.success);
    const Rigid3* est[3] = {&init.curr_from_prev, &motion.curr_from_prev, &ba.curr_from_prev};
    for (int k = 0; k < 3; ++k) {
      err[k][0] += RotationDistance(*est[k], p.curr_from_prev) * kDeg / 200;
      err[k][1] += TranslationDistance(*est[k], p.curr_from_prev) / 200;
    }
  }
  std::printf("init %.4f deg %.2f mm | motion %.4f deg %.2f mm | BA %.4f deg %.2f mm\n", err[0][0],
              1e3 * err[0][1], err[1][0], 1e3 * err[1][1], err[2][0], 1e3 * err[2][1]);
  EXPECT_LT(err[1][0], 0.5 * err[0][0]);
  EXPECT_LT(err[1][1], 0.5 * err[0][1]);
  EXPECT_LT(err[2][0], err[1][0]);
  EXPECT_LT(err[2][1], err[1][1]);
}

// The mean predicted covariance and the empirical covariance of the tangent errors over `trials` draws of one
// pair (no outliers; RANSAC with T = 4 px keeps every inlier), each refined as `ro` says.
struct CovarianceCheck {
  Matrix6d predicted = Matrix6d::Zero(), empirical = Matrix6d::Zero();
};
CovarianceCheck PredictedAndEmpirical(const sim::Scenario& s, InitOptions io, const RefineOptions& ro, int trials) {
  const sim::SequenceSimulator simulator(s);
  CovarianceCheck c;
  Vector6d mean = Vector6d::Zero();
  std::vector<Vector6d> errors;
  io.method = InitMethod::kRansac;
  io.threshold_px = 4.0;
  for (int trial = 0; trial < trials; ++trial) {
    const sim::SimulatedPair p = simulator.SimulatePair(1, trial);
    io.seed = trial;
    const InitReport init = Initialise(p.matches, s.rig, io);
    const RefineReport r = Refine(p.matches, s.rig, init, ro);
    EXPECT_TRUE(r.success) << r.failure;
    EXPECT_TRUE(r.motion_covariance.allFinite());
    if (!r.success || !r.motion_covariance.allFinite()) return c;
    c.predicted += r.motion_covariance / trials;
    errors.push_back(TangentError(r.curr_from_prev, p.curr_from_prev));
    mean += errors.back() / trials;
  }
  for (const Vector6d& e : errors) c.empirical += (e - mean) * (e - mean).transpose() / (trials - 1);
  std::printf("trace: predicted %.4g, empirical %.4g (ratio %.3f)\n", c.predicted.trace(), c.empirical.trace(),
              c.predicted.trace() / c.empirical.trace());
  return c;
}

TEST(Refine, GaussNewtonCovarianceMatchesTheMonteCarloCovariance) {
  // BA on the inliers with |e|^2 (RANSAC initialisation, no outliers), sigma = 0.5 px, 500 correspondences,
  // 500 trials of one pair: the mean predicted covariance and the empirical covariance of the tangent errors
  // agree in trace within 20% (the empirical trace of 500 draws has a relative sd of about sqrt(2/500) = 6%).
  RefineOptions ro;
  ro.strategy = RefineStrategy::kBundle;
  const CovarianceCheck c = PredictedAndEmpirical(KittiLike(0.5, 0.0, 500), InitOptions{}, ro, 500);
  EXPECT_NEAR(c.predicted.trace() / c.empirical.trace(), 1.0, 0.20);
  // Rotation and translation parts separately too.
  EXPECT_NEAR(c.predicted.topLeftCorner(3, 3).trace() / c.empirical.topLeftCorner(3, 3).trace(), 1.0, 0.25);
}

// The same for motion-only refinement under the residual's propagated noise model: each row whitened by its
// covariance propagated from both frames, and the motion's covariance from those per-row whitenings. 500 trials
// of one pair, sigma = 0.5 px, 300 rows: the predicted trace within 20% of the Monte-Carlo one (measured 0.992),
// rotation and translation each within 25%.
TEST(Refine, PropagatedMotionCovarianceMatchesTheMonteCarloCovariance) {
  InitOptions io;
  io.residual_noise = ResidualNoise::kPropagated;
  RefineOptions ro;
  ro.strategy = RefineStrategy::kMotion;
  ro.classification = Classification::kPaper;
  const CovarianceCheck c = PredictedAndEmpirical(KittiLike(0.5, 0.0, 300), io, ro, 500);
  EXPECT_NEAR(c.predicted.trace() / c.empirical.trace(), 1.0, 0.20);
  EXPECT_NEAR(c.predicted.topLeftCorner(3, 3).trace() / c.empirical.topLeftCorner(3, 3).trace(), 1.0, 0.25);
  EXPECT_NEAR(c.predicted.bottomRightCorner(3, 3).trace() / c.empirical.bottomRightCorner(3, 3).trace(), 1.0, 0.25);
}

TEST(Refine, Viso2WeightsHelpWithCalibrationBiasAndNotWithout) {
  // kitti_border_bias's bias (k1 = -0.08, right camera yaw 0.02 deg), sigma = 0.5 px, 30% outliers, 20 pairs;
  // MSAC + motion-only and MSAC + BA with and without the LIBVISO2 weights. Measured mean translation errors:
  // biased, motion 21.8 -> 13.8 mm and BA 30.3 -> 16.6 mm with the weights; unbiased, motion 2.75 -> 5.81 mm
  // and BA 2.39 -> 5.53 mm (the weights throw away the border rows' information when nothing is wrong with
  // them).
  for (bool biased : {true, false}) {
    sim::Scenario s;
    s.trajectory.frames = 21;
    if (biased) {
      s.bias.k1 = -0.08;
      s.bias.right_rotation_deg = Eigen::Vector3d(0, 0.02, 0);
    }
    const sim::SequenceSimulator simulator(s);
    for (RefineStrategy strategy : {RefineStrategy::kMotion, RefineStrategy::kBundle}) {
      double plain = 0, weighted = 0;
      for (int k = 1; k <= 20; ++k) {
        const sim::SimulatedPair p = simulator.SimulatePair(k);
        plain += TranslationDistance(
                     RunPipeline(p, s.rig, InitMethod::kMsac, strategy, k, false).refine.curr_from_prev,
                     p.curr_from_prev) /
                 20;
        weighted += TranslationDistance(
                        RunPipeline(p, s.rig, InitMethod::kMsac, strategy, k, true).refine.curr_from_prev,
                        p.curr_from_prev) /
                    20;
      }
      std::printf("%s, %s: translation error %.2f mm without weights, %.2f mm with\n",
                  biased ? "biased" : "unbiased", ToString(strategy), 1e3 * plain, 1e3 * weighted);
      if (biased) {
        EXPECT_LT(weighted, 0.8 * plain) << ToString(strategy);
      } else {
        EXPECT_GT(weighted, 0.95 * plain) << ToString(strategy);
      }
    }
  }
}

// RunVo hands each pair after the first the previous pair's output motion as the propagated model's prior
// (constant velocity), and the first pair none: pair k's initialisation is EstimatePair's with that prior, to the
// bit, and adaptive sampling stops sooner with it than at the identity's whitening.
TEST(Vo, EachPairIsInitialisedWithThePreviousPairsMotionAsItsPrior) {
  sim::Scenario s = KittiLike(0.5, 0.3, 400);
  s.trajectory.frames = 5;
  const sim::SequenceSimulator simulator(s);
  VoConfig config;
  config.init.method = InitMethod::kMsac;
  config.init.residual_noise = ResidualNoise::kPropagated;
  config.init.adaptive = true;  // the support under the prior's whitening sets the samples drawn
  config.refine.strategy = RefineStrategy::kMotion;
  const VoResult r = RunVo(simulator.num_frames(), [&](int k) { return simulator.SimulatePair(k).matches; }, s.rig, config);
  ASSERT_EQ(r.pairs.size(), 4u);
  const PairEstimate first = EstimatePair(simulator.SimulatePair(1).matches, s.rig, config, 1, 0, nullptr);
  EXPECT_EQ(r.pairs[0].init.score, first.init.score);
  EXPECT_EQ(r.pairs[0].init.iterations, first.init.iterations);
  for (int k = 2; k <= 4; ++k) {
    const std::vector<StereoMatch> m = simulator.SimulatePair(k).matches;
    const Rigid3 prior = r.pairs[k - 2].curr_from_prev;
    const PairEstimate with = EstimatePair(m, s.rig, config, k, 0, &prior);
    const PairEstimate without = EstimatePair(m, s.rig, config, k, 0, nullptr);
    EXPECT_EQ(r.pairs[k - 1].init.iterations, with.init.iterations) << "pair " << k;
    EXPECT_EQ(r.pairs[k - 1].init.score, with.init.score) << "pair " << k;
    EXPECT_EQ(r.pairs[k - 1].init.inliers, with.init.inliers) << "pair " << k;
    // Whitened at the prior, not the identity, the true inliers' support shows sooner (measured: 27-50 samples
    // against 74-111) than the loop's own support at the identity's whitening (with the initial inliers kept, the
    // paper's classification, the stop trusts nothing else: InitOptions::reclassified_after).
    VoConfig kept = config;
    kept.refine.classification = Classification::kPaper;
    const PairEstimate identity = EstimatePair(m, s.rig, kept, k, 0, nullptr);
    EXPECT_LT(with.init.iterations, identity.init.iterations) << "pair " << k;
    EXPECT_LE(without.init.iterations, identity.init.iterations) << "pair " << k;  // the trusted support's stop
    EXPECT_EQ(TranslationDistance(r.pairs[k - 1].curr_from_prev, with.curr_from_prev), 0.0) << "pair " << k;
  }
}

TEST(Vo, ChainsPairsAndStandsInForAFailedPair) {
  sim::Scenario s = KittiLike(0.5, 0.3, 400);
  s.trajectory.frames = 8;
  const sim::SequenceSimulator simulator(s);
  VoConfig config;
  config.refine.strategy = RefineStrategy::kMotion;
  const VoResult r = RunVo(
      simulator.num_frames(),
      [&](int k) {
        auto m = simulator.SimulatePair(k).matches;
        if (k == 4) m.resize(3);  // too few rows: a failed pair
        return m;
      },
      s.rig, config);
  ASSERT_EQ(r.world_from_cam.size(), 8u);
  EXPECT_EQ(r.failed_pairs, 1);
  EXPECT_FALSE(r.pairs[3].success);
  // Pair 4 reuses pair 3's motion (constant velocity).
  EXPECT_LT(RotationDistance(r.pairs[3].curr_from_prev, r.pairs[2].curr_from_prev), 1e-15);
  // The other poses follow the truth closely: T_k = T_{k-1} X_k^-1.
  EXPECT_LT(TranslationDistance(r.world_from_cam[3], simulator.world_from_cam()[3]), 0.05);
  EXPECT_LT((r.world_from_cam[1].translation - simulator.world_from_cam()[1].translation).norm(), 0.02);
}

}  // namespace
}  // namespace noisevo
