// Minimal solvers on exact data over many random configurations (PoseLib-style: a problem generator, a
// validator, and the success rate), degenerate input, and the polynomial root finders they rest on.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/solvers/absolute_orientation.h"
#include "estimators/solvers/minimal_solvers.h"
#include "estimators/solvers/p3p.h"
#include "estimators/solvers/polynomial.h"

namespace noisevo {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A random motion of up to 20 deg and 2 m, and four points seen by the KITTI rig in both frames.
struct Problem {
  Rigid3 motion;
  Eigen::Vector3d prev[4], bearing[4], curr[4];
};

Problem RandomProblem(Rng& rng) {
  const StereoRig rig = KittiRig();
  Problem p;
  const Eigen::Vector3d axis = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
  p.motion = Rigid3(ExpQuaternion(axis * rng.Uniform(0, 20) * kDeg),
                    Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-0.3, 0.3), rng.Uniform(-2, 2)));
  for (int i = 0; i < 4;) {
    const double z = rng.Uniform(3, 60);
    const Eigen::Vector3d Y((rng.Uniform(0, rig.width) - rig.cx) * z / rig.f,
                            (rng.Uniform(0, rig.height) - rig.cy) * z / rig.f, z);
    const Eigen::Vector3d Yc = p.motion * Y;
    if (Yc.z() < 1) continue;
    p.prev[i] = Y;
    p.curr[i] = Yc;
    p.bearing[i] = Yc / Yc.z();
    ++i;
  }
  return p;
}

bool Exact(const Rigid3& estimate, const Rigid3& truth) {
  return RotationDistance(estimate, truth) / kDeg < 1e-6 && TranslationDistance(estimate, truth) < 1e-6;
}

template <typename Solve>
double SuccessRate(Solve solve, int trials, std::uint64_t seed) {
  Rng rng(seed);
  int ok = 0;
  for (int t = 0; t < trials; ++t) {
    const Problem p = RandomProblem(rng);
    Rigid3 candidates[4];
    const int n = solve(p.prev, p.bearing, candidates);
    const int best = SelectByFourthPoint(candidates, n, p.prev[3], p.bearing[3]);
    ok += best >= 0 && Exact(candidates[best], p.motion);
  }
  return static_cast<double>(ok) / trials;
}

TEST(P3P, GaoRecoversTheExactMotionOnAtLeast99PercentOfConfigurations) {
  const double rate = SuccessRate(SolveP3PGao, 10000, 1);
  RecordProperty("gao_success_rate", std::to_string(rate));
  std::printf("Gao P3P: %.2f%% of 10000 random configurations exact (1e-6 deg, 1e-6 m)\n", 100 * rate);
  EXPECT_GE(rate, 0.99);
}

TEST(P3P, LambdaTwistRecoversTheExactMotionOnAtLeast99Point9Percent) {
  const double rate = SuccessRate(SolveP3PLambdaTwist, 10000, 1);
  std::printf("Lambda Twist: %.2f%% of 10000 random configurations exact\n", 100 * rate);
  EXPECT_GE(rate, 0.999);
}

TEST(P3P, BothSolversAgreeOnTheSameData) {
  // Cross-check: where both find the exact motion they find the same one; every Gao solution that satisfies
  // the three equations is also one of Lambda Twist's.
  Rng rng(2);
  int compared = 0;
  for (int t = 0; t < 2000; ++t) {
    const Problem p = RandomProblem(rng);
    Rigid3 g[4], l[4];
    const int ng = SolveP3PGao(p.prev, p.bearing, g), nl = SolveP3PLambdaTwist(p.prev, p.bearing, l);
    for (int i = 0; i < ng; ++i) {
      // Gao's solution i, if consistent (all three points reproject on their bearings), must be among Lambda
      // Twist's.
      bool consistent = true;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d c = g[i] * p.prev[k];
        consistent &= c.z() > 0 && (c / c.z() - p.bearing[k]).norm() < 1e-9;
      }
      if (!consistent) continue;
      bool found = false;
      for (int j = 0; j < nl; ++j)
        found |= RotationDistance(g[i], l[j]) < 1e-7 && TranslationDistance(g[i], l[j]) < 1e-6;
      EXPECT_TRUE(found) << "trial " << t;
      ++compared;
    }
  }
  EXPECT_GT(compared, 2000);
}

TEST(P3P, DegenerateInputGivesNoSolutionAndNoNaN) {
  Rigid3 s[4];
  const Eigen::Vector3d b[3] = {{0.1, 0, 1}, {-0.1, 0.05, 1}, {0, -0.1, 1}};
  const Eigen::Vector3d coincident[3] = {{1, 1, 10}, {1, 1, 10}, {2, 0, 12}};
  const Eigen::Vector3d collinear[3] = {{0, 0, 10}, {1, 0, 10}, {2, 0, 10}};
  const Eigen::Vector3d with_nan[3] = {{0, 0, NAN}, {1, 0, 10}, {2, 1, 10}};
  for (auto solve : {SolveP3PGao, SolveP3PLambdaTwist}) {
    EXPECT_EQ(solve(coincident, b, s), 0);
    EXPECT_EQ(solve(with_nan, b, s), 0);
    const int n = solve(collinear, b, s);
    for (int i = 0; i < n; ++i)
      EXPECT_TRUE(s[i].translation.allFinite() && s[i].rotation.coeffs().allFinite());
    const Eigen::Vector3d parallel[3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    const Eigen::Vector3d pts[3] = {{0, 0, 10}, {1, 0, 10}, {0, 1, 12}};
    EXPECT_EQ(solve(pts, parallel, s), 0);
  }
}

TEST(AbsoluteOrientation, ExactOnRandomConfigurationsAndRejectsDegenerateSets) {
  Rng rng(3);
  int ok = 0;
  for (int t = 0; t < 2000; ++t) {
    const Problem p = RandomProblem(rng);
    Rigid3 estimate;
    ASSERT_EQ(SolveAbsoluteOrientation(p.prev, p.curr, 3, &estimate), 1);
    ok += Exact(estimate, p.motion);
  }
  EXPECT_GE(ok, 1998);  // 99.9%
  Rigid3 e;
  const Eigen::Vector3d line[3] = {{0, 0, 1}, {0, 0, 2}, {0, 0, 3}};
  EXPECT_EQ(SolveAbsoluteOrientation(line, line, 3, &e), 0);
  EXPECT_EQ(SolveAbsoluteOrientation(line, line, 2, &e), 0);
  const Eigen::Vector3d nan[3] = {{0, 0, NAN}, {1, 0, 2}, {0, 1, 3}};
  EXPECT_EQ(SolveAbsoluteOrientation(nan, nan, 3, &e), 0);
}

TEST(Polynomial, RootsOfKnownPolynomials) {
  double r[4];
  // (x - 1)(x - 2)(x + 3)(x - 0.5) = x^4 - 0.5 x^3 - 7 x^2 + 9.5 x - 3
  int n = SolveQuartic(1, -0.5, -7, 9.5, -3, r);
  ASSERT_EQ(n, 4);
  std::sort(r, r + 4);
  EXPECT_NEAR(r[0], -3, 1e-12);
  EXPECT_NEAR(r[1], 0.5, 1e-12);
  EXPECT_NEAR(r[2], 1, 1e-12);
  EXPECT_NEAR(r[3], 2, 1e-12);
  // x^4 + 1 has no real root; x^4 - 5x^2 + 4 is biquadratic with roots +-1, +-2.
  EXPECT_EQ(SolveQuartic(1, 0, 0, 0, 1, r), 0);
  EXPECT_EQ(SolveQuartic(1, 0, -5, 0, 4, r), 4);
  // Cubic with three real roots and with one.
  EXPECT_EQ(SolveCubic(1, -6, 11, -6, r), 3);
  std::sort(r, r + 3);
  EXPECT_NEAR(r[0], 1, 1e-12);
  EXPECT_NEAR(r[2], 3, 1e-12);
  EXPECT_EQ(SolveCubic(1, 0, 0, -8, r), 1);
  EXPECT_NEAR(r[0], 2, 1e-12);
  EXPECT_EQ(SolveQuadratic(1, 0, 1, r), 0);
  EXPECT_EQ(SolveQuadratic(0, 2, -4, r), 1);
  EXPECT_NEAR(r[0], 2, 1e-15);
  // Random quartics with four known real roots.
  Rng rng(4);
  for (int t = 0; t < 1000; ++t) {
    double roots[4];
    for (double& x : roots) x = rng.Uniform(-10, 10);
    // Expand prod (x - r_i).
    double c[5] = {1, 0, 0, 0, 0};
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j >= 1; --j) c[j] -= roots[i] * c[j - 1];
    n = SolveQuartic(c[0], c[1], c[2], c[3], c[4], r);
    for (double x : roots) {
      double best = 1e9;
      for (int k = 0; k < n; ++k) best = std::min(best, std::abs(r[k] - x));
      // Close roots are ill-conditioned (error ~ sqrt(eps) / gap); random ones are separated enough for 1e-6.
      EXPECT_LT(best, 1e-6) << t;
    }
  }
}

}  // namespace
}  // namespace noisevo
