// A rigid transform of 3D space, named after the frames it connects.
//
// `Rigid3 curr_from_prev` maps a point's coordinates in frame prev to its coordinates in frame curr:
// Y_curr = curr_from_prev * Y_prev = R * Y_prev + t. Composition reads right to left:
// a_from_c = a_from_b * b_from_c. The tangent space used for errors and covariances is SO(3) x R^3:
// a 6-vector (w, t) with rotation ExpSO3(w) and translation t (so a rotation error is LogSO3 of the
// rotation difference, in radians, and a translation error is in metres).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace noisevo {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix34d = Eigen::Matrix<double, 3, 4>;

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : rotation(q.normalized()), translation(t) {}
  Rigid3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t)
      : rotation(Eigen::Quaterniond(R).normalized()), translation(t) {}

  static Rigid3 Identity() { return Rigid3(); }
  // From a 3x4 [R | t]; R is projected onto SO(3) first, so slightly non-orthonormal input (e.g. 6-digit
  // files) is fine.
  static Rigid3 FromMatrix34(const Matrix34d& Rt);
  // (w, t): rotation ExpSO3(w), translation t.
  static Rigid3 FromTangent(const Vector6d& w_t);

  Eigen::Matrix3d R() const { return rotation.toRotationMatrix(); }
  Matrix34d ToMatrix34() const;
  Eigen::Matrix4d ToMatrix4() const;
  // (LogSO3(R), t).
  Vector6d ToTangent() const;

  Rigid3 Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  Rigid3 operator*(const Rigid3& other) const;
};

// Rotation angle (radians) and translation distance (metres) between two transforms: the angle of
// R_a^T R_b and |t_a - t_b|.
double RotationDistance(const Rigid3& a, const Rigid3& b);
double TranslationDistance(const Rigid3& a, const Rigid3& b);

}  // namespace noisevo
