// The sliding window of the VO loop (RefineStrategy::kWindow, kWindowNoise): after pair k is estimated and
// refined by two-view BA (+ inlier noise), the last K frames k-K+1 .. k and the feature tracks seen in them
// are refined together (refine/window_bundle.h).
//
// - Observations: each pair's refined rows (the inliers for the inliers-only costs, every usable row for the
//   robust ones, as the pair's refinement chose), one observation per (track, frame): a track's frame-j
//   measurement is the same feature in pairs j and j+1, so it enters once. A track joins its pairs only
//   through their inliers: a track is a chain of temporal matches, and one wrong match in it (an outlier of
//   its pair) joins two different scene points, so a track that was rejected by a pair (or skipped one)
//   starts a new point after it, and a robust cost's outlier row is a point of its own, as is a row
//   without a track.
// - Start: the chained poses, the points of the first pair in the window that saw them (its two-view BA
//   points, frame k-1), moved into the window's frame (its oldest).
// - Cost: the newest pair's fitted noise model, as that pair's refinement used it (RefinementCostOf); with
//   LIBVISO2 weights, each observation's own weight (mean-normalised over the window).
// - Outliers, for the threshold kinds (RANSAC, MSAC, AC-RANSAC, MAGSAC++'s cut) under the two-view
//   classification: each observation is re-classified by its window residual, |r| < T, and the window is
//   solved again on the new set until it stops changing (at most max_reclassifications rounds). The robust
//   kinds keep every observation and their own loss.
// - kWindowNoise: the inlier covariance Sigma of the Cauchy (Student-t, the pair's nu) is fitted over the
//   window by EM with the points marginalised, as the pair's restricted EM (refine/inlier_noise_em.h): E-step
//   u_o = (nu + 3) / (nu + e_o' Sigma^-1 e_o), V_p = (sum_o w_o^2 u_o J_o' Sigma^-1 J_o)^-1 per point (J_o =
//   d pi / d X), M-step Sigma = sum_o w_o^2 u_o (e_o e_o' + J_o V_p J_o') / sum_o w_o^2 (the J V J' terms put
//   back the spread the point absorbed: no Neyman-Scott bias). Each round improves the window under the new
//   Sigma by a few warm-started iterations (a generalised EM), the last solves it fully (at most
//   kWindowEmRounds). It starts from the previous window's Sigma (plain EM converges linearly, ~0.84 a
//   round), the first window from the newest pair's.
// - The output is a fixed-lag smoother's: pair j's motion is taken from the window in which it sits in the
//   middle, the window whose newest frame is j + lag, lag = floor((K - 2) / 2) (K = 5: frames j-3 .. j+1, two
//   past frames and one future), not from the last window that moves frame j (where frame j-1 is the gauge
//   and only future frames inform it). The window's Cramer-Rao bound on the relative motion says why: on the
//   simulator's KITTI-like tracks, 0.90 of the pair's bound in the middle against 0.94 at the gauge
//   (docs/refinement.md). The trajectory is the chain of these motions (Finish); the last `lag` pairs come
//   from the last window.
// - Old frames leave by being dropped: the oldest frame of the window is held fixed (the gauge) at its last
//   estimate, and nothing is kept of the frames before it (no marginalisation prior). This is the local BA of
//   ORB-SLAM2 (fixed keyframes) rather than the marginalisation of DSO or basalt.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/refine.h"
#include "estimators/refine/window_bundle.h"

namespace noisevo {

constexpr int kWindowEmRounds = 20;
constexpr double kWindowEmTolerance = 1e-3;  // relative change of Sigma (Frobenius) that ends the EM
constexpr int kWindowEmSolveIterations = 4;  // per EM round but the last

// What the window did after pair k.
struct WindowReport {
  bool solved = false;
  std::string failure;  // why the poses were left as the pairs gave them
  int frames = 0, points = 0, observations = 0;
  int inliers = 0;     // observations with weight after re-classification
  int iterations = 0;  // of the last solve
  int reclassifications = 0, em_iterations = 0;
  std::string termination;
  double initial_cost = 0, final_cost = 0;
  Eigen::Matrix3d sigma =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());  // kWindowNoise
  double ms = 0;
};

class SlidingWindow {
 public:
  SlidingWindow(const StereoRig& rig, const RefineOptions& options) : rig_(rig), options_(options) {}

  // Adds pair k (frames k-1 -> k: its matches and refinement; `success` false for a pair that failed, which
  // brings no observations) and refines the window. `world_from_cam` holds frames 0..k; the window's free
  // frames are overwritten with their refined poses when the solve succeeds.
  WindowReport Add(int k, const std::vector<StereoMatch>& matches, const RefineReport& refine, bool success,
                   std::vector<Rigid3>* world_from_cam);

  // After the last pair: rewrites `world_from_cam` (frames 0..last) as the chain of each pair's output
  // motion.
  void Finish(std::vector<Rigid3>* world_from_cam);

  // Pair k - lag is output after pair k's window.
  static int OutputLag(int window_frames) { return std::max(0, (window_frames - 2) / 2); }

 private:
  struct Row {
    Eigen::Vector3d z_prev, z_curr, point_prev;  // point_prev: the pair's BA point, frame k-1
    std::int64_t track = -1;
  };
  struct Pair {
    int k = 0;
    std::vector<Row> rows;
  };
  StereoRig rig_;
  RefineOptions options_;
  void Finalise(int j, const std::vector<Rigid3>& world_from_cam);

  std::deque<Pair> pairs_;  // the pairs inside the window, oldest first
  int unlinked_frame_ = 0;  // the last frame k whose pair had fewer than 4 rows: no window reaches before it
  WindowWorkspace workspace_;
  std::vector<Rigid3> output_;  // per pair j: its output curr_from_prev (Finalise)
  Eigen::Matrix3d window_sigma_ =
      Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());  // last EM's
};

}  // namespace noisevo
