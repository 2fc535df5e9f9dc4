// The kernel layer (estimators/kernels/: geometry below it; robust/ and refine/ above, neither including the
// other's files for it). The hot loops of motion-only refinement (refine/pair_lm.cc), and of the robust
// scorers' weighted fits (robust/weighted_fit.h), in the style of the residual kernel
// (robust/residuals.h): rows in structure-of-arrays form, straight branch-free loops compiled twice (x86-64-v3
// with AVX2, and the baseline) and chosen at load time, no allocation, no virtual call. Both compilations give
// the same numbers (no floating-point contraction; the sums run in four fixed lanes).
//
// Per row, with Y_c = R Y + t, e = z - pi(Y_c), r = W e (W the whitening) and a_i the i-th row of W dpi/dY_c,
// the residual's Jacobian in the left tangent (w, t) is row by row A_i = [(a_i x Y_c)^T, -a_i^T]; the normal
// equations are H = sum_rows c A^T A and g = sum_rows c A^T r with c = w^2 rho'(|r|^2).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo {

// The rows' fixed points (frame k-1) and frame-k measurements, and w^2, padded with zero-weight copies to a
// multiple of 4 rows.
struct MotionRowsSoA {
  std::vector<double> X, Y, Z, ul, ur, v, w2;
  // Per-row whitening (the residual's propagated noise model, robust/residual_noise.h): when `whitened`,
  // row i's residual is r = W_i e with W_i row-major in row_w[0..9)[i], and the kernels' global W is unused.
  bool whitened = false;
  std::vector<double> row_w[9];
  int n = 0;       // real rows
  int padded = 0;  // n rounded up to a multiple of 4
};

// The motion, the camera and the whitening as plain numbers for the kernels.
struct MotionKernelParams {
  double R[9], t[3];  // row-major R
  double W[9];        // row-major W
  double f, cx, cy, fb;
};
MotionKernelParams MakeMotionKernelParams(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                          const Eigen::Matrix3d& W, const StereoRig& rig);

// s_i = |r_i|^2 for every (padded) row; returns the number of real rows at or behind the camera (depth <=
// 1e-9), whose s is then meaningless.
int MotionSquaredResiduals(const MotionRowsSoA& rows, const MotionKernelParams& p, double* s);

// H (upper triangle, 21 entries row by row) and g (6) into out[0..27) from the weights c_i, over the rows
// active[0..num_active): those with c_i != 0. A row with c_i = 0 adds nothing, and a truncated loss leaves
// many (MSAC's truncated quadratic: the ~45% of rows beyond T), so they are not computed at all.
void MotionNormalEquations(const MotionRowsSoA& rows, const MotionKernelParams& p, const double* c,
                           const int* active, int num_active, double out[27]);

// sum c_i |r_i|^2 over the rows active[0..num_active), in the same four lanes; infinity when one of them is at
// or behind the camera (depth <= 1e-9).
double MotionWeightedCost(const MotionRowsSoA& rows, const MotionKernelParams& p, const double* c,
                          const int* active, int num_active);

}  // namespace noisevo
