#include "estimators/robust/residuals.h"

namespace noisevo {
namespace {

template <bool kComponents>
inline void ResidualKernel(const PreparedMatches& m, const Rigid3& curr_from_prev, double* __restrict sq,
                           double* __restrict eu, double* __restrict er, double* __restrict ev) {
  const RowResidual row(curr_from_prev, m.rig);
  const double* __restrict X = m.X.data();
  const double* __restrict Y = m.Y.data();
  const double* __restrict Z = m.Z.data();
  const double* __restrict ul = m.ul.data();
  const double* __restrict ur = m.ur.data();
  const double* __restrict v = m.v.data();
  const int n = m.size();
  // Branch-free so that the compiler vectorises it (RowResidual: a select, no guarded division).
  for (int i = 0; i < n; ++i) {
    double e0, e1, e2;
    sq[i] = row.Squared(X[i], Y[i], Z[i], ul[i], ur[i], v[i], &e0, &e1, &e2);
    if constexpr (kComponents) {
      eu[i] = e0;
      er[i] = e1;
      ev[i] = e2;
    }
  }
}

}  // namespace

__attribute__((target_clones("arch=x86-64-v3", "default"))) void ComputeSquaredResiduals(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq) {
  ResidualKernel<false>(m, curr_from_prev, sq, nullptr, nullptr, nullptr);
}

__attribute__((target_clones("arch=x86-64-v3", "default"))) void ComputeResidualComponents(
    const PreparedMatches& m, const Rigid3& curr_from_prev, double* sq, double* eu, double* er, double* ev) {
  ResidualKernel<true>(m, curr_from_prev, sq, eu, er, ev);
}

}  // namespace noisevo
