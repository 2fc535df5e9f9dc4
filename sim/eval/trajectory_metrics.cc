#include "sim/eval/trajectory_metrics.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

#include "estimators/solvers/absolute_orientation.h"

namespace noisevo::eval {
namespace {

// The best rigid alignment of positions that are collinear or coincident, where Umeyama's rotation is not
// unique. With centred positions a_i (estimate) and b_i (truth) on lines of directions d_a and d_b, the
// cross-covariance is S = sum b_i a_i^T = s1 u1 v1^T (rank one), and trace(R^T S) = s1 u1^T R v1 is
// maximal for every R with R v1 = u1. The smallest such rotation is taken (any other differs by a rotation
// about u1, which moves no aligned position); coincident positions align by their centroids alone.
Rigid3 DegenerateAlignment(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt) {
  const int n = static_cast<int>(est.size());
  if (n == 0) return Rigid3::Identity();
  Eigen::Vector3d ce, cg;
  Eigen::Matrix3d S;
  CentredCrossCovariance(est.data(), gt.data(), n, &ce, &cg, &S);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (S.allFinite() && S.norm() > 0) {
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
    R = Eigen::Quaterniond::FromTwoVectors(svd.matrixV().col(0), svd.matrixU().col(0)).toRotationMatrix();
  }
  return Rigid3(R, cg - R * ce);
}

}  // namespace

TrajectoryErrors CompareTrajectories(const std::vector<Rigid3>& gt, const std::vector<Rigid3>& est) {
  if (gt.size() != est.size())
    throw std::invalid_argument("the estimate has " + std::to_string(est.size()) +
                                " poses, the ground truth " + std::to_string(gt.size()));
  TrajectoryErrors r;
  const int n = static_cast<int>(gt.size());
  std::vector<Eigen::Vector3d> pg, pe;
  for (int i = 0; i < n; ++i) pg.push_back(gt[i].translation), pe.push_back(est[i].translation);
  // Umeyama without scale. A collinear path (a straight drive, or 2 positions) leaves only the rotation about
  // its own line free, which moves none of its positions: DegenerateAlignment fits the rest.
  if (n < 3 || SolveAbsoluteOrientation(pe.data(), pg.data(), n, &r.alignment) == 0)
    r.alignment = DegenerateAlignment(pe, pg);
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

PairErrors ErrorsAgainstTruth(const std::vector<Rigid3>& world_from_cam_truth,
                              const std::vector<Rigid3>& curr_from_prev) {
  PairErrors e;
  for (size_t k = 1; k < world_from_cam_truth.size() && k <= curr_from_prev.size(); ++k) {
    const Rigid3 true_motion = world_from_cam_truth[k].Inverse() * world_from_cam_truth[k - 1];
    const Rigid3& estimate = curr_from_prev[k - 1];
    e.trans_mm.push_back(1000 * TranslationDistance(estimate, true_motion));
    e.rot_deg.push_back(RotationDistance(estimate, true_motion) * 180.0 / M_PI);
    e.step_ratio.push_back(estimate.translation.norm() / true_motion.translation.norm());
    e.true_step_m.push_back(true_motion.translation.norm());
  }
  return e;
}

}  // namespace noisevo::eval
