#include "estimators/robust/weighted_fit.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <vector>

#include "estimators/geometry/so3.h"

namespace noisevo {
namespace {

// sum w |e|^2 over the listed rows; a weighted row behind the camera makes the motion unusable (infinity).
double Cost(const PreparedMatches& m, const Rigid3& X, const std::vector<int>& rows, const double* w) {
  const Eigen::Matrix3d R = X.R();
  double cost = 0;
  for (int i : rows) {
    const Eigen::Vector3d Yc = R * m.point_prev[i] + X.translation;
    if (!(Yc.z() > 0)) return std::numeric_limits<double>::infinity();
    cost += w[i] * (m.Whitening(i) * (Eigen::Vector3d(m.ul[i], m.ur[i], m.v[i]) - m.rig.Project(Yc))).squaredNorm();
  }
  return cost;
}

}  // namespace

WeightedFit FitMotionWeighted(const PreparedMatches& m, const Rigid3& start, const double* weights,
                              int max_iterations) {
  WeightedFit fit;
  fit.curr_from_prev = start;
  std::vector<int> rows;
  for (int i = 0; i < m.size(); ++i)
    if (weights[i] > 0 && std::isfinite(weights[i])) rows.push_back(i);
  if (rows.size() < 3) return fit;  // six parameters, three residuals per row
  double cost = Cost(m, start, rows, weights);
  if (!std::isfinite(cost)) return fit;
  double mu = 1e-4;
  for (int it = 0; it < max_iterations; ++it) {
    fit.iterations = it + 1;
    const Rigid3& X = fit.curr_from_prev;
    const Eigen::Matrix3d R = X.R();
    Matrix6d H = Matrix6d::Zero();
    Vector6d g = Vector6d::Zero();
    for (int i : rows) {
      const Eigen::Vector3d Yc = R * m.point_prev[i] + X.translation;
      Eigen::Vector3d e = Eigen::Vector3d(m.ul[i], m.ur[i], m.v[i]) - m.rig.Project(Yc);
      Eigen::Matrix<double, 3, 6> A;
      A.leftCols<3>() = -Hat(Yc);
      A.rightCols<3>().setIdentity();
      A = m.rig.ProjectJacobian(Yc) * A;  // e(delta) ~ e - A delta
      if (m.whitened) {  // the row's propagated noise model: r = W e (robust/residual_noise.h)
        const Eigen::Matrix3d W = m.Whitening(i);
        A = W * A;
        e = W * e;
      }
      H.noalias() += weights[i] * A.transpose() * A;
      g.noalias() += weights[i] * A.transpose() * e;
    }
    bool converged = false;
    const bool improved = DampedStep(
        H, g, [&](const Rigid3& Y) { return Cost(m, Y, rows, weights); }, &fit.curr_from_prev, &cost, &mu,
        &converged);
    if (!improved || converged) break;  // a minimum (no descent left), or no further gain
  }
  fit.cost = cost;
  fit.ok = true;
  return fit;
}

}  // namespace noisevo
