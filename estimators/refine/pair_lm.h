// The dedicated refinement core: Levenberg-Marquardt for the small problems of frame-to-frame stereo VO,
// with analytic Jacobians and no allocation per iteration (Ceres, refine.cc's other back end, is the
// reference it is tested against: the same minimum on random problems with every loss).
//
//   motion only   6 parameters, the 6x6 normal equations accumulated row by row;
//   two-view BA   6 motion + 3 per point; each row's 3x3 point block is eliminated (Schur complement) into a
//                 6x6 reduced system, and the points are recovered by back-substitution.
//
// Residuals (paper eq. error_svo): r = W (z - pi(Y_view)), one 3-vector per view, W the whitening (identity,
// or Sigma^-1/2 for a noise model). The cost is 1/2 sum_i w_i^2 rho(|r_i|^2) (Ceres' convention; w_i the
// LIBVISO2 weight, 1 when off), with rho the fitted model's loss (refine/losses.h), per view, or per row on
// both views together (`joint`: the d = 6 Cauchy of BA + inlier noise).
//
// The motion is perturbed on the left, in the tangent (w, t) of Rigid3: R <- Exp(w) R, t <- Exp(w) t + dt,
// so dY_curr = -[Y_curr]x w + dt. The normal equations are the iteratively reweighted ones, H = sum w^2 rho'
// J^T J and g = sum w^2 rho' J^T r: the same as Ceres' for losses with rho'' <= 0 (its curvature correction
// is off there), and their stationary points are those of the cost.
//
// The trust region follows Ceres' Levenberg-Marquardt: damping diag(H)/radius (diag clamped to [1e-6,
// 1e32]), radius 1e4 at the start, a step is taken when it achieves 1e-3 of its predicted decrease, radius /=
// max(1/3, 1 - (2 rho - 1)^3) after a taken step, halved (then quartered, ...) after a rejected one. It stops
// (CONVERGENCE) when a step changes the cost by at most function_tolerance x cost, is shorter than
// parameter_tolerance x (|x| + parameter_tolerance), or the gradient's max-norm is below gradient_tolerance;
// NO_CONVERGENCE at max_iterations (still usable, as in Ceres); FAILURE when the start cannot be evaluated (a
// point at or behind a camera) or five linear solves in a row fail. A step that puts a point at or behind a
// camera is rejected like one that raises the cost.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimators/geometry/enum_names.h"
#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/bundle_kernel.h"
#include "estimators/refine/losses.h"

namespace noisevo {

// One row to refine: its measurements in both frames, its point triangulated in frame k-1 (the fixed point
// of motion-only refinement, BA's start) and its LIBVISO2 weight (mean-normalised; 1 when off).
struct RefineRow {
  int input_row = -1;
  Eigen::Vector3d z_prev, z_curr, point;
  double weight = 1.0;
  // Motion only, the residual's propagated noise model (robust/residual_noise.h): r = row_whitening W e,
  // W the solve's whitening. BA ignores it (it models the frame k-1 point itself).
  bool whitened = false;
  Eigen::Matrix3d row_whitening = Eigen::Matrix3d::Identity();
};

struct SolverSettings {
  int max_iterations = 50;
  double function_tolerance = 1e-12;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
};

// How a solve ended, in Ceres' terms: NO_CONVERGENCE (the iteration limit) is still a usable solution.
enum class Termination { kConvergence, kNoConvergence, kFailure };
template <>
struct EnumNameTable<Termination> {
  static constexpr std::pair<Termination, const char*> kNames[] = {{Termination::kConvergence, "CONVERGENCE"},
                                                                   {Termination::kNoConvergence, "NO_CONVERGENCE"},
                                                                   {Termination::kFailure, "FAILURE"}};
};

// What a solve did, in the same terms for both back ends.
struct SolverSummary {
  bool usable = false;  // kConvergence or kNoConvergence
  Termination termination = Termination::kFailure;
  std::string message;
  double initial_cost = 0.0, final_cost = 0.0;  // 1/2 sum w^2 rho
  int iterations = 0;                           // 1 + the steps tried (Ceres' count, iteration 0 included)
};

// Motion only: the points stay at row.point. `motion` is the start and, when usable, the solution.
SolverSummary SolveMotionLevenbergMarquardt(const std::vector<RefineRow>& rows, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss,
                                     const SolverSettings& settings, Rigid3* motion);

// Motion only under the residual's propagated noise model (robust/residual_noise.h): each round whitens the rows
// at the current motion and solves, until a solve moves the motion less than 1e-7 (rad + m: the whitening
// changes by ~1e-7 relative there; *settled) or after max_rounds solves. The rows are put in kernel form once;
// a round rewrites only their whitening. On return each row holds the whitening of the last solve.
SolverSummary SolveMotionPropagatedLevenbergMarquardt(std::vector<RefineRow>* rows, const StereoRig& rig,
                                               const Eigen::Matrix3d& W, const RobustLoss& loss,
                                               const SolverSettings& settings, int max_rounds, Rigid3* motion,
                                               bool* settled);

// The motion-only Gauss-Newton information at `motion` for the covariance: H = sum w^2 rho'(|r|^2) A^T A (the
// solver's normal matrix), the weighted squared residuals sum w^2 rho' |r|^2 and the number of residual
// scalars with weight (3 per row with rho' > 0). False, and nothing written, when a point is at or behind a
// camera.
bool MotionInformation(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                       const RobustLoss& loss, const Rigid3& motion, Matrix6d* H, double* weighted_r2,
                       int* residuals);

// The same for two-view BA at (motion, points), the points marginalised: H = H_mm - sum H_mp H_pp^-1 H_pm
// (the solver's undamped reduced system), the weighted squared residuals of both views and the residual
// scalars with weight less the points' 3 per row. False, and nothing written, when a point is at or behind a
// camera.
bool BundleInformation(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                       const RobustLoss& loss, bool joint, const Rigid3& motion,
                       const std::vector<Eigen::Vector3d>& points, Matrix6d* H, double* weighted_r2,
                       int* residual_dof);

// The rows' measurements in the bundle kernels' form (refine/bundle_kernel.h), padded to a multiple of 4.
void FillBundleRows(const std::vector<RefineRow>& rows, BundleRowsSoA* soa);

// The bundle kernels' buffers, kept between calls so that a sequence of solves (BA + inlier noise)
// allocates once.
struct BundleWorkspace {
  BundleRowsSoA rows;              // the rows' measurements in the kernels' form
  BundleBlocksSoA current, trial;  // the blocks at the current point and at the trial step
  SymmetricBlocksSoA pinv;         // (H_pp + D_p)^-1 per row
  std::vector<Eigen::Vector3d> trial_points;
  void Resize(size_t n);
};

// Two-view BA. `points` (one per row, frame k-1) is the start; when empty, row.point is.
SolverSummary SolveBundleLevenbergMarquardt(const std::vector<RefineRow>& rows, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss, bool joint,
                                     const SolverSettings& settings, Rigid3* motion,
                                     std::vector<Eigen::Vector3d>* points, BundleWorkspace* workspace);

}  // namespace noisevo
