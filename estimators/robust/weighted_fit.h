// Weighted least-squares motion on prepared rows: the non-minimal fit that local optimisation (LO-RANSAC)
// and MAGSAC++'s IRLS polish call.
//
//   minimise over X = (R, t):  sum_i w_i |z_i - pi(R Y_i + t)|^2      (w_i >= 0; rows with w_i = 0 are skipped)
//
// Levenberg-Marquardt from `start` on the left tangent (X <- (Exp(w), dt) X), the same Jacobian as ERODE and
// the refinement core (d pi / d Y_curr [-[Y_curr]x | I]). The normal equations and the cost are the motion
// refinement's four-lane kernels (kernels/motion_kernel.h) over the weighted rows. It runs once per new best
// model, never per hypothesis; local optimisation builds the kernels' rows once per loop.
#pragma once

#include <Eigen/Cholesky>
#include <algorithm>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/so3.h"
#include "estimators/kernels/motion_kernel.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

// One damped Gauss-Newton (Levenberg-Marquardt) step on the left tangent, shared by ERODE's IRLS and the
// weighted fit: solves (H + mu diag(H)) delta = g, tries X <- (Exp(w), dt) X, and keeps the first candidate
// with cost_of(candidate) < *cost (mu / 3 on success, x 4 on failure, x 10 on a non-finite step). Returns
// false when no damping up to 1e10 descends (a minimum); *converged is set when the gain or the step is
// negligible (1e-12 relative).
template <typename CostOf>
bool DampedStep(const Matrix6d& H, const Vector6d& g, CostOf cost_of, Rigid3* X, double* cost, double* mu,
                bool* converged) {
  while (*mu < 1e10) {
    Matrix6d Hd = H;
    Hd.diagonal() *= (1.0 + *mu);
    const Vector6d delta = Hd.ldlt().solve(g);
    if (!delta.allFinite()) {
      *mu *= 10;
      continue;
    }
    const Eigen::Quaterniond dq = ExpQuaternion(delta.head<3>());
    const Rigid3 candidate(dq * X->rotation, dq * X->translation + delta.tail<3>());
    const double candidate_cost = cost_of(candidate);
    if (candidate_cost < *cost) {
      *converged = *cost - candidate_cost < 1e-12 * *cost || delta.norm() < 1e-12;
      *X = candidate;
      *cost = candidate_cost;
      *mu = std::max(*mu / 3.0, 1e-10);
      return true;
    }
    *mu *= 4.0;
  }
  return false;
}

struct WeightedFit {
  Rigid3 curr_from_prev;
  double cost = 0.0;  // sum w_i |e_i|^2 at curr_from_prev
  int iterations = 0;
  bool ok = false;  // false: fewer than 3 weighted rows in front of the camera, or no finite step
};

// `weights`: m.size() values (m.weight is not applied: the caller folds it in when it wants it).
WeightedFit FitMotionWeighted(const PreparedMatches& m, const Rigid3& start, const double* weights,
                              int max_iterations);

// The prepared rows in the motion kernels' form, each with its whitening (robust/residual_noise.h) when m is
// whitened.
MotionRowsSoA MotionRowsOfPrepared(const PreparedMatches& m);

// The same fit on rows in kernel form, over the rows `active` (indices into m's rows) with weights[i] > 0
// (finite).
WeightedFit FitMotionWeighted(const MotionRowsSoA& rows, const StereoRig& rig, const Rigid3& start,
                              const double* weights, const std::vector<int>& active, int max_iterations);

}  // namespace noisevo
