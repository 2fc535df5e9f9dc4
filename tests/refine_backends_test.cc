// The two refinement back ends and their parts: the dedicated core reaches Ceres' minimum with every loss, the
// four-lane kernels equal the plain formulas, the analytic Jacobians equal automatic differentiation.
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
#include "estimators/robust/initialise.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"
#include "tests/refine_fixtures.h"

namespace noisevo {
namespace {

using namespace refine_testing;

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
    io.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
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
        ro.backend = SolverBackend::kLevenbergMarquardt;
        const RefineReport dedicated = Refine(p.matches, s.rig, init, ro);
        ro.backend = SolverBackend::kCeres;
        const RefineReport reference = Refine(p.matches, s.rig, init, ro);
        ASSERT_TRUE(dedicated.success) << dedicated.failure;
        ASSERT_TRUE(reference.success) << reference.failure;
        EXPECT_EQ(dedicated.backend, SolverBackend::kLevenbergMarquardt);
        EXPECT_EQ(reference.backend, SolverBackend::kCeres);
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
  io.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
  const InitReport init = Initialise(p.matches, s.rig, io);
  RefineOptions ro;
  ro.strategy = RefineStrategy::kBundleNoise;
  ro.backend = SolverBackend::kLevenbergMarquardt;
  const RefineReport dedicated = Refine(p.matches, s.rig, init, ro);
  ro.backend = SolverBackend::kCeres;
  const RefineReport reference = Refine(p.matches, s.rig, init, ro);
  ASSERT_TRUE(dedicated.success && reference.success) << dedicated.failure << reference.failure;
  // (The EM stops when Sigma changes by < 1e-6 per iteration; the two runs stop within a few of that.)
  EXPECT_LT((dedicated.sigma - reference.sigma).norm(), 1e-5 * reference.sigma.norm());
  EXPECT_LT(TranslationDistance(dedicated.curr_from_prev, reference.curr_from_prev), 1e-7);
}

// Two-view BA's iteration count does not grow with the rows (issue 38): the tolerances are relative to the
// cost, which grows with N as the decrease of a step does. A single pair is no measure (its start's error
// sets its count: 11 at N = 4000 on frame 1, 7 on frames 2 and 3), so 6 pairs of each size are averaged; the
// mean at N = 4000 is within 1.5 iterations of the mean at N = 250 (measured: 7.3 and 8.2), and Ceres on the
// same problems takes one fewer at each size (6.3 and 7.2).
TEST(Backends, BundleIterationsAreFlatInTheRows) {
  double mean[2][2] = {};  // [size][back end]
  const int sizes[2] = {250, 4000};
  for (int k = 0; k < 2; ++k) {
    sim::Scenario s;
    s.trajectory.frames = 7;
    s.scene.points_per_pair = sizes[k];
    const sim::SequenceSimulator simulator(s);
    for (int frame = 1; frame <= 6; ++frame) {
      const sim::SimulatedPair p = simulator.SimulatePair(frame);
      InitOptions io;
      io.adaptive = false;
      const InitReport init = Initialise(p.matches, s.rig, io);
      RefineOptions ro;
      ro.strategy = RefineStrategy::kBundle;
      ro.classification = Classification::kPaper;  // one solve: its own iterations
      for (int b = 0; b < 2; ++b) {
        ro.backend = b == 0 ? SolverBackend::kLevenbergMarquardt : SolverBackend::kCeres;
        const RefineReport r = Refine(p.matches, s.rig, init, ro);
        ASSERT_TRUE(r.success) << r.failure;
        EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 0.02) << sizes[k] << " " << frame;
        mean[k][b] += r.iterations / 6.0;
      }
    }
  }
  EXPECT_LT(mean[1][0], mean[0][0] + 1.5) << "N = 250: " << mean[0][0] << ", N = 4000: " << mean[1][0];
  EXPECT_LT(mean[1][0], 12.0);
  std::cout << "mean iterations: N = 250 " << mean[0][0] << " (Ceres " << mean[0][1] << "), N = 4000 " << mean[1][0]
            << " (Ceres " << mean[1][1] << ")\n";
  EXPECT_LT(mean[1][0], mean[1][1] + 2.0) << "Ceres takes " << mean[1][1];
}

TEST(Backends, AutomaticDifferentiationNeedsCeres) {
  RefineOptions ro;
  ro.autodiff = true;
  ro.backend = SolverBackend::kLevenbergMarquardt;
  EXPECT_EQ(ro.Check(), "autodiff: applies with backend=ceres; not with backend=gauss_newton");
  ro.backend = SolverBackend::kCeres;
  EXPECT_EQ(ro.Check(), "");
  SolverBackend b;
  EXPECT_TRUE(ParseEnum("ceres", &b));
  EXPECT_EQ(b, SolverBackend::kCeres);
  EXPECT_FALSE(ParseEnum("Ceres", &b));
  EXPECT_EQ(EnumNames<SolverBackend>(), "gauss_newton, ceres");
}

// The four-lane kernels (kernels/motion_kernel.h, refine/bundle_kernel.h: the blocks, the damped reduction,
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

}  // namespace
}  // namespace noisevo
