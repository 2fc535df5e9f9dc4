// eval::EstimateTruthError (sim/eval/truth_error.h): the ground truth's own per-pair error, from the spread of the
// estimates beyond their covariances. Known answers on synthetic pairs: a known added error comes back, none
// gives none, independent per-pose errors show as a lag-1 correlation of -1/2, and degenerate input is counted.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "sim/eval/truth_error.h"

namespace noisevo {
namespace {

constexpr double kDeg = M_PI / 180.0;

// n pairs of a 1 m forward step; each estimate is the truth moved by N(0, S_k) (S_k a diagonal covariance whose
// translation sd varies from 4 to 12 mm and rotation sd from 0.01 to 0.03 deg) and by a ground-truth error of
// (g_t, g_w) per axis.
struct Pairs {
  std::vector<Rigid3> truth, estimate;
  std::vector<Matrix6d> covariance;
};
Pairs Make(int n, double g_t_m, double g_w_rad, std::uint64_t seed) {
  Pairs p;
  Rng rng = Rng::For(seed, 0, 0, RngPurpose::kTest);
  for (int k = 0; k < n; ++k) {
    const Rigid3 truth(ExpQuaternion(Eigen::Vector3d(0, 0.01, 0)), Eigen::Vector3d(0, 0, -1));
    const double st = 0.004 + 0.008 * rng.Uniform01(), sw = (0.01 + 0.02 * rng.Uniform01()) * kDeg;
    Matrix6d S = Matrix6d::Zero();
    S.diagonal() << sw * sw, sw * sw, sw * sw, st * st, st * st, st * st;
    Eigen::Vector3d w, t;
    for (int i = 0; i < 3; ++i) w(i) = sw * rng.Normal() + g_w_rad * rng.Normal();
    for (int i = 0; i < 3; ++i) t(i) = 0.002 + st * rng.Normal() + g_t_m * rng.Normal();  // 2 mm bias in x, y, z
    const Eigen::Quaterniond dq = ExpQuaternion(w);
    p.truth.push_back(truth);
    p.estimate.push_back(Rigid3(dq * truth.rotation, dq * truth.translation + t));
    p.covariance.push_back(S);
  }
  return p;
}

TEST(TruthError, AKnownGroundTruthErrorComesBackWithinItsSamplingError) {
  // 2000 pairs: the sd of a variance estimate from 6000 components is about 2-3% here; bound 8%.
  const Pairs p = Make(2000, 0.010, 0.02 * kDeg, 5);
  const eval::TruthErrorEstimate e = eval::EstimateTruthError(p.truth, p.estimate, p.covariance, 1, 400);
  EXPECT_EQ(e.pairs, 2000);
  EXPECT_NEAR(e.trans_sd_mm, 10.0, 0.8);
  EXPECT_NEAR(e.rot_sd_deg, 0.02, 0.0016);
  EXPECT_LT(e.trans_sd_ci_mm[0], 10.0);
  EXPECT_GT(e.trans_sd_ci_mm[1], 10.0);
  EXPECT_NEAR(e.trans_bias_mm.x(), 2.0, 0.6);  // the common bias is not counted as ground-truth error
  EXPECT_GT(e.trans_spread_ratio, 2.0);        // 10 mm against a 4-12 mm covariance
}

TEST(TruthError, NoGroundTruthErrorGivesNearZeroAndASpreadRatioOfOne) {
  const Pairs p = Make(2000, 0.0, 0.0, 6);
  const eval::TruthErrorEstimate e = eval::EstimateTruthError(p.truth, p.estimate, p.covariance, 1, 400);
  EXPECT_NEAR(e.trans_spread_ratio, 1.0, 0.05);
  EXPECT_NEAR(e.rot_spread_ratio, 1.0, 0.05);
  EXPECT_LT(e.trans_sd_mm, 2.0);  // against covariances of 4-12 mm: the clamped estimate of nothing
  EXPECT_LT(e.trans_sd_ci_mm[0], 0.5);
}

TEST(TruthError, IndependentPoseErrorsAnticorrelateConsecutivePairs) {
  // Each pose of the ground truth off by N(0, 10 mm) independently: pair k's error is e_{k+1} - e_k, and
  // consecutive pairs share one pose, correlation -1/2. An exact estimator (tiny covariance) sees only that.
  Rng rng = Rng::For(9, 0, 0, RngPurpose::kTest);
  const int n = 3000;
  std::vector<Eigen::Vector3d> pose_error(n + 1);
  for (auto& e : pose_error) e = 0.01 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  std::vector<Rigid3> truth, estimate;
  std::vector<Matrix6d> covariance(n, 1e-12 * Matrix6d::Identity());
  for (int k = 0; k < n; ++k) {
    truth.push_back(Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -1)));
    estimate.push_back(Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, -1) + pose_error[k + 1] - pose_error[k]));
  }
  const eval::TruthErrorEstimate e = eval::EstimateTruthError(truth, estimate, covariance, 1, 0);
  EXPECT_NEAR(e.trans_lag1, -0.5, 0.05);
  EXPECT_NEAR(e.trans_sd_mm, 10.0 * std::sqrt(2.0), 0.6);  // a pair's error: two poses' (sqrt 2 x 10 mm)
}

TEST(TruthError, DegenerateInputIsCountedNeverANaN) {
  Pairs p = Make(10, 0.01, 0.0, 7);
  p.covariance[3] = Matrix6d::Constant(NAN);
  p.estimate[4].translation.x() = NAN;
  const eval::TruthErrorEstimate e = eval::EstimateTruthError(p.truth, p.estimate, p.covariance, 1, 50);
  EXPECT_EQ(e.pairs, 8);
  EXPECT_EQ(e.skipped, 2);
  EXPECT_TRUE(std::isfinite(e.trans_sd_mm) && std::isfinite(e.trans_sd_ci_mm[1]));
  const eval::TruthErrorEstimate two = eval::EstimateTruthError({p.truth[0], p.truth[1]}, {p.estimate[0], p.estimate[1]},
                                                                {p.covariance[0], p.covariance[1]}, 1, 50);
  EXPECT_EQ(two.pairs, 2);
  EXPECT_EQ(two.trans_sd_mm, 0.0);
  const eval::TruthErrorEstimate empty = eval::EstimateTruthError({}, {}, {}, 1, 50);
  EXPECT_EQ(empty.pairs, 0);
}

TEST(TruthError, APerturbedMotionHasTheModelsSpread) {
  const Rigid3 motion(ExpQuaternion(Eigen::Vector3d(0.01, 0.02, 0)), Eigen::Vector3d(0.1, 0, -1));
  double t2 = 0, w2 = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const Rigid3 g = eval::PerturbMotion(motion, 0.01, 0.02 * kDeg, 3, k, 0);
    t2 += (g.translation - (g.rotation * motion.rotation.conjugate()) * motion.translation).squaredNorm() / (3 * n);
    w2 += LogQuaternion(g.rotation * motion.rotation.conjugate()).squaredNorm() / (3 * n);
  }
  EXPECT_NEAR(std::sqrt(t2), 0.01, 0.0005);
  EXPECT_NEAR(std::sqrt(w2), 0.02 * kDeg, 0.001 * kDeg);
  // Deterministic: (seed, pair, trial) decides the draw.
  EXPECT_EQ(eval::PerturbMotion(motion, 0.01, 0.001, 3, 5, 1).translation,
            eval::PerturbMotion(motion, 0.01, 0.001, 3, 5, 1).translation);
  EXPECT_NE(eval::PerturbMotion(motion, 0.01, 0.001, 3, 5, 1).translation,
            eval::PerturbMotion(motion, 0.01, 0.001, 3, 5, 2).translation);
}

}  // namespace
}  // namespace noisevo
