// The hot loops of two-view BA (refine/pair_lm.cc), in the style of the motion kernel
// (kernels/motion_kernel.h): four rows at a time, compiled for x86-64-v3 and the baseline with the same
// numbers, rows and blocks in structure-of-arrays form, no allocation, no virtual call (the loss is a switch
// per row).
//
// Per row, with the point Y (frame k-1), Y_c = R Y + t, r_0 = W (z_prev - pi(Y)), r_1 = W (z_curr - pi(Y_c)),
// a_0k / a_1k the rows of W dpi/dY at Y / Y_c, A_k = [(a_1k x Y_c)^T, -a_1k^T] (dr_1/d(w, t)) and
// P_k = -a_1k^T R (dr_1/dY), the blocks of the normal equations are
//   H_mm += c_1 A^T A,  g_m += c_1 A^T r_1,  H_mp = c_1 A^T P,
//   H_pp = c_0 (W J_0)^T (W J_0) + c_1 P^T P,  g_p = -c_0 (W J_0)^T r_0 + c_1 P^T r_1,
// with c_v = w^2 rho'(|r_v|^2) per view, or c_0 = c_1 = w^2 rho'(|r_0|^2 + |r_1|^2) on both together (joint).
//
// The Levenberg-Marquardt step eliminates the points: with D the damping, S = H_mm + D_m - sum H_mp (H_pp +
// D_p)^-1 H_pm and b = g_m - sum H_mp (H_pp + D_p)^-1 g_p, S dm = -b, then per row dp = -(H_pp + D_p)^-1 (g_p
// + H_pm dm).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "estimators/refine/losses.h"
#include "estimators/kernels/motion_kernel.h"

namespace noisevo {

// The rows' measurements in both frames and w^2, padded with zero-weight copies of row 0 to a multiple of 4.
struct BundleRowsSoA {
  std::vector<double> ul0, ur0, v0, ul1, ur1, v1, w2;
  int n = 0;
  int padded = 0;
};

// Per-row blocks, one array per entry (padded length): H_mp row-major (18), H_pp's upper triangle (00, 01,
// 02, 11, 12, 22), g_p (3). Padding rows have zero blocks.
struct BundleBlocksSoA {
  std::vector<double> hmp[18], hpp[6], gp[3];
  void Resize(int padded);
  Eigen::Matrix<double, 6, 3> Hmp(int i) const;
  Eigen::Matrix3d Hpp(int i) const;
  Eigen::Vector3d Gp(int i) const;
};

struct BundleSums {
  double cost = 0.0;  // 1/2 sum w^2 rho
  double mm[27];      // H_mm upper triangle (21, row by row) and g_m (6)
  // For the covariance's residual scale: sum over views of c |r|^2, and the residual scalars with weight (3
  // per view with c > 0) less the points' (3 per row).
  double weighted_r2 = 0.0;
  int residual_dof = 0;
};

// The blocks at (R, t) (in p) and the points (one per real row). False when a real row's point is at or
// behind a camera (depth <= 1e-9); the outputs are then meaningless.
bool BundleNormalEquations(const BundleRowsSoA& rows, const MotionKernelParams& p, const RobustLoss& loss,
                           bool joint, const Eigen::Vector3d* points, BundleBlocksSoA* blocks,
                           BundleSums* sums);

// The damped reduced system: S - H_mm - D_m (= -sum H_mp P^-1 H_pm, upper triangle, 21) and -sum H_mp P^-1
// g_p (6) into out[0..27), P = H_pp + D_p with D_p = clamp(diag H_pp, 1e-6, 1e32) / radius. P^-1 (upper
// triangle) into pinv for the back-substitution.
using SymmetricBlocksSoA = std::array<std::vector<double>, 6>;  // per row, upper triangle as H_pp
void BundleReduce(const BundleBlocksSoA& blocks, int padded, double radius, SymmetricBlocksSoA* pinv,
                  double out[27]);

// The back-substitution dp = -P^-1 (g_p + H_pm dm) into trial = points + dp (real rows), and the sums the
// trust region needs: sum |dp|^2, sum |point|^2, sum g_p . dp and sum (2 dm . H_mp dp + dp . H_pp dp).
struct BundleStepSums {
  double step2 = 0, x2 = 0, g_dot = 0, dHd = 0;
};
BundleStepSums BundleBackSubstitute(const BundleBlocksSoA& blocks, const SymmetricBlocksSoA& pinv, int n,
                                    const double dm[6], const Eigen::Vector3d* points,
                                    Eigen::Vector3d* trial);

}  // namespace noisevo
