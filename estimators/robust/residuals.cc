#include "estimators/robust/residuals.h"

#include <algorithm>
#include <type_traits>

#include "estimators/robust/threshold_sums.h"

namespace noisevo {
namespace {

// Rows [i0, i1): squared residuals into sq and, with kComponents, the components into eu, er, ev. Branch-free
// so that the compiler vectorises it (RowResidual: a select, no guarded division); always inlined, so that
// it is compiled for each target of its callers.
template <bool kComponents>
__attribute__((always_inline)) inline void ResidualRows(const PreparedMatches& m, const RowResidual& row, int i0,
                                                        int i1, double* __restrict sq, double* __restrict eu,
                                                        double* __restrict er, double* __restrict ev) {
  const double* __restrict X = m.X.data();
  const double* __restrict Y = m.Y.data();
  const double* __restrict Z = m.Z.data();
  const double* __restrict ul = m.ul.data();
  const double* __restrict ur = m.ur.data();
  const double* __restrict v = m.v.data();
  for (int i = i0; i < i1; ++i) {
    double e0, e1, e2;
    sq[i] = row.Squared(X[i], Y[i], Z[i], ul[i], ur[i], v[i], &e0, &e1, &e2);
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
  ResidualRows<kComponents>(m, RowResidual(curr_from_prev, m.rig), 0, m.size(), sq, eu, er, ev);
}

// The fused pass: `Sums` is TruncatedLanes or OutlierCount.
template <typename Sums>
__attribute__((always_inline)) inline bool ScoreKernel(const PreparedMatches& m, const Rigid3& curr_from_prev,
                                                       double t2, double bound, double* sq, double* cost,
                                                       int* inliers) {
  const RowResidual row(curr_from_prev, m.rig);
  const double* w = m.weighted ? m.weight.data() : nullptr;
  const int n = m.size();
  Sums sums;
  const auto partial_cost = [&] {
    if constexpr (std::is_same_v<Sums, TruncatedLanes>) {
      return sums.Sum();
    } else {
      return sums.Cost(w != nullptr);
    }
  };
  for (int i0 = 0; i0 < n; i0 += kScoreBlock) {
    const int i1 = std::min(i0 + kScoreBlock, n);
    ResidualRows<false>(m, row, i0, i1, sq, nullptr, nullptr, nullptr);
    if constexpr (std::is_same_v<Sums, TruncatedLanes>) {
      sums.Add(sq, w, i0, i1, n & ~3, t2);
    } else {
      sums.Add(sq, w, i0, i1, t2);
    }
    if (i1 < n && !(partial_cost() < bound)) return false;
  }
  *cost = partial_cost();
  if constexpr (std::is_same_v<Sums, TruncatedLanes>) {
    *inliers = sums.Inliers();
  } else {
    *inliers = sums.inliers;
  }
  return true;
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) bool TruncatedCostOfMotion(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double t2, double bound, double* sq, double* cost,
    int* inliers) {
  return ScoreKernel<TruncatedLanes>(m, curr_from_prev, t2, bound, sq, cost, inliers);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) bool OutlierCostOfMotion(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double t2, double bound, double* sq, double* cost,
    int* inliers) {
  return ScoreKernel<OutlierCount>(m, curr_from_prev, t2, bound, sq, cost, inliers);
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
