// Perspective-3-Point solvers for the left camera, and the choice among their solutions by a fourth point.
//
// Input: three points x_i in frame k-1 (triangulated from the previous stereo pair) and the unit bearings y_i
// of their left-image measurements in frame k. Output: the motions curr_from_prev with y_i ~ R x_i + t
// (lambda_i > 0).
//
// * SolveP3PGao: Gao, Hou, Tang & Cheng, "Complete solution classification for the perspective-three-point
// problem",
//   PAMI 2003. With x = |PA|/|PC|, y = |PB|/|PC|, p = 2cos(BPC), q = 2cos(APC), r = 2cos(APB), a =
//   |BC|^2/|AB|^2, b = |AC|^2/|AB|^2, the law of cosines gives the two conics (Gao eq. 4)
//       (1 - a) y^2 + (a r x - p) y + 1 - a x^2 = 0,     -b y^2 + b r x y + (1 - b) x^2 - q x + 1 = 0.
//   Their resultant in y is a quartic in x; each real root gives y linearly (the y^2 terms cancel in a
//   combination of the two conics), then |PC| = |AB| / sqrt(x^2 + y^2 - x y r). Known weakness: the
//   elimination is ill-conditioned when the linear coefficient of y vanishes and near the "danger cylinder";
//   it loses roots there (measured by the tests: 99.95% of 10 000 random KITTI-like configurations exact to
//   1e-6 deg and 1e-6 m, against 100% for Lambda Twist).
// * SolveP3PLambdaTwist: Persson & Nordberg, "Lambda Twist: An Accurate Fast Robust Perspective Three Point
// (P3P)
//   Solver", ECCV 2018. The three equations |l_i y_i - l_j y_j|^2 = |x_i - x_j|^2 are combined into two
//   homogeneous conics D1, D2; a root g of the cubic det(D1 + g D2) = 0 makes D0 = D1 + g D2 degenerate (a
//   pair of lines through the origin), found from its eigen-decomposition; each line reduces the problem to a
//   quadratic; the lambdas are then refined by Gauss-Newton on the original three equations.
//
// Both return the number of solutions written (at most 4). Degenerate input (coincident or collinear points,
// parallel bearings, non-finite values) returns 0, never NaN.
#pragma once

#include <Eigen/Core>

#include "estimators/geometry/rigid3.h"

namespace noisevo {

int SolveP3PGao(const Eigen::Vector3d points[3], const Eigen::Vector3d bearings[3], Rigid3 solutions[4]);
int SolveP3PLambdaTwist(const Eigen::Vector3d points[3], const Eigen::Vector3d bearings[3],
                        Rigid3 solutions[4]);

// The motion mapping three points x_i onto camera points c_i = lambda_i y_i exactly (for consistent data):
// R = [c1 - c2, c1 - c3, (c1 - c2) x (c1 - c3)] [x1 - x2, x1 - x3, (x1 - x2) x (x1 - x3)]^-1, t = c1 - R x1.
// False when the points are (nearly) collinear.
bool PoseFromThreePoints(const Eigen::Vector3d points[3], const Eigen::Vector3d camera_points[3],
                         Rigid3* pose);

// Among `n` candidate motions, the one that best predicts a fourth point's bearing (smallest squared
// difference of its normalised image coordinates x/z, y/z; points behind the camera are rejected). -1 when
// none qualifies.
int SelectByFourthPoint(const Rigid3* candidates, int n, const Eigen::Vector3d& point,
                        const Eigen::Vector3d& bearing);

}  // namespace noisevo
