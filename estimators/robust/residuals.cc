#include "estimators/robust/residuals.h"

namespace noisevo {
namespace {

template <bool kComponents>
inline void ResidualKernel(const PreparedMatches& m, const Rigid3& curr_from_prev, double* __restrict sq,
                           double* __restrict eu, double* __restrict er, double* __restrict ev) {
  const Eigen::Matrix3d R = curr_from_prev.R();
  const double r00 = R(0, 0), r01 = R(0, 1), r02 = R(0, 2), r10 = R(1, 0), r11 = R(1, 1), r12 = R(1, 2),
               r20 = R(2, 0), r21 = R(2, 1), r22 = R(2, 2);
  const double tx = curr_from_prev.translation.x(), ty = curr_from_prev.translation.y(),
               tz = curr_from_prev.translation.z();
  const double f = m.rig.f, cx = m.rig.cx, cy = m.rig.cy, fb = m.rig.f * m.rig.baseline;
  const double* __restrict X = m.X.data();
  const double* __restrict Y = m.Y.data();
  const double* __restrict Z = m.Z.data();
  const double* __restrict ul = m.ul.data();
  const double* __restrict ur = m.ur.data();
  const double* __restrict v = m.v.data();
  const int n = m.size();
  // Branch-free so that the compiler vectorises it (a select between constants is fine, a guarded division is
  // not): points at or behind the camera are flagged by adding kBehindCamera. A depth of exactly 0 gives NaN;
  // scorers compare with `<`, false for NaN, so such a row is an outlier everywhere.
  constexpr double kMinDepth = 1e-9;
  for (int i = 0; i < n; ++i) {
    const double xc = r00 * X[i] + r01 * Y[i] + r02 * Z[i] + tx;
    const double yc = r10 * X[i] + r11 * Y[i] + r12 * Z[i] + ty;
    const double zc = r20 * X[i] + r21 * Y[i] + r22 * Z[i] + tz;
    const double iz = 1.0 / zc;
    const double pul = f * xc * iz + cx;
    const double e0 = ul[i] - pul;
    const double e1 = ur[i] - (pul - fb * iz);
    const double e2 = v[i] - (f * yc * iz + cy);
    sq[i] = e0 * e0 + e1 * e1 + e2 * e2 + (zc > kMinDepth ? 0.0 : kBehindCamera);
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
