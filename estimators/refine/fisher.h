// The Fisher information of the stereo projection for the frame-to-frame motion, and its Cramer-Rao lower
// bound.
//
// Model: for each row i, z_prev = pi(Y_i) + n and z_curr = pi(X Y_i) + n', n ~ N(0, Sigma_prev,i),
// n' ~ N(0, Sigma_curr,i), the motion X and every point Y_i unknown (the points are nuisance parameters). The
// Fisher information of (motion, points) is sum_i J_i^T Sigma_i^-1 J_i; the motion's bound is the inverse of
// its Schur complement over the points (the points marginalised), in the tangent (w, t) of Rigid3 (R <-
// Exp(w) R, t <- Exp(w) t + dt): CRLB = (I_mm - sum_i I_mp,i I_pp,i^-1 I_pm,i)^-1. Any unbiased estimator of
// the motion that does not know the points has a covariance >= this bound; two-view BA (the
// maximum-likelihood estimate) reaches it as the noise shrinks.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"

namespace noisevo {

struct FisherRow {
  Eigen::Vector3d point_prev;  // true point, frame k-1
  Eigen::Matrix3d sigma_prev;  // noise covariance of its frame k-1 measurement (px^2)
  Eigen::Matrix3d sigma_curr;  // and of its frame k measurement
};

// The motion's Fisher information with the points marginalised. Rows behind either camera are skipped.
Matrix6d MotionFisherInformation(const StereoRig& rig, const Rigid3& curr_from_prev,
                                 const std::vector<FisherRow>& rows);

// Its inverse; NaN when the information is singular (e.g. fewer than three rows).
Matrix6d MotionCramerRaoBound(const StereoRig& rig, const Rigid3& curr_from_prev,
                              const std::vector<FisherRow>& rows);

}  // namespace noisevo
