// The residual's propagated noise model (robust/residual_noise.h): its covariance against a Monte-Carlo one,
// exact data, and what it buys in scoring and motion-only refinement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include "estimators/geometry/random.h"
#include "estimators/geometry/two_view_point.h"
#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/residual_noise.h"
#include "sim/eval/pair_metrics.h"
#include "sim/simulator.h"
#include "test_scenarios.h"

namespace noisevo {
namespace {

using testing::KittiLike;
using testing::TrueInliers;

Rigid3 Motion(double yaw_deg, const Eigen::Vector3d& t) {
  return Rigid3(Eigen::Matrix3d(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY())), t);
}

TEST(ResidualNoise, CovarianceMatchesMonteCarloPerRowType) {
  // e = z_k - pi(R tri(z_{k-1}) + t) with both measurements N(0, sigma^2 I): its sample covariance over K draws
  // against sigma^2 (I + M M^T). Each entry's sampling sd is sqrt((S_ii S_jj + S_ij^2) / K); the bound is 5 of
  // them (the linearisation's own error at sigma = 0.05 px is far below).
  const StereoRig rig = KittiRig();
  const double sigma = 0.05;
  const int K = 40000;
  struct Case {
    const char* name;
    Eigen::Vector3d point;
    Rigid3 motion;
  };
  const Case cases[] = {
      {"near, toward the camera", {1.5, 0.8, 4.0}, Motion(0, {0, 0, -1.5})},
      {"far", {-6.0, 1.0, 45.0}, Motion(2, {0.1, 0, -1.0})},
      {"near, turning", {-2.0, 1.2, 6.0}, Motion(8, {0.3, 0.02, -1.0})},
      {"small motion", {0.5, 0.2, 10.0}, Motion(0.1, {0.01, 0, -0.01})},
  };
  int case_index = 0;
  for (const Case& c : cases) {
    const Eigen::Vector3d z0 = rig.Project(c.point);
    const Eigen::Vector3d z1 = rig.Project(c.motion * c.point);
    Rng rng = Rng::For(7, 1, case_index++, RngPurpose::kTest);
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < K; ++k) {
      const Eigen::Vector3d n0(rng.Normal(), rng.Normal(), rng.Normal()), n1(rng.Normal(), rng.Normal(), rng.Normal());
      Eigen::Vector3d Y;
      ASSERT_TRUE(rig.Triangulate(z0 + sigma * n0, &Y));
      const Eigen::Vector3d e = z1 + sigma * n1 - rig.Project(c.motion * Y);
      mean += e;
      S += e * e.transpose();
    }
    mean /= K;
    S = S / K - mean * mean.transpose();
    const Eigen::Matrix3d expected = sigma * sigma * PropagatedResidualCovariance(rig, c.point, c.motion);
    SCOPED_TRACE(c.name);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double sd = std::sqrt((expected(i, i) * expected(j, j) + expected(i, j) * expected(i, j)) / K);
        EXPECT_NEAR(S(i, j), expected(i, j), 5 * sd) << "entry " << i << j;
      }
    std::printf("%s: Sigma_e / sigma^2 diagonal %.3f %.3f %.3f, uL-uR correlation %.3f\n", c.name,
                expected(0, 0) / (sigma * sigma), expected(1, 1) / (sigma * sigma), expected(2, 2) / (sigma * sigma),
                expected(0, 1) / std::sqrt(expected(0, 0) * expected(1, 1)));
  }
  // At the identity M = I exactly: the whitening is the identity (the isotropic model).
  EXPECT_LT((PropagatedWhitening(rig, cases[0].point, Rigid3::Identity()) - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
  // W^T W (I + M M^T) = 2 I.
  const Eigen::Matrix3d W = PropagatedWhitening(rig, cases[0].point, cases[0].motion);
  EXPECT_LT((W.transpose() * W * PropagatedResidualCovariance(rig, cases[0].point, cases[0].motion) -
             2.0 * Eigen::Matrix3d::Identity())
                .norm(),
            1e-12);
}

TEST(ResidualNoise, ClosedFormWhiteningMatchesTheDefinition) {
  // The whitening is computed in closed form (residual_noise.cc); the covariance by the definition's general
  // inverse. Over random points and motions, U^T U (V Sigma_e V^T) = 2 I to rounding, with Sigma_e = C + M C M^T
  // for the measurement covariance C = V^-1 V^-T (V = I, and an anisotropic correlated V), and U is upper
  // triangular with a positive diagonal.
  const StereoRig rig = KittiRig();
  Rng rng = Rng::For(11, 0, 0, RngPurpose::kTest);
  Eigen::Matrix3d V_aniso;
  V_aniso << 1.0 / 0.4, 0.3, -0.2, 0, 1.0 / 0.7, 0.1, 0, 0, 1.0 / 0.3;
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d point(rng.Uniform(-15, 15), rng.Uniform(-3, 3), rng.Uniform(2, 60));
    const Rigid3 motion(Eigen::Matrix3d(Eigen::AngleAxisd(rng.Uniform(-0.3, 0.3), Eigen::Vector3d::UnitY()) *
                                        Eigen::AngleAxisd(rng.Uniform(-0.05, 0.05), Eigen::Vector3d::UnitX())),
                        Eigen::Vector3d(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.1, 0.1), rng.Uniform(-2, 0.5)));
    if (!((motion * point).z() > 0.5)) continue;
    const Eigen::Matrix3d S = PropagatedResidualCovariance(rig, point, motion);  // I + M M^T
    const Eigen::Matrix3d MMt = S - Eigen::Matrix3d::Identity();
    for (const Eigen::Matrix3d& V : {Eigen::Matrix3d(Eigen::Matrix3d::Identity()), V_aniso}) {
      const Eigen::Matrix3d U = PropagatedWhitening(rig, point, motion, V);
      const Eigen::Matrix3d C = (V.transpose() * V).inverse();
      // M C M^T from M M^T is only right for C = I; build M itself for the general check.
      const Eigen::Matrix3d R = motion.R();
      const Eigen::Matrix3d M =
          rig.ProjectJacobian(motion * point) * R * rig.TriangulateJacobian(rig.Project(point));
      const Eigen::Matrix3d sigma_e = C + M * C * M.transpose();
      const Eigen::Matrix3d check = U.transpose() * U * (V * sigma_e * V.transpose());
      EXPECT_LT((check - 2.0 * Eigen::Matrix3d::Identity()).norm(), 1e-9) << "point " << point.transpose();
      EXPECT_LT((M * M.transpose() - MMt).norm(), 1e-9 * (1 + MMt.norm()));
      EXPECT_EQ(U(1, 0), 0.0);
      EXPECT_EQ(U(2, 0), 0.0);
      EXPECT_EQ(U(2, 1), 0.0);
      EXPECT_GT(U.diagonal().minCoeff(), 0.0);
    }
    ++checked;
  }
  EXPECT_GT(checked, 1500);
  // Many rows at once (four lanes and a scalar tail) give operator()'s bits, the identity rows included.
  for (const Eigen::Matrix3d& V : {Eigen::Matrix3d(Eigen::Matrix3d::Identity()), V_aniso}) {
    const Rigid3 motion(Eigen::Matrix3d(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())), {0.2, 0.01, -1.2});
    const int n = 1003;
    std::vector<double> X(n), Y(n), Z(n), u(6 * n);
    for (int i = 0; i < n; ++i) {
      X[i] = rng.Uniform(-15, 15), Y[i] = rng.Uniform(-3, 3), Z[i] = rng.Uniform(0.3, 60);
      if (i % 97 == 0) Z[i] = -1.0;                                   // behind the camera
      if (i % 101 == 0) X[i] = std::numeric_limits<double>::quiet_NaN();  // not finite
    }
    double* const U[6] = {&u[0], &u[n], &u[2 * n], &u[3 * n], &u[4 * n], &u[5 * n]};
    const PropagatedWhitener whitening(rig, motion, V);
    whitening.Apply(n, X.data(), Y.data(), Z.data(), U);
    int identities = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Matrix3d one = whitening(Eigen::Vector3d(X[i], Y[i], Z[i]));
      const double lanes[6] = {U[0][i], U[1][i], U[2][i], U[3][i], U[4][i], U[5][i]};
      const double single[6] = {one(0, 0), one(0, 1), one(0, 2), one(1, 1), one(1, 2), one(2, 2)};
      for (int k = 0; k < 6; ++k) ASSERT_EQ(lanes[k], single[k]) << "row " << i << " entry " << k;
      identities += one.isIdentity(0.0);
    }
    EXPECT_GE(identities, 20);  // the rows behind the camera or not finite, at least
  }
  // Undefined propagation (the moved point behind the camera): the identity.
  EXPECT_EQ(PropagatedWhitening(rig, {0, 0, 3}, Rigid3(Eigen::Matrix3d::Identity(), {0, 0, -5})),
            Eigen::Matrix3d::Identity());
}

TEST(ResidualNoise, WhiteningLeavesExactDataExact) {
  sim::Scenario s = KittiLike(0.0, 0.3, 300);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(3);
  for (InitMethod method : {InitMethod::kMsac, InitMethod::kRansac, InitMethod::kMlesac, InitMethod::kAcRansac,
                            InitMethod::kMagsacPlusPlus}) {
    InitOptions io;
    io.method = method;
    io.residual_noise = ResidualNoise::kPropagated;
    io.local_optimisation = method == InitMethod::kMsac;
    const InitReport init = Initialise(p.matches, s.rig, io);
    ASSERT_TRUE(init.success) << ToString(method) << ": " << init.failure;
    EXPECT_LT((init.curr_from_prev.translation - p.curr_from_prev.translation).norm(), 1e-9) << ToString(method);
    EXPECT_EQ(init.residual_noise, ResidualNoise::kPropagated);
    RefineOptions ro;  // under init.residual_noise, the propagated model
    for (SolverBackend backend : {SolverBackend::kLevenbergMarquardt, SolverBackend::kCeres}) {
      ro.backend = backend;
      const RefineReport r = Refine(p.matches, s.rig, init, ro);
      ASSERT_TRUE(r.success) << r.failure;
      EXPECT_LT((r.curr_from_prev.translation - p.curr_from_prev.translation).norm(), 1e-7) << ToString(method);
      EXPECT_LT(r.curr_from_prev.rotation.angularDistance(p.curr_from_prev.rotation), 1e-9) << ToString(method);
    }
  }
  // Adaptive LO-MSAC with SPRT, no prior: the loop re-whitens at each locally optimised best, SPRT with it.
  InitOptions lo_sprt;
  lo_sprt.residual_noise = ResidualNoise::kPropagated;
  lo_sprt.local_optimisation = lo_sprt.sprt = lo_sprt.adaptive = true;
  const InitReport lo_sprt_init = Initialise(p.matches, s.rig, lo_sprt);
  ASSERT_TRUE(lo_sprt_init.success) << lo_sprt_init.failure;
  EXPECT_LT((lo_sprt_init.curr_from_prev.translation - p.curr_from_prev.translation).norm(), 1e-9);
  EXPECT_GE(lo_sprt_init.inliers.size(), TrueInliers(p).size());
  InitOptions erode;
  erode.method = InitMethod::kErode;
  erode.residual_noise = ResidualNoise::kPropagated;
  EXPECT_NE(erode.Check().find("residual_noise: propagated applies to the hypothesise-and-test scorers"),
            std::string::npos);
}

TEST(ResidualNoise, FirstOrderTwoViewResidualIsTheIteratedOne) {
  // Under the propagated model the re-classification judges |W e|^2 / 2 = e^T (I + M M^T)^-1 e, the two-view
  // residual |e_6|^2 with the point's fit eliminated to first order (docs/noise-models.md#propagated). Against
  // the iterated two-view point (RefinePointTwoView, five Gauss-Newton steps) at the true motion, on kitti_like
  // at sigma = 0.5 px: for the rows near the threshold (|e_6| in [1, 4] px, where the classification is decided)
  // they agree to 1% (measured: median 0.18%, 90% 0.50% relative, 175 rows), and give the same verdict at
  // T = 2 px on every row but a few (measured: 0 of 924).
  sim::Scenario s = KittiLike(0.5, 0.3, 1000);
  s.seed = 21;
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  const PreparedMatches m = PrepareMatches(p.matches, s.rig, false);
  const PropagatedWhitener whitening(s.rig, p.curr_from_prev);
  const Eigen::Matrix3d R = p.curr_from_prev.R();
  std::vector<double> relative;
  int disagree = 0, judged = 0;
  for (int j = 0; j < m.size(); ++j) {
    const StereoMatch& match = p.matches[m.row[j]];
    const TwoViewPoint iterated = RefinePointTwoView(s.rig, p.curr_from_prev, match);
    if (!iterated.ok) continue;
    const Eigen::Vector3d moved = R * m.point_prev[j] + p.curr_from_prev.translation;
    const Eigen::Vector3d e = match.curr - s.rig.Project(moved);
    const double first_order = (whitening(m.point_prev[j]) * e).squaredNorm() / 2;
    const double exact = iterated.residual.squaredNorm();
    ++judged;
    disagree += (first_order < 4.0) != (exact < 4.0);
    if (exact > 1.0 && exact < 16.0) relative.push_back(std::abs(first_order - exact) / exact);
  }
  ASSERT_GT(relative.size(), 50u);
  std::sort(relative.begin(), relative.end());
  const double median = relative[relative.size() / 2], q90 = relative[relative.size() * 9 / 10];
  std::printf("first order against iterated, |e_6| in [1, 4] px (%zu rows): median %.4f, 90%% %.4f relative; "
              "%d of %d rows judged differently at T = 2 px\n",
              relative.size(), median, q90, disagree, judged);
  EXPECT_LT(median, 0.01);
  EXPECT_LT(q90, 0.03);
  EXPECT_LE(disagree, judged / 200);  // at most 0.5%
}

TEST(ResidualNoise, TheDedicatedCoreAndCeresReachTheSameWhitenedMinimum) {
  // The per-row whitening in both back ends (the dedicated core's four-lane kernel, and Ceres' cost per block)
  // on noisy pairs with outliers, for MSAC (least squares on its two-view inliers) and MLESAC (its own
  // Gaussian-uniform cost, a model whitening composed with each row's): the same minimum.
  for (int k = 1; k <= 3; ++k) {
    sim::Scenario s = KittiLike(0.5, 0.3, 600, 5);
    const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(k);
    for (InitMethod method : {InitMethod::kMsac, InitMethod::kMlesac}) {
      InitOptions io;
      io.method = method;
      io.residual_noise = ResidualNoise::kPropagated;
      const InitReport init = Initialise(p.matches, s.rig, io);
      ASSERT_TRUE(init.success) << init.failure;
      RefineOptions ro;  // under init.residual_noise, the propagated model
      const RefineReport core = Refine(p.matches, s.rig, init, ro);
      ro.backend = SolverBackend::kCeres;
      const RefineReport ceres = Refine(p.matches, s.rig, init, ro);
      ASSERT_TRUE(core.success && ceres.success) << core.failure << ceres.failure;
      SCOPED_TRACE(std::string(ToString(method)) + " pair " + std::to_string(k));
      EXPECT_EQ(core.inliers, ceres.inliers);
      EXPECT_LT((core.curr_from_prev.translation - ceres.curr_from_prev.translation).norm(), 1e-7);
      EXPECT_LT(core.curr_from_prev.rotation.angularDistance(ceres.curr_from_prev.rotation), 1e-8);
      // And the propagated minimum is not the isotropic one: the whitening changed the answer.
      ro.backend = SolverBackend::kLevenbergMarquardt;
      InitReport isotropic_init = init;  // the same start, refined under the isotropic model
      isotropic_init.residual_noise = ResidualNoise::kIsotropic;
      const RefineReport isotropic = Refine(p.matches, s.rig, isotropic_init, ro);
      EXPECT_GT((core.curr_from_prev.translation - isotropic.curr_from_prev.translation).norm(), 1e-5);
    }
  }
}

// Mean squared translation error of MSAC + motion-only refinement over `trials` pairs, isotropic and
// propagated, and the CRLB's translation trace; the propagated model seen from a constant-velocity prior (the
// true motion of the previous pair, as the VO gives it).
struct Efficiency {
  double isotropic = 0, propagated = 0, bundle = 0, bound = 0;
  double inlier_recall_iso = 0, inlier_recall_prop = 0, precision_iso = 0, precision_prop = 0;
};

Efficiency MeasureEfficiency(int trials) {
  Efficiency e;
  for (int trial = 0; trial < trials; ++trial) {
    sim::Scenario s = KittiLike(0.5, 0.3, 1000, 3);
    s.seed = 100 + trial;
    sim::SequenceSimulator simulator(s);
    const sim::SimulatedPair prev = simulator.SimulatePair(1);
    const sim::SimulatedPair p = simulator.SimulatePair(2);
    const std::vector<int> truth = TrueInliers(p);
    for (bool propagated : {false, true}) {
      InitOptions io;
      io.seed = 1 + trial;
      io.residual_noise = ResidualNoise::kIsotropic;  // against the paper's model
      if (propagated) {
        io.residual_noise = ResidualNoise::kPropagated;
        io.motion_prior = prev.curr_from_prev;
      }
      const InitReport init = Initialise(p.matches, s.rig, io);
      RefineOptions ro;  // under init.residual_noise, io's
      const RefineReport r = Refine(p.matches, s.rig, init, ro);
      EXPECT_TRUE(r.success) << r.failure;
      const double err2 = (r.curr_from_prev.translation - p.curr_from_prev.translation).squaredNorm();
      int hit = 0;
      for (int i : r.inliers) hit += std::binary_search(truth.begin(), truth.end(), i);
      const double recall = static_cast<double>(hit) / truth.size();
      const double precision = r.inliers.empty() ? 0.0 : static_cast<double>(hit) / r.inliers.size();
      (propagated ? e.propagated : e.isotropic) += err2 / trials;
      (propagated ? e.inlier_recall_prop : e.inlier_recall_iso) += recall / trials;
      (propagated ? e.precision_prop : e.precision_iso) += precision / trials;
    }
    {  // two-view BA on the isotropic initialisation: the reference the propagated model approximates
      InitOptions io;
      io.seed = 1 + trial;
      RefineOptions ro;
      ro.strategy = RefineStrategy::kBundle;
      const RefineReport r = Refine(p.matches, s.rig, Initialise(p.matches, s.rig, io), ro);
      e.bundle += (r.curr_from_prev.translation - p.curr_from_prev.translation).squaredNorm() / trials;
    }
    e.bound += eval::PairCramerRaoBound(s, p).bottomRightCorner<3, 3>().trace() / trials;
  }
  return e;
}

TEST(ResidualNoise, MotionOnlyRefinementGainsEfficiency) {
  // kitti_like at sigma = 0.5 px and 30% outliers, 1000 rows: motion-only refinement's translation efficiency
  // tr(CRLB_t) / E|t - t*|^2. Isotropic, the frame k-1 point's error is not modelled; propagated, the cost is
  // the first-order profile likelihood of two-view BA, so it should be as efficient as BA on the same pairs.
  // Measured over 100 pairs: isotropic 0.62, propagated 0.86, BA 0.86. The ratios are paired (the same pairs),
  // so over 40 pairs (0.53, 0.68, 0.68) they are far tighter than the efficiencies themselves.
  const char* env = std::getenv("NOISEVO_TRIALS");
  const Efficiency e = MeasureEfficiency(env ? std::atoi(env) : 40);
  const double eff_iso = e.bound / e.isotropic, eff_prop = e.bound / e.propagated, eff_ba = e.bound / e.bundle;
  std::printf("translation efficiency: isotropic %.3f, propagated %.3f, BA %.3f; inliers recall %.3f / %.3f, "
              "precision %.3f / %.3f\n",
              eff_iso, eff_prop, eff_ba, e.inlier_recall_iso, e.inlier_recall_prop, e.precision_iso,
              e.precision_prop);
  EXPECT_GT(eff_prop, 1.15 * eff_iso);
  EXPECT_GT(eff_prop, 0.9 * eff_ba);
  EXPECT_GT(e.inlier_recall_prop, 0.97);
  EXPECT_GT(e.precision_prop, 0.97);
}

TEST(ResidualNoise, AdaptiveLoStopsNearTheTheoryAndLosesNothingAgainstAFixedBudget) {
  // Adaptive LO-MSAC on the propagated model on 20 kitti_like pairs (sigma 0.5 px, 30% outliers, N = 1000,
  // p = 0.999), with the constant-velocity prior (the previous pair's motion, as `vo` runs it) and without one
  // (as `estimate` and the pair sweeps run it: the loop starts isotropic at the identity). The stopping rule
  // counts LO's support, and the whitening is re-evaluated at each locally optimised best
  // (robust/hypothesise_and_test.h). Against the theory for the true inlier ratio w = 0.7,
  // log(1 - p) / log(1 - w^4) = 25.2 samples, it draws at most 1.5x; against the same loop with a fixed budget
  // of 1000 samples, its refined inliers and motion are as good.
  const double theory = std::log(1 - 0.999) / std::log(1 - std::pow(0.7, 4));
  for (bool with_prior : {true, false}) {
    double samples = 0, err_adaptive = 0, err_fixed = 0, recall = 0, precision = 0;
    const int pairs = 20;
    for (int trial = 0; trial < pairs; ++trial) {
      sim::Scenario s = KittiLike(0.5, 0.3, 1000, 3);
      s.seed = 300 + trial;
      sim::SequenceSimulator simulator(s);
      const Rigid3 prior = simulator.SimulatePair(1).curr_from_prev;
      const sim::SimulatedPair p = simulator.SimulatePair(2);
      const std::vector<int> truth = TrueInliers(p);
      for (bool adaptive : {true, false}) {
        InitOptions io;
        io.seed = 1 + trial;
        io.adaptive = adaptive;
        io.local_optimisation = true;
        io.residual_noise = ResidualNoise::kPropagated;
        if (with_prior) io.motion_prior = prior;
        const InitReport init = Initialise(p.matches, s.rig, io);
        RefineOptions ro;
        const RefineReport r = Refine(p.matches, s.rig, init, ro);
        ASSERT_TRUE(r.success) << r.failure;
        const double err = (r.curr_from_prev.translation - p.curr_from_prev.translation).norm();
        if (!adaptive) {
          err_fixed += err / pairs;
          continue;
        }
        samples += static_cast<double>(init.iterations) / pairs;
        err_adaptive += err / pairs;
        int hit = 0;
        for (int i : r.inliers) hit += std::binary_search(truth.begin(), truth.end(), i);
        recall += static_cast<double>(hit) / truth.size() / pairs;
        precision += (r.inliers.empty() ? 0.0 : static_cast<double>(hit) / r.inliers.size()) / pairs;
      }
    }
    std::printf("adaptive LO-MSAC, propagated, %s: %.1f samples (theory %.1f), recall %.4f, precision %.4f; "
                "translation %.3f mm against %.3f mm with 1000 samples\n",
                with_prior ? "constant-velocity prior" : "no prior", samples, theory, recall, precision,
                1e3 * err_adaptive, 1e3 * err_fixed);
    SCOPED_TRACE(with_prior ? "with the prior" : "without a prior");
    EXPECT_LE(samples, 1.5 * theory);
    EXPECT_GE(recall, 0.97);
    EXPECT_GE(precision, 0.97);
    EXPECT_LT(err_adaptive, 1.05 * err_fixed);
  }
}

}  // namespace
}  // namespace noisevo
