#include "estimators/robust/residuals.h"

#include <algorithm>
#include <cstring>

#include "estimators/robust/threshold_sums.h"

namespace noisevo {
namespace {

// Rows [i0, i1): squared residuals into sq and, with kComponents, the components into eu, er, ev. Branch-free
// so that the compiler vectorises it (RowResidual: a select, no guarded division); always inlined, so that
// it is compiled for each target of its callers.
template <bool kComponents, bool kWhitened = false>
__attribute__((always_inline)) inline void ResidualRows(const PreparedMatches& m, const RowResidual& row,
                                                        int i0, int i1, double* __restrict sq,
                                                        double* __restrict eu, double* __restrict er,
                                                        double* __restrict ev) {
  const double* __restrict X = m.X.data();
  const double* __restrict Y = m.Y.data();
  const double* __restrict Z = m.Z.data();
  const double* __restrict ul = m.ul.data();
  const double* __restrict ur = m.ur.data();
  const double* __restrict v = m.v.data();
  const double* __restrict w00 = m.w00.data();
  const double* __restrict w01 = m.w01.data();
  const double* __restrict w02 = m.w02.data();
  const double* __restrict w11 = m.w11.data();
  const double* __restrict w12 = m.w12.data();
  const double* __restrict w22 = m.w22.data();
  for (int i = i0; i < i1; ++i) {
    double e0, e1, e2;
    if constexpr (kWhitened) {
      sq[i] = row.WhitenedSquared(X[i], Y[i], Z[i], ul[i], ur[i], v[i], w00[i], w01[i], w02[i], w11[i], w12[i],
                                  w22[i], &e0, &e1, &e2);
    } else {
      sq[i] = row.Squared(X[i], Y[i], Z[i], ul[i], ur[i], v[i], &e0, &e1, &e2);
    }
    if constexpr (kComponents) {
      eu[i] = e0;
      er[i] = e1;
      ev[i] = e2;
    }
  }
}

template <bool kComponents>
inline void ResidualKernel(const PreparedMatches& m, const Rigid3& curr_from_prev, double* __restrict sq,
                           double* __restrict eu, double* __restrict er, double* __restrict ev) {
  if (m.whitened) {
    ResidualRows<kComponents, true>(m, RowResidual(curr_from_prev, m.rig), 0, m.size(), sq, eu, er, ev);
  } else {
    ResidualRows<kComponents>(m, RowResidual(curr_from_prev, m.rig), 0, m.size(), sq, eu, er, ev);
  }
}

// The fused pass: `Sums` is TruncatedLanes or OutlierCount.
template <typename Sums, bool kWhitened>
__attribute__((always_inline)) inline bool ScoreKernel(const PreparedMatches& m, const Rigid3& curr_from_prev,
                                                       double t2, double bound, double* sq, double* cost,
                                                       int* inliers) {
  const RowResidual row(curr_from_prev, m.rig);
  const double* w = m.weighted ? m.weight.data() : nullptr;
  const int n = m.size();
  Sums sums(n);
  for (int i0 = 0; i0 < n; i0 += kScoreBlock) {
    const int i1 = std::min(i0 + kScoreBlock, n);
    ResidualRows<false, kWhitened>(m, row, i0, i1, sq, nullptr, nullptr, nullptr);
    sums.Add(sq, w, i0, i1, t2);
    if (i1 < n && !(sums.Cost() < bound)) return false;
  }
  *cost = sums.Cost();
  *inliers = sums.Inliers();
  return true;
}

// MSAC without weights, the hot path of the sweeps, as explicit four-lane vectors: lane l of a group holds
// row i + l and performs RowResidual::Squared's operations in its order (element-wise IEEE operations, no
// contraction), so the residuals have the same bits; lane l's accumulator is TruncatedLanes' sum l, so the
// sums have the same bits too. The selects are bit masks (the same in GCC and Clang). No vector crosses a
// function boundary: the two compilations pass them differently (kernels/lanes.h).
typedef double V4 __attribute__((vector_size(32)));
typedef long long V4i __attribute__((vector_size(32)));

// Rows i..i+3 of a column (memcpy: the rows are only 8-byte aligned; one unaligned load).
__attribute__((always_inline)) inline void Load(const std::vector<double>& column, int i, V4* out) {
  std::memcpy(out, column.data() + i, sizeof(V4));
}

// kWhitened: the rows' propagated whitening applied as RowResidual::WhitenedSquared does, in its order.
template <bool kWhitened>
__attribute__((always_inline)) inline bool TruncatedVectorKernel(const PreparedMatches& m,
                                                                 const Rigid3& curr_from_prev, double t2,
                                                                 double bound, double* sq, double* cost,
                                                                 int* inliers) {
  const RowResidual row(curr_from_prev, m.rig);
  const int n = m.size(), n4 = n & ~3;
  const V4 t2v = {t2, t2, t2, t2};
  const V4 min_depth = {1e-9, 1e-9, 1e-9, 1e-9};
  const V4 behind = {kBehindCamera, kBehindCamera, kBehindCamera, kBehindCamera};
  V4i behind_bits, t2_bits;
  std::memcpy(&behind_bits, &behind, sizeof behind);
  std::memcpy(&t2_bits, &t2v, sizeof t2v);
  V4 acc = {0, 0, 0, 0};
  V4i count = {0, 0, 0, 0};
  const auto partial = [&] { return (acc[0] + acc[1]) + (acc[2] + acc[3]); };
  for (int i0 = 0; i0 < n4; i0 += kScoreBlock) {
    const int i1 = std::min(i0 + kScoreBlock, n4);
    for (int i = i0; i < i1; i += 4) {
      V4 X, Y, Z, ul, ur, v;
      Load(m.X, i, &X), Load(m.Y, i, &Y), Load(m.Z, i, &Z);
      Load(m.ul, i, &ul), Load(m.ur, i, &ur), Load(m.v, i, &v);
      const V4 xc = row.r00 * X + row.r01 * Y + row.r02 * Z + row.tx;
      const V4 yc = row.r10 * X + row.r11 * Y + row.r12 * Z + row.ty;
      const V4 zc = row.r20 * X + row.r21 * Y + row.r22 * Z + row.tz;
      const V4 iz = 1.0 / zc;
      const V4 pul = row.f * xc * iz + row.cx;
      V4 e0 = ul - pul;
      V4 e1 = ur - (pul - row.fb * iz);
      V4 e2 = v - (row.f * yc * iz + row.cy);
      if constexpr (kWhitened) {
        V4 w00, w01, w02, w11, w12, w22;
        Load(m.w00, i, &w00), Load(m.w01, i, &w01), Load(m.w02, i, &w02);
        Load(m.w11, i, &w11), Load(m.w12, i, &w12), Load(m.w22, i, &w22);
        const V4 r0 = w00 * e0 + w01 * e1 + w02 * e2;
        const V4 r1 = w11 * e1 + w12 * e2;
        const V4 r2 = w22 * e2;
        e0 = r0, e1 = r1, e2 = r2;
      }
      const V4i in_front = zc > min_depth;  // -1 or 0 per lane; false for NaN
      V4 penalty;
      const V4i penalty_bits = behind_bits & ~in_front;  // +0.0 in front, kBehindCamera behind
      std::memcpy(&penalty, &penalty_bits, sizeof penalty);
      const V4 s = e0 * e0 + e1 * e1 + e2 * e2 + penalty;
      std::memcpy(sq + i, &s, sizeof s);
      const V4i inlier = s < t2v;  // false for NaN: the row costs T^2
      V4i s_bits;
      std::memcpy(&s_bits, &s, sizeof s);
      const V4i term_bits = (s_bits & inlier) | (t2_bits & ~inlier);
      V4 term;
      std::memcpy(&term, &term_bits, sizeof term);
      acc += term;
      count -= inlier;
    }
    if (i1 < n && !(partial() < bound)) return false;
  }
  TruncatedLanes lanes(n);
  for (int l = 0; l < 4; ++l) lanes.c[l] = acc[l], lanes.count[l] = static_cast<int>(count[l]);
  if (n4 < n) {  // the rows past the last multiple of four, as TruncatedLanes adds them
    ResidualRows<false, kWhitened>(m, row, n4, n, sq, nullptr, nullptr, nullptr);
    lanes.Add(sq, nullptr, n4, n, t2);
  }
  *cost = lanes.Cost();
  *inliers = lanes.Inliers();
  return true;
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) bool TruncatedCostOfMotion(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double t2, double bound, double* sq, double* cost,
    int* inliers) {
  if (!m.weighted && m.whitened) return TruncatedVectorKernel<true>(m, curr_from_prev, t2, bound, sq, cost, inliers);
  if (m.whitened) return ScoreKernel<TruncatedLanes, true>(m, curr_from_prev, t2, bound, sq, cost, inliers);
  if (!m.weighted) return TruncatedVectorKernel<false>(m, curr_from_prev, t2, bound, sq, cost, inliers);
  return ScoreKernel<TruncatedLanes, false>(m, curr_from_prev, t2, bound, sq, cost, inliers);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) bool OutlierCostOfMotion(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double t2, double bound, double* sq, double* cost,
    int* inliers) {
  if (m.whitened) return ScoreKernel<OutlierCount, true>(m, curr_from_prev, t2, bound, sq, cost, inliers);
  return ScoreKernel<OutlierCount, false>(m, curr_from_prev, t2, bound, sq, cost, inliers);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void ComputeSquaredResiduals(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq) {
  ResidualKernel<false>(m, curr_from_prev, sq, nullptr, nullptr, nullptr);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void ComputeResidualComponents(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq, double* eu, double* er, double* ev) {
  ResidualKernel<true>(m, curr_from_prev, sq, eu, er, ev);
}

}  // namespace noisevo
