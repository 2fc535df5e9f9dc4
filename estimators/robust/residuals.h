// The stereo reprojection residual of a motion hypothesis, for every usable row: the hot loop of
// hypothesise-and-test.
//
// e_i = z_i^k - pi(R Y_i^{k-1} + t), d = 3 (uL, uR, v) (paper eq. error_svo; CONVENTIONS.md). A point that
// lands behind the camera gets a squared residual of at least kBehindCamera, so every scorer treats it as an
// outlier without special cases. No allocation, no virtual call: a straight loop over the arrays.
#pragma once

#include "estimators/geometry/rigid3.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

constexpr double kBehindCamera = 1e30;

// The squared residual of one row under a motion, in the one order of operations both the vectorised kernel
// (residuals.cc) and SPRT's blocked check (sprt.h) use, so the two give the same bits. Inline and
// branch-free: it vectorises inside either loop.
struct RowResidual {
  double r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz, f, cx, cy, fb;
  RowResidual(const Rigid3& curr_from_prev, const StereoRig& rig) {
    const Eigen::Matrix3d R = curr_from_prev.R();
    r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2);
    r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
    tx = curr_from_prev.translation.x(), ty = curr_from_prev.translation.y(),
    tz = curr_from_prev.translation.z();
    f = rig.f, cx = rig.cx, cy = rig.cy, fb = rig.f * rig.baseline;
  }
  // Points at or behind the camera (depth <= 1e-9) get kBehindCamera added; depth exactly 0 gives NaN, which
  // every scorer's `<` treats as an outlier. e0, e1, e2: the components (uL, uR, v).
  double Squared(double X, double Y, double Z, double ul, double ur, double v, double* e0, double* e1,
                 double* e2) const {
    const double zc = Errors(X, Y, Z, ul, ur, v, e0, e1, e2);
    return *e0 * *e0 + *e1 * *e1 + *e2 * *e2 + (zc > 1e-9 ? 0.0 : kBehindCamera);
  }
  // The same for the whitened residual r = W e, W upper triangular (w00 w01 w02 / w11 w12 / w22): the row's
  // propagated noise model (robust/residual_noise.h). r0, r1, r2: the whitened components.
  double WhitenedSquared(double X, double Y, double Z, double ul, double ur, double v, double w00, double w01,
                         double w02, double w11, double w12, double w22, double* r0, double* r1,
                         double* r2) const {
    double e0, e1, e2;
    const double zc = Errors(X, Y, Z, ul, ur, v, &e0, &e1, &e2);
    *r0 = w00 * e0 + w01 * e1 + w02 * e2;
    *r1 = w11 * e1 + w12 * e2;
    *r2 = w22 * e2;
    return *r0 * *r0 + *r1 * *r1 + *r2 * *r2 + (zc > 1e-9 ? 0.0 : kBehindCamera);
  }

 private:
  // e = z - pi(R Y + t); returns the moved point's depth.
  double Errors(double X, double Y, double Z, double ul, double ur, double v, double* e0, double* e1,
                double* e2) const {
    const double xc = r00 * X + r01 * Y + r02 * Z + tx;
    const double yc = r10 * X + r11 * Y + r12 * Z + ty;
    const double zc = r20 * X + r21 * Y + r22 * Z + tz;
    const double iz = 1.0 / zc;
    const double pul = f * xc * iz + cx;
    *e0 = ul - pul;
    *e1 = ur - (pul - fb * iz);
    *e2 = v - (f * yc * iz + cy);
    return zc;
  }
};

// True for a usable squared residual: finite and not flagged behind the camera (false for NaN).
inline bool InFront(double sq) { return sq < kBehindCamera; }

// Squared residual norms into sq[0..n), and optionally the components e_uL, e_uR, e_v (of r = W e when m is
// whitened: robust/residual_noise.h). Compiled twice
// (x86-64-v3 with AVX2, and the baseline) and chosen at load time; both give the same numbers (no
// floating-point contraction).
void ComputeSquaredResiduals(const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq);
void ComputeResidualComponents(const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq, double* eu,
                               double* er, double* ev);

// MSAC's and RANSAC's scores fused with the residuals (threshold_sums.h): rows go in blocks of kScoreBlock,
// each block's squared residuals into sq, then into the score's sums; after each block the partial cost is
// compared with `bound` (the best cost so far) and the pass stops, returning false, once it has reached it:
// the hypothesis cannot be better, so its remaining rows need not be computed. A complete pass returns true
// with the same bits as ComputeSquaredResiduals followed by the scorer's own sums. t2 = T^2; weights are m's.
constexpr int kScoreBlock = 32;
bool TruncatedCostOfMotion(const PreparedMatches& m, const Rigid3& curr_from_prev, double t2, double bound,
                           double* sq, double* cost, int* inliers);
bool OutlierCostOfMotion(const PreparedMatches& m, const Rigid3& curr_from_prev, double t2, double bound,
                         double* sq, double* cost, int* inliers);

template <bool kComponents>
inline void ComputeResiduals(const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq,
                             double* eu = nullptr, double* er = nullptr, double* ev = nullptr) {
  if constexpr (kComponents) {
    ComputeResidualComponents(m, curr_from_prev, sq, eu, er, ev);
  } else {
    ComputeSquaredResiduals(m, curr_from_prev, sq);
  }
}

}  // namespace noisevo
