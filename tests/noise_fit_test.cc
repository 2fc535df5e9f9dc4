// The noise fit of real measurements (sim/eval/noise_fit.h) against differences drawn from known models: the
// family, the per-image scale, the tail parameters and the gross share come back within bounds derived from the
// sample size; the row offset's slope and intercept too.
#include "sim/eval/noise_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace noisevo::eval {
namespace {

using sim::NoiseDistribution;

// n differences e1 - e2 of per-image errors drawn by `draw`, a share g of them gross: uniform on 5 < |d| < w.
template <typename Draw>
std::vector<double> Differences(int n, double g, double w, Draw draw, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1), gross(5, w);
  std::vector<double> d;
  for (int i = 0; i < n; ++i)
    d.push_back(unit(rng) < g ? (unit(rng) < 0.5 ? -1 : 1) * gross(rng) : draw(rng) - draw(rng));
  return d;
}

TEST(NoiseFit, LaplaceWithGrossErrorsComesBack) {
  const double s = 0.4, b = s / std::sqrt(2.0);
  auto laplace = [&](std::mt19937_64& r) {
    std::exponential_distribution<double> e(1.0 / b);  // a random sign times an exponential of mean b
    return (std::uniform_real_distribution<double>(0, 1)(r) < 0.5 ? -1 : 1) * e(r);
  };
  const auto d = Differences(20000, 0.08, 50, laplace, 1);
  const auto fits = FitDifferenceNoise(d, 5);
  ASSERT_TRUE(fits[0].converged);
  EXPECT_EQ(fits[0].distribution, NoiseDistribution::kLaplace) << fits[0].Name();
  // The ML scale of 18400 Laplace differences: relative SE about 1 / sqrt(2 n) < 1%; 3% allows 3 SE.
  EXPECT_NEAR(fits[0].sigma_px, s, 0.03 * s);
  EXPECT_EQ(fits[0].core, static_cast<int>(MeasureDifferences(d, 5).core));
  EXPECT_LT(fits[0].mass_beyond_cut, 1e-4);  // (2 + 5/b) e^(-5/b) / 2 at b = 0.28
  EXPECT_NEAR(MeasureDifferences(d, 5).gross_rate, 0.08, 3 * std::sqrt(0.08 * 0.92 / 20000));
}

TEST(NoiseFit, GaussianIsPickedForGaussianErrors) {
  std::normal_distribution<double> n01(0, 0.3);
  auto gaussian = [&](std::mt19937_64& r) { return n01(r); };
  const auto fits = FitDifferenceNoise(Differences(10000, 0.05, 20, gaussian, 2), 5);
  EXPECT_EQ(fits[0].distribution, NoiseDistribution::kGaussian) << fits[0].Name();
  EXPECT_NEAR(fits[0].sigma_px, 0.3, 0.03 * 0.3);
}

TEST(NoiseFit, MixedScalesComeBackAsAMixture) {
  const double s = 0.25, f = 0.25, k = 4;
  std::normal_distribution<double> n01(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  // One scale for both detections of a difference (the simulator's one Bernoulli per measurement), 3% gross.
  std::mt19937_64 rng(3);
  std::vector<double> d;
  for (int i = 0; i < 30000; ++i) {
    const double scale = unit(rng) < f ? k * s : s;
    d.push_back(unit(rng) < 0.03 ? (unit(rng) < 0.5 ? -1 : 1) * (10 + 20 * unit(rng)) : scale * (n01(rng) - n01(rng)));
  }
  const auto fits = FitDifferenceNoise(d, 10);
  ASSERT_EQ(fits[0].distribution, NoiseDistribution::kGaussianMixture) << fits[0].Name();
  // Three quantiles fix (s, f, k) only loosely (f and k trade against each other), the statistics exactly.
  EXPECT_NEAR(fits[0].sigma_px, s, 0.1 * s);
  EXPECT_NEAR(fits[0].mixture_fraction, f, 0.1);
  EXPECT_NEAR(fits[0].mixture_factor, k, 1.0);
  EXPECT_LT(fits[0].misfit, 0.002);
  const DifferenceStatistics m = MeasureDifferences(d, 10);
  EXPECT_NEAR(fits[0].model_q99, m.q99, 0.002 * m.q99);
  EXPECT_NEAR(m.gross_rate, 0.03, 3 * std::sqrt(0.03 * 0.97 / 30000));
  EXPECT_GT(fits[1].misfit, 0.1) << fits[1].Name();  // no one-parameter family has these tails
}

TEST(NoiseFit, RowOffsetOfARollAndAPitch) {
  // A roll of -0.035 deg and a 0.1 px pitch offset, over KITTI's columns, with 0.5 px noise and 10% gross errors.
  const double theta = -0.035 * M_PI / 180, u0 = 607;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> col(0, 1241), unit(0, 1), gross(-30, 30);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<double> d, u;
  for (int i = 0; i < 5000; ++i) {
    u.push_back(col(rng));
    d.push_back(unit(rng) < 0.1 ? gross(rng) : 0.1 - theta * (u.back() - u0) + noise(rng));
  }
  const RowOffset r = FitRowOffset(d, u, u0, 5);
  EXPECT_NEAR(r.intercept_px, 0.1, 0.03);
  EXPECT_NEAR(-r.slope, theta, 0.05 * std::abs(theta));
}

TEST(NoiseFit, MeasuredStatisticsOfAKnownNormal) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0, 1);
  std::vector<double> d;
  for (int i = 0; i < 40000; ++i) d.push_back(n01(rng));
  const DifferenceStatistics s = MeasureDifferences(d, 1e9);
  EXPECT_NEAR(s.robust_sigma, 1.0, 0.02);  // MAD's SE: 1.17 / sqrt(n) = 0.006
  EXPECT_NEAR(s.q95, 1.960, 0.03);
  EXPECT_NEAR(s.q99, 2.576, 0.05);
  EXPECT_EQ(s.gross_rate, 0.0);
  // 200 replicates estimate an SE to a relative SE of 1 / sqrt(2 * 199) = 5%: bounded at 3 of them, 15%.
  const DifferenceStatistics se = BootstrapStandardErrors(d, 1e9, 200, 1);
  EXPECT_NEAR(se.robust_sigma, 1.17 / std::sqrt(40000.0), 0.15 * 1.17 / std::sqrt(40000.0));
}

TEST(NoiseFit, TooFewSamplesIsAnError) {
  EXPECT_THROW(FitDifferenceNoise({0.1, 0.2}, 10), std::invalid_argument);
  EXPECT_THROW(FitDifferenceNoise(std::vector<double>(100, 0.1), 0), std::invalid_argument);
}

}  // namespace
}  // namespace noisevo::eval
