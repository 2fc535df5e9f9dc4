// Rotations: the exponential and logarithm maps of SO(3).
//
// A rotation vector w (axis * angle, radians) maps to R = exp([w]x) by Rodrigues' formula; Log is its inverse
// on angles in [0, pi]. Both are accurate near the identity (Taylor expansions below 1e-8 rad) and Log is
// accurate near pi, because it goes through the unit quaternion: angle = 2 atan2(|q_v|, q_w).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace noisevo {

// The skew-symmetric matrix [w]x with [w]x * v = w x v.
Eigen::Matrix3d Hat(const Eigen::Vector3d& w);

// exp([w]x) as a rotation matrix and as a unit quaternion.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w);
Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& w);

// The rotation vector of R (|result| in [0, pi]). R must be a rotation matrix (orthonormal, det +1).
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);
Eigen::Vector3d LogQuaternion(const Eigen::Quaterniond& q);

// The angle of R in radians, in [0, pi].
double RotationAngle(const Eigen::Matrix3d& R);

// The nearest rotation matrix to M in the Frobenius norm (polar decomposition by SVD).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& M);

}  // namespace noisevo
