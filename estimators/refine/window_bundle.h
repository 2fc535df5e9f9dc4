// Sliding-window bundle adjustment over feature tracks (beyond the paper, which refines each pair on its
// own): the K poses of a window and the points of the tracks seen in it, refined together.
//
// The window works in the coordinates of its oldest frame: pose 0 is the gauge, held fixed (at the identity
// when the window is built by the VO loop), and every point X is in frame-0 coordinates. An observation o of
// point p in frame f costs, as in two-view BA (paper eq. error_svo, one 3-vector view),
//   r_o = W (z_o - pi(R_f X_p + t_f)),   cost = 1/2 sum_o w_o^2 rho(|r_o|^2),
// with W the noise model's whitening and rho its loss (refine/losses.h): every initialiser's fitted model
// serves. So a window of two frames is exactly two-view BA (a test checks it).
//
// The dedicated solver (SolveWindowLevenbergMarquardt) is the Levenberg-Marquardt of refine/pair_lm.h (the same
// trust region, tolerances and terminations) on the iteratively reweighted normal equations. Each
// observation touches one pose and one point, so the poses' own block is block-diagonal; the points are
// eliminated by the Schur complement point by point,
//   S = H_ff + D_f - sum_p sum_{a, b in obs(p)} H_fa,p (H_pp + D_p)^-1 H_p,fb,
//   b = g_f - sum_p sum_{a in obs(p)} H_fa,p (H_pp + D_p)^-1 g_p,
// into the 6(K-1) reduced system S dx = -b (dense: in a sliding window nearly every pair of poses shares a
// point), solved by LDLT, and dp = -(H_pp + D_p)^-1 (g_p + sum_a H_p,fa dx_fa) by back-substitution. One pass
// over the observations evaluates residuals, Jacobians and blocks; the reduction is a second pass over the
// points with their observations contiguous. Both are linear in the observations (a point's cost is
// quadratic in its own track length, at most K^2); the buffers are sized once per solve, none per iteration.
// Ceres (SolveWindowCeres, refine/ceres_backend.h) is the reference it is tested against.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/pair_lm.h"
#include "estimators/refine/losses.h"

namespace noisevo {

struct WindowObservation {
  int point = -1;                               // index into WindowState::points
  int frame = -1;                               // 0 .. K-1; frame 0 is the gauge
  Eigen::Vector3d z = Eigen::Vector3d::Zero();  // (uL, uR, v)
  double weight = 1.0;  // the LIBVISO2 weight (1 when off); 0 leaves the observation out of the cost
};

struct WindowState {
  std::vector<Rigid3> cam_from_ref;     // K poses; [0] is held fixed
  std::vector<Eigen::Vector3d> points;  // frame-0 coordinates
};

// The solver's buffers, sized once per solve (Prepare), reused by every iteration and by later solves of the
// same size.
struct WindowWorkspace {
  struct Blocks {
    std::vector<Eigen::Matrix<double, 6, 3>> hfp;  // per observation: H_f,p
    std::vector<Eigen::Matrix3d> hpp;              // per point
    std::vector<Eigen::Vector3d> gp;
    std::vector<Matrix6d> hff;  // per frame (frame 0's unused)
    std::vector<Vector6d> gf;
    double cost = 0.0;
    double weighted_r2 = 0.0;    // sum c |r|^2 (the residual scale)
    int weighted_residuals = 0;  // 3 per observation with c > 0
  };
  std::vector<int> order;        // observation indices grouped by point
  std::vector<int> point_begin;  // point p's observations: order[point_begin[p] .. point_begin[p + 1])
  Blocks current, trial;
  std::vector<Eigen::Matrix3d> pinv;  // (H_pp + D_p)^-1 of the last step
  std::vector<Eigen::Vector3d> dp, trial_points;
  std::vector<Rigid3> trial_poses;
  Eigen::MatrixXd S;
  Eigen::VectorXd b, dx;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  // Groups the observations by point and sizes every buffer. False when an observation names a point or
  // frame out of range.
  bool Prepare(const std::vector<WindowObservation>& obs, int frames, int points);
};

// Refines `state` in place (when usable). Failure when an observation is out of range, the start puts a
// point at or behind a camera, or fewer than two frames.
SolverSummary SolveWindowLevenbergMarquardt(const std::vector<WindowObservation>& obs, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss,
                                     const SolverSettings& settings, WindowState* state, WindowWorkspace* ws);

// The window's information for the free poses 1..K-1 (6(K-1) square, tangent (w, t) per pose as in
// Rigid3), points marginalised: the solver's undamped reduced system at `state`. With the squared loss and W
// = Sigma^-1/2 at the true state it is the Fisher information of the window (its inverse the Cramer-Rao
// bound of every pose at once); at a solution, times the residual scale, the covariance's inverse. False
// when a point is at or behind a camera or an observation is out of range.
bool WindowInformation(const std::vector<WindowObservation>& obs, const StereoRig& rig,
                       const Eigen::Matrix3d& W, const RobustLoss& loss, const WindowState& state,
                       Eigen::MatrixXd* information, double* weighted_r2 = nullptr,
                       int* residual_dof = nullptr);

// The squared whitened residual |W (z - pi(R_f X_p + t_f))|^2 of one observation; +inf at or behind the
// camera. For re-classification.
double WindowSquaredResidual(const WindowObservation& o, const StereoRig& rig, const Eigen::Matrix3d& W,
                             const WindowState& state);

}  // namespace noisevo
