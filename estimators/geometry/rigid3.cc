#include "estimators/geometry/rigid3.h"

#include "estimators/geometry/so3.h"

namespace noisevo {

Rigid3 Rigid3::FromMatrix34(const Matrix34d& Rt) {
  return Rigid3(NearestRotation(Rt.leftCols<3>()), Eigen::Vector3d(Rt.col(3)));
}

Rigid3 Rigid3::FromTangent(const Vector6d& w_t) {
  return Rigid3(ExpQuaternion(w_t.head<3>()), Eigen::Vector3d(w_t.tail<3>()));
}

Matrix34d Rigid3::ToMatrix34() const {
  Matrix34d Rt;
  Rt.leftCols<3>() = R();
  Rt.col(3) = translation;
  return Rt;
}

Eigen::Matrix4d Rigid3::ToMatrix4() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRows<3>() = ToMatrix34();
  return T;
}

Vector6d Rigid3::ToTangent() const {
  Vector6d v;
  v << LogQuaternion(rotation), translation;
  return v;
}

Rigid3 Rigid3::Inverse() const {
  const Eigen::Quaterniond q_inv = rotation.conjugate();
  return Rigid3(q_inv, -(q_inv * translation));
}

Rigid3 Rigid3::operator*(const Rigid3& other) const {
  return Rigid3(rotation * other.rotation, rotation * other.translation + translation);
}

double RotationDistance(const Rigid3& a, const Rigid3& b) {
  return LogQuaternion(a.rotation.conjugate() * b.rotation).norm();
}

double TranslationDistance(const Rigid3& a, const Rigid3& b) {
  return (a.translation - b.translation).norm();
}

}  // namespace noisevo
