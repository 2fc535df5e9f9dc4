#include "estimators/kernels/motion_kernel.h"

#include <limits>

#include "estimators/kernels/lanes.h"

namespace noisevo {

MotionKernelParams MakeMotionKernelParams(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                          const Eigen::Matrix3d& W, const StereoRig& rig) {
  MotionKernelParams p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.R[3 * i + j] = R(i, j), p.W[3 * i + j] = W(i, j);
    p.t[i] = t(i);
  }
  p.f = rig.f;
  p.cx = rig.cx;
  p.cy = rig.cy;
  p.fb = rig.f * rig.baseline;
  return p;
}

using lanes::V4;

namespace {

constexpr double kMinDepth = 1e-9;

// Rows i0..i0+3: Y_c = R Y + t and the view there.
inline void RowsView(const MotionRowsSoA& m, const MotionKernelParams& p, int i0, V4* xc, V4* yc, V4* zc,
                     lanes::View* g) {
  V4 X, Y, Z, ul, ur, v;
  lanes::Load3(m.X, m.Y, m.Z, i0, &X, &Y, &Z);
  lanes::Load3(m.ul, m.ur, m.v, i0, &ul, &ur, &v);
  lanes::Transform(p, X, Y, Z, xc, yc, zc);
  if (m.whitened) {
    V4 w[9];
    for (int k = 0; k < 9; ++k) lanes::Get(m.row_w[k], i0, &w[k]);
    lanes::StereoViewRowW(p, *xc, *yc, *zc, ul, ur, v, w, g);
  } else {
    lanes::StereoView(p, *xc, *yc, *zc, ul, ur, v, g);
  }
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) int MotionSquaredResiduals(
    const MotionRowsSoA& m, const MotionKernelParams& p, double* __restrict s) {
  int behind = 0;
  for (int i0 = 0; i0 < m.padded; i0 += 4) {
    V4 xc, yc, zc;
    lanes::View g;
    RowsView(m, p, i0, &xc, &yc, &zc, &g);
    const V4 s4 = g.r[0] * g.r[0] + g.r[1] * g.r[1] + g.r[2] * g.r[2];
    lanes::Put(s, i0, s4);
    for (int l = 0; l < 4; ++l) behind += (i0 + l < m.n) & !(zc[l] > kMinDepth);
  }
  return behind;
}

namespace {

// The active rows j0..j0+3 gathered into lanes with their weights c (a missing lane repeats the first active
// row with weight 0), moved by p and viewed.
inline void GatherView(const MotionRowsSoA& m, const MotionKernelParams& p, const double* c, const int* active,
                       int num_active, int j0, V4* ci, V4* xc, V4* yc, V4* zc, lanes::View* g) {
  V4 X, Y, Z, ul, ur, v, row_w[9] = {};
  for (int l = 0; l < 4; ++l) {
    const bool real = j0 + l < num_active;
    const int i = active[real ? j0 + l : 0];
    X[l] = m.X[i], Y[l] = m.Y[i], Z[l] = m.Z[i], ul[l] = m.ul[i], ur[l] = m.ur[i], v[l] = m.v[i];
    (*ci)[l] = real ? c[i] : 0.0;
    if (m.whitened)
      for (int k = 0; k < 9; ++k) row_w[k][l] = m.row_w[k][i];
  }
  lanes::Transform(p, X, Y, Z, xc, yc, zc);
  if (m.whitened) {
    lanes::StereoViewRowW(p, *xc, *yc, *zc, ul, ur, v, row_w, g);
  } else {
    lanes::StereoView(p, *xc, *yc, *zc, ul, ur, v, g);
  }
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) void MotionNormalEquations(
    const MotionRowsSoA& m, const MotionKernelParams& p, const double* __restrict c, const int* __restrict active,
    int num_active, double out[27]) {
  // 27 accumulators of 4 lanes: lane l sums the active rows j = l mod 4, in order; the lanes are added at the
  // end. The last group's missing lanes repeat the first active row with weight 0.
  V4 acc[27];
  for (V4& a : acc) a = V4{};
  for (int j0 = 0; j0 < num_active; j0 += 4) {
    V4 ci, xc, yc, zc;
    lanes::View g;
    GatherView(m, p, c, active, num_active, j0, &ci, &xc, &yc, &zc, &g);
    const V4* r = g.r;
    V4 A[3][6];
    lanes::MotionJacobian(g, xc, yc, zc, A);
    int e = 0;
    for (int u = 0; u < 6; ++u)
      for (int w = u; w < 6; ++w, ++e)
        acc[e] += ci * (A[0][u] * A[0][w] + A[1][u] * A[1][w] + A[2][u] * A[2][w]);
    for (int u = 0; u < 6; ++u) acc[21 + u] += ci * (A[0][u] * r[0] + A[1][u] * r[1] + A[2][u] * r[2]);
  }
  for (int e = 0; e < 27; ++e) out[e] = lanes::Sum(acc[e]);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) double MotionWeightedCost(
    const MotionRowsSoA& m, const MotionKernelParams& p, const double* __restrict c, const int* __restrict active,
    int num_active) {
  V4 acc{};
  bool behind = false;
  for (int j0 = 0; j0 < num_active; j0 += 4) {
    V4 ci, xc, yc, zc;
    lanes::View g;
    GatherView(m, p, c, active, num_active, j0, &ci, &xc, &yc, &zc, &g);
    acc += ci * (g.r[0] * g.r[0] + g.r[1] * g.r[1] + g.r[2] * g.r[2]);
    for (int l = 0; l < 4; ++l) behind |= (j0 + l < num_active) & !(zc[l] > kMinDepth);
  }
  return behind ? std::numeric_limits<double>::infinity() : lanes::Sum(acc);
}

}  // namespace noisevo
