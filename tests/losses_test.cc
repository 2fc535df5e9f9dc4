// Every robust loss of refinement (refine/losses.h): rho' and rho'' against central differences of rho and rho',
// rho(0) = 0 and rho'(0) = 1 where the model says so, continuity at the kinks, and Ceres' wrapper saying the same.
#include "estimators/refine/losses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace noisevo {
namespace {

struct NamedLoss {
  std::string name;
  RobustLoss loss;
  double kink = -1;          // s where rho' jumps (the truncation), or -1
  bool unit_slope = true;    // rho'(0) = 1
};

std::vector<NamedLoss> Losses() {
  const double T = 2.0, sigma_max = 8.0;
  const double kq = MagsacLoss::SigmaQuantile();
  return {
      {"squared", RobustLoss::Squared()},
      {"truncated_quadratic", RobustLoss::TruncatedQuadratic(T), T * T},
      // MLESAC: gamma 0.7, Sigma = 0.5^2 I (log|Sigma| = 3 log 0.25), a KITTI-sized outlier volume.
      {"gaussian_uniform", RobustLoss::GaussianUniform(0.7, 3 * std::log(0.25), 1241.0 * 376 * 387), -1, false},
      {"pseudo_huber(b=1)", RobustLoss::PseudoHuber(1.0)},
      {"pseudo_huber(b=0.1)", RobustLoss::PseudoHuber(0.1)},
      {"cauchy", RobustLoss::Cauchy()},
      {"student_t(nu=4)", RobustLoss::Cauchy(4.0)},
      {"magsac_plus_plus", RobustLoss::MagsacPlusPlus(sigma_max), kq * kq * sigma_max * sigma_max},
  };
}

double Rho(const RobustLoss& l, double s, int k) {
  double rho[3];
  l.Evaluate(s, rho);
  return rho[k];
}

TEST(Losses, DerivativesMatchCentralDifferences) {
  for (const NamedLoss& n : Losses()) {
    for (double s : {1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 3.9, 4.1, 9.0, 30.0, 100.0, 700.0, 2000.0}) {
      // Central differences with a step relative to s, away from a kink (there they are not derivatives).
      const double h = 1e-5 * std::max(s, 1e-2);
      if (n.kink > 0 && std::abs(s - n.kink) < 10 * h) continue;
      const double d1 = (Rho(n.loss, s + h, 0) - Rho(n.loss, s - h, 0)) / (2 * h);
      const double d2 = (Rho(n.loss, s + h, 1) - Rho(n.loss, s - h, 1)) / (2 * h);
      const double r1 = Rho(n.loss, s, 1), r2 = Rho(n.loss, s, 2);
      // Truncation error O(h^2 rho''') plus rounding O(eps rho / h): both far below these bounds here.
      EXPECT_NEAR(r1, d1, 1e-6 * std::max(1.0, std::abs(r1))) << n.name << " rho' at s = " << s;
      EXPECT_NEAR(r2, d2, 1e-6 * std::max(1.0, std::abs(r2)) + 1e-9) << n.name << " rho'' at s = " << s;
      EXPECT_GE(r1, 0.0) << n.name << ": a loss never rewards a larger residual";
      EXPECT_LE(r2, 1e-15) << n.name << ": every loss here is concave in s (IRLS and Ceres' Triggs correction "
                                           "both rely on it)";
      EXPECT_EQ(n.loss.Weight(s), r1) << n.name;
    }
  }
}

TEST(Losses, ZeroAtZeroUnitSlopeAndContinuousAtTheKinks) {
  for (const NamedLoss& n : Losses()) {
    EXPECT_NEAR(Rho(n.loss, 0.0, 0), 0.0, 1e-12) << n.name;
    if (n.unit_slope) {
      EXPECT_NEAR(Rho(n.loss, 0.0, 1), 1.0, 1e-12) << n.name;
    }
    if (n.kink > 0) {
      // rho is continuous where rho' jumps to 0: the truncation costs the same on either side.
      EXPECT_NEAR(Rho(n.loss, n.kink * (1 - 1e-12), 0), Rho(n.loss, n.kink * (1 + 1e-12), 0), 1e-6 * n.kink) << n.name;
      EXPECT_EQ(Rho(n.loss, n.kink * 1.01, 1), 0.0) << n.name;
    }
  }
  // MLESAC's rho' is the posterior of being an inlier: a / (a + c) at s = 0, falling to 0.
  const NamedLoss& g = Losses()[2];
  const double a = 0.7 / (std::pow(2 * M_PI, 1.5) * std::pow(0.25, 1.5)), c = 0.3 / (1241.0 * 376 * 387);
  EXPECT_NEAR(Rho(g.loss, 0.0, 1), a / (a + c), 1e-12);
  EXPECT_LT(Rho(g.loss, 200.0, 1), 1e-6);
  // The Student-t with nu degrees of freedom: nu log(1 + s / nu), whose nu -> infinity end is least squares.
  EXPECT_NEAR(Rho(RobustLoss::Cauchy(1e8), 3.0, 0), 3.0, 1e-6);
  EXPECT_NEAR(Rho(RobustLoss::Cauchy(1.0), 3.0, 0), std::log(4.0), 1e-15);
}

TEST(Losses, CeresWrapperSaysTheSame) {
  for (const NamedLoss& n : Losses()) {
    const CeresLoss ceres_loss(n.loss);
    for (double s : {0.0, 0.3, 3.0, 50.0, 5000.0}) {
      double a[3], b[3];
      n.loss.Evaluate(s, a);
      ceres_loss.Evaluate(s, b);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k], b[k]) << n.name << " s = " << s << " k = " << k;
    }
  }
}

}  // namespace
}  // namespace noisevo
