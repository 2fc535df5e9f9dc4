#include "estimators/robust/erode.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "estimators/geometry/so3.h"
#include "estimators/robust/residuals.h"
#include "estimators/robust/weighted_fit.h"

namespace noisevo {
namespace {

double PseudoHuberCost(const PreparedMatches& m, const Rigid3& X, double b, std::vector<double>* sq) {
  ComputeResiduals<false>(m, X, sq->data());
  const double b2 = b * b;
  double cost = 0;
  for (int i = 0; i < m.size(); ++i) {
    const double s = InFront((*sq)[i]) ? (*sq)[i] : kBehindCamera;  // NaN (depth exactly 0) counts as behind
    cost += m.weight[i] * 2.0 * b2 * (std::sqrt(1.0 + s / b2) - 1.0);
  }
  return cost;
}

}  // namespace

PseudoHuberResult MinimisePseudoHuber(const PreparedMatches& m, const Rigid3& start, double b,
                                      int max_iterations) {
  PseudoHuberResult result;
  result.curr_from_prev = start;
  std::vector<double> sq(m.size());
  double cost = PseudoHuberCost(m, start, b, &sq);
  double mu = 1e-4;
  const double b2 = b * b;
  for (int it = 0; it < max_iterations; ++it) {
    result.iterations = it + 1;
    const Rigid3& X = result.curr_from_prev;
    const Eigen::Matrix3d R = X.R();
    Matrix6d H = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (int i = 0; i < m.size(); ++i) {
      const Eigen::Vector3d Yc = R * m.point_prev[i] + X.translation;
      if (!(Yc.z() > 0)) continue;
      const Eigen::Vector3d z(m.ul[i], m.ur[i], m.v[i]);
      const Eigen::Vector3d e = z - m.rig.Project(Yc);
      const double omega = m.weight[i] / std::sqrt(1.0 + e.squaredNorm() / b2);  // IRLS weight rho'(|e|^2)
      Eigen::Matrix<double, 3, 6> A;
      A.leftCols<3>() = -Hat(Yc);
      A.rightCols<3>().setIdentity();
      A = m.rig.ProjectJacobian(Yc) * A;  // e(delta) ~ e - A delta
      H.noalias() += omega * A.transpose() * A;
      g.noalias() += omega * A.transpose() * e;
    }
    bool converged = false;
    const bool improved = DampedStep(
        H, g, [&](const Rigid3& Y) { return PseudoHuberCost(m, Y, b, &sq); }, &result.curr_from_prev, &cost, &mu,
        &converged);
    result.converged = converged;
    if (!improved) result.converged = true;  // no descent direction left: a (local) minimum
    if (result.converged) break;
  }
  result.cost = cost;
  return result;
}

}  // namespace noisevo
