// Metrics against exact truth: the KITTI odometry metric (known answers and its segment rule at the edges),
// ATE/RPE, and the Cramer-Rao bound against the Monte-Carlo covariance of the maximum-likelihood estimate.
#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/refine/fisher.h"
#include "estimators/refine/refine.h"
#include "estimators/refine/stereo_costs.h"
#include "sim/eval/kitti_metric.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/trajectory_metrics.h"
#include "sim/inlier_noise.h"
#include "sim/simulator.h"

namespace noisevo::eval {
namespace {

// A straight path along z, 1 m per frame.
std::vector<Rigid3> Straight(int frames) {
  std::vector<Rigid3> p;
  for (int k = 0; k < frames; ++k) p.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, k));
  return p;
}

TEST(KittiMetric, TruthGivesZero) {
  const auto gt = Straight(1000);
  const KittiResult r = KittiOdometryError(gt, gt, KittiLengths());
  EXPECT_GT(r.segments, 0);
  EXPECT_EQ(r.t_err_percent, 0.0);
  EXPECT_EQ(r.r_err_deg_per_m, 0.0);
}

TEST(KittiMetric, ConstantScaleDriftGivesItsKnownError) {
  // The estimate travels 1.01 m per true metre: over a segment of length L (the true distance covered is L +
  // 1 m: the first frame whose distance exceeds L), the error is 0.01 x that distance. Straight path: no
  // rotation error.
  const auto gt = Straight(1000);
  std::vector<Rigid3> est;
  for (const Rigid3& p : gt) est.emplace_back(p.rotation, 1.01 * p.translation);
  const KittiResult r = KittiOdometryError(gt, est, {100.0});
  // Segment from f ends at the first frame with dist > dist[f] + 100, i.e. f + 101: 101 m covered, error 1.01
  // m.
  EXPECT_NEAR(r.t_err_percent, 100.0 * 1.01 / 100.0, 1e-9);
  EXPECT_EQ(r.r_err_deg_per_m, 0.0);
  // Starts every 10 frames while a segment fits: f + 101 <= 999, f = 0, 10, ..., 890: 90 segments.
  EXPECT_EQ(r.segments, 90);
}

// Beyond the devkit: a length shorter than the longest step is not evaluated. Two 1 m steps, the estimate 1% long:
// L = 0.25 m would divide the 2 m segment's 0.02 m error by 0.25 (8%, for a 1% error); it has no segment and is
// flagged. L = 1 m (one step, to round-off) is evaluated: the segment ends at frame 2 (dist 2 > 1), 0.02 / 1 = 2%.
TEST(KittiMetric, ALengthShorterThanAStepIsNotEvaluated) {
  const auto gt = Straight(3);
  std::vector<Rigid3> est;
  for (const Rigid3& p : gt) est.emplace_back(p.rotation, 1.01 * p.translation);
  EXPECT_DOUBLE_EQ(LongestStep(gt), 1.0);
  const KittiResult r = KittiOdometryError(gt, est, {0.25, 1.0});
  ASSERT_EQ(r.per_length.size(), 2u);
  EXPECT_TRUE(r.per_length[0].shorter_than_a_step);
  EXPECT_EQ(r.per_length[0].segments, 0);
  EXPECT_FALSE(r.per_length[1].shorter_than_a_step);
  EXPECT_EQ(r.per_length[1].segments, 1);
  EXPECT_NEAR(r.t_err_percent, 2.0, 1e-9);
  EXPECT_TRUE(SpansAStep(1.0 - 1e-12, 1.0));
  EXPECT_FALSE(SpansAStep(0.999, 1.0));
}

TEST(KittiMetric, ConstantYawDriftGivesItsKnownRotationError) {
  // The estimate turns 0.001 rad per frame where the truth goes straight; over a segment of n frames the
  // rotation error is n * 0.001 rad. For L = 100 m: n = 101 frames, r_err = 0.101 rad / 100 m.
  const auto gt = Straight(400);
  std::vector<Rigid3> est = {Rigid3::Identity()};
  const Rigid3 step(ExpQuaternion(Eigen::Vector3d(0, 0.001, 0)), Eigen::Vector3d(0, 0, 1));
  for (int k = 1; k < 400; ++k) est.push_back(est.back() * step);
  const KittiResult r = KittiOdometryError(gt, est, {100.0});
  EXPECT_NEAR(r.r_err_deg_per_m, 0.101 / 100.0 * 180.0 / M_PI, 1e-9);
}

TEST(KittiMetric, PerLengthFiguresOfAHandWorkedDrift) {
  // The estimate steps 1.01 m where the truth steps 1 m, and rolls 0.002 rad a frame about its forward axis z
  // (which keeps it on the z axis). A segment of nominal length L ends L + 1 frames on (the first frame past L
  // m), so its error pose is a roll of (L + 1) 0.002 rad and a shift of (L + 1) 0.01 m along z: per length,
  // t_err = (L + 1) / L %, r_err = (L + 1) / L x 0.002 rad/m = (L + 1) / L x 0.11459 deg/m.
  const auto gt = Straight(41);
  std::vector<Rigid3> est = {Rigid3::Identity()};
  const Rigid3 step(ExpQuaternion(Eigen::Vector3d(0, 0, 0.002)), Eigen::Vector3d(0, 0, 1.01));
  for (int k = 1; k < 41; ++k) est.push_back(est.back() * step);
  const std::vector<double> lengths = {5.0, 10.0, 20.0};
  const KittiResult r = KittiOdometryError(gt, est, lengths);
  ASSERT_EQ(r.per_length.size(), 3u);
  const double by_hand_t[] = {1.2, 1.1, 1.05};                      // %
  const double by_hand_r[] = {0.137510, 0.126051, 0.120321};         // deg/m: 0.114592 x 1.2, 1.1, 1.05
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.per_length[i].length, lengths[i]);
    EXPECT_GT(r.per_length[i].segments, 0);
    EXPECT_NEAR(r.per_length[i].t_err_percent, by_hand_t[i], 1e-9) << lengths[i];
    EXPECT_NEAR(r.per_length[i].r_err_deg_per_m, by_hand_r[i], 1e-5) << lengths[i];
  }
  // The overall figures are the means over every segment of every length.
  double t = 0, rot = 0;
  for (int i = 0; i < 3; ++i) t += by_hand_t[i] * r.per_length[i].segments, rot += by_hand_r[i] * r.per_length[i].segments;
  EXPECT_NEAR(r.t_err_percent, t / r.segments, 1e-9);
  EXPECT_NEAR(r.r_err_deg_per_m, rot / r.segments, 1e-5);
}

TEST(KittiMetric, SegmentRuleAtItsEdges) {
  // dist = 0, 1, 2, ...: the end of a 5 m segment from frame 0 is the first frame with dist > 5, frame 6 (not
  // 5).
  const std::vector<double> dist = TrajectoryDistances(Straight(10));
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 0, 5.0), 6);
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 0, 4.999), 5);
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 3, 5.0), 9);   // the last frame still qualifies
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 4, 5.0), -1);  // would need frame 10: no segment
  EXPECT_EQ(LastFrameFromSegmentLength(dist, 0, 9.0), -1);  // dist 9 is not > 9
  // With 11 frames (0..10 m) and L = 5: starts at 0 (ends 6) only, since start 10 cannot reach 15 m.
  const KittiResult r = KittiOdometryError(Straight(11), Straight(11), {5.0, 20.0});
  EXPECT_EQ(r.segments, 1);
  EXPECT_EQ(r.per_length[0].segments, 1);
  EXPECT_EQ(r.per_length[1].segments, 0);
  EXPECT_THROW(KittiOdometryError(Straight(11), Straight(12), {5.0}), std::invalid_argument);
}

TEST(KittiMetric, LengthSets) {
  EXPECT_EQ(KittiLengths().size(), 8u);
  EXPECT_EQ(PaperLengths().size(), 15u);  // 100, 150, ..., 800
  EXPECT_EQ(PaperLengths()[1], 150.0);
  const auto t = TsukubaLengths();
  ASSERT_EQ(t.size(), 10u);  // 0.05, 0.1, 0.5, 1, 1.5, ..., 4
  EXPECT_EQ(t[2], 0.5);
  EXPECT_EQ(t.back(), 4.0);
  std::vector<double> l;
  EXPECT_TRUE(ParseLengths("1,2.5", &l));
  EXPECT_EQ(l, (std::vector<double>{1.0, 2.5}));
  EXPECT_FALSE(ParseLengths("1,-2", &l));
  EXPECT_FALSE(ParseLengths("miles", &l));
}

TEST(TrajectoryMetrics, AlignedRigidCopyHasNoErrorAndDriftHasTheKnownOne) {
  const auto gt = Straight(50);
  const Rigid3 offset(ExpQuaternion(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(5, -2, 1));
  std::vector<Rigid3> moved;
  for (const Rigid3& p : gt) moved.push_back(offset * p);
  // A straight line is degenerate for the alignment's rotation about it, but its positions still align
  // exactly: a rigidly moved straight drive has no ATE (it was reported as the 5 m offset itself when the
  // degenerate case kept the identity alignment).
  const TrajectoryErrors straight = CompareTrajectories(gt, moved);
  EXPECT_LT(straight.ate_rmse_m, 1e-9);
  EXPECT_LT(straight.ate_max_m, 1e-9);
  EXPECT_LT(straight.rpe_trans_rmse_m, 1e-9);
  std::vector<Rigid3> shifted;  // a pure 5 m shift, and two positions only: both collinear
  for (const Rigid3& p : gt) shifted.emplace_back(p.rotation, p.translation + Eigen::Vector3d(5, 0, 0));
  EXPECT_LT(CompareTrajectories(gt, shifted).ate_rmse_m, 1e-9);
  EXPECT_LT(CompareTrajectories({gt[0], gt[7]}, {shifted[0], shifted[7]}).ate_rmse_m, 1e-9);
  EXPECT_LT(CompareTrajectories({gt[3]}, {shifted[3]}).ate_rmse_m, 1e-9);
  // Collinear but not rigidly related (the estimate is 2% long): the ATE is that of the best fit, which
  // centres the 50 positions (z = 0..49): the residuals are 0.02 (z - 24.5), RMSE 0.02 sqrt((50^2 - 1) / 12).
  std::vector<Rigid3> longer;
  for (const Rigid3& p : moved)
    longer.emplace_back(p.rotation, offset * (1.02 * (offset.Inverse() * p).translation));
  EXPECT_NEAR(CompareTrajectories(gt, longer).ate_rmse_m, 0.02 * std::sqrt((50.0 * 50.0 - 1) / 12), 1e-9);
  std::vector<Rigid3> curve;
  for (int k = 0; k < 50; ++k)
    curve.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(std::sin(0.1 * k), 0.01 * k * k, k));
  std::vector<Rigid3> curve_moved;
  for (const Rigid3& p : curve) curve_moved.push_back(offset * p);
  const TrajectoryErrors e = CompareTrajectories(curve, curve_moved);
  EXPECT_LT(e.ate_rmse_m, 1e-9);
  EXPECT_LT(e.rpe_trans_rmse_m, 1e-9);
  std::vector<Rigid3> drift;
  for (const Rigid3& p : gt) drift.emplace_back(p.rotation, 1.01 * p.translation);
  EXPECT_NEAR(CompareTrajectories(gt, drift).rpe_trans_rmse_m, 0.01, 1e-12);
}

TEST(CramerRao, MaximumLikelihoodCovarianceReachesTheBound) {
  // BA with |e|^2 on the true inliers is the maximum-likelihood estimate under Gaussian noise; over 1000
  // trials (sigma = 0.5 px, N = 500, no outliers) its empirical covariance must be within 10% of the bound in
  // trace. The empirical trace of 1000 draws has a relative standard deviation of about
  // sqrt(2/1000)/sqrt(dof) < 4.5%.
  sim::Scenario s;
  s.trajectory.frames = 3;
  s.noise.sigma_px = 0.5;
  s.outliers.rate = 0.0;
  s.scene.points_per_pair = 500;
  const sim::SequenceSimulator simulator(s);
  const int trials = 1000;
  Matrix6d crlb = Matrix6d::Zero(), empirical = Matrix6d::Zero();
  std::vector<Vector6d> errors;
  Vector6d mean = Vector6d::Zero();
  for (int trial = 0; trial < trials; ++trial) {
    const sim::SimulatedPair p = simulator.SimulatePair(1, trial);
    InitReport init;
    init.success = true;
    init.method = InitMethod::kRansac;
    init.curr_from_prev =
        p.curr_from_prev;  // start at the truth: the bound is about the estimate, not the search
    for (int i = 0; i < static_cast<int>(p.matches.size()); ++i) init.inliers.push_back(i);
    RefineOptions ro;
    ro.strategy = RefineStrategy::kBundle;
    ro.estimate_covariance = false;
    const RefineReport r = Refine(p.matches, s.rig, init, ro);
    ASSERT_TRUE(r.success);
    crlb += PairCramerRaoBound(s, p) / trials;
    errors.push_back(TangentError(r.curr_from_prev, p.curr_from_prev));
    mean += errors.back() / trials;
  }
  for (const Vector6d& e : errors) empirical += (e - mean) * (e - mean).transpose() / (trials - 1);
  const double ratio = crlb.trace() / empirical.trace();
  std::printf("efficiency tr(CRLB)/tr(cov) = %.3f (rotation %.3f, translation %.3f)\n", ratio,
              crlb.topLeftCorner<3, 3>().trace() / empirical.topLeftCorner<3, 3>().trace(),
              crlb.bottomRightCorner<3, 3>().trace() / empirical.bottomRightCorner<3, 3>().trace());
  EXPECT_NEAR(ratio, 1.0, 0.10);
}

TEST(EvaluatePair, HandMadeRowsGiveTheirKnownMetrics) {
  // Ten rows, the truth says rows 0-5 are inliers. The estimate reports rows {0, 1, 2, 7} and a motion 2 cm
  // and 0.5 deg off: precision 3/4, recall 3/6, F1 = 2 (0.75 0.5) / 1.25 = 0.6.
  sim::SimulatedPair pair;
  pair.curr_from_prev = Rigid3(ExpQuaternion(Eigen::Vector3d(0, 0.02, 0)), Eigen::Vector3d(0, 0, -1));
  pair.truth.resize(10);
  pair.matches.resize(10);
  for (int i = 0; i < 10; ++i) pair.truth[i].inlier = i < 6;
  PairEstimate est;
  est.success = true;
  const Eigen::Vector3d w(0, 0, 0.5 * M_PI / 180.0);
  const Eigen::Vector3d dt(0.02, 0, 0);
  const Eigen::Quaterniond dq = ExpQuaternion(w);
  est.curr_from_prev = Rigid3(dq * pair.curr_from_prev.rotation, dq * pair.curr_from_prev.translation + dt);
  est.init.inliers = {0, 1, 2, 7};
  est.init.threshold_px = 2.0;
  est.init_ms = 1.5;
  est.refine_ms = 0.25;
  const PairMetrics m = EvaluatePair(pair, est);
  EXPECT_TRUE(m.success);
  EXPECT_NEAR(m.rot_err_deg, 0.5, 1e-9);
  EXPECT_NEAR(m.trans_err_m, (est.curr_from_prev.translation - pair.curr_from_prev.translation).norm(),
              1e-12);
  EXPECT_NEAR(m.trans_err_percent, 100.0 * m.trans_err_m / 1.0, 1e-9);
  Vector6d expected;
  expected << w, dt;
  EXPECT_LT((m.signed_error - expected).norm(), 1e-12);
  EXPECT_EQ(m.inliers_found, 4);
  EXPECT_DOUBLE_EQ(m.precision, 0.75);
  EXPECT_DOUBLE_EQ(m.recall, 0.5);
  EXPECT_NEAR(m.f1, 0.6, 1e-15);
  EXPECT_EQ(m.threshold_px, 2.0);
  EXPECT_EQ(m.init_ms, 1.5);
  EXPECT_EQ(m.refine_ms, 0.25);
  // Nothing reported: precision, recall and F1 are 0, not NaN.
  est.init.inliers.clear();
  const PairMetrics none = EvaluatePair(pair, est);
  EXPECT_EQ(none.precision, 0.0);
  EXPECT_EQ(none.f1, 0.0);
}

TEST(CramerRao, RadialGainEpisodesAndStudentTBranchesHaveTheirKnownScale) {
  // The bound of a pair against the bound built by hand from the same rows with the documented covariance
  // per row: s(u, v)^2 Sigma with s = (episode factor) (1 + gain (r / r_max)^2), and nu / (nu - 2) for
  // Student-t (the bound of a Gaussian of that covariance, as pair_metrics.h states).
  sim::Scenario s;
  s.trajectory.frames = 3;
  s.noise.sigma_px = 0.5;
  s.outliers.rate = 0.0;
  s.scene.points_per_pair = 300;
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  const Matrix6d plain = PairCramerRaoBound(s, p);
  const double r_max = 0.5 * std::hypot(s.rig.width, s.rig.height);
  auto by_hand = [&](double gain, double factor_prev, double factor_curr, double variance_factor) {
    std::vector<FisherRow> rows;
    auto cov = [&](const Eigen::Vector3d& z, double factor) {
      const double r = std::hypot(z.x() - s.rig.cx, z.z() - s.rig.cy) / r_max;
      const double scale = factor * (1 + gain * r * r);
      return Eigen::Matrix3d(scale * scale * variance_factor * 0.25 * Eigen::Matrix3d::Identity() +
                             1e-12 * Eigen::Matrix3d::Identity());
    };
    for (const auto& t : p.truth)
      if (t.inlier)
        rows.push_back({t.point_prev, cov(t.clean_prev, factor_prev), cov(t.clean_curr, factor_curr)});
    return MotionCramerRaoBound(s.rig, p.curr_from_prev, rows);
  };
  EXPECT_LT((plain - by_hand(0, 1, 1, 1)).norm(), 1e-9 * plain.norm());
  // Radial gain: every row's covariance grows, and so does the bound; it equals the hand-built one.
  sim::Scenario g = s;
  g.noise.radial_gain = 2.0;
  const Matrix6d gained = PairCramerRaoBound(g, p);
  EXPECT_LT((gained - by_hand(2.0, 1, 1, 1)).norm(), 1e-9 * gained.norm());
  EXPECT_GT(gained.trace(), 1.5 * plain.trace());
  // Episodes in both frames: every covariance scales by factor^2, so the bound does too (exactly).
  sim::SimulatedPair q = p;
  q.episode_prev = q.episode_curr = true;
  sim::Scenario e = s;
  e.noise.episode_factor = 3.0;
  EXPECT_LT((PairCramerRaoBound(e, q) - 9.0 * plain).norm(), 1e-6 * plain.norm());
  q.episode_curr = false;  // one frame only: the hand-built bound with mixed factors
  EXPECT_LT((PairCramerRaoBound(e, q) - by_hand(0, 3, 1, 1)).norm(), 1e-9 * plain.norm());
  // Student-t: its own Fisher information, (nu + 3)/(nu + 5) Sigma^-1 with Sigma the scale matrix: the bound
  // is built from Sigma (nu + 5)/(nu + 3) = 8/6 Sigma at nu = 3 (not from the covariance nu/(nu - 2) Sigma =
  // 3 Sigma).
  sim::Scenario t = s;
  t.noise.distribution = sim::NoiseDistribution::kStudentT;
  t.noise.student_t_dof = 3.0;
  EXPECT_LT((PairCramerRaoBound(t, p) - by_hand(0, 1, 1, 8.0 / 6.0)).norm(), 1e-6 * plain.norm());
  EXPECT_EQ(CramerRaoBoundName(t), "student_t(nu=3)");
  // Laplace of covariance Sigma: information 2 Sigma^-1, the bound is half the Gaussian one.
  sim::Scenario l = s;
  l.noise.distribution = sim::NoiseDistribution::kLaplace;
  EXPECT_LT((PairCramerRaoBound(l, p) - by_hand(0, 1, 1, 0.5)).norm(), 1e-6 * plain.norm());
  EXPECT_EQ(CramerRaoBoundName(l), "laplace");
  EXPECT_EQ(CramerRaoBoundName(s), "gaussian");
}

// The multivariate Student-t negative log-likelihood of a whitened 3-vector, as a Ceres loss on q = |r|^2:
// rho(q) = (nu + 3) log(1 + q / nu) (up to a constant; Ceres minimises 1/2 sum rho).
class StudentTLoss final : public ceres::LossFunction {
 public:
  explicit StudentTLoss(double nu) : nu_(nu) {}
  void Evaluate(double q, double rho[3]) const override {
    rho[0] = (nu_ + 3) * std::log1p(q / nu_);
    rho[1] = (nu_ + 3) / (nu_ + q);
    rho[2] = -(nu_ + 3) / ((nu_ + q) * (nu_ + q));
  }

 private:
  double nu_;
};

// The Gaussian scale mixture's negative log-likelihood, x2, of the whitened squared residual s: rho(s) =
// -2 log[((1 - f) e^(-s/2) + f k^-3 e^(-s/(2 k^2))) / ((1 - f) + f k^-3)].
class GaussianMixtureLoss final : public ceres::LossFunction {
 public:
  GaussianMixtureLoss(double f, double k) : f_(f), k_(k) {}
  void Evaluate(double s, double rho[3]) const override {
    const double a = (1 - f_) * std::exp(-0.5 * s), b = f_ * std::pow(k_, -3.0) * std::exp(-0.5 * s / (k_ * k_));
    const double d = a + b, n = a + b / (k_ * k_);
    const double dn = -0.5 * a - 0.5 * b / std::pow(k_, 4.0);
    rho[0] = -2.0 * std::log(d / ((1 - f_) + f_ * std::pow(k_, -3.0)));
    rho[1] = n / d;
    rho[2] = dn / d + n * n / (2 * d * d);
  }

 private:
  double f_, k_;
};

// One component of the whitened motion-only residual (a per-coordinate loss for Laplace noise).
struct MotionResidualComponent {
  MotionResidualAutoDiff full;
  int component;
  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    T all[3];
    if (!full(q, t, all)) return false;
    r[0] = all[component];
    return true;
  }
};

TEST(CramerRao, EachDistributionsOwnBoundIsReachedByItsMaximumLikelihoodEstimate) {
  // The Fisher information of each simulated distribution, checked against an efficient estimator. Known
  // points, noise on the frame-k measurements only: the motion-only maximum-likelihood fit of 300 rows (900
  // observations for 6 parameters: asymptotic) with the distribution's own negative log-likelihood -- least
  // squares (Gaussian), the multivariate t cost (Student-t, nu = 3), a smoothed L1 per whitened coordinate,
  // pseudo-Huber with b = 0.1 of the unit scale (Laplace), the mixture's own likelihood (Gaussian mixture, 25%
  // at 5x) -- has the covariance of the bound built from
  // sim::InlierNoise's information. 600 trials: the trace of an empirical 3x3 covariance has a relative
  // standard deviation of about sqrt(2 / (3 * 600)) = 3.3%; the bounds [0.88, 1.12] are 3.5 of those. The
  // Gaussian of the same covariance (the bound used before) is 2.25 times too loose for Student-t at nu = 3:
  // an efficient estimator would score 2.25.
  sim::Scenario s;
  s.trajectory.frames = 3;
  s.noise.sigma_px = 0.0;
  s.outliers.rate = 0.0;
  s.scene.points_per_pair = 300;
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  for (sim::NoiseDistribution d : {sim::NoiseDistribution::kGaussian, sim::NoiseDistribution::kStudentT,
                                   sim::NoiseDistribution::kLaplace, sim::NoiseDistribution::kGaussianMixture}) {
    sim::NoiseOptions o;
    o.distribution = d;
    o.sigma_px = 0.5;
    o.student_t_dof = 3.0;
    const sim::InlierNoise noise(o, s.rig);
    SCOPED_TRACE(noise.BoundName());
    const Eigen::Matrix3d W = noise.SquareRoot().inverse();
    std::vector<FisherRow> rows;
    for (const auto& t : p.truth)
      rows.push_back(
          {t.point_prev, 1e-12 * Eigen::Matrix3d::Identity(), noise.InverseInformation(t.clean_curr, 1.0)});
    const Matrix6d crlb = MotionCramerRaoBound(s.rig, p.curr_from_prev, rows);
    std::vector<FisherRow> gaussian_rows = rows;
    for (size_t i = 0; i < rows.size(); ++i)
      gaussian_rows[i].sigma_curr = noise.Covariance(p.truth[i].clean_curr, 1.0);
    const Matrix6d same_covariance = MotionCramerRaoBound(s.rig, p.curr_from_prev, gaussian_rows);
    const int trials = 600;
    std::vector<Vector6d> errors;
    Vector6d mean = Vector6d::Zero();
    StudentTLoss t_loss(o.student_t_dof);
    GaussianMixtureLoss mixture_loss(o.mixture_fraction, o.mixture_factor);
    ceres::SoftLOneLoss l1_loss(0.1);
    for (int trial = 0; trial < trials; ++trial) {
      Rng rng = Rng::For(11, 1, trial, RngPurpose::kInlierNoise);
      double q[4], t[3];
      Eigen::Vector4d::Map(q) = p.curr_from_prev.rotation.coeffs();
      Eigen::Vector3d::Map(t) = p.curr_from_prev.translation;
      ceres::Problem::Options po;
      po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      ceres::Problem problem(po);
      for (const auto& truth : p.truth) {
        const Eigen::Vector3d z = truth.clean_curr + noise.Draw(truth.clean_curr, 1.0, rng);
        const MotionResidualAutoDiff r{s.rig, truth.point_prev, z, W};
        if (d == sim::NoiseDistribution::kLaplace) {
          for (int c = 0; c < 3; ++c)
            problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MotionResidualComponent, 1, 4, 3>(
                                         new MotionResidualComponent{r, c}),
                                     &l1_loss, q, t);
        } else {
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<MotionResidualAutoDiff, 3, 4, 3>(new MotionResidualAutoDiff(r)),
              d == sim::NoiseDistribution::kStudentT         ? static_cast<ceres::LossFunction*>(&t_loss)
              : d == sim::NoiseDistribution::kGaussianMixture ? &mixture_loss
                                                              : nullptr,
              q, t);
        }
      }
      problem.SetManifold(q, new ceres::EigenQuaternionManifold);
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_QR;
      so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-14;
      so.max_num_iterations = 1000;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      ASSERT_TRUE(summary.IsSolutionUsable());
      const Rigid3 est(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), Eigen::Vector3d(t[0], t[1], t[2]));
      errors.push_back(TangentError(est, p.curr_from_prev));
      mean += errors.back() / trials;
    }
    Matrix6d cov = Matrix6d::Zero();
    for (const Vector6d& e : errors) cov += (e - mean) * (e - mean).transpose() / (trials - 1);
    const double eff_rot = crlb.topLeftCorner<3, 3>().trace() / cov.topLeftCorner<3, 3>().trace();
    const double eff_trans = crlb.bottomRightCorner<3, 3>().trace() / cov.bottomRightCorner<3, 3>().trace();
    std::printf(
        "%s: efficiency rotation %.3f, translation %.3f; against the same-covariance Gaussian bound %.3f\n",
        noise.BoundName().c_str(), eff_rot, eff_trans,
        same_covariance.bottomRightCorner<3, 3>().trace() / cov.bottomRightCorner<3, 3>().trace());
    // No estimator beats the bound (within the Monte-Carlo error), and the ML fit comes close to it. The L1
    // fit of Laplace rows stays a little below it at this size (measured 0.92 and 0.88: the finite-sample
    // inefficiency of least absolute deviations, which falls as N grows), hence its lower bound of 0.8.
    const double floor = d == sim::NoiseDistribution::kLaplace ? 0.8 : 0.88;
    EXPECT_GT(eff_rot, floor);
    EXPECT_LT(eff_rot, 1.12);
    EXPECT_GT(eff_trans, floor);
    EXPECT_LT(eff_trans, 1.12);
    // The bound of the Gaussian with the same covariance is exceeded by the heavy-tailed ML fits: not a
    // bound.
    if (d != sim::NoiseDistribution::kGaussian) {
      const double old_efficiency =
          same_covariance.bottomRightCorner<3, 3>().trace() / cov.bottomRightCorner<3, 3>().trace();
      EXPECT_GT(old_efficiency, 1.5);
    }
  }
}

}  // namespace
}  // namespace noisevo::eval
