// Refinement: exact answers on exact data, accuracy gains under noise, the Gauss-Newton covariance against
// Monte-Carlo, the inlier-noise model (Cauchy, full Sigma) and its log-det term, the analytic Jacobians, and
// the LIBVISO2 weights.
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
#include "estimators/refine/gauss_newton.h"
#include "estimators/refine/motion_kernel.h"
#include "estimators/refine/inlier_noise_em.h"
#include "estimators/refine/stereo_costs.h"
#include "estimators/refine/two_view_kernel.h"
#include "estimators/robust/prepared_matches.h"
#include "estimators/geometry/two_view_point.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

constexpr double kDeg = 180.0 / M_PI;
const InitMethod kAllInit[] = {InitMethod::kRansac,  InitMethod::kMsac,     InitMethod::kMlesac,
                               InitMethod::kAmlesac, InitMethod::kAcRansac, InitMethod::kErode,
                               InitMethod::kViso2};
const RefineStrategy kStrategies[] = {RefineStrategy::kMotion, RefineStrategy::kBundle,
                                      RefineStrategy::kBundleNoise};

using testing::KittiLike;
using testing::TrueInliers;
using testing::TsukubaLike;

// Error of an estimate in the (w, t) tangent of Rigid3: R = Exp(w) R_true, t = Exp(w) t_true + dt.
Vector6d TangentError(const Rigid3& estimate, const Rigid3& truth) {
  const Eigen::Quaterniond dq = estimate.rotation * truth.rotation.conjugate();
  Vector6d e;
  e << LogQuaternion(dq), estimate.translation - dq * truth.translation;
  return e;
}

struct Estimate {
  InitReport init;
  RefineReport refine;
};

Estimate RunPipeline(const sim::SimulatedPair& p, const StereoRig& rig, InitMethod method,
                     RefineStrategy strategy, std::uint64_t seed, bool weights = false) {
  InitOptions io;
  io.method = method;
  io.seed = seed;
  io.viso2_weights = weights;
  if (method == InitMethod::kViso2) io.iterations = 200;
  Estimate e;
  e.init = Initialise(p.matches, rig, io);
  RefineOptions ro;
  ro.strategy = strategy;
  ro.viso2_weights = weights;
  e.refine = Refine(p.matches, rig, e.init, ro);
  return e;
}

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

TEST(Refine, GaussNewtonCovarianceMatchesTheMonteCarloCovariance) {
  // BA on the inliers with |e|^2 (RANSAC initialisation, no outliers), sigma = 0.5 px, 500 correspondences,
  // 500 trials of one pair: the mean predicted covariance and the empirical covariance of the tangent errors
  // agree in trace within 20% (the empirical trace of 500 draws has a relative sd of about sqrt(2/500) = 6%).
  const sim::Scenario s = KittiLike(0.5, 0.0, 500);
  const sim::SequenceSimulator simulator(s);
  Matrix6d predicted = Matrix6d::Zero(), empirical = Matrix6d::Zero();
  Vector6d mean = Vector6d::Zero();
  std::vector<Vector6d> errors;
  const int trials = 500;
  for (int trial = 0; trial < trials; ++trial) {
    const sim::SimulatedPair p = simulator.SimulatePair(1, trial);
    InitOptions io;
    io.method = InitMethod::kRansac;
    io.seed = trial;
    io.threshold_px = 4.0;  // every inlier kept (no outliers here)
    const InitReport init = Initialise(p.matches, s.rig, io);
    RefineOptions ro;
    ro.strategy = RefineStrategy::kBundle;
    const RefineReport ba = Refine(p.matches, s.rig, init, ro);
    ASSERT_TRUE(ba.success);
    ASSERT_TRUE(ba.motion_covariance.allFinite());
    predicted += ba.motion_covariance / trials;
    errors.push_back(TangentError(ba.curr_from_prev, p.curr_from_prev));
    mean += errors.back() / trials;
  }
  for (const Vector6d& e : errors) empirical += (e - mean) * (e - mean).transpose() / (trials - 1);
  std::printf("trace: predicted %.4g, empirical %.4g (ratio %.3f)\n", predicted.trace(), empirical.trace(),
              predicted.trace() / empirical.trace());
  EXPECT_NEAR(predicted.trace() / empirical.trace(), 1.0, 0.20);
  // Rotation and translation parts separately too.
  const double rotation_ratio = predicted.topLeftCorner(3, 3).trace() / empirical.topLeftCorner(3, 3).trace();
  EXPECT_NEAR(rotation_ratio, 1.0, 0.25);
}

// The Cauchy (multivariate t, nu = 1) scatter of Gaussian data in dimension p: a t fit to N(0, C) converges
// to kappa C, E[(1 + p) x / (p (kappa + x))] = 1 with x ~ chi2(p). Solved by bisection over a midpoint
// quadrature of the chi2(p) density. With the points integrated out each row's residual has p = 3.
double CauchyScaleOfGaussian(int p, const std::vector<std::pair<double, double>>& scale_mixture = {{1.0, 1.0}}) {
  auto mean_weight = [&](double kappa) {
    double sum = 0;
    const double h = 1e-3;
    for (const auto& [weight, s2] : scale_mixture)
      for (double x = h / 2; x < 200; x += h) {
        const double density = std::pow(x, p / 2.0 - 1) * std::exp(-x / 2 - std::lgamma(p / 2.0)) /
                               std::pow(2.0, p / 2.0);
        sum += weight * (1.0 + p) * s2 * x / (p * (kappa + s2 * x)) * density * h;
      }
    return sum;
  };
  double lo = 1e-3, hi = 100;
  for (int it = 0; it < 60; ++it) {
    const double mid = std::sqrt(lo * hi);
    (mean_weight(mid) > 1 ? lo : hi) = mid;  // the mean weight falls as kappa grows
  }
  return std::sqrt(lo * hi);
}

RefineReport RefineAllRowsWithNoise(const sim::Scenario& s, const sim::SimulatedPair& p,
                                    RefineOptions ro = RefineOptions{}) {
  InitOptions io;
  InitReport init = Initialise(p.matches, s.rig, io);
  init.inliers.clear();
  for (int i = 0; i < static_cast<int>(p.matches.size()); ++i) init.inliers.push_back(i);  // outliers left in
  ro.strategy = RefineStrategy::kBundleNoise;
  return Refine(p.matches, s.rig, init, ro);
}

TEST(BundleNoise, RecoversAnAnisotropicInlierCovarianceAndIsNotBrokenByOutliers) {
  // Pixel noise sigma_u = 0.3 px (uL and uR correlated 0.6) and sigma_v = 0.8 px, 2000 correspondences,
  // Tsukuba-like motion. The restricted EM fit converges to kappa_3 C (CauchyScaleOfGaussian(3)); every entry
  // must be within 10% of sqrt(E_ii E_jj).
  sim::Scenario s = TsukubaLike(0.0, 0.0, 2000);
  Eigen::Matrix3d C;
  C << 0.09, 0.054, 0.0, 0.054, 0.09, 0.0, 0.0, 0.0, 0.64;
  s.noise.covariance_px2 = C;
  const RefineReport clean = RefineAllRowsWithNoise(s, sim::SequenceSimulator(s).SimulatePair(1));
  ASSERT_TRUE(clean.success) << clean.failure;
  const double kappa = CauchyScaleOfGaussian(3);
  EXPECT_NEAR(kappa, 0.5808, 0.001);
  const Eigen::Matrix3d expected = kappa * C;
  std::printf("kappa = %.4f; Sigma diag %.4f %.4f %.4f, uL-uR %.4f; expected %.4f %.4f %.4f, %.4f (%d EM)\n",
              kappa, clean.sigma(0, 0), clean.sigma(1, 1), clean.sigma(2, 2), clean.sigma(0, 1), expected(0, 0),
              expected(1, 1), expected(2, 2), expected(0, 1), clean.em_iterations);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(clean.sigma(i, j), expected(i, j), 0.10 * std::sqrt(expected(i, i) * expected(j, j)))
          << i << "," << j << "\n"
          << clean.sigma << "\nexpected\n"
          << expected;
  // 10% outliers (uniform and near misses) left in the refined rows: the motion stays accurate and Sigma is
  // inflated, not broken (on either back end).
  s.outliers.rate = 0.1;
  s.outliers.weight_near_miss = 1.0;
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  const RefineReport dirty = RefineAllRowsWithNoise(s, p);
  ASSERT_TRUE(dirty.success) << dirty.failure;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(dirty.sigma(i, i), 0.9 * clean.sigma(i, i));
    EXPECT_LT(dirty.sigma(i, i), 2.5 * clean.sigma(i, i));
  }
  RefineOptions ceres;
  ceres.backend = SolverBackend::kCeres;
  const RefineReport dirty_ceres = RefineAllRowsWithNoise(s, p, ceres);
  std::printf("10%% outliers: rotation %.4f deg (ceres %.4f), translation %.3f mm (ceres %.3f), %d EM\n",
              RotationDistance(dirty.curr_from_prev, p.curr_from_prev) * kDeg,
              RotationDistance(dirty_ceres.curr_from_prev, p.curr_from_prev) * kDeg,
              1e3 * TranslationDistance(dirty.curr_from_prev, p.curr_from_prev),
              1e3 * TranslationDistance(dirty_ceres.curr_from_prev, p.curr_from_prev), dirty.em_iterations);
  // With outliers among the rows the Cauchy BA is not convex in an outlier's point (it can fit either view),
  // so the two back ends, started alike, may end in different minima: measured 0.057 deg / 1.86 mm
  // (gauss_newton) and 0.045 deg / 1.46 mm (ceres); both must stay accurate.
  for (const RefineReport* r : {&dirty, &dirty_ceres}) {
    EXPECT_LT(RotationDistance(r->curr_from_prev, p.curr_from_prev) * kDeg, 0.08);
    EXPECT_LT(TranslationDistance(r->curr_from_prev, p.curr_from_prev), 0.0025);
  }
}

// The Sigma the restricted Cauchy EM converges to, derived for small motion: with both views' Jacobians equal
// the two-view point leaves e_prev = -e_curr = d / 2, d = w_prev - w_curr, and the fixed point of the M step is
// Sigma = Sigma_d / 2 with Sigma_d the 3-variate t (nu = 1) scatter of d (inlier_noise_em.cc). Rows enter only
// if |e_6| = |d| / sqrt(2) < T (the two-view classification at threshold T; T = inf: every row). Computed by
// Monte Carlo from the simulator's own sampler, n draws of d, and the same fixed point.
Eigen::Matrix3d ExpectedCauchySigma(const sim::NoiseOptions& noise, const StereoRig& rig, double T, int n) {
  const sim::InlierNoise sampler(noise, rig);
  const Eigen::Vector3d clean(rig.cx, rig.cx - 50.0, rig.cy);  // at the principal point: no radial gain
  Rng rng = Rng::For(77, 0, 0, RngPurpose::kTest);
  std::vector<Eigen::Vector3d> d;
  while (static_cast<int>(d.size()) < n) {
    const Eigen::Vector3d x = sampler.Draw(clean, 1.0, rng) - sampler.Draw(clean, 1.0, rng);
    if (x.norm() < std::sqrt(2.0) * T) d.push_back(x);
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& x : d) S += x * x.transpose() / n;
  for (int it = 0; it < 150; ++it) {
    const Eigen::Matrix3d P = S.inverse();
    Eigen::Matrix3d next = Eigen::Matrix3d::Zero();
    double tau_sum = 0;
    for (const auto& x : d) {
      const double tau = 4.0 / (1.0 + x.dot(P * x));  // (nu + p) / (nu + m), nu = 1, p = 3
      next += tau * x * x.transpose();
      tau_sum += tau;
    }
    S = next / tau_sum;  // PX-EM, as the fit: the same fixed point
  }
  return S / 2.0;
}

TEST(BundleNoise, RecoversTheExpectedSigmaOnMixedScaleAnisotropicNoise) {
  // Issue 10's mixed noise: sigma_u 0.3 px, sigma_v 0.6 px, corr(uL, uR) 0.5, 25% of the measurements at 5x.
  // Sigma is a Cauchy scatter, not the covariance: its expected value is derived above (small motion:
  // Tsukuba-like, 1 cm). Every entry within 10% of sqrt(E_ii E_jj), (a) refining every row, where the value
  // has a closed form (the scatter of a Gaussian scale mixture, CauchyScaleOfGaussian), and (b) refining MSAC's
  // two-view inliers (T = 2 px), where the 5x measurements beyond T are cut: the prediction truncates d the
  // same way. Earlier measurements compared (b) with the untruncated value and found 0.69-0.86 of it.
  sim::Scenario s = TsukubaLike(0.0, 0.0, 4000);
  Eigen::Matrix3d C;
  C << 0.09, 0.045, 0.0, 0.045, 0.09, 0.0, 0.0, 0.0, 0.36;
  s.noise.covariance_px2 = C;
  s.noise.distribution = sim::NoiseDistribution::kGaussianMixture;
  s.noise.mixture_fraction = 0.25;
  s.noise.mixture_factor = 5.0;
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  auto expect_sigma = [](const Eigen::Matrix3d& fit, const Eigen::Matrix3d& expected, const char* what) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(fit(i, j), expected(i, j), 0.10 * std::sqrt(expected(i, i) * expected(j, j)))
            << what << " " << i << "," << j << "\n"
            << fit << "\nexpected\n"
            << expected;
  };
  // (a) Every row (the paper's classification keeps them all). d / sqrt(2) is a scale mixture of C: 1 (both
  // core), 13 (one at 5x), 25 (both).
  RefineOptions every_row;
  every_row.classification = Classification::kPaper;
  const RefineReport all = RefineAllRowsWithNoise(s, p, every_row);
  EXPECT_EQ(all.rows.size(), p.matches.size());
  ASSERT_TRUE(all.success) << all.failure;
  const double kappa = CauchyScaleOfGaussian(3, {{0.5625, 1.0}, {0.375, 13.0}, {0.0625, 25.0}});
  const Eigen::Matrix3d closed_form = kappa * C;
  const Eigen::Matrix3d monte_carlo = ExpectedCauchySigma(s.noise, s.rig, 1e9, 100000);
  expect_sigma(monte_carlo, closed_form, "Monte Carlo against the closed form");
  expect_sigma(all.sigma, closed_form, "every row");
  // (b) MSAC's inliers under the two-view classification (the default): those within T = 2 px.
  InitOptions io;
  io.method = InitMethod::kMsac;
  const InitReport init = Initialise(p.matches, s.rig, io);
  ASSERT_TRUE(init.success);
  RefineOptions ro;
  ro.strategy = RefineStrategy::kBundleNoise;
  const RefineReport cut = Refine(p.matches, s.rig, init, ro);
  ASSERT_TRUE(cut.success) << cut.failure;
  const Eigen::Matrix3d truncated = ExpectedCauchySigma(s.noise, s.rig, 2.0, 100000);
  std::printf("kappa %.4f; every row: fit diag %.4f %.4f %.4f (expected %.4f %.4f %.4f); inliers within T: fit "
              "%.4f %.4f %.4f, uL-uR %.4f (expected %.4f %.4f %.4f, %.4f), %zu rows\n",
              kappa, all.sigma(0, 0), all.sigma(1, 1), all.sigma(2, 2), closed_form(0, 0), closed_form(1, 1),
              closed_form(2, 2), cut.sigma(0, 0), cut.sigma(1, 1), cut.sigma(2, 2), cut.sigma(0, 1),
              truncated(0, 0), truncated(1, 1), truncated(2, 2), truncated(0, 1), cut.rows.size());
  expect_sigma(cut.sigma, truncated, "two-view inliers");
}

TEST(BundleNoise, SquaremReachesThePlainEmFixedPointInFewerIterations) {
  // SQUAREM only extrapolates along the EM's own path and declares convergence on a plain EM step, so both
  // stop within the same tolerance (1e-6 per step, at a linear rate of ~0.85: ~6e-6 from the fixed point):
  // Sigma within 3e-5 in its own whitened metric, the motion within 1e-6 m and 1e-7 rad. Gaussian,
  // anisotropic, heavy-tailed and contaminated rows; nu fixed and fitted.
  struct Case {
    const char* name;
    sim::Scenario scenario;
    double dof;
  };
  std::vector<Case> cases;
  cases.push_back({"kitti gaussian", KittiLike(0.5, 0.0), 1.0});
  cases.push_back({"tsukuba anisotropic, 10% outliers", TsukubaLike(0.0, 0.1), 1.0});
  cases.back().scenario.noise.covariance_px2 = Eigen::Matrix3d(Eigen::Vector3d(0.09, 0.09, 0.64).asDiagonal());
  cases.push_back({"kitti student-t, nu fitted", KittiLike(0.5, 0.0), 0.0});
  cases.back().scenario.noise.distribution = sim::NoiseDistribution::kStudentT;
  cases.push_back({"kitti laplace", KittiLike(0.5, 0.0), 1.0});
  cases.back().scenario.noise.distribution = sim::NoiseDistribution::kLaplace;
  int plain_total = 0, squarem_total = 0;
  for (const Case& c : cases) {
    const sim::SimulatedPair p = sim::SequenceSimulator(c.scenario).SimulatePair(2);
    RefineOptions plain;
    plain.noise_dof = c.dof;
    plain.accelerate_noise = false;
    RefineOptions squarem = plain;
    squarem.accelerate_noise = true;
    const RefineReport a = RefineAllRowsWithNoise(c.scenario, p, plain);
    const RefineReport b = RefineAllRowsWithNoise(c.scenario, p, squarem);
    SCOPED_TRACE(c.name);
    ASSERT_TRUE(a.success && b.success) << a.failure << b.failure;
    const Eigen::Matrix3d W = WhiteningOf(a.sigma);
    const double sigma_change = (W * (b.sigma - a.sigma) * W.transpose()).norm();
    std::printf("%s: EM %d plain, %d SQUAREM; Sigma %.1e apart, motion %.1e m, nu %.3f / %.3f\n", c.name,
                a.em_iterations, b.em_iterations, sigma_change,
                TranslationDistance(a.curr_from_prev, b.curr_from_prev), a.noise_dof, b.noise_dof);
    EXPECT_LT(sigma_change, 3e-5);
    EXPECT_LT(TranslationDistance(a.curr_from_prev, b.curr_from_prev), 1e-6);
    EXPECT_LT(RotationDistance(a.curr_from_prev, b.curr_from_prev), 1e-7);
    EXPECT_NEAR(1.0 / a.noise_dof, 1.0 / b.noise_dof, 1e-3);
    EXPECT_LT(b.em_iterations, a.em_iterations);
    plain_total += a.em_iterations, squarem_total += b.em_iterations;
  }
  EXPECT_LT(squarem_total, 0.6 * plain_total);
}

TEST(BundleNoise, AFittedDegreesOfFreedomGoesToTheGaussianEndOnGaussianNoise) {
  // --noise-dof 0: nu is fitted with Sigma (ECME). Gaussian noise has no tails: nu goes to the Gaussian end
  // (the bound, 1000) and the motion is then BA's least squares in all but name; the default stays the
  // paper's Cauchy, nu = 1. (On Student-t noise, nu = 3 per measurement, the fit gives nu ~ 50 on this pair:
  // see docs/refinement.md; not asserted.)
  sim::Scenario s = TsukubaLike(0.5, 0.0, 2000);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  RefineOptions fitted;
  fitted.noise_dof = 0;
  const RefineReport r = RefineAllRowsWithNoise(s, p, fitted);
  const RefineReport cauchy = RefineAllRowsWithNoise(s, p);
  ASSERT_TRUE(r.success && cauchy.success) << r.failure << cauchy.failure;
  std::printf("gaussian: fitted nu %.2f (%d EM), translation %.3f mm; Cauchy %.3f mm\n", r.noise_dof,
              r.em_iterations, 1e3 * TranslationDistance(r.curr_from_prev, p.curr_from_prev),
              1e3 * TranslationDistance(cauchy.curr_from_prev, p.curr_from_prev));
  EXPECT_EQ(cauchy.noise_dof, 1.0);
  EXPECT_EQ(std::get<CauchySigma>(r.noise_model).nu, r.noise_dof);
  EXPECT_GT(r.noise_dof, 999.0);
  RefineOptions bad;
  bad.noise_dof = -1;
  EXPECT_NE(bad.Check().find("noise_dof"), std::string::npos);
}

TEST(BundleNoise, TheRestrictedLikelihoodRemovesTheNeymanScottBias) {
  // Each row's point absorbs 3 of its 6 residual dof. The joint fit (points not integrated out) sees only the
  // 3 left: on Gaussian noise it converges to less than half of the restricted fit's kappa_3 C.
  sim::Scenario s = TsukubaLike(0.5, 0.0, 2000);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  const RefineReport restricted = RefineAllRowsWithNoise(s, p);
  RefineOptions joint;
  joint.restricted_noise = false;
  const RefineReport unrestricted = RefineAllRowsWithNoise(s, p, joint);
  ASSERT_TRUE(restricted.success) << restricted.failure;
  ASSERT_TRUE(unrestricted.success) << unrestricted.failure;
  const double r = restricted.sigma.trace() / (3 * 0.25), u = unrestricted.sigma.trace() / (3 * 0.25);
  std::printf("Sigma / sigma^2: restricted %.4f (kappa_3 %.4f), joint %.4f\n", r, CauchyScaleOfGaussian(3), u);
  EXPECT_NEAR(r, CauchyScaleOfGaussian(3), 0.05 * r);
  EXPECT_LT(u, 0.5 * r);
}

TEST(BundleNoise, ASigmaThatCannotBeEstimatedIsAFailedReportNeverANaNPose) {
  sim::Scenario s = KittiLike(0.5, 0.0, 60);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  InitOptions io;
  InitReport init = Initialise(p.matches, s.rig, io);
  ASSERT_TRUE(init.success);
  RefineOptions ro;
  ro.strategy = RefineStrategy::kBundleNoise;
  // Too few rows: 6 inliers (kept as given: the paper's classification).
  ro.classification = Classification::kPaper;
  InitReport few = init;
  few.inliers.assign(init.inliers.begin(), init.inliers.begin() + 6);
  const RefineReport r = Refine(p.matches, s.rig, few, ro);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.failure.find("too few rows to estimate the inlier covariance: 6"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.curr_from_prev.translation.allFinite());
  // A singular estimate. The restricted M step cannot produce one in a step (the spread the points absorbed
  // is added back); a direction with no noise at all makes Sigma shrink along it without end, and the fit
  // reports that it does not converge. Here the v coordinate is exact in every row and the BA
  // is stood in for by one that returns the true motion and points, so every v residual is exactly 0.
  std::vector<RefineRow> rows;
  std::vector<Eigen::Vector3d> truth;
  for (size_t i = 0; i < p.matches.size(); ++i) {
    if (!p.truth[i].inlier) continue;
    RefineRow row;
    row.input_row = static_cast<int>(i);
    row.z_prev = p.matches[i].prev;
    row.z_curr = p.matches[i].curr;
    row.z_prev.z() = p.truth[i].clean_prev.z();
    row.z_curr.z() = p.truth[i].clean_curr.z();
    row.point = p.truth[i].point_prev;
    rows.push_back(row);
    truth.push_back(p.truth[i].point_prev);
  }
  const CauchyBundleSolve exact_bundle = [&](const Eigen::Matrix3d&, double, int, Rigid3* m,
                                             std::vector<Eigen::Vector3d>* y) {
    *m = p.curr_from_prev;
    *y = truth;
    SolverSummary summary;
    summary.usable = true;
    return summary;
  };
  Rigid3 motion = p.curr_from_prev;
  std::vector<Eigen::Vector3d> points;
  InlierNoiseSettings ml;
  ml.prior_rows = 0;  // the plain ML fit: no maximum exists
  const InlierNoiseFit singular = FitInlierNoise(rows, s.rig, exact_bundle, ml, &motion, &points);
  EXPECT_FALSE(singular.ok);
  EXPECT_NE(singular.failure.find("did not converge in 1000 EM iterations"), std::string::npos) << singular.failure;
  EXPECT_LT(singular.sigma(2, 2), 1e-5 * singular.sigma(0, 0));  // collapsing along v
  // With the default inverse-Wishart prior (one pseudo-row at 0.1 px) the fixed point exists: the fit
  // converges, the noiseless v ends near the prior's share, about 0.1^2 / N with N rows (at most a few times
  // that: the restricted term puts part of it back), and u keeps its noise.
  motion = p.curr_from_prev;
  const InlierNoiseFit map = FitInlierNoise(rows, s.rig, exact_bundle, InlierNoiseSettings{}, &motion, &points);
  ASSERT_TRUE(map.ok) << map.failure;
  const double n = static_cast<double>(rows.size());
  EXPECT_GT(map.sigma(2, 2), 0.5 * 0.01 / n);
  EXPECT_LT(map.sigma(2, 2), 8.0 * 0.01 / n);
  EXPECT_GT(map.sigma(0, 0), 0.05);  // sigma 0.5 px of Gaussian noise: kappa 0.58 x 0.25 px^2 = 0.145
}

TEST(BundleNoise, NoiseFloorNeverBindsOnTheShippedScenarios) {
  // The one guard left in the EM: Sigma below (1e-6 px)^2 in every direction means exact data. On noisy
  // data the estimate stays orders of magnitude above it; on exact data the fit stops there with the exact
  // motion.
  for (const sim::Scenario& s : {KittiLike(0.5, 0.3, 1000), TsukubaLike(0.5, 0.3, 1000)}) {
    const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
    InitOptions io;
    RefineOptions ro;
    ro.strategy = RefineStrategy::kBundleNoise;
    const RefineReport r = Refine(p.matches, s.rig, Initialise(p.matches, s.rig, io), ro);
    ASSERT_TRUE(r.success) << r.failure;
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(r.sigma).eigenvalues()(0);
    EXPECT_GT(smallest, 1e6 * kNoiseFloorPx * kNoiseFloorPx);
  }
}

TEST(Backends, TheDedicatedCoreReachesCeresMinimumWithEveryLoss) {
  // Random problems (KITTI-like and Tsukuba-like, sigma 0.3-1.5 px, 0-40% outliers, 100-675 rows), every
  // refinement loss, motion-only and BA, started from the same RANSAC motion: the dedicated Levenberg-
  // Marquardt core and Ceres end at the same minimum, cost within 1e-9 relative and motion within 1e-7
  // (rad, m). One exception, a property of the problem and not of a solver: pseudo-Huber BA on rows that
  // include outliers has many minima (an outlier row's free point can fit either view, or neither: its
  // two-view pseudo-Huber cost is not convex in the point), and two correct solvers started alike can end in
  // different ones (measured: either back end lower, by 1e-6 to 10% of the cost). It is compared on the
  // outlier-free problems (every third one).
  Rng rng(11);
  Eigen::Matrix3d sigma;
  sigma << 0.25, 0.05, 0, 0.05, 0.25, 0, 0, 0, 0.3;
  const FittedNoiseModel models[] = {TopHat{2.0}, TruncatedQuadratic{2.5},
                                     GaussianUniform{sigma, 0.7, 1241.0 * 376 * 200}, PseudoHuber{1.0},
                                     CauchySigma{sigma}, MagsacPlusPlus{3.0}};
  int compared = 0;
  for (int problem = 0; problem < 24; ++problem) {
    const double sigma_px = rng.Uniform(0.3, 1.5);
    const double rate = problem % 3 == 0 ? 0.0 : rng.Uniform(0.05, 0.4);
    sim::Scenario s = problem % 2 ? TsukubaLike(sigma_px, rate, 100 + 25 * problem)
                                  : KittiLike(sigma_px, rate, 100 + 25 * problem);
    s.seed = 100 + problem;
    const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1 + problem % 5);
    InitOptions io;
    io.method = InitMethod::kRansac;
    InitReport init = Initialise(p.matches, s.rig, io);
    ASSERT_TRUE(init.success);
    for (const FittedNoiseModel& model : models)
      for (RefineStrategy strategy : {RefineStrategy::kMotion, RefineStrategy::kBundle}) {
        if (std::holds_alternative<PseudoHuber>(model) && strategy == RefineStrategy::kBundle && rate > 0) continue;
        SCOPED_TRACE(std::string(KindName(model)) + " " + ToString(strategy) + " problem " +
                     std::to_string(problem));
        init.noise_model = model;
        RefineOptions ro;
        ro.strategy = strategy;
        ro.classification = Classification::kPaper;  // one solve each: the minimum, not the re-classification
        ro.max_iterations = 500;
        ro.tolerance = 1e-15;  // both at the bottom of the valley, not stopped on its slope
        ro.backend = SolverBackend::kGaussNewton;
        const RefineReport dedicated = Refine(p.matches, s.rig, init, ro);
        ro.backend = SolverBackend::kCeres;
        const RefineReport reference = Refine(p.matches, s.rig, init, ro);
        ASSERT_TRUE(dedicated.success) << dedicated.failure;
        ASSERT_TRUE(reference.success) << reference.failure;
        EXPECT_EQ(dedicated.backend, "gauss_newton");
        EXPECT_EQ(reference.backend, "ceres");
        EXPECT_NEAR(dedicated.final_cost, reference.final_cost, 1e-9 * reference.final_cost);
        EXPECT_LT(RotationDistance(dedicated.curr_from_prev, reference.curr_from_prev), 1e-7);
        EXPECT_LT(TranslationDistance(dedicated.curr_from_prev, reference.curr_from_prev), 1e-7);
        ++compared;
      }
  }
  EXPECT_EQ(compared, 24 * 6 * 2 - 16);
  // BA + inlier noise: the same EM on either back end gives the same Sigma and motion.
  const sim::Scenario s = KittiLike(0.7, 0.2, 400);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  InitOptions io;
  const InitReport init = Initialise(p.matches, s.rig, io);
  RefineOptions ro;
  ro.strategy = RefineStrategy::kBundleNoise;
  ro.backend = SolverBackend::kGaussNewton;
  const RefineReport dedicated = Refine(p.matches, s.rig, init, ro);
  ro.backend = SolverBackend::kCeres;
  const RefineReport reference = Refine(p.matches, s.rig, init, ro);
  ASSERT_TRUE(dedicated.success && reference.success) << dedicated.failure << reference.failure;
  // (The EM stops when Sigma changes by < 1e-6 per iteration; the two runs stop within a few of that.)
  EXPECT_LT((dedicated.sigma - reference.sigma).norm(), 1e-5 * reference.sigma.norm());
  EXPECT_LT(TranslationDistance(dedicated.curr_from_prev, reference.curr_from_prev), 1e-7);
}

TEST(Backends, AutomaticDifferentiationNeedsCeres) {
  RefineOptions ro;
  ro.autodiff = true;
  ro.backend = SolverBackend::kGaussNewton;
  EXPECT_NE(ro.Check().find("ceres"), std::string::npos);
  ro.backend = SolverBackend::kCeres;
  EXPECT_EQ(ro.Check(), "");
  SolverBackend b;
  EXPECT_TRUE(ParseEnum("ceres", &b));
  EXPECT_EQ(b, SolverBackend::kCeres);
  EXPECT_FALSE(ParseEnum("Ceres", &b));
  EXPECT_EQ(EnumNames<SolverBackend>(), "gauss_newton, ceres");
}

// The four-lane kernels (refine/motion_kernel.h, refine/bundle_kernel.h: the blocks, the damped reduction,
// the back-substitution) against the plain formulas row by row with Eigen: 7 rows (not a multiple of 4, so
// the padding is exercised), a full whitening, every view's loss and the joint one. A relative 1e-12 allows
// only for the different order of the sums.
TEST(Kernels, TheFourLaneBlocksEqualThePlainFormulasRowByRow) {
  Rng rng(5);
  StereoRig rig;
  rig.f = 718.856, rig.cx = 607.19, rig.cy = 185.22, rig.baseline = 0.537;
  Eigen::Matrix3d W;
  W << 1.3, 0, 0, 0.4, 0.9, 0, -0.2, 0.1, 1.7;
  const Rigid3 motion(ExpQuaternion(Eigen::Vector3d(0.01, -0.02, 0.005)), Eigen::Vector3d(0.1, -0.05, 0.9));
  std::vector<RefineRow> rows;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 7; ++i) {
    RefineRow row;
    row.input_row = i;
    row.point = Eigen::Vector3d(rng.Uniform(-10, 10), rng.Uniform(-2, 2), rng.Uniform(5, 40));
    points.push_back(row.point +
                     Eigen::Vector3d(0.05 * rng.Normal(), 0.05 * rng.Normal(), 0.2 * rng.Normal()));
    row.z_prev =
        rig.Project(row.point) + Eigen::Vector3d(1 * rng.Normal(), 1 * rng.Normal(), 1 * rng.Normal());
    row.z_curr = rig.Project(motion.R() * row.point + motion.translation) +
                 Eigen::Vector3d(3 * rng.Normal(), 3 * rng.Normal(), 3 * rng.Normal());
    row.weight = rng.Uniform(0.5, 1.5);
    rows.push_back(row);
  }
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-12 * (1.0 + std::abs(b)); };
  const Eigen::Matrix3d R = motion.R();
  for (const RobustLoss& loss : {RobustLoss::Squared(), RobustLoss::TruncatedQuadratic(4.0),
                                 RobustLoss::Cauchy(1.0), RobustLoss::PseudoHuber(2.0)}) {
    // Motion only: the information matrix and its weighted residuals.
    Matrix6d H_plain = Matrix6d::Zero(), H_kernel;
    double r2_plain = 0, r2_kernel;
    int count_plain = 0, count_kernel;
    for (const RefineRow& row : rows) {
      const Eigen::Vector3d Yc = R * row.point + motion.translation;
      const Eigen::Vector3d r = W * (row.z_curr - rig.Project(Yc));
      Eigen::Matrix<double, 3, 6> A;
      A << -Hat(Yc), Eigen::Matrix3d::Identity();
      A = W * rig.ProjectJacobian(Yc) * A;
      const double c = row.weight * row.weight * loss.Weight(r.squaredNorm());
      H_plain += c * A.transpose() * A;
      r2_plain += c * r.squaredNorm();
      count_plain += c > 0 ? 3 : 0;
    }
    ASSERT_TRUE(MotionInformation(rows, rig, W, loss, motion, &H_kernel, &r2_kernel, &count_kernel));
    for (int k = 0; k < 36; ++k) EXPECT_TRUE(near(H_kernel(k), H_plain(k))) << k;
    EXPECT_TRUE(near(r2_kernel, r2_plain));
    EXPECT_EQ(count_kernel, count_plain);
    // Two-view BA blocks, per view and joint.
    for (bool joint : {false, true}) {
      BundleRowsSoA soa;
      FillBundleRows(rows, &soa);
      ASSERT_EQ(soa.padded, 8);
      BundleBlocksSoA blocks;
      blocks.Resize(8);
      BundleSums sums;
      ASSERT_TRUE(BundleNormalEquations(soa, MakeMotionKernelParams(R, motion.translation, W, rig), loss,
                                        joint, points.data(), &blocks, &sums));
      // The damped reduction and the back-substitution at radius 1e3 and a made-up motion step.
      const double radius = 1e3;
      Vector6d dm;
      dm << 1e-3, -2e-3, 5e-4, 0.01, -0.02, 0.03;
      SymmetricBlocksSoA pinv;
      for (std::vector<double>& v : pinv) v.assign(8, 0.0);
      double reduced[27];
      BundleReduce(blocks, 8, radius, &pinv, reduced);
      std::vector<Eigen::Vector3d> trial(7);
      const BundleStepSums step =
          BundleBackSubstitute(blocks, pinv, 7, dm.data(), points.data(), trial.data());
      Matrix6d reduced_plain = Matrix6d::Zero();
      Vector6d b_plain = Vector6d::Zero();
      BundleStepSums step_plain;
      Matrix6d Hmm = Matrix6d::Zero();
      Vector6d gm = Vector6d::Zero();
      double cost_plain = 0;
      for (int i = 0; i < 7; ++i) {
        const Eigen::Vector3d& Y = points[i];
        const Eigen::Vector3d Yc = R * Y + motion.translation;
        const Eigen::Vector3d r0 = W * (rows[i].z_prev - rig.Project(Y)),
                              r1 = W * (rows[i].z_curr - rig.Project(Yc));
        const Eigen::Matrix3d WJ0 = W * rig.ProjectJacobian(Y), WJ1 = W * rig.ProjectJacobian(Yc);
        const double w2 = rows[i].weight * rows[i].weight;
        double rho0[3], rho1[3];
        double c0, c1;
        if (joint) {
          loss.Evaluate(r0.squaredNorm() + r1.squaredNorm(), rho0);
          cost_plain += w2 * rho0[0];
          c0 = c1 = w2 * rho0[1];
        } else {
          loss.Evaluate(r0.squaredNorm(), rho0);
          loss.Evaluate(r1.squaredNorm(), rho1);
          cost_plain += w2 * (rho0[0] + rho1[0]);
          c0 = w2 * rho0[1], c1 = w2 * rho1[1];
        }
        Eigen::Matrix<double, 3, 6> A;  // dr1/d(w, t) under the left perturbation
        A << Hat(Yc), -Eigen::Matrix3d::Identity();
        A = WJ1 * A;
        const Eigen::Matrix3d P = -WJ1 * R;  // dr1/dY
        Hmm += c1 * A.transpose() * A;
        gm += c1 * A.transpose() * r1;
        const Eigen::Matrix<double, 6, 3> Hmp_plain = c1 * A.transpose() * P;
        const Eigen::Matrix3d Hpp_plain = c0 * WJ0.transpose() * WJ0 + c1 * P.transpose() * P;
        const Eigen::Vector3d gp_plain = -c0 * WJ0.transpose() * r0 + c1 * P.transpose() * r1;
        for (int k = 0; k < 18; ++k) EXPECT_TRUE(near(blocks.Hmp(i)(k), Hmp_plain(k))) << i << " " << k;
        for (int k = 0; k < 9; ++k) EXPECT_TRUE(near(blocks.Hpp(i)(k), Hpp_plain(k))) << i << " " << k;
        for (int k = 0; k < 3; ++k) EXPECT_TRUE(near(blocks.Gp(i)(k), gp_plain(k))) << i << " " << k;
        Eigen::Matrix3d damped = Hpp_plain;
        for (int k = 0; k < 3; ++k) damped(k, k) += std::clamp(Hpp_plain(k, k), 1e-6, 1e32) / radius;
        const Eigen::Matrix3d Pinv = damped.inverse();
        reduced_plain -= Hmp_plain * Pinv * Hmp_plain.transpose();
        b_plain -= Hmp_plain * Pinv * gp_plain;
        const Eigen::Vector3d dp = -Pinv * (gp_plain + Hmp_plain.transpose() * dm);
        for (int k = 0; k < 3; ++k) EXPECT_TRUE(near(trial[i](k), Y(k) + dp(k))) << i << " " << k;
        step_plain.step2 += dp.squaredNorm();
        step_plain.x2 += Y.squaredNorm();
        step_plain.g_dot += gp_plain.dot(dp);
        step_plain.dHd += 2 * dm.dot(Hmp_plain * dp) + dp.dot(Hpp_plain * dp);
      }
      EXPECT_TRUE(near(sums.cost, 0.5 * cost_plain));
      int e = 0;
      for (int u = 0; u < 6; ++u)
        for (int w = u; w < 6; ++w, ++e) {
          EXPECT_TRUE(near(sums.mm[e], Hmm(u, w))) << u << w;
          EXPECT_TRUE(near(reduced[e], reduced_plain(u, w))) << u << w;
        }
      for (int u = 0; u < 6; ++u) EXPECT_TRUE(near(sums.mm[21 + u], gm(u))) << u;
      // The reduced gradient sums terms that cancel (measured: 3e-12 relative): 1e-10 there.
      for (int u = 0; u < 6; ++u)
        EXPECT_NEAR(reduced[21 + u], b_plain(u), 1e-10 * (1.0 + std::abs(b_plain(u)))) << u;
      EXPECT_TRUE(near(step.step2, step_plain.step2));
      EXPECT_TRUE(near(step.x2, step_plain.x2));
      EXPECT_TRUE(near(step.g_dot, step_plain.g_dot));
      EXPECT_TRUE(near(step.dHd, step_plain.dHd));
    }
  }
}

// The four-lane two-view classification kernel against RefinePointTwoView row by row: a KITTI-like and a
// Tsukuba-like pair with outliers, at a motion off the truth, plus rows whose point ends behind a camera.
// The M step's four-lane kernel (refine/noise_kernel.h) against the plain formula with Eigen row by row:
// tau-weighted scatter plus the restricted B V B^T + A V A^T with V the inverse, and for a point at infinity
// (its depth column empty: flagged) the pseudo-inverse; 11 rows (padding), one behind the camera (left out),
// weights, with and without parameter expansion and the restricted term, and the nu update's distances.
TEST(Kernels, TheNoiseStepEqualsThePlainFormula) {
  Rng rng(8);
  StereoRig rig;
  rig.f = 718.856, rig.cx = 607.19, rig.cy = 185.22, rig.baseline = 0.537;
  const Rigid3 motion(ExpQuaternion(Eigen::Vector3d(0.01, -0.02, 0.005)), Eigen::Vector3d(0.1, -0.05, 0.9));
  Eigen::Matrix3d sigma;
  sigma << 0.3, 0.1, 0.02, 0.1, 0.4, -0.05, 0.02, -0.05, 0.6;
  std::vector<RefineRow> rows;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 11; ++i) {
    RefineRow row;
    row.point = Eigen::Vector3d(rng.Uniform(-10, 10), rng.Uniform(-2, 2), rng.Uniform(5, 40));
    if (i == 4) row.point.z() = 1e200;  // at infinity: its depth column underflows to 0
    if (i == 7) row.point.z() = -3.0;   // behind the camera
    points.push_back(row.point);
    const Eigen::Vector3d zp = i == 7 ? Eigen::Vector3d(600, 550, 180) : rig.Project(row.point);
    const Eigen::Vector3d zc =
        i == 7 ? Eigen::Vector3d(600, 550, 180) : rig.Project(motion.R() * row.point + motion.translation);
    row.z_prev = zp + Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    row.z_curr = zc + Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    row.weight = rng.Uniform(0.5, 1.5);
    rows.push_back(row);
  }
  const Eigen::Matrix3d P = sigma.inverse(), R = motion.R();
  for (bool restricted : {true, false})
    for (bool px : {true, false}) {
      const double nu = 1.0, dim = restricted ? 3.0 : 6.0;
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      double n = 0, tau_sum = 0;
      std::vector<double> m_plain;
      for (int i = 0; i < 11; ++i) {
        const Eigen::Vector3d& Y = points[i];
        const Eigen::Vector3d Yc = R * Y + motion.translation;
        if (!(Y.z() > 0) || !(Yc.z() > 0)) continue;
        const Eigen::Vector3d e0 = rows[i].z_prev - rig.Project(Y), e1 = rows[i].z_curr - rig.Project(Yc);
        const double m = e0.dot(P * e0) + e1.dot(P * e1), tau = (nu + dim) / (nu + m);
        const double w2 = rows[i].weight * rows[i].weight;
        S += w2 * tau * (e0 * e0.transpose() + e1 * e1.transpose());
        if (restricted) {
          const Eigen::Matrix3d B = rig.ProjectJacobian(Y), A = rig.ProjectJacobian(Yc) * R;
          const Eigen::Matrix3d M = B.transpose() * P * B + A.transpose() * P * A;
          Eigen::Matrix3d V;
          const Eigen::Vector3d d = M.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
          const Eigen::Matrix3d Ms = d.asDiagonal() * M * d.asDiagonal();
          EXPECT_EQ(Ms.determinant() <= 2.7e-11, i == 4) << i;  // only the point at infinity is degenerate
          if (i == 4) {                                         // pseudo-inverse of the column-scaled M
            Eigen::JacobiSVD<Eigen::Matrix3d> svd(Ms, Eigen::ComputeFullU | Eigen::ComputeFullV);
            Eigen::Vector3d inv = Eigen::Vector3d::Zero();
            for (int k = 0; k < 3; ++k)
              if (svd.singularValues()(k) > 1e-12 * svd.singularValues()(0))
                inv(k) = 1 / svd.singularValues()(k);
            V = d.asDiagonal() * svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose() *
                d.asDiagonal();
          } else {
            V = M.inverse();
          }
          S += w2 * (B * V * B.transpose() + A * V * A.transpose());
        }
        n += w2, tau_sum += w2 * tau;
        m_plain.push_back(m);
      }
      const Eigen::Matrix3d expected = S / (2.0 * (px ? tau_sum : n));
      NuUpdate nu_update;
      const Eigen::Matrix3d got =
          InlierNoiseMStep(rows, rig, motion, points, sigma, nu, restricted, px, 0.0, 0.1, &nu_update);
      SCOPED_TRACE(std::string(restricted ? "restricted" : "joint") + (px ? " px" : ""));
      EXPECT_LT((got - expected).norm(), 1e-10 * expected.norm());
      ASSERT_EQ(nu_update.m.size(), m_plain.size());  // the row behind the camera left out
      for (size_t k = 0; k < m_plain.size(); ++k)
        EXPECT_NEAR(nu_update.m[k], m_plain[k], 1e-10 * (1 + m_plain[k]));
    }
}

TEST(Kernels, TheTwoViewResidualsEqualRefinePointTwoView) {
  int compared = 0;
  for (int which = 0; which < 2; ++which) {
    sim::Scenario sc = which ? TsukubaLike(0.8, 0.3, 401) : KittiLike(0.5, 0.3, 403);
    const sim::SimulatedPair pair = sim::SequenceSimulator(sc).SimulatePair(1);
    const PreparedMatches m = PrepareMatches(pair.matches, sc.rig, false);
    const Rigid3 motion(ExpQuaternion(Eigen::Vector3d(0.002, -0.003, 0.001)) * pair.curr_from_prev.rotation,
                        pair.curr_from_prev.translation + Eigen::Vector3d(0.02, -0.01, which ? 0.5 : 0.05));
    TwoViewRowsSoA soa = TwoViewRowsOf(pair.matches, m);
    // A start point behind the first camera: no two-view point.
    soa.X[1] = 0.1, soa.Y[1] = 0.0, soa.Z[1] = -1.0;
    std::vector<double> s(soa.padded);
    const MotionKernelParams p =
        MakeMotionKernelParams(motion.R(), motion.translation, Eigen::Matrix3d::Identity(), sc.rig);
    TwoViewSquaredResiduals(soa, p, 5, s.data());
    for (int j = 0; j < soa.n; ++j) {
      const StereoMatch& match = pair.matches[m.row[j]];
      const TwoViewPoint tv = RefinePointTwoView(sc.rig, motion.R(), motion.translation, match,
                                                 Eigen::Vector3d(soa.X[j], soa.Y[j], soa.Z[j]));
      // Every threshold a user would set classifies the row alike (no point: never an inlier); below
      // (100 px)^2 the values agree to rounding. Above it are gross outliers whose Gauss-Newton diverges
      // (points flung to 1e16 m), where rounding differences grow and either side may end behind a camera.
      const double reference = tv.ok ? tv.residual.squaredNorm() : std::numeric_limits<double>::quiet_NaN();
      for (double t : {0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0}) EXPECT_EQ(s[j] < t * t, reference < t * t) << j;
      if (reference < 1e4) {
        EXPECT_NEAR(s[j], reference, 1e-9 * (1.0 + reference)) << j;
        ++compared;
      }
    }
    EXPECT_TRUE(std::isnan(s[1]));  // the planted row: no two-view point
  }
  EXPECT_GT(compared, 500);
}

TEST(Jacobians, AnalyticStereoCostsMatchAutomaticDifferentiation) {
  const StereoRig rig = KittiRig();
  Rng rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Quaterniond q =
        ExpQuaternion(Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()) * 0.05);
    double qa[4] = {q.x(), q.y(), q.z(), q.w()};
    double t[3] = {rng.Normal() * 0.3, rng.Normal() * 0.1, -1.0};
    double Y[3] = {rng.Uniform(-5, 5), rng.Uniform(-1, 2), rng.Uniform(4, 40)};
    const Eigen::Vector3d z(600 + rng.Normal() * 50, 560 + rng.Normal() * 50, 180 + rng.Normal() * 30);
    Eigen::Matrix3d W = Eigen::Matrix3d::Identity();
    W(0, 1) = 0.3;
    W(2, 2) = 1.7;
    const CurrViewCost analytic(rig, z, W);
    ceres::AutoDiffCostFunction<CurrViewResidualAutoDiff, 3, 4, 3, 3> automatic(
        new CurrViewResidualAutoDiff{rig, z, W});
    const double* params[] = {qa, t, Y};
    double ra[3], rb[3], Ja0[12], Ja1[9], Ja2[9], Jb0[12], Jb1[9], Jb2[9];
    double* ja[] = {Ja0, Ja1, Ja2};
    double* jb[] = {Jb0, Jb1, Jb2};
    ASSERT_TRUE(analytic.Evaluate(params, ra, ja));
    ASSERT_TRUE(automatic.Evaluate(params, rb, jb));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ra[i], rb[i], 1e-9);
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(Ja0[i], Jb0[i], 1e-6 * (1 + std::abs(Jb0[i])));
    for (int i = 0; i < 9; ++i) {
      EXPECT_NEAR(Ja1[i], Jb1[i], 1e-9 * (1 + std::abs(Jb1[i])));
      EXPECT_NEAR(Ja2[i], Jb2[i], 1e-9 * (1 + std::abs(Jb2[i])));
    }
    // The fixed-point motion cost against automatic differentiation and against central differences in the
    // ambient quaternion coordinates (ceres::GradientChecker's manifold path differentiates through Plus and
    // disagrees with both by ~1% here, so it is not used for the quaternion block).
    const MotionCost motion(rig, Eigen::Vector3d(Y[0], Y[1], Y[2]), z, W);
    ceres::AutoDiffCostFunction<MotionResidualAutoDiff, 3, 4, 3> motion_auto(
        new MotionResidualAutoDiff{rig, Eigen::Vector3d(Y[0], Y[1], Y[2]), z, W});
    double Jm0[12], Jm1[9], Jn0[12], Jn1[9];
    double* jm[] = {Jm0, Jm1};
    double* jn[] = {Jn0, Jn1};
    ASSERT_TRUE(motion.Evaluate(params, ra, jm));
    ASSERT_TRUE(motion_auto.Evaluate(params, rb, jn));
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(Jm0[i], Jn0[i], 1e-6 * (1 + std::abs(Jn0[i])));
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(Jm1[i], Jn1[i], 1e-9 * (1 + std::abs(Jn1[i])));
    for (int c = 0; c < 4; ++c) {
      double qp[4], qm[4];
      std::copy(qa, qa + 4, qp);
      std::copy(qa, qa + 4, qm);
      qp[c] += 1e-6;
      qm[c] -= 1e-6;
      const double* pp[] = {qp, t};
      const double* pm[] = {qm, t};
      double rp[3], rm[3];
      ASSERT_TRUE(motion.Evaluate(pp, rp, nullptr) && motion.Evaluate(pm, rm, nullptr));
      for (int row = 0; row < 3; ++row)
        EXPECT_NEAR(Jm0[row * 4 + c], (rp[row] - rm[row]) / 2e-6, 1e-4 * (1 + std::abs(Jm0[row * 4 + c])));
    }
    const PrevViewCost prev(rig, z, W);
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker prev_checker(&prev, no_manifolds, ceres::NumericDiffOptions());
    const double* prev_params[] = {Y};
    EXPECT_TRUE(
        prev_checker.Probe(prev_params, 1e-6, nullptr));  // no ProbeResults: Eigen allocator mismatch under ASan
  }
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
