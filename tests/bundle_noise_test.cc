// BA + inlier noise (refine/inlier_noise_em.h): the fitted Cauchy Sigma against its expected value, robust to the
// outliers left in, SQUAREM against the plain EM, the fitted degrees of freedom, the restricted likelihood.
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

}  // namespace
}  // namespace noisevo
