#include "estimators/refine/noise_kernel.h"

#include <algorithm>

#include "estimators/kernels/lanes.h"

namespace noisevo {

using lanes::V4;

namespace {
// (j, q) of the upper-triangle index 0..5 of a symmetric 3x3 block.
constexpr int kUpper[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) void NoiseStep(
    const BundleRowsSoA& rows, const MotionKernelParams& p_in, const Eigen::Vector3d* points,
    const double P[9], double nu, double dim, bool restricted, double* m_out, char* in_front, char* pinv,
    NoiseStepSums* sums) {
  MotionKernelParams p = p_in;
  for (int k = 0; k < 9; ++k) p.W[k] = k % 4 == 0 ? 1.0 : 0.0;  // pixel residuals
  const double* R = p.R;
  V4 acc[8] = {};
  for (int i0 = 0; i0 < rows.padded; i0 += 4) {
    const int lanes_real = std::min(rows.n - i0, 4);
    V4 X, Y, Z, xc, yc, zc, ul, ur, v;
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3d& Q = points[l < lanes_real ? i0 + l : 0];
      X[l] = Q.x(), Y[l] = Q.y(), Z[l] = Q.z();
    }
    lanes::Transform(p, X, Y, Z, &xc, &yc, &zc);
    lanes::View v0, v1;
    lanes::Load3(rows.ul0, rows.ur0, rows.v0, i0, &ul, &ur, &v);
    lanes::StereoView(p, X, Y, Z, ul, ur, v, &v0);
    lanes::Load3(rows.ul1, rows.ur1, rows.v1, i0, &ul, &ur, &v);
    lanes::StereoView(p, xc, yc, zc, ul, ur, v, &v1);
    const V4* e0 = v0.r;
    const V4* e1 = v1.r;
    V4 Pe0[3], Pe1[3];
    for (int k = 0; k < 3; ++k) {
      Pe0[k] = P[3 * k] * e0[0] + P[3 * k + 1] * e0[1] + P[3 * k + 2] * e0[2];
      Pe1[k] = P[3 * k] * e1[0] + P[3 * k + 1] * e1[1] + P[3 * k + 2] * e1[2];
    }
    const V4 m = (e0[0] * Pe0[0] + e0[1] * Pe0[1] + e0[2] * Pe0[2]) +
                 (e1[0] * Pe1[0] + e1[1] * Pe1[1] + e1[2] * Pe1[2]);
    V4 tau = (nu + dim) / (nu + m);
    V4 w2;
    lanes::Get(rows.w2, i0, &w2);
    V4 term[6];
    for (int k = 0; k < 6; ++k) {
      const int j = kUpper[k][0], q = kUpper[k][1];
      term[k] = tau * (e0[j] * e0[q] + e1[j] * e1[q]);
    }
    bool flagged[4] = {false, false, false, false};
    if (restricted) {
      // B = dpi/dY at Y (rows v0.a), A = dpi/dY at Y_c times R; M = B^T P B + A^T P A.
      V4 A[3][3], PB[3][3], PA[3][3], M[3][3];
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
          A[k][j] = v1.a[k][0] * R[j] + v1.a[k][1] * R[3 + j] + v1.a[k][2] * R[6 + j];
      const V4(&B)[3][3] = v0.a;
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
          PB[k][j] = P[3 * k] * B[0][j] + P[3 * k + 1] * B[1][j] + P[3 * k + 2] * B[2][j];
          PA[k][j] = P[3 * k] * A[0][j] + P[3 * k + 1] * A[1][j] + P[3 * k + 2] * A[2][j];
        }
      for (int j = 0; j < 3; ++j)
        for (int q = j; q < 3; ++q)
          M[j][q] = M[q][j] = (B[0][j] * PB[0][q] + B[1][j] * PB[1][q] + B[2][j] * PB[2][q]) +
                              (A[0][j] * PA[0][q] + A[1][j] * PA[1][q] + A[2][j] * PA[2][q]);
      V4 d[3];
      for (int j = 0; j < 3; ++j) {
        d[j] = M[j][j];
        for (int l = 0; l < 4; ++l) d[j][l] = 1.0 / std::sqrt(std::max(d[j][l], 1e-300));
      }
      // Ms = D M D (unit diagonal: trace 3, so lambda_max <= 3 and lambda_min >= det / 9; a determinant
      // above 2.7e-11 means lambda_min > 1e-12 lambda_max and the pseudo-inverse is the inverse).
      const V4 a = d[0] * M[0][0] * d[0], b = d[0] * M[0][1] * d[1], c = d[0] * M[0][2] * d[2];
      const V4 dd = d[1] * M[1][1] * d[1], e = d[1] * M[1][2] * d[2], f = d[2] * M[2][2] * d[2];
      const V4 C00 = dd * f - e * e, C01 = c * e - b * f, C02 = b * e - c * dd;
      const V4 C11 = a * f - c * c, C12 = b * c - a * e, C22 = a * dd - b * b;
      const V4 det = a * C00 + b * C01 + c * C02;
      const V4 inv_det = 1.0 / det;
      const V4 Ci[3][3] = {{C00, C01, C02}, {C01, C11, C12}, {C02, C12, C22}};
      V4 V[3][3];
      for (int j = 0; j < 3; ++j)
        for (int q = 0; q < 3; ++q) V[j][q] = d[j] * (Ci[j][q] * inv_det) * d[q];
      V4 BV[3][3], AV[3][3];
      for (int k = 0; k < 3; ++k)
        for (int q = 0; q < 3; ++q) {
          BV[k][q] = B[k][0] * V[0][q] + B[k][1] * V[1][q] + B[k][2] * V[2][q];
          AV[k][q] = A[k][0] * V[0][q] + A[k][1] * V[1][q] + A[k][2] * V[2][q];
        }
      V4 extra[6];
      for (int k = 0; k < 6; ++k) {
        const int j = kUpper[k][0], q = kUpper[k][1];
        extra[k] = (BV[j][0] * B[q][0] + BV[j][1] * B[q][1] + BV[j][2] * B[q][2]) +
                   (AV[j][0] * A[q][0] + AV[j][1] * A[q][1] + AV[j][2] * A[q][2]);
      }
      for (int l = 0; l < 4; ++l) {
        flagged[l] = !(det[l] > 2.7e-11);
        for (int k = 0; k < 6; ++k) term[k][l] += flagged[l] ? 0.0 : extra[k][l];
      }
    }
    for (int l = 0; l < 4; ++l) {
      const bool real = l < lanes_real;
      const bool front = real && Z[l] > 0 && zc[l] > 0;
      if (real) {
        in_front[i0 + l] = front;
        pinv[i0 + l] = front && flagged[l];
        m_out[i0 + l] = m[l];
      }
      if (!front) {  // no part in the sums (its terms may be NaN)
        w2[l] = tau[l] = 0.0;
        for (int k = 0; k < 6; ++k) term[k][l] = 0.0;
      }
    }
    for (int k = 0; k < 6; ++k) acc[k] += w2 * term[k];
    acc[6] += w2;
    acc[7] += w2 * tau;
  }
  for (int k = 0; k < 6; ++k) sums->S[k] = lanes::Sum(acc[k]);
  sums->n = lanes::Sum(acc[6]);
  sums->tau_sum = lanes::Sum(acc[7]);
}

}  // namespace noisevo
