#include "estimators/refine/window_bundle.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "estimators/geometry/so3.h"
#include "estimators/refine/levenberg_marquardt.h"

namespace noisevo {
namespace {

using Matrix63d = Eigen::Matrix<double, 6, 3>;

// Every block at (poses, points): one pass over the points, each with its observations. Frame f's observation
// of X is r = W (z - pi(Y)), Y = R_f X + t_f, with the left perturbation of the pose (dY = -[Y]x w + dt,
// dY/dX = R_f). False when a point is at or behind a camera or the cost is not finite.
bool Evaluate(const std::vector<WindowObservation>& obs, const StereoRig& rig, const Eigen::Matrix3d& W,
              const RobustLoss& loss, const std::vector<Rigid3>& poses,
              const std::vector<Eigen::Vector3d>& points, const WindowWorkspace& ws,
              std::vector<Eigen::Matrix3d>* rotations, WindowWorkspace::Blocks* b) {
  const int frames = static_cast<int>(poses.size());
  for (int f = 0; f < frames; ++f) {
    (*rotations)[f] = poses[f].R();
    b->hff[f].setZero();
    b->gf[f].setZero();
  }
  b->cost = 0.0;
  b->weighted_r2 = 0.0;
  b->weighted_residuals = 0;
  // Per observation only A = W dpi/dY (3 x 3) is formed: with M = c A'A and g = c A'r every block is M or g
  // moved by R or [Y]x (jf = [A [Y]x, -A], jp = -A R), fewer products than from the 3 x 6 and 3 x 3
  // Jacobians.
  const int num_points = static_cast<int>(points.size());
  for (int p = 0; p < num_points; ++p) {
    Eigen::Matrix3d hpp = Eigen::Matrix3d::Zero();
    Eigen::Vector3d gp = Eigen::Vector3d::Zero();
    for (int k = ws.point_begin[p]; k < ws.point_begin[p + 1]; ++k) {
      const int i = ws.order[k];
      const WindowObservation& o = obs[i];
      const int f = o.frame;
      const Eigen::Matrix3d& R = (*rotations)[f];
      const Eigen::Vector3d Y = R * points[p] + poses[f].translation;
      if (!(Y.z() > lm::kMinDepth)) return false;
      const Eigen::Vector3d r = W * (o.z - rig.Project(Y));
      const Eigen::Matrix3d A = W * rig.ProjectJacobian(Y);  // -dr/dY
      const double s = r.squaredNorm(), w2 = o.weight * o.weight;
      double rho[3];
      loss.Evaluate(s, rho);
      b->cost += w2 * rho[0];
      const double c = w2 * rho[1];
      b->weighted_r2 += c * s;
      b->weighted_residuals += c > 0 ? 3 : 0;
      const Eigen::Matrix3d M = c * (A.transpose() * A);
      const Eigen::Vector3d g = c * (A.transpose() * r);
      const Eigen::Matrix3d MR = M * R;
      hpp.noalias() += R.transpose() * MR;  // jp' jp
      gp.noalias() -= R.transpose() * g;    // jp' r
      if (f == 0) continue;                 // the gauge: no pose block
      // jf' jp = [[Y]x M R; M R], jf' jf = [[-[Y]x M [Y]x, [Y]x M]; [-M [Y]x, M]], jf' r = [g x Y; -g].
      const Eigen::Matrix3d hat = Hat(Y);
      const Eigen::Matrix3d MH = M * hat;
      Matrix63d& hfp = b->hfp[i];
      hfp.topRows<3>().noalias() = hat * MR;
      hfp.bottomRows<3>() = MR;
      Matrix6d& hff = b->hff[f];
      hff.topLeftCorner<3, 3>().noalias() -= hat * MH;
      hff.topRightCorner<3, 3>() -= MH.transpose();
      hff.bottomLeftCorner<3, 3>() -= MH;
      hff.bottomRightCorner<3, 3>() += M;
      b->gf[f].head<3>() += g.cross(Y);
      b->gf[f].tail<3>() -= g;
    }
    b->hpp[p] = hpp;
    b->gp[p] = gp;
  }
  b->cost *= 0.5;
  return std::isfinite(b->cost);
}

// S = H_ff + D_f - sum H_fp P^-1 H_pf and b = g_f - sum H_fp P^-1 g_p, P = H_pp + D_p (D = clamped diagonal /
// radius; radius = +inf: undamped), P^-1 kept per point. Frame f (1..K-1) is block f - 1. Only S's lower
// triangle is written (the blocks of frame pairs fa >= fb), the half that the LDLT reads.
void Reduce(const std::vector<WindowObservation>& obs, const WindowWorkspace::Blocks& blk, double radius,
            const std::vector<int>& order, const std::vector<int>& point_begin,
            std::vector<Eigen::Matrix3d>* pinv, Eigen::MatrixXd* S, Eigen::VectorXd* b) {
  const int frames = static_cast<int>(blk.hff.size());
  S->setZero();
  for (int f = 1; f < frames; ++f) {
    Matrix6d h = blk.hff[f];
    if (std::isfinite(radius))
      for (int d = 0; d < 6; ++d) h(d, d) += lm::Damping(h(d, d)) / radius;
    S->block<6, 6>(6 * (f - 1), 6 * (f - 1)) = h;
    b->segment<6>(6 * (f - 1)) = blk.gf[f];
  }
  const int num_points = static_cast<int>(blk.hpp.size());
  for (int p = 0; p < num_points; ++p) {
    Eigen::Matrix3d P = blk.hpp[p];
    if (std::isfinite(radius))
      for (int d = 0; d < 3; ++d) P(d, d) += lm::Damping(P(d, d)) / radius;
    const Eigen::Matrix3d Pi = P.inverse();
    (*pinv)[p] = Pi;
    for (int ka = point_begin[p]; ka < point_begin[p + 1]; ++ka) {
      const WindowObservation& a = obs[order[ka]];
      if (a.frame == 0) continue;
      const Matrix63d T = blk.hfp[order[ka]] * Pi;
      const int ra = 6 * (a.frame - 1);
      b->segment<6>(ra).noalias() -= T * blk.gp[p];
      for (int kb = point_begin[p]; kb < point_begin[p + 1]; ++kb) {
        const WindowObservation& o = obs[order[kb]];
        if (o.frame == 0 || o.frame > a.frame) continue;
        S->block<6, 6>(ra, 6 * (o.frame - 1)).noalias() -= T * blk.hfp[order[kb]].transpose();
      }
    }
  }
}

// The window as the driver's problem (refine/levenberg_marquardt.h).
struct WindowProblem {
  const std::vector<WindowObservation>& obs;
  const StereoRig& rig;
  const Eigen::Matrix3d& W;
  const RobustLoss& loss;
  WindowState& state;
  WindowWorkspace& ws;
  std::vector<Eigen::Matrix3d>& rotations;

  int Frames() const { return static_cast<int>(state.cam_from_ref.size()); }
  double Cost() const { return ws.current.cost; }
  double GradientMax() const {
    double g = 0.0;
    for (int f = 1; f < Frames(); ++f) g = std::max(g, ws.current.gf[f].lpNorm<Eigen::Infinity>());
    for (const Eigen::Vector3d& gp : ws.current.gp) g = std::max(g, gp.lpNorm<Eigen::Infinity>());
    return g;
  }
  lm::StepInfo Step(double radius) {
    const WindowWorkspace::Blocks& c = ws.current;
    Reduce(obs, c, radius, ws.order, ws.point_begin, &ws.pinv, &ws.S, &ws.b);
    ws.ldlt.compute(ws.S);
    ws.dx.noalias() = ws.ldlt.solve(ws.b);
    ws.dx *= -1.0;
    if (ws.ldlt.info() != Eigen::Success || !ws.dx.allFinite()) return lm::StepInfo{};
    double step2 = ws.dx.squaredNorm(), x2 = 1.0;
    double g_dot = 0.0, dHd = 0.0;
    for (int f = 1; f < Frames(); ++f) {
      const auto d = ws.dx.segment<6>(6 * (f - 1));
      x2 += state.cam_from_ref[f].translation.squaredNorm();
      g_dot += c.gf[f].dot(d);
      dHd += d.dot(c.hff[f] * d);
    }
    const int num_points = static_cast<int>(state.points.size());
    for (int p = 0; p < num_points; ++p) {
      Eigen::Vector3d q = c.gp[p];
      for (int k = ws.point_begin[p]; k < ws.point_begin[p + 1]; ++k) {
        const WindowObservation& o = obs[ws.order[k]];
        if (o.frame > 0) q.noalias() += c.hfp[ws.order[k]].transpose() * ws.dx.segment<6>(6 * (o.frame - 1));
      }
      const Eigen::Vector3d dp = -(ws.pinv[p] * q);
      ws.dp[p] = dp;
      ws.trial_points[p] = state.points[p] + dp;
      step2 += dp.squaredNorm();
      x2 += state.points[p].squaredNorm();
      g_dot += c.gp[p].dot(dp);
      dHd += dp.dot(c.hpp[p] * dp);
      for (int k = ws.point_begin[p]; k < ws.point_begin[p + 1]; ++k) {
        const WindowObservation& o = obs[ws.order[k]];
        if (o.frame > 0) dHd += 2.0 * ws.dx.segment<6>(6 * (o.frame - 1)).dot(c.hfp[ws.order[k]] * dp);
      }
    }
    return lm::StepInfoOf(step2, x2, g_dot, dHd);
  }
  double TrialCost() {
    ws.trial_poses[0] = state.cam_from_ref[0];
    for (int f = 1; f < Frames(); ++f) {
      const Rigid3& x = state.cam_from_ref[f];
      Rigid3& y = ws.trial_poses[f];
      lm::Perturb(x.rotation, x.translation, ws.dx.segment<6>(6 * (f - 1)), &y.rotation, &y.translation);
    }
    if (!Evaluate(obs, rig, W, loss, ws.trial_poses, ws.trial_points, ws, &rotations, &ws.trial))
      ws.trial.cost = std::numeric_limits<double>::infinity();
    return ws.trial.cost;
  }
  void Accept() {
    state.cam_from_ref.swap(ws.trial_poses);
    state.points.swap(ws.trial_points);
    std::swap(ws.current, ws.trial);
  }
};

void ResizeBlocks(int obs, int frames, int points, WindowWorkspace::Blocks* b) {
  b->hfp.resize(obs);
  b->hpp.resize(points);
  b->gp.resize(points);
  b->hff.resize(frames);
  b->gf.resize(frames);
}

}  // namespace

bool WindowWorkspace::Prepare(const std::vector<WindowObservation>& obs, int frames, int points) {
  const int n = static_cast<int>(obs.size());
  point_begin.assign(points + 1, 0);
  for (const WindowObservation& o : obs) {
    if (o.point < 0 || o.point >= points || o.frame < 0 || o.frame >= frames || !o.z.allFinite() ||
        !std::isfinite(o.weight))
      return false;
    ++point_begin[o.point + 1];
  }
  for (int p = 0; p < points; ++p) point_begin[p + 1] += point_begin[p];
  order.resize(n);
  std::vector<int> next(point_begin.begin(), point_begin.end() - 1);
  for (int i = 0; i < n; ++i) order[next[obs[i].point]++] = i;
  ResizeBlocks(n, frames, points, &current);
  ResizeBlocks(n, frames, points, &trial);
  pinv.resize(points);
  dp.resize(points);
  trial_points.resize(points);
  trial_poses.resize(frames);
  const int m = 6 * (frames - 1);
  S.resize(m, m);
  b.resize(m);
  dx.resize(m);
  return true;
}

SolverSummary SolveWindowLevenbergMarquardt(const std::vector<WindowObservation>& obs, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss,
                                     const SolverSettings& settings, WindowState* state,
                                     WindowWorkspace* ws) {
  SolverSummary summary;
  const int frames = static_cast<int>(state->cam_from_ref.size());
  if (frames < 2) {
    lm::Finish(&summary, Termination::kFailure, "a window needs at least two frames");
    return summary;
  }
  if (!ws->Prepare(obs, frames, static_cast<int>(state->points.size()))) {
    lm::Finish(&summary, Termination::kFailure,
               "an observation names a point or frame out of range, or is not finite");
    return summary;
  }
  std::vector<Eigen::Matrix3d> rotations(frames);  // per solve, reused by every evaluation
  WindowState solution = *state;                   // written back only when usable
  WindowProblem p{obs, rig, W, loss, solution, *ws, rotations};
  if (!Evaluate(obs, rig, W, loss, solution.cam_from_ref, solution.points, *ws, &rotations, &ws->current)) {
    lm::Finish(&summary, Termination::kFailure, "the start puts a point at or behind a camera");
    return summary;
  }
  lm::LevenbergMarquardt(p, settings, &summary);
  if (summary.usable) *state = std::move(solution);
  return summary;
}

bool WindowInformation(const std::vector<WindowObservation>& obs, const StereoRig& rig,
                       const Eigen::Matrix3d& W, const RobustLoss& loss, const WindowState& state,
                       Eigen::MatrixXd* information, double* weighted_r2, int* residual_dof) {
  const int frames = static_cast<int>(state.cam_from_ref.size());
  const int points = static_cast<int>(state.points.size());
  WindowWorkspace ws;
  if (frames < 2 || !ws.Prepare(obs, frames, points)) return false;
  std::vector<Eigen::Matrix3d> rotations(frames);
  if (!Evaluate(obs, rig, W, loss, state.cam_from_ref, state.points, ws, &rotations, &ws.current))
    return false;
  Reduce(obs, ws.current, std::numeric_limits<double>::infinity(), ws.order, ws.point_begin, &ws.pinv, &ws.S,
         &ws.b);
  *information = ws.S.selfadjointView<Eigen::Lower>();
  if (weighted_r2) *weighted_r2 = ws.current.weighted_r2;
  if (residual_dof) *residual_dof = ws.current.weighted_residuals - 3 * points - 6 * (frames - 1);
  return true;
}

double WindowSquaredResidual(const WindowObservation& o, const StereoRig& rig, const Eigen::Matrix3d& W,
                             const WindowState& state) {
  const Rigid3& pose = state.cam_from_ref[o.frame];
  const Eigen::Vector3d Y = pose * state.points[o.point];
  if (!(Y.z() > lm::kMinDepth)) return std::numeric_limits<double>::infinity();
  return (W * (o.z - rig.Project(Y))).squaredNorm();
}

}  // namespace noisevo
