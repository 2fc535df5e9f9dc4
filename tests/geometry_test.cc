// Property tests of the geometry layer, in the style of Sophus and Ceres: every invariant on many random
// cases.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/so3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/geometry/two_view_point.h"

namespace noisevo {
namespace {

Eigen::Vector3d RandomUnit(Rng& rng) {
  return Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
}

// Rotation vectors of every size that matters: tiny, ordinary, and within 1e-6 of pi.
Eigen::Vector3d RandomRotationVector(Rng& rng, int i) {
  const double angles[] = {1e-12, 1e-7, 1e-3, 0.5, 2.0, M_PI - 1e-6};
  return RandomUnit(rng) * angles[i % 6] * (i % 6 == 5 ? 1.0 : rng.Uniform(0.5, 1.0));
}

TEST(So3, ExpOfLogIsIdentityMap) {
  Rng rng(11);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Matrix3d R = ExpSO3(RandomRotationVector(rng, i));
    EXPECT_LT((ExpSO3(LogSO3(R)) - R).norm(), 1e-12) << i;
  }
}

TEST(So3, LogOfExpIsIdentityMapBelowPi) {
  Rng rng(12);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d w = RandomRotationVector(rng, i);
    // Near pi the rotation vector is ill-conditioned in direction by ~eps/(pi - |w|); allow for it.
    const double tol = i % 6 == 5 ? 1e-8 : 1e-12 * std::max(1.0, w.norm());
    EXPECT_LT((LogSO3(ExpSO3(w)) - w).norm(), tol) << i << " |w| = " << w.norm();
  }
}

TEST(So3, ExpIsARotation) {
  Rng rng(13);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Matrix3d R = ExpSO3(RandomRotationVector(rng, i));
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(So3, HatIsCrossProduct) {
  Rng rng(14);
  const Eigen::Vector3d a = RandomUnit(rng), b = RandomUnit(rng);
  EXPECT_LT((Hat(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(Rigid3, InverseAndComposition) {
  Rng rng(21);
  for (int i = 0; i < 500; ++i) {
    const Rigid3 a_from_b(ExpQuaternion(RandomRotationVector(rng, i)), 5.0 * RandomUnit(rng));
    const Rigid3 b_from_c(ExpQuaternion(RandomRotationVector(rng, i + 1)), 3.0 * RandomUnit(rng));
    const Eigen::Vector3d p = 10.0 * RandomUnit(rng);
    EXPECT_LT(((a_from_b * b_from_c) * p - a_from_b * (b_from_c * p)).norm(), 1e-12);
    EXPECT_LT((a_from_b.Inverse() * (a_from_b * p) - p).norm(), 1e-12);
    const Rigid3 back = Rigid3::FromMatrix34(a_from_b.ToMatrix34());
    EXPECT_LT(RotationDistance(back, a_from_b), 1e-12);
    EXPECT_LT(TranslationDistance(back, a_from_b), 1e-12);
    const Rigid3 from_tangent = Rigid3::FromTangent(a_from_b.ToTangent());
    EXPECT_LT(RotationDistance(from_tangent, a_from_b), 1e-9);
  }
}

// Points the KITTI rig sees, 1.5 m to 80 m away.
Eigen::Vector3d RandomVisiblePoint(const StereoRig& rig, Rng& rng) {
  const double z = rng.Uniform(1.5, 80.0);
  return {(rng.Uniform(0, rig.width) - rig.cx) * z / rig.f, (rng.Uniform(0, rig.height) - rig.cy) * z / rig.f,
          z};
}

TEST(StereoRig, ProjectionMatchesConventions) {
  const StereoRig rig = KittiRig();
  const Eigen::Vector3d Y(1.0, -0.5, 10.0);
  const Eigen::Vector3d z = rig.Project(Y);
  EXPECT_DOUBLE_EQ(z.x(), rig.f * 1.0 / 10.0 + rig.cx);
  EXPECT_DOUBLE_EQ(z.y(), rig.f * (1.0 - rig.baseline) / 10.0 + rig.cx);
  EXPECT_DOUBLE_EQ(z.z(), rig.f * -0.5 / 10.0 + rig.cy);
  EXPECT_NEAR(z.x() - z.y(), rig.f * rig.baseline / 10.0, 1e-12);
  EXPECT_NEAR(rig.baseline, 0.537, 1e-3);
}

TEST(StereoRig, ProjectTriangulateRoundTripTo1e9Px) {
  for (const StereoRig& rig : {KittiRig(), TsukubaRig()}) {
    Rng rng(31);
    for (int i = 0; i < 10000; ++i) {
      const Eigen::Vector3d Y = RandomVisiblePoint(rig, rng);
      const Eigen::Vector3d z = rig.Project(Y);
      Eigen::Vector3d back;
      ASSERT_TRUE(rig.Triangulate(z, &back));
      EXPECT_LT((rig.Project(back) - z).norm(), 1e-9);
      EXPECT_LT((back - Y).norm(), 1e-9 * Y.norm());
    }
  }
}

TEST(StereoRig, TriangulationRejectsNonPositiveDisparityAndNaN) {
  const StereoRig rig = KittiRig();
  Eigen::Vector3d Y(7, 7, 7);
  EXPECT_FALSE(rig.Triangulate({500, 500, 100}, &Y));
  EXPECT_FALSE(rig.Triangulate({500, 501, 100}, &Y));
  EXPECT_FALSE(rig.Triangulate({NAN, 400, 100}, &Y));
  EXPECT_FALSE(rig.Triangulate({500, 400, INFINITY}, &Y));
  EXPECT_EQ(Y, Eigen::Vector3d(7, 7, 7));  // untouched
}

// Central differences with a step scaled to the variable: truncation ~h^2, rounding ~eps/h.
template <typename F>
Eigen::Matrix3d NumericJacobian(F f, const Eigen::Vector3d& x) {
  Eigen::Matrix3d J;
  for (int c = 0; c < 3; ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(x(c)));
    Eigen::Vector3d a = x, b = x;
    a(c) += h;
    b(c) -= h;
    J.col(c) = (f(a) - f(b)) / (2 * h);
  }
  return J;
}

TEST(StereoRig, AnalyticJacobiansMatchNumericalDifferentiation) {
  const StereoRig rig = KittiRig();
  Rng rng(41);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d Y = RandomVisiblePoint(rig, rng);
    const Eigen::Matrix3d J = rig.ProjectJacobian(Y);
    const Eigen::Matrix3d Jn = NumericJacobian([&](const Eigen::Vector3d& p) { return rig.Project(p); }, Y);
    EXPECT_LT((J - Jn).norm(), 1e-6 * J.norm()) << i;
    const Eigen::Vector3d z = rig.Project(Y);
    const Eigen::Matrix3d T = rig.TriangulateJacobian(z);
    const Eigen::Matrix3d Tn = NumericJacobian(
        [&](const Eigen::Vector3d& m) {
          Eigen::Vector3d p;
          rig.Triangulate(m, &p);
          return p;
        },
        z);
    EXPECT_LT((T - Tn).norm(), 1e-6 * T.norm()) << i;
    // Triangulation is the inverse of projection, so the Jacobians are inverse matrices.
    EXPECT_LT((J * T - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  }
}

TEST(TwoViewPoint, ExactDataGivesZeroResidualAndTheExactPoint) {
  const StereoRig rig = KittiRig();
  Rng rng(51);
  const Rigid3 motion(ExpQuaternion(Eigen::Vector3d(0.01, 0.03, -0.005)), Eigen::Vector3d(0.05, -0.02, 1.0));
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d Y = RandomVisiblePoint(rig, rng) + Eigen::Vector3d(0, 0, 2);
    const StereoMatch m{rig.Project(Y), rig.Project(motion * Y)};
    const TwoViewPoint p = RefinePointTwoView(rig, motion, m);
    ASSERT_TRUE(p.ok);
    EXPECT_LT(p.residual.norm(), 1e-9);
    EXPECT_LT((p.point - Y).norm(), 1e-9 * Y.norm());
  }
}

TEST(TwoViewPoint, NoiseLeavesThreeDegreesOfFreedom) {
  // With Gaussian noise sigma per coordinate, E|r|^2 = sigma^2 (6 - 3) at the optimum. Over n = 4000 rows the
  // mean of |r|^2 / sigma^2 ~ chi2(3n)/n has standard deviation sqrt(6/n) = 0.039; allow 4 of them.
  const StereoRig rig = KittiRig();
  Rng rng(52);
  const Rigid3 motion(ExpQuaternion(Eigen::Vector3d(0, 0.02, 0)), Eigen::Vector3d(0, 0, 1.0));
  const double sigma = 0.5;
  double sum = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d Y = RandomVisiblePoint(rig, rng) + Eigen::Vector3d(0, 0, 3);
    StereoMatch m{rig.Project(Y), rig.Project(motion * Y)};
    for (int c = 0; c < 3; ++c) m.prev(c) += sigma * rng.Normal(), m.curr(c) += sigma * rng.Normal();
    const TwoViewPoint p = RefinePointTwoView(rig, motion, m);
    ASSERT_TRUE(p.ok);
    sum += p.residual.squaredNorm() / (sigma * sigma);
  }
  EXPECT_NEAR(sum / n, 3.0, 4 * std::sqrt(6.0 / n));
}

TEST(Random, SameKeySameNumbersDifferentKeyDifferent) {
  Rng a = Rng::For(1, 2, 3, RngPurpose::kScene), b = Rng::For(1, 2, 3, RngPurpose::kScene);
  Rng c = Rng::For(1, 2, 4, RngPurpose::kScene), d = Rng::For(1, 2, 3, RngPurpose::kInlierNoise);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    EXPECT_NE(x, c.NextU64());
    EXPECT_NE(x, d.NextU64());
  }
}

TEST(Random, DistributionsHaveTheirMoments) {
  // n = 200000 draws: the sample mean of a unit-variance variable has sd 1/sqrt(n) = 0.0022; the sample
  // variance of a normal has sd sqrt(2/n) = 0.0032 (Laplace: sqrt((kurtosis - 1)/n) = sqrt(5/n) = 0.005).
  // Bounds are 5 sd.
  Rng rng(61);
  const int n = 200000;
  double sn = 0, sn2 = 0, sl = 0, sl2 = 0, sg = 0, su = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal(), l = rng.Laplace(std::sqrt(0.5));
    sn += x, sn2 += x * x, sl += l, sl2 += l * l;
    sg += rng.Gamma(2.5);
    su += static_cast<double>(rng.UniformInt(10));
  }
  EXPECT_NEAR(sn / n, 0.0, 5 * 0.0022);
  EXPECT_NEAR(sn2 / n, 1.0, 5 * 0.0032);
  EXPECT_NEAR(sl / n, 0.0, 5 * 0.0022);
  EXPECT_NEAR(sl2 / n, 1.0, 5 * 0.005);
  EXPECT_NEAR(sg / n, 2.5, 5 * std::sqrt(2.5 / n));          // Gamma(k): mean k, variance k
  EXPECT_NEAR(su / n, 4.5, 5 * std::sqrt(99.0 / 12.0 / n));  // discrete uniform 0..9: variance (10^2 - 1)/12
  for (int i = 0; i < 1000; ++i) EXPECT_LT(rng.UniformInt(7), 7u);
}

}  // namespace
}  // namespace noisevo
