// Four rows at a time as GCC/Clang vectors for the refinement kernels (motion_kernel.cc, bundle_kernel.cc,
// two_view_kernel.cc): element-wise IEEE operations, so lane l computes exactly what scalar code computes for
// row i0 + l, in the same order, in both compilations of a target_clones kernel (no contraction:
// -ffp-contract=off). A scalar in an expression with a V4 is broadcast to every lane.
//
// Include from those kernel files only. The two compilations pass a V4 by value by different ABIs (in a ymm
// register with AVX, in memory without), which Clang refuses and GCC warns about (-Wpsabi): so no function
// here takes or returns a V4 by value; vectors go by reference or pointer, and loads and stores are memcpy.
#pragma once

#include <cmath>
#include <cstring>
#include <vector>

#include "estimators/kernels/motion_kernel.h"

namespace noisevo {
namespace lanes {

typedef double V4 __attribute__((vector_size(32)));
// Rows i..i+3 of an array copied into or out of a V4 (memcpy: the rows are only 8-byte aligned; it compiles
// to one unaligned load or store).
inline void Get(const double* v, int i, V4* out) { std::memcpy(out, v + i, sizeof(V4)); }
inline void Get(const std::vector<double>& v, int i, V4* out) { Get(v.data(), i, out); }
inline void Put(double* v, int i, const V4& x) { std::memcpy(v + i, &x, sizeof(V4)); }
inline void Put(std::vector<double>& v, int i, const V4& x) { Put(v.data(), i, x); }
// Three arrays' rows i..i+3.
inline void Load3(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& c,
                  int i, V4* x, V4* y, V4* z) {
  Get(a, i, x), Get(b, i, y), Get(c, i, z);
}

inline void Sqrt(V4* a) {
  for (int l = 0; l < 4; ++l) (*a)[l] = std::sqrt((*a)[l]);
}
// The sum of the four lanes, in a fixed order.
inline double Sum(const V4& a) { return (a[0] + a[1]) + (a[2] + a[3]); }

// One view of four rows at camera-frame points (x, y, z) with measurements (ul, ur, v): the whitened
// residual r = W (z - pi) and the rows a_k of W dpi/dY (paper eq. error_svo; p holds the camera and W).
struct View {
  V4 r[3];
  V4 a[3][3];
};

// W's entry k (row-major) comes from w(k): a scalar for the solve's one W, a V4 for a whitening per row. Both
// give the same bits for the same W (a scalar times a V4 is the element-wise product).
template <typename WEntry>
inline void StereoViewWith(const MotionKernelParams& p, const V4& x, const V4& y, const V4& z, const V4& ul,
                           const V4& ur, const V4& v, const WEntry& w, View* out) {
  const V4 iz = 1.0 / z;
  const V4 fx = p.f * iz;
  const double fb = p.fb;
  const V4 pul = fx * x + p.cx;
  const V4 e0 = ul - pul;
  const V4 e1 = ur - (pul - fb * iz);
  const V4 e2 = v - (fx * y + p.cy);
  // dpi/dY: rows (fx, 0, j0), (fx, 0, j1), (0, fx, j2).
  const V4 j0 = -fx * x * iz, j1 = -(fx * x - fb * iz) * iz, j2 = -fx * y * iz;
  for (int k = 0; k < 3; ++k) {
    const auto& w0 = w(3 * k);
    const auto& w1 = w(3 * k + 1);
    const auto& w2 = w(3 * k + 2);
    out->r[k] = w0 * e0 + w1 * e1 + w2 * e2;
    out->a[k][0] = fx * (w0 + w1);
    out->a[k][1] = fx * w2;
    out->a[k][2] = w0 * j0 + w1 * j1 + w2 * j2;
  }
}

inline void StereoView(const MotionKernelParams& p, const V4& x, const V4& y, const V4& z, const V4& ul,
                       const V4& ur, const V4& v, View* out) {
  StereoViewWith(p, x, y, z, ul, ur, v, [&](int k) -> const double& { return p.W[k]; }, out);
}

// StereoView with a whitening per lane (w[k]: entry k of each row's row-major W).
inline void StereoViewRowW(const MotionKernelParams& p, const V4& x, const V4& y, const V4& z, const V4& ul,
                           const V4& ur, const V4& v, const V4 (&w)[9], View* out) {
  StereoViewWith(p, x, y, z, ul, ur, v, [&](int k) -> const V4& { return w[k]; }, out);
}

// dr/d(w, t) under the left perturbation at Y_c = (xc, yc, zc): row k is A_k = [(a_k x Y_c)^T, -a_k^T].
inline void MotionJacobian(const View& g, const V4& xc, const V4& yc, const V4& zc, V4 A[3][6]) {
  for (int k = 0; k < 3; ++k) {
    const V4* a = g.a[k];
    A[k][0] = a[1] * zc - a[2] * yc;
    A[k][1] = a[2] * xc - a[0] * zc;
    A[k][2] = a[0] * yc - a[1] * xc;
    A[k][3] = -a[0];
    A[k][4] = -a[1];
    A[k][5] = -a[2];
  }
}

// R Y + t for four points.
inline void Transform(const MotionKernelParams& p, const V4& X, const V4& Y, const V4& Z, V4* xc, V4* yc,
                      V4* zc) {
  const double* R = p.R;
  *xc = R[0] * X + R[1] * Y + R[2] * Z + p.t[0];
  *yc = R[3] * X + R[4] * Y + R[5] * Z + p.t[1];
  *zc = R[6] * X + R[7] * Y + R[8] * Z + p.t[2];
}

}  // namespace lanes
}  // namespace noisevo
