// The E and M steps of BA + inlier noise (refine/inlier_noise_em.h) over the rows, four at a time in the
// style of the bundle kernel (refine/bundle_kernel.h, kernels/lanes.h). Per row, at its point Y and Y_c = R Y
// + t, with the pixel residuals e_0, e_1 of both views, B = dpi/dY at Y, A = dpi/dY at Y_c times R and P =
// Sigma^-1:
//   m = e_0^T P e_0 + e_1^T P e_1,  tau = (nu + p) / (nu + m),
//   S += w^2 tau (e_0 e_0^T + e_1 e_1^T),  n += w^2,  tau_sum += w^2 tau,
// and, restricted, S += w^2 (B V B^T + A V A^T) with V = (B^T P B + A^T P A)^-1, inverted with its columns
// scaled to unit diagonal (a far point's depth column is tiny). Where that scaled matrix is near singular
// (determinant <= 2.7e-11, a point at infinity) the row is flagged instead: the caller adds its term with the
// pseudo-inverse. A row whose point is at or behind a camera (depth <= 0) takes no part.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimators/refine/bundle_kernel.h"

namespace noisevo {

struct NoiseStepSums {
  double S[6] = {0, 0, 0, 0, 0, 0};  // upper triangle 00, 01, 02, 11, 12, 22
  double n = 0.0, tau_sum = 0.0;
};

// m[i] (row i's Mahalanobis distance), in_front[i] and pinv[i] (flagged for the caller) per row (padded
// length). p's whitening is ignored (pixel residuals); P row-major.
void NoiseStep(const BundleRowsSoA& rows, const MotionKernelParams& p, const Eigen::Vector3d* points,
               const double P[9], double nu, double dim, bool restricted, double* m, char* in_front,
               char* pinv, NoiseStepSums* sums);

}  // namespace noisevo
