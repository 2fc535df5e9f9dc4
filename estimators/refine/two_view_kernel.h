// The two-view classification's hot loop (refine.cc's TwoViewInliers): for every row, the squared residual
// |z_prev - pi(Y)|^2 + |z_curr - pi(R Y + t)|^2 (d = 6) at the row's best point Y for both frames under one
// motion, four rows at a time in the style of the motion kernel (kernels/motion_kernel.h).
//
// It is RefinePointTwoView (geometry/two_view_point.h) per lane: Gauss-Newton from the frame k-1 point, at
// most `iterations` steps, a lane finished once its step is below 1e-12 |Y|, failed when its point is at or
// behind a camera at the start of a step. Equal to it up to rounding (the 3x3 Cholesky solve is written out
// here).
#pragma once

#include <vector>

#include "estimators/kernels/motion_kernel.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

// Per row, padded with copies of row 0 to a multiple of 4: the start point (frame k-1) and both frames'
// measurements (uL, uR, v).
struct TwoViewRowsSoA {
  std::vector<double> X, Y, Z, ul0, ur0, v0, ul1, ur1, v1;
  int n = 0;
  int padded = 0;
};

// The usable rows of `prepared` (their frame k-1 points) with their measurements from `matches`.
TwoViewRowsSoA TwoViewRowsOf(const std::vector<StereoMatch>& matches, const PreparedMatches& prepared);
// The same into *out, whose vectors keep their capacity (every padded row is overwritten).
void TwoViewRowsInto(const std::vector<StereoMatch>& matches, const PreparedMatches& prepared, TwoViewRowsSoA* out);

// s[i] = the squared two-view residual of row i (padded length), NaN where RefinePointTwoView is not ok.
// p's whitening is ignored (pixel residuals).
void TwoViewSquaredResiduals(const TwoViewRowsSoA& rows, const MotionKernelParams& p, int iterations,
                             double* s);

}  // namespace noisevo
