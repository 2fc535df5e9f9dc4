// The stereo reprojection residual of a motion hypothesis, for every usable row: the hot loop of
// hypothesise-and-test.
//
// e_i = z_i^k - pi(R Y_i^{k-1} + t), d = 3 (uL, uR, v) (paper eq. error_svo; CONVENTIONS.md). A point that
// lands behind the camera gets a squared residual of at least kBehindCamera, so every scorer treats it as an
// outlier without special cases. No allocation, no virtual call: a straight loop over the arrays.
#pragma once

#include "estimators/geometry/rigid3.h"
#include "estimators/robust/prepared_matches.h"

namespace noisevo {

constexpr double kBehindCamera = 1e30;

// True for a usable squared residual: finite and not flagged behind the camera (false for NaN).
inline bool InFront(double sq) { return sq < kBehindCamera; }

// Squared residual norms into sq[0..n), and optionally the components e_uL, e_uR, e_v. Compiled twice
// (x86-64-v3 with AVX2, and the baseline) and chosen at load time; both give the same numbers (no
// floating-point contraction).
void ComputeSquaredResiduals(const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq);
void ComputeResidualComponents(const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq, double* eu,
                               double* er, double* ev);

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
