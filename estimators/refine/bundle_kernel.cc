#include "estimators/refine/bundle_kernel.h"

#include <algorithm>

#include "estimators/kernels/lanes.h"

namespace noisevo {

using lanes::V4;

void BundleBlocksSoA::Resize(int padded) {  // no zeroing: BundleNormalEquations writes every padded row
  for (std::vector<double>& v : hmp) v.resize(padded);
  for (std::vector<double>& v : hpp) v.resize(padded);
  for (std::vector<double>& v : gp) v.resize(padded);
}

Eigen::Matrix<double, 6, 3> BundleBlocksSoA::Hmp(int i) const {
  Eigen::Matrix<double, 6, 3> m;
  for (int u = 0; u < 6; ++u)
    for (int j = 0; j < 3; ++j) m(u, j) = hmp[3 * u + j][i];
  return m;
}

Eigen::Matrix3d BundleBlocksSoA::Hpp(int i) const {
  Eigen::Matrix3d m;
  m << hpp[0][i], hpp[1][i], hpp[2][i], hpp[1][i], hpp[3][i], hpp[4][i], hpp[2][i], hpp[4][i], hpp[5][i];
  return m;
}

Eigen::Vector3d BundleBlocksSoA::Gp(int i) const { return Eigen::Vector3d(gp[0][i], gp[1][i], gp[2][i]); }

namespace {

constexpr double kMinDepth = 1e-9;
// (j, q) of the upper-triangle index 0..5 of a symmetric 3x3 block.
constexpr int kUpper[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
// The upper-triangle index of (j, q), either order.
constexpr int kSym[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) bool BundleNormalEquations(
    const BundleRowsSoA& m, const MotionKernelParams& p, const RobustLoss& loss, bool joint,
    const Eigen::Vector3d* points, BundleBlocksSoA* blocks, BundleSums* sums) {
  V4 acc[27];
  for (V4& a : acc) a = V4{};
  double cost = 0.0, weighted_r2 = 0.0;
  int residual_dof = 0;
  bool in_front = true;
  const double* R = p.R;
  for (int i0 = 0; i0 < m.padded; i0 += 4) {
    const int lanes_real = std::min(m.n - i0, 4);
    V4 X, Y, Z;
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3d& P = points[l < lanes_real ? i0 + l : 0];
      X[l] = P.x(), Y[l] = P.y(), Z[l] = P.z();
    }
    V4 xc, yc, zc;
    lanes::Transform(p, X, Y, Z, &xc, &yc, &zc);
    lanes::View v0;
    V4 ul, ur, v;
    lanes::Load3(m.ul0, m.ur0, m.v0, i0, &ul, &ur, &v);
    lanes::StereoView(p, X, Y, Z, ul, ur, v, &v0);
    lanes::View v1;
    lanes::Load3(m.ul1, m.ur1, m.v1, i0, &ul, &ur, &v);
    lanes::StereoView(p, xc, yc, zc, ul, ur, v, &v1);
    const V4 s0 = v0.r[0] * v0.r[0] + v0.r[1] * v0.r[1] + v0.r[2] * v0.r[2];
    const V4 s1 = v1.r[0] * v1.r[0] + v1.r[1] * v1.r[1] + v1.r[2] * v1.r[2];
    // The loss per row (a switch on its kind), the cost summed row by row in order.
    V4 c0, c1;
    for (int l = 0; l < 4; ++l) {
      const double w2 = m.w2[i0 + l];
      double rho[3];
      if (joint) {
        loss.Evaluate(s0[l] + s1[l], rho);
        if (l < lanes_real) cost += w2 * rho[0];
        c0[l] = c1[l] = w2 * rho[1];
      } else {
        loss.Evaluate(s0[l], rho);
        const double rho0 = w2 * rho[0];
        c0[l] = w2 * rho[1];
        loss.Evaluate(s1[l], rho);
        if (l < lanes_real) cost += rho0, cost += w2 * rho[0];
        c1[l] = w2 * rho[1];
      }
      if (l < lanes_real) {
        in_front = in_front && Z[l] > kMinDepth && zc[l] > kMinDepth;
        weighted_r2 += c0[l] * s0[l] + c1[l] * s1[l];
        residual_dof += (c0[l] > 0 ? 3 : 0) + (c1[l] > 0 ? 3 : 0) - 3;
      }
    }
    if (!in_front) return false;
    // A_k = [(a_1k x Y_c)^T, -a_1k^T], P_k = -a_1k^T R.
    V4 A[3][6], Pk[3][3];
    lanes::MotionJacobian(v1, xc, yc, zc, A);
    for (int k = 0; k < 3; ++k) {
      const V4* a = v1.a[k];
      for (int j = 0; j < 3; ++j) Pk[k][j] = -(a[0] * R[j] + a[1] * R[3 + j] + a[2] * R[6 + j]);
    }
    int e = 0;
    for (int u = 0; u < 6; ++u)
      for (int w = u; w < 6; ++w, ++e)
        acc[e] += c1 * (A[0][u] * A[0][w] + A[1][u] * A[1][w] + A[2][u] * A[2][w]);
    for (int u = 0; u < 6; ++u)
      acc[21 + u] += c1 * (A[0][u] * v1.r[0] + A[1][u] * v1.r[1] + A[2][u] * v1.r[2]);
    for (int u = 0; u < 6; ++u)
      for (int j = 0; j < 3; ++j)
        lanes::Put(blocks->hmp[3 * u + j], i0,
                   c1 * (A[0][u] * Pk[0][j] + A[1][u] * Pk[1][j] + A[2][u] * Pk[2][j]));
    for (int k = 0; k < 6; ++k) {
      const int j = kUpper[k][0], q = kUpper[k][1];
      lanes::Put(blocks->hpp[k], i0,
                 c0 * (v0.a[0][j] * v0.a[0][q] + v0.a[1][j] * v0.a[1][q] + v0.a[2][j] * v0.a[2][q]) +
                     c1 * (Pk[0][j] * Pk[0][q] + Pk[1][j] * Pk[1][q] + Pk[2][j] * Pk[2][q]));
    }
    for (int j = 0; j < 3; ++j)
      lanes::Put(blocks->gp[j], i0,
                 c1 * (Pk[0][j] * v1.r[0] + Pk[1][j] * v1.r[1] + Pk[2][j] * v1.r[2]) -
                     c0 * (v0.a[0][j] * v0.r[0] + v0.a[1][j] * v0.r[1] + v0.a[2][j] * v0.r[2]));
  }
  for (int e = 0; e < 27; ++e) sums->mm[e] = lanes::Sum(acc[e]);
  sums->cost = 0.5 * cost;
  sums->weighted_r2 = weighted_r2;
  sums->residual_dof = residual_dof;
  return true;
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void BundleReduce(const BundleBlocksSoA& b,
                                                                              int padded, double radius,
                                                                              SymmetricBlocksSoA* pinv,
                                                                              double out[27]) {
  V4 acc[27];
  for (V4& a : acc) a = V4{};
  for (int i0 = 0; i0 < padded; i0 += 4) {
    // P = H_pp + D_p, inverted by its adjugate (symmetric: six cofactors).
    V4 h[6];
    for (int k = 0; k < 6; ++k) lanes::Get(b.hpp[k], i0, &h[k]);
    V4 a = h[0], d = h[3], f = h[5];
    for (int l = 0; l < 4; ++l) {
      a[l] += std::clamp(h[0][l], 1e-6, 1e32) / radius;
      d[l] += std::clamp(h[3][l], 1e-6, 1e32) / radius;
      f[l] += std::clamp(h[5][l], 1e-6, 1e32) / radius;
    }
    const V4 bb = h[1], c = h[2], e = h[4];
    const V4 A00 = d * f - e * e, A01 = c * e - bb * f, A02 = bb * e - c * d;
    const V4 A11 = a * f - c * c, A12 = bb * c - a * e, A22 = a * d - bb * bb;
    const V4 inv_det = 1.0 / (a * A00 + bb * A01 + c * A02);
    const V4 Pi[6] = {A00 * inv_det, A01 * inv_det, A02 * inv_det,
                      A11 * inv_det, A12 * inv_det, A22 * inv_det};
    for (int k = 0; k < 6; ++k) lanes::Put((*pinv)[k], i0, Pi[k]);
    V4 hmp[6][3], K[6][3], g[3];
    for (int u = 0; u < 6; ++u)
      for (int j = 0; j < 3; ++j) lanes::Get(b.hmp[3 * u + j], i0, &hmp[u][j]);
    for (int j = 0; j < 3; ++j) lanes::Get(b.gp[j], i0, &g[j]);
    for (int u = 0; u < 6; ++u)
      for (int j = 0; j < 3; ++j)
        K[u][j] = hmp[u][0] * Pi[kSym[0][j]] + hmp[u][1] * Pi[kSym[1][j]] + hmp[u][2] * Pi[kSym[2][j]];
    int k = 0;
    for (int u = 0; u < 6; ++u)
      for (int w = u; w < 6; ++w, ++k)
        acc[k] += K[u][0] * hmp[w][0] + K[u][1] * hmp[w][1] + K[u][2] * hmp[w][2];
    for (int u = 0; u < 6; ++u) acc[21 + u] += K[u][0] * g[0] + K[u][1] * g[1] + K[u][2] * g[2];
  }
  for (int k = 0; k < 27; ++k) out[k] = -lanes::Sum(acc[k]);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) BundleStepSums BundleBackSubstitute(
    const BundleBlocksSoA& b, const SymmetricBlocksSoA& pinv, int n, const double dm[6],
    const Eigen::Vector3d* points, Eigen::Vector3d* trial) {
  V4 step2 = {}, x2 = {}, g_dot = {}, dHd = {};
  const double* m = dm;
  const int padded = (n + 3) / 4 * 4;
  for (int i0 = 0; i0 < padded; i0 += 4) {
    const int lanes_real = std::min(n - i0, 4);
    V4 hmp[6][3], g[3], Pi[6], h[6];
    for (int u = 0; u < 6; ++u)
      for (int j = 0; j < 3; ++j) lanes::Get(b.hmp[3 * u + j], i0, &hmp[u][j]);
    for (int j = 0; j < 3; ++j) lanes::Get(b.gp[j], i0, &g[j]);
    for (int k = 0; k < 6; ++k) lanes::Get(pinv[k], i0, &Pi[k]), lanes::Get(b.hpp[k], i0, &h[k]);
    V4 q[3], dp[3];
    for (int j = 0; j < 3; ++j)
      q[j] = g[j] + (hmp[0][j] * m[0] + hmp[1][j] * m[1] + hmp[2][j] * m[2] + hmp[3][j] * m[3] +
                     hmp[4][j] * m[4] + hmp[5][j] * m[5]);
    for (int j = 0; j < 3; ++j)
      dp[j] = -(Pi[kSym[j][0]] * q[0] + Pi[kSym[j][1]] * q[1] + Pi[kSym[j][2]] * q[2]);
    // H_mp dp (6) and H_pp dp (3).
    V4 mdp = {};
    for (int u = 0; u < 6; ++u) mdp += m[u] * (hmp[u][0] * dp[0] + hmp[u][1] * dp[1] + hmp[u][2] * dp[2]);
    V4 pdp = {};
    for (int j = 0; j < 3; ++j)
      pdp += dp[j] * (h[kSym[j][0]] * dp[0] + h[kSym[j][1]] * dp[1] + h[kSym[j][2]] * dp[2]);
    V4 X, Y, Z;
    for (int l = 0; l < 4; ++l) {
      const Eigen::Vector3d& P = points[l < lanes_real ? i0 + l : 0];
      X[l] = P.x(), Y[l] = P.y(), Z[l] = P.z();
    }
    // Padding rows have zero blocks, so zero dp, but a copy of row 0's point: masked out of x2.
    V4 real;
    for (int l = 0; l < 4; ++l) real[l] = l < lanes_real ? 1.0 : 0.0;
    step2 += dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
    x2 += real * (X * X + Y * Y + Z * Z);
    g_dot += g[0] * dp[0] + g[1] * dp[1] + g[2] * dp[2];
    dHd += 2.0 * mdp + pdp;
    for (int l = 0; l < lanes_real; ++l)
      trial[i0 + l] = Eigen::Vector3d(X[l] + dp[0][l], Y[l] + dp[1][l], Z[l] + dp[2][l]);
  }
  BundleStepSums s;
  s.step2 = lanes::Sum(step2);
  s.x2 = lanes::Sum(x2);
  s.g_dot = lanes::Sum(g_dot);
  s.dHd = lanes::Sum(dHd);
  return s;
}

}  // namespace noisevo
