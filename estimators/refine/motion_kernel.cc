#include "estimators/refine/motion_kernel.h"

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

namespace {

constexpr double kMinDepth = 1e-9;

// One row's geometry: Y_c, the whitened residual r and the rows a_i of W dpi/dY_c.
struct RowGeometry {
  double xc, yc, zc;
  double r[3];
  double a[3][3];
};

inline RowGeometry Geometry(const MotionRowsSoA& m, const MotionKernelParams& p, int i) {
  RowGeometry g;
  const double* R = p.R;
  g.xc = R[0] * m.X[i] + R[1] * m.Y[i] + R[2] * m.Z[i] + p.t[0];
  g.yc = R[3] * m.X[i] + R[4] * m.Y[i] + R[5] * m.Z[i] + p.t[1];
  g.zc = R[6] * m.X[i] + R[7] * m.Y[i] + R[8] * m.Z[i] + p.t[2];
  const double iz = 1.0 / g.zc;
  const double fx = p.f * iz;
  const double pul = fx * g.xc + p.cx;
  const double e0 = m.ul[i] - pul;
  const double e1 = m.ur[i] - (pul - p.fb * iz);
  const double e2 = m.v[i] - (fx * g.yc + p.cy);
  // dpi/dY_c: rows (fx, 0, j0), (fx, 0, j1), (0, fx, j2).
  const double j0 = -fx * g.xc * iz, j1 = -(fx * g.xc - p.fb * iz) * iz, j2 = -fx * g.yc * iz;
  const double* W = p.W;
  for (int k = 0; k < 3; ++k) {
    const double w0 = W[3 * k], w1 = W[3 * k + 1], w2 = W[3 * k + 2];
    g.r[k] = w0 * e0 + w1 * e1 + w2 * e2;
    g.a[k][0] = fx * (w0 + w1);
    g.a[k][1] = fx * w2;
    g.a[k][2] = w0 * j0 + w1 * j1 + w2 * j2;
  }
  return g;
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) int MotionSquaredResiduals(
    const MotionRowsSoA& m, const MotionKernelParams& p, double* __restrict s) {
  int behind = 0;
  for (int i = 0; i < m.padded; ++i) {
    const RowGeometry g = Geometry(m, p, i);
    s[i] = g.r[0] * g.r[0] + g.r[1] * g.r[1] + g.r[2] * g.r[2];
    behind += (i < m.n) & !(g.zc > kMinDepth);
  }
  return behind;
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void MotionNormalEquations(
    const MotionRowsSoA& m, const MotionKernelParams& p, const double* __restrict c, double out[27]) {
  // 27 accumulators in 4 lanes: lane l sums rows i = l mod 4, in order; the lanes are added at the end.
  double acc[27][4] = {};
  for (int i0 = 0; i0 < m.padded; i0 += 4) {
    for (int l = 0; l < 4; ++l) {
      const int i = i0 + l;
      const RowGeometry g = Geometry(m, p, i);
      double A[3][6];
      for (int k = 0; k < 3; ++k) {
        const double* a = g.a[k];
        A[k][0] = a[1] * g.zc - a[2] * g.yc;  // a x Y_c
        A[k][1] = a[2] * g.xc - a[0] * g.zc;
        A[k][2] = a[0] * g.yc - a[1] * g.xc;
        A[k][3] = -a[0];
        A[k][4] = -a[1];
        A[k][5] = -a[2];
      }
      const double ci = c[i];
      int e = 0;
      for (int u = 0; u < 6; ++u)
        for (int w = u; w < 6; ++w, ++e)
          acc[e][l] += ci * (A[0][u] * A[0][w] + A[1][u] * A[1][w] + A[2][u] * A[2][w]);
      for (int u = 0; u < 6; ++u)
        acc[21 + u][l] += ci * (A[0][u] * g.r[0] + A[1][u] * g.r[1] + A[2][u] * g.r[2]);
    }
  }
  for (int e = 0; e < 27; ++e) out[e] = (acc[e][0] + acc[e][1]) + (acc[e][2] + acc[e][3]);
}

}  // namespace noisevo
