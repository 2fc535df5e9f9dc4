// Ceres Solver as refinement's reference back end (RefineOptions::backend = kCeres): motion only and two-view
// BA, the same costs as the dedicated core (refine/pair_lm.h), analytic Jacobians or, with
// RefineOptions::autodiff, automatic ones. Tests show both back ends reach the same minimum.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/pair_lm.h"
#include "estimators/refine/refine.h"
#include "estimators/refine/window_bundle.h"

namespace noisevo {

// Motion only: the rows' points fixed, each row's residual whitened by model.whitening (times its own
// row_whitening when set) under model.loss, weighted by w^2 when options.viso2_weights.
SolverSummary SolveMotionCeres(const std::vector<RefineRow>& rows, const StereoRig& rig, const RefinementCost& model,
                               const RefineOptions& options, Rigid3* motion);

// Two-view BA from and into (motion, points); `joint`: one loss on both views of a row (a d = 6 block), as BA
// + inlier noise's Cauchy. Points are eliminated first (DENSE_SCHUR).
SolverSummary SolveBundleCeres(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                               const RobustLoss& robust, bool joint, const RefineOptions& options, Rigid3* motion,
                               std::vector<Eigen::Vector3d>* points);

// Sliding-window BA (refine/window_bundle.h) from and into `state`: each observation a CurrViewCost on its
// frame's pose and its point, pose 0 held constant, points eliminated first (DENSE_SCHUR). An observation's
// loss is scaled by w^2 when its weight is not 1.
SolverSummary SolveWindowCeres(const std::vector<WindowObservation>& obs, const StereoRig& rig,
                               const Eigen::Matrix3d& W, const RobustLoss& robust, const RefineOptions& options,
                               WindowState* state);

}  // namespace noisevo
