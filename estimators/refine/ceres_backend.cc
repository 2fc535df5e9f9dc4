// Ceres Solver as refinement's reference back end: the same problems as the dedicated core
// (refine/pair_lm.h) with the same analytic Jacobians (refine/stereo_costs.h), or automatic ones.
#include "estimators/refine/ceres_backend.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <memory>

#include "estimators/refine/stereo_costs.h"

namespace noisevo {
namespace {

using Row = RefineRow;

ceres::Solver::Options SolverOptions(const RefineOptions& o, bool schur) {
  ceres::Solver::Options s;
  s.max_num_iterations = o.max_iterations;
  s.linear_solver_type = schur ? ceres::DENSE_SCHUR : ceres::DENSE_NORMAL_CHOLESKY;
  s.function_tolerance = o.tolerance;
  s.gradient_tolerance = o.tolerance;
  s.parameter_tolerance = o.tolerance;
  s.num_threads = 1;  // deterministic; parallelism is across pairs and trials
  s.logging_type = ceres::SILENT;
  s.minimizer_progress_to_stdout = false;
  return s;
}

// The loss of one block: the model's, scaled by w^2 when weights are on. Owned by `owned`.
ceres::LossFunction* BlockLoss(ceres::LossFunction* loss, double weight, bool weighted,
                               std::vector<std::unique_ptr<ceres::LossFunction>>* owned) {
  if (!weighted) return loss;
  owned->push_back(std::make_unique<ceres::ScaledLoss>(loss, weight * weight, ceres::DO_NOT_TAKE_OWNERSHIP));
  return owned->back().get();
}

SolverSummary SummaryOf(const ceres::Solver::Summary& c) {
  SolverSummary s;
  s.usable = c.IsSolutionUsable();
  s.termination = c.termination_type == ceres::CONVERGENCE || c.termination_type == ceres::USER_SUCCESS
                      ? Termination::kConvergence
                  : c.termination_type == ceres::NO_CONVERGENCE ? Termination::kNoConvergence
                                                                : Termination::kFailure;
  s.message = c.message;
  s.initial_cost = c.initial_cost;
  s.final_cost = c.final_cost;
  s.iterations = static_cast<int>(c.iterations.size());
  return s;
}

// Solves with the points eliminated first (`ordering`: points in group 0, poses in group 1; taken over).
SolverSummary SolveSchur(const RefineOptions& o, ceres::ParameterBlockOrdering* ordering,
                         ceres::Problem* problem) {
  ceres::Solver::Options options = SolverOptions(o, true);
  options.linear_solver_ordering.reset(ordering);
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  return SummaryOf(summary);
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options p;
  p.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return p;
}

// The Ceres form of a loss: none for |r|^2 (as plain least squares), else the shared RobustLoss.
std::unique_ptr<ceres::LossFunction> CeresLossOf(const RobustLoss& loss) {
  if (loss.IsSquared()) return nullptr;
  return std::make_unique<CeresLoss>(loss);
}

// The motion as Ceres' parameter blocks (Eigen quaternion order x, y, z, w).
struct CeresMotion {
  double q[4], t[3];
  explicit CeresMotion(const Rigid3& m) {
    Eigen::Map<Eigen::Vector4d>{q} = m.rotation.coeffs();
    Eigen::Map<Eigen::Vector3d>{t} = m.translation;
  }
  Rigid3 ToRigid3() const {
    return Rigid3(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), Eigen::Vector3d(t[0], t[1], t[2]));
  }
};

}  // namespace

SolverSummary SolveMotionCeres(const std::vector<Row>& rows, const StereoRig& rig,
                               const RefinementCost& model, const RefineOptions& o, Rigid3* motion) {
  CeresMotion x(*motion);
  ceres::Problem problem(ProblemOptions());
  const std::unique_ptr<ceres::LossFunction> loss = CeresLossOf(model.loss);
  std::vector<std::unique_ptr<ceres::LossFunction>> owned;
  for (const Row& row : rows) {
    ceres::CostFunction* cost =
        o.autodiff
            ? static_cast<ceres::CostFunction*>(
                  new ceres::AutoDiffCostFunction<MotionResidualAutoDiff, 3, 4, 3>(new MotionResidualAutoDiff{
                      rig, row.point, row.z_curr,
                      row.whitened ? Eigen::Matrix3d(row.row_whitening * model.whitening) : model.whitening}))
            : new MotionCost(
                  rig, row.point, row.z_curr,
                  row.whitened ? Eigen::Matrix3d(row.row_whitening * model.whitening) : model.whitening);
    problem.AddResidualBlock(cost, BlockLoss(loss.get(), row.weight, o.viso2_weights, &owned), x.q, x.t);
  }
  problem.SetManifold(x.q, new ceres::EigenQuaternionManifold);
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(o, false), &problem, &summary);
  const SolverSummary s = SummaryOf(summary);
  if (s.usable) *motion = x.ToRigid3();
  return s;
}

// `joint`: one loss on both views of a row (a d = 6 block), as BA + inlier noise's Cauchy.
SolverSummary SolveBundleCeres(const std::vector<Row>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                               const RobustLoss& robust, bool joint, const RefineOptions& o, Rigid3* motion,
                               std::vector<Eigen::Vector3d>* points) {
  if (points->size() != rows.size()) {
    points->clear();
    for (const Row& row : rows) points->push_back(row.point);
  }
  std::vector<Eigen::Vector3d> y = *points;  // written back only when usable
  CeresMotion x(*motion);
  ceres::Problem problem(ProblemOptions());
  const std::unique_ptr<ceres::LossFunction> loss_owner = CeresLossOf(robust);
  std::vector<std::unique_ptr<ceres::LossFunction>> owned;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    double* Y = y[i].data();
    ceres::LossFunction* loss = BlockLoss(loss_owner.get(), row.weight, o.viso2_weights, &owned);
    if (joint) {
      problem.AddResidualBlock(new TwoViewCost(rig, row.z_prev, row.z_curr, W), loss, x.q, x.t, Y);
    } else {
      problem.AddResidualBlock(new PrevViewCost(rig, row.z_prev, W), loss, Y);
      ceres::CostFunction* curr =
          o.autodiff ? static_cast<ceres::CostFunction*>(
                           new ceres::AutoDiffCostFunction<CurrViewResidualAutoDiff, 3, 4, 3, 3>(
                               new CurrViewResidualAutoDiff{rig, row.z_curr, W}))
                     : new CurrViewCost(rig, row.z_curr, W);
      problem.AddResidualBlock(curr, loss, x.q, x.t, Y);
    }
    ordering->AddElementToGroup(Y, 0);  // points first: eliminated by the Schur complement
  }
  ordering->AddElementToGroup(x.q, 1);
  ordering->AddElementToGroup(x.t, 1);
  problem.SetManifold(x.q, new ceres::EigenQuaternionManifold);
  const SolverSummary s = SolveSchur(o, ordering, &problem);
  if (s.usable) {
    *motion = x.ToRigid3();
    *points = std::move(y);
  }
  return s;
}

SolverSummary SolveWindowCeres(const std::vector<WindowObservation>& obs, const StereoRig& rig,
                               const Eigen::Matrix3d& W, const RobustLoss& robust, const RefineOptions& o,
                               WindowState* state) {
  SolverSummary failed;
  const int frames = static_cast<int>(state->cam_from_ref.size());
  const int num_points = static_cast<int>(state->points.size());
  for (const WindowObservation& ob : obs)
    if (ob.point < 0 || ob.point >= num_points || ob.frame < 0 || ob.frame >= frames) {
      failed.message = "an observation names a point or frame out of range";
      return failed;
    }
  std::vector<CeresMotion> poses;
  for (const Rigid3& pose : state->cam_from_ref) poses.emplace_back(pose);
  std::vector<Eigen::Vector3d> y = state->points;  // written back only when usable
  ceres::Problem problem(ProblemOptions());
  const std::unique_ptr<ceres::LossFunction> loss_owner = CeresLossOf(robust);
  std::vector<std::unique_ptr<ceres::LossFunction>> owned;
  auto* ordering = new ceres::ParameterBlockOrdering;
  for (const WindowObservation& ob : obs) {
    CeresMotion& x = poses[ob.frame];
    double* Y = y[ob.point].data();
    problem.AddResidualBlock(new CurrViewCost(rig, ob.z, W),
                             BlockLoss(loss_owner.get(), ob.weight, ob.weight != 1.0, &owned), x.q, x.t, Y);
  }
  for (Eigen::Vector3d& point : y)
    if (problem.HasParameterBlock(point.data())) ordering->AddElementToGroup(point.data(), 0);
  for (int f = 0; f < frames; ++f) {
    if (!problem.HasParameterBlock(poses[f].q)) continue;
    problem.SetManifold(poses[f].q, new ceres::EigenQuaternionManifold);
    ordering->AddElementToGroup(poses[f].q, 1);
    ordering->AddElementToGroup(poses[f].t, 1);
    if (f == 0) {  // the gauge
      problem.SetParameterBlockConstant(poses[f].q);
      problem.SetParameterBlockConstant(poses[f].t);
    }
  }
  const SolverSummary s = SolveSchur(o, ordering, &problem);
  if (s.usable) {
    for (int f = 1; f < frames; ++f) state->cam_from_ref[f] = poses[f].ToRigid3();
    state->points = std::move(y);
  }
  return s;
}

}  // namespace noisevo
