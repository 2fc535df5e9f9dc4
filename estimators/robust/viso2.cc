#include "estimators/robust/viso2.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "estimators/geometry/so3.h"
#include "estimators/robust/sampler.h"

namespace noisevo {
namespace {

enum class Step { kUpdated, kConverged, kFailed };

// One Gauss-Newton step on the rows `active` (count n) with the 4-vector residual (uL, v, uR, v), weights
// applied to residual and Jacobian.
Step GaussNewtonStep(const PreparedMatches& m, const int* active, int n, bool weighted, double eps,
                     Rigid3* X) {
  if (n < 3) return Step::kFailed;
  const Eigen::Matrix3d R = X->R();
  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  for (int k = 0; k < n; ++k) {
    const int i = active[k];
    const double w = weighted ? Viso2Weight(m.ul[i], m.rig.cx) : 1.0;
    Eigen::Vector4d e;
    Eigen::Matrix<double, 4, 6> J;
    if (!Viso2Residual(m.rig, R, X->translation, m.point_prev[i], Eigen::Vector3d(m.ul[i], m.ur[i], m.v[i]), &e, &J, w))
      return Step::kFailed;
    H.noalias() += J.transpose() * J;
    g.noalias() += J.transpose() * (w * e);
  }
  const Eigen::LDLT<Matrix6d> ldlt(H);
  if (ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().cwiseAbs().minCoeff() > 1e-12 * ldlt.vectorD().cwiseAbs().maxCoeff()))
    return Step::kFailed;
  const Vector6d delta = ldlt.solve(g);
  if (!delta.allFinite()) return Step::kFailed;
  const Eigen::Quaterniond dq = ExpQuaternion(delta.head<3>());
  *X = Rigid3(dq * X->rotation, dq * X->translation + delta.tail<3>());
  return delta.cwiseAbs().maxCoeff() > eps ? Step::kUpdated : Step::kConverged;
}

Step Fit(const PreparedMatches& m, const int* active, int n, bool weighted, double eps, int max_steps,
         Rigid3* X) {
  Step s = Step::kUpdated;
  for (int it = 0; it <= max_steps && s == Step::kUpdated; ++it)
    s = GaussNewtonStep(m, active, n, weighted, eps, X);
  return s;
}

int CountInliers(const PreparedMatches& m, const Rigid3& X, double t2, std::vector<int>* inliers) {
  const Eigen::Matrix3d R = X.R();
  inliers->clear();
  Eigen::Vector4d e;
  for (int i = 0; i < m.size(); ++i)
    if (Viso2Residual(m.rig, R, X.translation, m.point_prev[i], Eigen::Vector3d(m.ul[i], m.ur[i], m.v[i]), &e,
                      nullptr) &&
        Viso2IsInlier(e, t2))
      inliers->push_back(i);
  return static_cast<int>(inliers->size());
}

}  // namespace

bool Viso2Residual(const StereoRig& rig, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                   const Eigen::Vector3d& point_prev, const Eigen::Vector3d& z_curr, Eigen::Vector4d* e,
                   Eigen::Matrix<double, 4, 6>* J, double weight) {
  const Eigen::Vector3d Yc = R * point_prev + t;
  if (!(Yc.z() > 1e-9)) return false;
  const Eigen::Vector3d p = rig.Project(Yc);
  *e = Eigen::Vector4d(z_curr.x() - p.x(), z_curr.z() - p.z(), z_curr.y() - p.y(), z_curr.z() - p.z());
  if (!J) return true;
  const double f = rig.f, iz = 1.0 / Yc.z(), iz2 = iz * iz;
  // d(uL, v, uR, v)/dYc, then dYc/d(w, dt) = [-[Yc]x | I].
  Eigen::Matrix<double, 4, 3> Jp;
  Jp << f * iz, 0, -f * Yc.x() * iz2,  //
      0, f * iz, -f * Yc.y() * iz2,    //
      f * iz, 0, -f * (Yc.x() - rig.baseline) * iz2, 0, f * iz, -f * Yc.y() * iz2;
  Eigen::Matrix<double, 3, 6> D;
  D.leftCols<3>() = -Hat(Yc);
  D.rightCols<3>().setIdentity();
  *J = weight * Jp * D;  // (w Jp) D: the weight where LIBVISO2's fit has always applied it, to the bit
  return true;
}

InitReport EstimateViso2(const PreparedMatches& m, int rows_total, const Viso2Options& o) {
  InitReport r;
  r.method = InitMethod::kViso2;
  r.solver = "gauss_newton_3";
  r.rows_used = m.size();
  r.rows_rejected = rows_total - m.size();
  r.threshold_px = o.threshold_px;
  r.noise_model = TopHat{o.threshold_px};
  if (m.size() < 6) {
    r.failure = "too few points: " + std::to_string(m.size()) + " usable rows (LIBVISO2 needs 6)";
    return r;
  }
  const double t2 = o.threshold_px * o.threshold_px;
  const SampleSequence samples(o.seed, m.size(), 3, o.iterations);
  r.sample_hash = samples.Hash();
  std::vector<int> best, current;
  Rigid3 best_motion;
  for (int it = 0; it < o.iterations; ++it) {
    Rigid3 X;  // zero motion
    ++r.iterations;
    if (Fit(m, samples.sample(it), 3, o.weights, 1e-6, 20, &X) == Step::kFailed) continue;
    ++r.hypotheses;
    if (CountInliers(m, X, t2, &current) > static_cast<int>(best.size())) {
      best.swap(current);
      best_motion = X;
    }
  }
  if (best.size() < 6) {
    r.failure = "no consensus: " + std::to_string(best.size()) + " inliers (LIBVISO2 needs 6)";
    return r;
  }
  Rigid3 X = best_motion;
  if (Fit(m, best.data(), static_cast<int>(best.size()), o.weights, 1e-8, 100, &X) != Step::kConverged) {
    r.failure = "the final Gauss-Newton on the inliers did not converge";
    return r;
  }
  // LIBVISO2 reports the RANSAC inliers (of the best hypothesis), refined motion.
  for (int i : best) r.inliers.push_back(m.row[i]);
  r.curr_from_prev = X;
  r.score = static_cast<double>(m.size() - static_cast<int>(best.size()));
  r.success = true;
  return r;
}

}  // namespace noisevo
