#include "estimators/robust/residual_noise.h"

#include <Eigen/LU>
#include <cmath>

#include "estimators/kernels/lanes.h"

namespace noisevo {
namespace {

using lanes::V4;

// In place: no V4 is passed or returned by value (lanes.h: the two compilations' ABIs differ).
inline void SquareRoot(double* x) { *x = std::sqrt(*x); }
inline void SquareRoot(V4* x) { lanes::Sqrt(x); }

// The whitening U of rows with frame k-1 points (X, Y, Z), one row (T = double) or four (T = V4) at a time; the
// same operations in the same order either way (no contraction), so both give the same bits.
//
// M = d pi(R tri(z) + t) / dz = J_pi(R Y + t) R J_pi(Y)^-1 in closed form. With c = Z / f and q = R Y, the
// triangulation's Jacobian J_pi(Y)^-1 = c [[1 - X/B, X/B, 0], [-Y/B, Y/B, 1], [-Z/B, Z/B, 0]] (rows X, Y, Z;
// columns uL, uR, v) makes P = R J_pi(Y)^-1 = c [R_0 - q/B | q/B | R_1] (R_j: R's columns), and J_pi(Y_c)
// then gives M's rows: uL = f/z_c (P_0 - x_c/z_c P_2), uR = uL + f B/z_c^2 P_2, v = f/z_c (P_1 - y_c/z_c P_2).
// With a model whitening V, N = V M V^-1 replaces M.
//
// U is upper triangular with U^T U = 2 (I + N N^T)^-1: S = I + N N^T = V V^T with V upper triangular (the
// Cholesky factorisation taken from the last row up), so S^-1 = V^-T V^-1 and U = sqrt(2) V^-1, upper
// triangular with a positive diagonal: the one such factor. N and the moved point are returned too, for
// Defined().
template <typename T>
void WhiteningCore(const PropagatedWhitener::Params& p, const T& X, const T& Y, const T& Z, T U[6], T N[9],
                   T moved[3]) {
  const double* R = p.R;
  const T qx = R[0] * X + R[1] * Y + R[2] * Z, qy = R[3] * X + R[4] * Y + R[5] * Z,
          qz = R[6] * X + R[7] * Y + R[8] * Z;
  moved[0] = qx + p.t[0], moved[1] = qy + p.t[1], moved[2] = qz + p.t[2];
  const T c = Z * p.inv_f;
  const T cb = c * p.inv_b;
  const T P[9] = {c * (R[0] - p.inv_b * qx), cb * qx, c * R[1],   //
                  c * (R[3] - p.inv_b * qy), cb * qy, c * R[4],   //
                  c * (R[6] - p.inv_b * qz), cb * qz, c * R[7]};
  const T iz = 1.0 / moved[2];
  const T fiz = p.f * iz;
  const T ax = moved[0] * iz, ay = moved[1] * iz;
  const T g = p.fb * iz * iz;
  T M[9];
  for (int j = 0; j < 3; ++j) {
    M[j] = fiz * (P[j] - ax * P[6 + j]);
    M[3 + j] = M[j] + g * P[6 + j];
    M[6 + j] = fiz * (P[3 + j] - ay * P[6 + j]);
  }
  if (p.has_model) {  // N = V M V^-1
    T VM[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) VM[3 * i + j] = p.V[3 * i] * M[j] + p.V[3 * i + 1] * M[3 + j] + p.V[3 * i + 2] * M[6 + j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        N[3 * i + j] = VM[3 * i] * p.Vinv[j] + VM[3 * i + 1] * p.Vinv[3 + j] + VM[3 * i + 2] * p.Vinv[6 + j];
  } else {
    for (int k = 0; k < 9; ++k) N[k] = M[k];
  }
  const T s00 = 1.0 + (N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
  const T s11 = 1.0 + (N[3] * N[3] + N[4] * N[4] + N[5] * N[5]);
  const T s22 = 1.0 + (N[6] * N[6] + N[7] * N[7] + N[8] * N[8]);
  const T s01 = N[0] * N[3] + N[1] * N[4] + N[2] * N[5];
  const T s02 = N[0] * N[6] + N[1] * N[7] + N[2] * N[8];
  const T s12 = N[3] * N[6] + N[4] * N[7] + N[5] * N[8];
  T v22 = s22;
  SquareRoot(&v22);
  const T r22 = 1.0 / v22;
  const T v12 = s12 * r22, v02 = s02 * r22;
  T v11 = s11 - v12 * v12;
  SquareRoot(&v11);
  const T r11 = 1.0 / v11;
  const T v01 = (s01 - v02 * v12) * r11;
  T v00 = s00 - v01 * v01 - v02 * v02;
  SquareRoot(&v00);
  const T r00 = 1.0 / v00;
  U[0] = M_SQRT2 * r00;                    // u00
  U[3] = M_SQRT2 * r11;                    // u11
  U[5] = M_SQRT2 * r22;                    // u22
  U[4] = -v12 * U[5] * r11;                // u12
  U[1] = -v01 * U[3] * r00;                // u01
  U[2] = -(v01 * U[4] + v02 * U[5]) * r00;  // u02
}

// Where the propagation is defined, one row (a bool) or four (a lane mask): both points in front of their camera
// and every value finite (x - x is 0 exactly for a finite x, NaN otherwise).
// Out through a pointer: no V4 (or its mask) is returned by value.
template <typename T, typename Mask>
void Defined(const T& Z, const T moved[3], const T N[9], const T U[6], Mask* ok) {
  T zero = (moved[0] - moved[0]) + (moved[1] - moved[1]) + (moved[2] - moved[2]);
  for (int k = 0; k < 9; ++k) zero += N[k] - N[k];
  for (int k = 0; k < 6; ++k) zero += U[k] - U[k];
  *ok = (Z > 1e-9) & (moved[2] > 1e-9) & (zero == 0.0);
}

constexpr double kIdentityU[6] = {1, 0, 0, 1, 0, 1};

typedef long L4 __attribute__((vector_size(32)));  // a V4 comparison's lane mask

__attribute__((target_clones("arch=x86-64-v3", "default"))) void WhitenRows(
    const PropagatedWhitener::Params& p, int n, const double* __restrict X, const double* __restrict Y,
    const double* __restrict Z, double* const* __restrict U) {
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    V4 x, y, z;
    lanes::Get(X, i, &x), lanes::Get(Y, i, &y), lanes::Get(Z, i, &z);
    V4 u[6], N[9], moved[3];
    WhiteningCore(p, x, y, z, u, N, moved);
    L4 ok;
    Defined(z, moved, N, u, &ok);
    for (int k = 0; k < 6; ++k) {
      const V4 identity = V4{} + kIdentityU[k];
      lanes::Put(U[k], i, ok ? u[k] : identity);
    }
  }
  for (; i < n; ++i) {
    double u[6], N[9], moved[3];
    WhiteningCore(p, X[i], Y[i], Z[i], u, N, moved);
    bool ok;
    Defined(Z[i], moved, N, u, &ok);
    for (int k = 0; k < 6; ++k) U[k][i] = ok ? u[k] : kIdentityU[k];
  }
}

}  // namespace

PropagatedWhitener::PropagatedWhitener(const StereoRig& rig, const Rigid3& curr_from_prev) {
  const Eigen::Matrix3d R = curr_from_prev.R();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) params_.R[3 * i + j] = R(i, j);
    params_.t[i] = curr_from_prev.translation(i);
  }
  params_.f = rig.f;
  params_.inv_f = 1.0 / rig.f;
  params_.inv_b = 1.0 / rig.baseline;
  params_.fb = rig.f * rig.baseline;
}

PropagatedWhitener::PropagatedWhitener(const StereoRig& rig, const Rigid3& curr_from_prev,
                                       const Eigen::Matrix3d& model_whitening)
    : PropagatedWhitener(rig, curr_from_prev) {
  if (!model_whitening.isIdentity(0.0)) {
    const Eigen::Matrix3d inverse = model_whitening.inverse();
    for (int k = 0; k < 9; ++k) params_.V[k] = model_whitening(k / 3, k % 3), params_.Vinv[k] = inverse(k / 3, k % 3);
    params_.has_model = true;
  }
}

Eigen::Matrix3d PropagatedWhitener::operator()(const Eigen::Vector3d& point_prev) const {
  double u[6], N[9], moved[3];
  const double Z = point_prev.z();
  WhiteningCore(params_, point_prev.x(), point_prev.y(), Z, u, N, moved);
  bool ok;
  Defined(Z, moved, N, u, &ok);
  if (!ok) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3d U;
  U << u[0], u[1], u[2], 0, u[3], u[4], 0, 0, u[5];
  return U;
}

void PropagatedWhitener::Apply(int n, const double* X, const double* Y, const double* Z, double* const U[6]) const {
  WhitenRows(params_, n, X, Y, Z, U);
}

void PropagatedWhitener::Apply(const double* X, const double* Y, const double* Z, RowWhitenings* out) const {
  WhitenRows(params_, out->size(), X, Y, Z, out->U);
}

RowWhitenings::RowWhitenings(int n) { Resize(n); }

void RowWhitenings::Resize(int n) {
  n_ = n;
  store_.resize(6 * static_cast<size_t>(n));
  for (int k = 0; k < 6; ++k) U[k] = store_.data() + k * static_cast<size_t>(n);
}

Eigen::Matrix3d RowWhitenings::operator()(int i) const {
  Eigen::Matrix3d W;
  W << U[0][i], U[1][i], U[2][i], 0, U[3][i], U[4][i], 0, 0, U[5][i];
  return W;
}

Eigen::Matrix3d PropagatedResidualCovariance(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                             const Rigid3& curr_from_prev) {
  // The definition's form (J_pi(Y)^-1 by a general inverse), independent of the closed forms above: the
  // tests hold the whitening against it.
  const Eigen::Matrix3d R = curr_from_prev.R();
  const Eigen::Vector3d moved = R * point_prev + curr_from_prev.translation;
  if (!(moved.z() > 1e-9) || !(point_prev.z() > 1e-9) || !moved.allFinite()) return 2.0 * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d M = rig.ProjectJacobian(moved) * R * rig.ProjectJacobian(point_prev).inverse();
  if (!M.allFinite()) return 2.0 * Eigen::Matrix3d::Identity();
  return Eigen::Matrix3d::Identity() + M * M.transpose();
}

Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev) {
  return PropagatedWhitener(rig, curr_from_prev)(point_prev);
}

Eigen::Matrix3d PropagatedWhitening(const StereoRig& rig, const Eigen::Vector3d& point_prev,
                                    const Rigid3& curr_from_prev, const Eigen::Matrix3d& model_whitening) {
  return PropagatedWhitener(rig, curr_from_prev, model_whitening)(point_prev);
}

void SetPropagatedWhitening(PreparedMatches* m, const Rigid3& curr_from_prev) {
  const int n = m->size();
  for (auto* w : {&m->w00, &m->w01, &m->w02, &m->w11, &m->w12, &m->w22}) w->resize(n);
  double* const U[6] = {m->w00.data(), m->w01.data(), m->w02.data(), m->w11.data(), m->w12.data(), m->w22.data()};
  PropagatedWhitener(m->rig, curr_from_prev).Apply(n, m->X.data(), m->Y.data(), m->Z.data(), U);
  m->whitened = true;
}

}  // namespace noisevo
