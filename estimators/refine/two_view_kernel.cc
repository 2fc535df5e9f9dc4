#include "estimators/refine/two_view_kernel.h"

#include <cmath>
#include <limits>

#include "estimators/kernels/lanes.h"

namespace noisevo {

using lanes::V4;

TwoViewRowsSoA TwoViewRowsOf(const std::vector<StereoMatch>& matches, const PreparedMatches& m) {
  TwoViewRowsSoA soa;
  TwoViewRowsInto(matches, m, &soa);
  return soa;
}

void TwoViewRowsInto(const std::vector<StereoMatch>& matches, const PreparedMatches& m, TwoViewRowsSoA* out) {
  TwoViewRowsSoA& soa = *out;
  soa.n = m.size();
  soa.padded = (soa.n + 3) / 4 * 4;
  for (std::vector<double>* v :
       {&soa.X, &soa.Y, &soa.Z, &soa.ul0, &soa.ur0, &soa.v0, &soa.ul1, &soa.ur1, &soa.v1})
    v->resize(soa.padded);
  for (int i = 0; i < soa.padded; ++i) {
    const int j = i < soa.n ? i : 0;  // padding: copies of row 0
    const StereoMatch& match = matches[m.row[j]];
    soa.X[i] = m.point_prev[j].x(), soa.Y[i] = m.point_prev[j].y(), soa.Z[i] = m.point_prev[j].z();
    soa.ul0[i] = match.prev.x(), soa.ur0[i] = match.prev.y(), soa.v0[i] = match.prev.z();
    soa.ul1[i] = match.curr.x(), soa.ur1[i] = match.curr.y(), soa.v1[i] = match.curr.z();
  }
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void TwoViewSquaredResiduals(
    const TwoViewRowsSoA& m, const MotionKernelParams& p_in, int iterations, double* s) {
  MotionKernelParams p = p_in;
  for (int k = 0; k < 9; ++k) p.W[k] = k % 4 == 0 ? 1.0 : 0.0;  // pixel residuals
  const double* R = p.R;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i0 = 0; i0 < m.padded; i0 += 4) {
    V4 X, Y, Z, ul0, ur0, v0, ul1, ur1, v1;
    lanes::Load3(m.X, m.Y, m.Z, i0, &X, &Y, &Z);
    lanes::Load3(m.ul0, m.ur0, m.v0, i0, &ul0, &ur0, &v0);
    lanes::Load3(m.ul1, m.ur1, m.v1, i0, &ul1, &ur1, &v1);
    // Per lane: stepping; converged (its residual at the new point is taken at the next evaluation, with no
    // depth test, as RefinePointTwoView does); done (result set, or it left a camera: NaN).
    enum State { kStepping, kConverged, kDone };
    State state[4] = {kStepping, kStepping, kStepping, kStepping};
    double result[4] = {nan, nan, nan, nan};
    for (int it = 0; it <= iterations; ++it) {
      V4 xc, yc, zc;
      lanes::Transform(p, X, Y, Z, &xc, &yc, &zc);
      for (int l = 0; l < 4; ++l)
        if (state[l] == kStepping && !(Z[l] > 0 && zc[l] > 0)) state[l] = kDone;  // left a camera
      lanes::View a, b;
      lanes::StereoView(p, X, Y, Z, ul0, ur0, v0, &a);
      lanes::StereoView(p, xc, yc, zc, ul1, ur1, v1, &b);
      const V4 e2 = a.r[0] * a.r[0] + a.r[1] * a.r[1] + a.r[2] * a.r[2] + b.r[0] * b.r[0] + b.r[1] * b.r[1] +
                    b.r[2] * b.r[2];
      bool stepping = false;
      for (int l = 0; l < 4; ++l) {
        if (state[l] == kConverged || (state[l] == kStepping && it == iterations))
          result[l] = e2[l], state[l] = kDone;
        stepping = stepping || state[l] == kStepping;
      }
      if (!stepping) break;
      // J = [dpi/dY at Y; dpi/dY at Y_c times R] (6 x 3): H = J^T J, g = J^T e, step = H^-1 g.
      V4 J[6][3];
      for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) J[k][j] = a.a[k][j];
        for (int j = 0; j < 3; ++j)
          J[3 + k][j] = b.a[k][0] * R[j] + b.a[k][1] * R[3 + j] + b.a[k][2] * R[6 + j];
      }
      const V4 e[6] = {a.r[0], a.r[1], a.r[2], b.r[0], b.r[1], b.r[2]};
      V4 H[3][3], g[3];
      for (int j = 0; j < 3; ++j) {
        for (int q = j; q < 3; ++q) {
          V4 h = J[0][j] * J[0][q];
          for (int k = 1; k < 6; ++k) h += J[k][j] * J[k][q];
          H[j][q] = h;
        }
        V4 gj = J[0][j] * e[0];
        for (int k = 1; k < 6; ++k) gj += J[k][j] * e[k];
        g[j] = gj;
      }
      // Cholesky H = L L^T, then L y = g, L^T x = y.
      V4 L00 = H[0][0];
      lanes::Sqrt(&L00);
      V4 L10 = H[0][1] / L00, L20 = H[0][2] / L00;
      const V4 d11 = H[1][1] - L10 * L10;
      V4 L11 = d11;
      lanes::Sqrt(&L11);
      V4 L21 = (H[1][2] - L20 * L10) / L11;
      const V4 d22 = H[2][2] - L20 * L20 - L21 * L21;
      V4 L22 = d22;
      lanes::Sqrt(&L22);
      // A pivot <= 0 (H numerically singular: a diverging outlier's point far away): as Eigen's LLT, which
      // RefinePointTwoView uses, the columns from that pivot on keep H's own entries and the solve goes on.
      for (int l = 0; l < 4; ++l) {
        const int fail = H[0][0][l] <= 0 ? 0 : d11[l] <= 0 ? 1 : d22[l] <= 0 ? 2 : 3;
        if (fail == 0) L00[l] = H[0][0][l], L10[l] = H[0][1][l], L20[l] = H[0][2][l];
        if (fail <= 1) L11[l] = H[1][1][l], L21[l] = H[1][2][l];
        if (fail <= 2) L22[l] = H[2][2][l];
      }
      const V4 y0 = g[0] / L00, y1 = (g[1] - L10 * y0) / L11, y2 = (g[2] - L20 * y0 - L21 * y1) / L22;
      const V4 x2 = y2 / L22, x1 = (y1 - L21 * x2) / L11, x0 = (y0 - L10 * x1 - L20 * x2) / L00;
      const V4 Xn = X + x0, Yn = Y + x1, Zn = Z + x2;
      const V4 step2 = x0 * x0 + x1 * x1 + x2 * x2, norm2 = Xn * Xn + Yn * Yn + Zn * Zn;
      for (int l = 0; l < 4; ++l) {
        if (state[l] != kStepping) continue;
        X[l] = Xn[l], Y[l] = Yn[l], Z[l] = Zn[l];
        if (step2[l] < 1e-24 * norm2[l]) state[l] = kConverged;  // |step| < 1e-12 |Y|, squared
      }
    }
    for (int l = 0; l < 4; ++l) s[i0 + l] = std::isfinite(result[l]) ? result[l] : nan;
  }
}

}  // namespace noisevo
