// Sliding-window BA (refine/window_bundle.h): exact data stays exact, a window of two is two-view BA, the
// dedicated solver and Ceres reach the same minimum with every loss, and the estimate sits at the window's
// Cramer-Rao bound on Gaussian noise.
#include "estimators/refine/window_bundle.h"

#include <gtest/gtest.h>

#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/refine/ceres_backend.h"
#include "estimators/refine/pair_lm.h"

namespace noisevo {
namespace {

// The error of a pose in the (w, t) tangent: R = Exp(w) R_true, t = Exp(w) t_true + dt.
Vector6d PoseError(const Rigid3& estimate, const Rigid3& truth) {
  const Eigen::Quaterniond dq = estimate.rotation * truth.rotation.conjugate();
  Vector6d e;
  e << LogQuaternion(dq), estimate.translation - dq * truth.translation;
  return e;
}

// A KITTI-like window: K frames 1 m apart with a slight turn, points 4..60 m ahead, each seen by a run of at
// least two consecutive frames (its track), observed with Gaussian noise sigma and, with probability
// `outliers`, replaced by a uniform image point of the same row's disparity range.
struct Window {
  StereoRig rig = KittiRig();
  WindowState truth;
  std::vector<WindowObservation> obs;
};

Window MakeWindow(int frames, int points, double sigma, double outliers, std::uint64_t seed) {
  Window w;
  Rng rng = Rng::For(seed, 0, 0, RngPurpose::kTest);
  for (int f = 0; f < frames; ++f) {
    const Eigen::Vector3d wt(0.02 * f, 0.01 * f, 0.003 * f);
    const Eigen::Quaterniond q = ExpQuaternion(Eigen::Vector3d(0.002 * f, 0.01 * f, 0.001 * f));
    // cam_f_from_ref: the camera at (wt_x, wt_y, f) in frame 0, looking ahead.
    w.truth.cam_from_ref.push_back(Rigid3(q, -(q * Eigen::Vector3d(wt.x(), wt.y(), 1.0 * f))));
  }
  while (static_cast<int>(w.truth.points.size()) < points) {
    const double depth = rng.Uniform(4.0, 60.0);
    const Eigen::Vector3d X(rng.Uniform(-0.8, 0.8) * depth, rng.Uniform(-0.2, 0.25) * depth, depth + frames);
    const int first = static_cast<int>(rng.UniformInt(frames - 1));
    const int last = first + 1 + static_cast<int>(rng.UniformInt(frames - 1 - first));
    std::vector<WindowObservation> track;
    bool visible = true;
    for (int f = first; f <= last && visible; ++f) {
      const Eigen::Vector3d Y = w.truth.cam_from_ref[f] * X;
      const Eigen::Vector3d z = w.rig.Project(Y);
      visible = Y.z() > 1.0 && w.rig.InBothImages(z);
      WindowObservation o;
      o.point = static_cast<int>(w.truth.points.size());
      o.frame = f;
      o.z = z + sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
      if (rng.Uniform01() < outliers)
        o.z = Eigen::Vector3d(rng.Uniform(0, 1241), 0, rng.Uniform(0, 376)),
        o.z.y() = o.z.x() - rng.Uniform(1, 80);
      track.push_back(o);
    }
    if (!visible) continue;
    w.truth.points.push_back(X);
    w.obs.insert(w.obs.end(), track.begin(), track.end());
  }
  return w;
}

// A start away from the truth: every free pose moved by ~scale (0.3 deg, 5 cm), every point by ~scale 2%.
WindowState Perturbed(const WindowState& s, std::uint64_t seed, double scale = 1.0) {
  Rng rng = Rng::For(seed, 1, 0, RngPurpose::kTest);
  WindowState p = s;
  for (size_t f = 1; f < p.cam_from_ref.size(); ++f) {
    Vector6d d;
    for (int k = 0; k < 3; ++k) d(k) = scale * 0.005 * rng.Normal(), d(k + 3) = scale * 0.05 * rng.Normal();
    p.cam_from_ref[f] = Rigid3::FromTangent(d) * p.cam_from_ref[f];
  }
  for (Eigen::Vector3d& X : p.points) X *= 1.0 + scale * 0.02 * rng.Normal();
  return p;
}

// Starts at each point's first stereo triangulation and the true poses perturbed, as the VO loop does.
WindowState TriangulatedStart(const Window& w, std::uint64_t seed) {
  WindowState s = Perturbed(w.truth, seed);
  std::vector<char> done(s.points.size(), 0);
  for (const WindowObservation& o : w.obs) {
    Eigen::Vector3d Y;
    if (done[o.point] || !w.rig.Triangulate(o.z, &Y) || Y.z() < 1.0 || Y.z() > 200.0) continue;
    s.points[o.point] = s.cam_from_ref[o.frame].Inverse() * Y;
    done[o.point] = 1;
  }
  return s;
}

TEST(WindowBundle, ExactDataStaysExactAndIsFoundFromAPerturbedStart) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Window w = MakeWindow(5, 150, 0.0, 0.0, seed);
    WindowState s = Perturbed(w.truth, seed);
    WindowWorkspace ws;
    const SolverSummary r =
        SolveWindowLevenbergMarquardt(w.obs, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &s, &ws);
    ASSERT_TRUE(r.usable) << r.message;
    EXPECT_LT(r.final_cost, 1e-16);
    for (int f = 0; f < 5; ++f) EXPECT_LT(PoseError(s.cam_from_ref[f], w.truth.cam_from_ref[f]).norm(), 1e-9);
    for (size_t p = 0; p < s.points.size(); ++p) EXPECT_LT((s.points[p] - w.truth.points[p]).norm(), 1e-7);
    // At the truth it does not move.
    WindowState t = w.truth;
    ASSERT_TRUE(
        SolveWindowLevenbergMarquardt(w.obs, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &t, &ws)
            .usable);
    for (int f = 0; f < 5; ++f)
      EXPECT_LT(PoseError(t.cam_from_ref[f], w.truth.cam_from_ref[f]).norm(), 1e-12);
  }
}

TEST(WindowBundle, AWindowOfTwoIsTwoViewBundleAdjustment) {
  const RobustLoss losses[] = {RobustLoss::Squared(), RobustLoss::TruncatedQuadratic(2.0),
                               RobustLoss::Cauchy()};
  for (const RobustLoss& loss : losses) {
    const Window w = MakeWindow(2, 200, 0.5, 0.1, 7);
    std::vector<RefineRow> rows(w.truth.points.size());
    for (const WindowObservation& o : w.obs)
      (o.frame == 0 ? rows[o.point].z_prev : rows[o.point].z_curr) = o.z;
    const WindowState start = TriangulatedStart(w, 7);
    for (size_t p = 0; p < rows.size(); ++p) rows[p].point = start.points[p];
    Rigid3 motion = start.cam_from_ref[1];
    std::vector<Eigen::Vector3d> points;
    BundleWorkspace bws;
    const SolverSummary ba = SolveBundleLevenbergMarquardt(rows, w.rig, Eigen::Matrix3d::Identity(), loss, false, {},
                                                    &motion, &points, &bws);
    WindowState s = start;
    WindowWorkspace ws;
    const SolverSummary win =
        SolveWindowLevenbergMarquardt(w.obs, w.rig, Eigen::Matrix3d::Identity(), loss, {}, &s, &ws);
    ASSERT_TRUE(ba.usable && win.usable);
    EXPECT_NEAR(win.final_cost, ba.final_cost, 1e-9 * ba.final_cost);
    EXPECT_LT(PoseError(s.cam_from_ref[1], motion).norm(), 1e-9);
    for (size_t p = 0; p < rows.size(); ++p)
      EXPECT_LT((s.points[p] - points[p]).norm(), 1e-6 * points[p].norm());
  }
}

TEST(WindowBundle, TheDedicatedSolverAndCeresReachTheSameMinimumWithEveryLoss) {
  const RobustLoss losses[] = {RobustLoss::Squared(),
                               RobustLoss::TruncatedQuadratic(2.0),
                               RobustLoss::GaussianUniform(0.8, 3 * std::log(0.25), 1241.0 * 376 * 80),
                               RobustLoss::PseudoHuber(1.0),
                               RobustLoss::Cauchy(),
                               RobustLoss::MagsacPlusPlus(2.0)};
  RefineOptions ceres_options;
  ceres_options.tolerance = 1e-14;
  SolverSettings tight;
  tight.function_tolerance = tight.gradient_tolerance = tight.parameter_tolerance = 1e-14;
  tight.max_iterations = ceres_options.max_iterations = 200;
  for (std::uint64_t seed = 11; seed <= 13; ++seed)
    for (const RobustLoss& loss : losses) {
      // Outliers for the losses that bound their influence. (The pseudo-Huber's linear tails let gross
      // outliers drag a window's last poses away: both solvers follow the same path there, but it does not
      // converge.)
      const bool bounded = !loss.IsSquared() && loss.kind != RobustLoss::Kind::kPseudoHuber;
      const double outliers = bounded ? 0.1 : 0.0;
      const Window w = MakeWindow(5, 120, 0.5, outliers, seed);
      Eigen::Matrix3d W = Eigen::Matrix3d::Identity();
      if (loss.kind == RobustLoss::Kind::kGaussianUniform) W /= 0.5;
      // From the truth perturbed: a robust cost has local minima, and both solvers must find the one nearest.
      WindowState a = Perturbed(w.truth, seed, 0.2);
      WindowState b = a;
      WindowWorkspace ws;
      const SolverSummary ra = SolveWindowLevenbergMarquardt(w.obs, w.rig, W, loss, tight, &a, &ws);
      const SolverSummary rb = SolveWindowCeres(w.obs, w.rig, W, loss, ceres_options, &b);
      ASSERT_TRUE(ra.usable && rb.usable) << ra.message << " / " << rb.message;
      EXPECT_NEAR(ra.initial_cost, rb.initial_cost, 1e-9 * rb.initial_cost);
      EXPECT_NEAR(ra.final_cost, rb.final_cost, 1e-9 * rb.final_cost) << static_cast<int>(loss.kind);
      for (int f = 1; f < 5; ++f)
        EXPECT_LT(PoseError(a.cam_from_ref[f], b.cam_from_ref[f]).norm(), 1e-7)
            << "loss " << static_cast<int>(loss.kind) << " seed " << seed << " frame " << f;
    }
}

TEST(WindowBundle, EachPoseIsEfficientAgainstTheWindowCramerRaoBound) {
  // Gaussian noise, sigma = 0.5 px: the bound is the inverse of the window's Fisher information at the truth
  // (WindowInformation with W = I / sigma). The efficiency tr(CRLB_t) / MSE_t of each frame's translation
  // over 300 trials has a relative standard error of about sqrt(2 / (3 * 300)) = 5%, so 0.9 is 2 errors
  // below 1.
  const double sigma = 0.5;
  const int frames = 5, trials = 300;
  const Window geometry = MakeWindow(frames, 150, 0.0, 0.0, 21);
  Eigen::MatrixXd information;
  ASSERT_TRUE(WindowInformation(geometry.obs, geometry.rig, Eigen::Matrix3d::Identity() / sigma,
                                RobustLoss::Squared(), geometry.truth, &information));
  const Eigen::MatrixXd crlb = information.inverse();
  std::vector<double> mse(frames, 0.0);
  WindowWorkspace ws;
  for (int trial = 0; trial < trials; ++trial) {
    Window w = geometry;
    Rng rng = Rng::For(99, 0, static_cast<std::uint64_t>(trial), RngPurpose::kTest);
    for (WindowObservation& o : w.obs)
      o.z += sigma * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    WindowState s = w.truth;
    ASSERT_TRUE(
        SolveWindowLevenbergMarquardt(w.obs, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &s, &ws)
            .usable);
    for (int f = 1; f < frames; ++f)
      mse[f] += PoseError(s.cam_from_ref[f], w.truth.cam_from_ref[f]).tail<3>().squaredNorm() / trials;
  }
  for (int f = 1; f < frames; ++f) {
    const double bound = crlb.block<3, 3>(6 * (f - 1) + 3, 6 * (f - 1) + 3).trace();
    EXPECT_GT(bound / mse[f], 0.9) << "frame " << f;
    EXPECT_LT(bound / mse[f], 1.15) << "frame " << f;  // above 1 only by sampling error
  }
}

TEST(WindowBundle, BadInputIsAFailedSolveNotACrash) {
  Window w = MakeWindow(3, 30, 0.5, 0.0, 5);
  WindowWorkspace ws;
  WindowState s = w.truth;
  std::vector<WindowObservation> bad = w.obs;
  bad[0].frame = 3;
  EXPECT_FALSE(
      SolveWindowLevenbergMarquardt(bad, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &s, &ws)
          .usable);
  EXPECT_FALSE(
      SolveWindowCeres(bad, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &s).usable);
  bad = w.obs;
  bad[1].z.x() = NAN;
  EXPECT_FALSE(
      SolveWindowLevenbergMarquardt(bad, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &s, &ws)
          .usable);
  s.points[w.obs[0].point].z() = -5.0;  // behind every camera
  EXPECT_FALSE(
      SolveWindowLevenbergMarquardt(w.obs, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &s, &ws)
          .usable);
  WindowState one;
  one.cam_from_ref.push_back(Rigid3::Identity());
  EXPECT_FALSE(
      SolveWindowLevenbergMarquardt({}, w.rig, Eigen::Matrix3d::Identity(), RobustLoss::Squared(), {}, &one, &ws)
          .usable);
}

}  // namespace
}  // namespace noisevo
