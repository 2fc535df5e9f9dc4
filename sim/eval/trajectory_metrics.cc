#include "sim/eval/trajectory_metrics.h"

#include <cmath>
#include <stdexcept>

#include "estimators/solvers/absolute_orientation.h"

namespace noisevo::eval {

TrajectoryErrors CompareTrajectories(const std::vector<Rigid3>& gt, const std::vector<Rigid3>& est) {
  if (gt.size() != est.size())
    throw std::invalid_argument("the estimate has " + std::to_string(est.size()) +
                                " poses, the ground truth " + std::to_string(gt.size()));
  TrajectoryErrors r;
  const int n = static_cast<int>(gt.size());
  std::vector<Eigen::Vector3d> pg, pe;
  for (int i = 0; i < n; ++i) pg.push_back(gt[i].translation), pe.push_back(est[i].translation);
  // Umeyama without scale; a degenerate path (fewer than 3 non-collinear positions) keeps the identity.
  if (n < 3 || SolveAbsoluteOrientation(pe.data(), pg.data(), n, &r.alignment) == 0)
    r.alignment = Rigid3::Identity();
  double sq = 0, sum = 0;
  for (int i = 0; i < n; ++i) {
    const double e = (r.alignment * pe[i] - pg[i]).norm();
    sq += e * e;
    sum += e;
    r.ate_max_m = std::max(r.ate_max_m, e);
  }
  if (n > 0) r.ate_rmse_m = std::sqrt(sq / n), r.ate_mean_m = sum / n;
  double tsq = 0, rsq = 0;
  for (int k = 1; k < n; ++k) {
    const Rigid3 E = (gt[k - 1].Inverse() * gt[k]).Inverse() * (est[k - 1].Inverse() * est[k]);
    tsq += E.translation.squaredNorm();
    const double angle = RotationDistance(Rigid3::Identity(), E) * 180.0 / M_PI;
    rsq += angle * angle;
  }
  if (n > 1) r.rpe_trans_rmse_m = std::sqrt(tsq / (n - 1)), r.rpe_rot_rmse_deg = std::sqrt(rsq / (n - 1));
  return r;
}

}  // namespace noisevo::eval
