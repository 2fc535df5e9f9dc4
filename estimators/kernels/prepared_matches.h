// Putative correspondences made ready for hypothesise-and-test: the usable rows, in structure-of-arrays form.
//
// A row is usable when all six measurements are finite and within 1e7 px, and both disparities are positive
// (CONVENTIONS.md: a non-positive disparity is an error for that match: it is rejected and counted, never
// turned into NaN). For each usable row this holds the point triangulated in frame k-1, the frame-k
// measurement, the frame-k left bearing (for P3P), the point triangulated in frame k (for the 3D-3D solver)
// and the LIBVISO2 weight.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "estimators/geometry/stereo_rig.h"

namespace noisevo {

struct PreparedMatches {
  StereoRig rig;
  std::vector<int> row;   // index of each usable match in the caller's input
  int rows_rejected = 0;  // rows dropped: non-finite value or non-positive disparity
  // Frame k-1 point (triangulated), and frame k measurement, per usable row.
  std::vector<double> X, Y, Z;
  std::vector<double> ul, ur, v;
  std::vector<Eigen::Vector3d> bearing;     // ((uL - cx)/f, (v - cy)/f, 1) in frame k
  std::vector<Eigen::Vector3d> point_prev;  // (X, Y, Z) again, as vectors, for the solvers
  std::vector<Eigen::Vector3d> point_curr;  // triangulated from the frame-k measurement
  // LIBVISO2 weight w = (|uL - cx| / cx + 0.05)^-1 (paper eq. viso_weight) of the observed frame-k uL,
  // divided by the mean weight so that weighted costs keep their units; all 1 when weighting is off.
  std::vector<double> weight;
  bool weighted = false;
  std::vector<double> distance;  // StereoMatch::distance of each usable row (NaN when unknown): PROSAC's ranking
  // The residual's propagated noise model (robust/residual_noise.h), when whitened: the upper-triangular W_i
  // of each row (r = W e: r0 = w00 e0 + w01 e1 + w02 e2, r1 = w11 e1 + w12 e2, r2 = w22 e2), which the
  // residual kernels apply before squaring. Empty and false by default (r = e).
  bool whitened = false;
  std::vector<double> w00, w01, w02, w11, w12, w22;

  int size() const { return static_cast<int>(row.size()); }
  // Row i's whitening W (the identity when not whitened).
  Eigen::Matrix3d Whitening(int i) const {
    if (!whitened) return Eigen::Matrix3d::Identity();
    Eigen::Matrix3d W;
    W << w00[i], w01[i], w02[i], 0, w11[i], w12[i], 0, 0, w22[i];
    return W;
  }
};

// Rows with a coordinate beyond this many px (or not finite, or a non-positive disparity) are rejected and
// counted.
constexpr double kMaxCoordinatePx = 1e7;

PreparedMatches PrepareMatches(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                               bool viso2_weights);
// The same into *out, whose vectors keep their capacity (a caller's buffers reused from pair to pair allocate
// nothing in steady state; EstimatePair's).
void PrepareMatchesInto(const std::vector<StereoMatch>& matches, const StereoRig& rig, bool viso2_weights,
                        PreparedMatches* out);

// The LIBVISO2 feature weight of a left-image column (paper eq. viso_weight), unnormalised.
inline double Viso2Weight(double ul, double cx) { return 1.0 / (std::abs(ul - cx) / std::abs(cx) + 0.05); }

}  // namespace noisevo
