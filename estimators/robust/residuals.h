// The stereo reprojection residual of a motion hypothesis, for every usable row: the hot loop of hypothesise-and-test.
//
// e_i = z_i^k - pi(R Y_i^{k-1} + t), d = 3 (uL, uR, v) (paper eq. error_svo; CONVENTIONS.md). A point that lands
// behind the camera gets the residual kBehindCamera (a very large, finite squared error), so every scorer treats it as
// an outlier without special cases. No allocation, no virtual call: a straight loop over the arrays.
#pragma once

#include "estimators/geometry/rigid3.h"
#include "estimators/robust/prepared_matches.h"

namespace noisevo {

constexpr double kBehindCamera = 1e30;

// Squared residual norms into sq[0..n); if `components` is true, also e_uL, e_uR, e_v into eu, er, ev.
template <bool kComponents>
inline void ComputeResiduals(const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq, double* eu = nullptr,
                             double* er = nullptr, double* ev = nullptr) {
  const Eigen::Matrix3d R = curr_from_prev.R();
  const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2),
               r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  const double tx = curr_from_prev.translation.x(), ty = curr_from_prev.translation.y(),
               tz = curr_from_prev.translation.z();
  const double f = m.rig.f, cx = m.rig.cx, cy = m.rig.cy, fb = m.rig.f * m.rig.baseline;
  const double* X = m.X.data();
  const double* Y = m.Y.data();
  const double* Z = m.Z.data();
  const double* ul = m.ul.data();
  const double* ur = m.ur.data();
  const double* v = m.v.data();
  const int n = m.size();
  for (int i = 0; i < n; ++i) {
    const double xc = r00 * X[i] + r01 * Y[i] + r02 * Z[i] + tx;
    const double yc = r10 * X[i] + r11 * Y[i] + r12 * Z[i] + ty;
    const double zc = r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz;
    const double iz = 1.0 / zc;
    const double pul = f * xc * iz + cx;
    const double e0 = ul[i] - pul;
    const double e1 = ur[i] - (pul - fb * iz);
    const double e2 = v[i] - (f * yc * iz + cy);
    const double s = e0 * e0 + e1 * e1 + e2 * e2;
    sq[i] = zc > 0 ? s : kBehindCamera;
    if constexpr (kComponents) {
      eu[i] = e0;
      er[i] = e1;
      ev[i] = e2;
    }
  }
}

}  // namespace noisevo
