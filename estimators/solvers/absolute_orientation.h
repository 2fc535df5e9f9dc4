// Stereo 3-point solver: absolute orientation between two sets of 3D points (Horn 1987; Umeyama 1991, without
// scale).
//
// Stereo gives a 3D point in both frames: Y_prev = tri(z_prev), Y_curr = tri(z_curr). The motion minimising
// sum_i |Y_curr_i - (R Y_prev_i + t)|^2 is R = U diag(1, 1, det(U V^T)) V^T from the SVD of the
// cross-covariance S = sum (Y_curr_i - c_curr)(Y_prev_i - c_prev)^T = U D V^T, and t = c_curr - R c_prev
// (Umeyama, eq. 39-41). This is what many stereo VO systems use as their minimal solver (3 points).
//
// Preconditions: n >= 3 non-collinear points. Degenerate input (fewer than 3 points, collinear or coincident
// points, non-finite values) gives no solution.
#pragma once

#include <Eigen/Core>

#include "estimators/geometry/rigid3.h"

namespace noisevo {

// The centroids of the two sets and their cross-covariance S = sum (curr_i - c_curr)(prev_i - c_prev)^T (n >=
// 1): the first half of the solver, shared with callers that handle the degenerate cases themselves
// (sim/eval's ATE).
void CentredCrossCovariance(const Eigen::Vector3d* points_prev, const Eigen::Vector3d* points_curr, int n,
                            Eigen::Vector3d* c_prev, Eigen::Vector3d* c_curr, Eigen::Matrix3d* S);

// Returns the number of solutions (0 or 1) written to *curr_from_prev.
int SolveAbsoluteOrientation(const Eigen::Vector3d* points_prev, const Eigen::Vector3d* points_curr, int n,
                             Rigid3* curr_from_prev);

}  // namespace noisevo
