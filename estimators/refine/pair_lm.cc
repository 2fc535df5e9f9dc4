#include "estimators/refine/pair_lm.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "estimators/geometry/so3.h"
#include "estimators/refine/levenberg_marquardt.h"
#include "estimators/kernels/motion_kernel.h"
#include "estimators/robust/residual_noise.h"

namespace noisevo {
// The shared driver (refine/levenberg_marquardt.h).
using lm::Damping;
using lm::Finish;
using lm::kMinDepth;
using lm::LevenbergMarquardt;
using lm::Perturb;
using lm::StepInfo;
using lm::StepInfoOf;
namespace {

// Motion only: H, g, cost at (R, t).
struct MotionSystem {
  Matrix6d H;
  Vector6d g;
  double cost = 0.0;
};

// The rows once per solve, in the kernels' form (kernels/motion_kernel.h), into *out (its vectors resized, every
// padded row overwritten). Rows with their own whitening get W_i = row_whitening W per row (the kernels' per-row
// form).
void MotionRowsOf(const std::vector<RefineRow>& rows, const Eigen::Matrix3d& W, MotionRowsSoA* out) {
  MotionRowsSoA& m = *out;
  m.n = static_cast<int>(rows.size());
  m.padded = (m.n + 3) / 4 * 4;
  for (std::vector<double>* v : {&m.X, &m.Y, &m.Z, &m.ul, &m.ur, &m.v, &m.w2}) v->resize(m.padded);
  m.whitened = std::any_of(rows.begin(), rows.end(), [](const RefineRow& r) { return r.whitened; });
  if (m.whitened)
    for (std::vector<double>& v : m.row_w) v.resize(m.padded);
  for (int i = 0; i < m.padded; ++i) {
    const RefineRow& row = rows[i < m.n ? i : 0];  // padding: copies of row 0 with weight 0
    m.X[i] = row.point.x(), m.Y[i] = row.point.y(), m.Z[i] = row.point.z();
    m.ul[i] = row.z_curr.x(), m.ur[i] = row.z_curr.y(), m.v[i] = row.z_curr.z();
    m.w2[i] = i < m.n ? row.weight * row.weight : 0.0;
    if (m.whitened) {
      const Eigen::Matrix3d Wi = row.whitened ? Eigen::Matrix3d(row.row_whitening * W) : W;
      for (int k = 0; k < 9; ++k) m.row_w[k][i] = Wi(k / 3, k % 3);
    }
  }
}

// A solve's buffers of m.padded: the squared residuals s, the IRLS weights c, and the rows with c != 0.
struct MotionBuffers {
  void Resize(int padded) {
    s.resize(padded);
    c.resize(padded);
    active.resize(padded);
    num_active = 0;
  }
  std::vector<double> s, c;
  std::vector<int> active;
  int num_active = 0;
};

// A thread's motion-only buffers, kept between solves as BundleWorkspace is: a pair's solves and the next
// pair's reuse them, so that steady-state calls allocate nothing here (issue 38, tests/bench/allocation_bench.cc).
// Each solve resizes them and overwrites what it reads; no solve calls another while it holds them.
struct MotionWorkspace {
  MotionRowsSoA rows;
  MotionBuffers buffers;
  RowWhitenings whitening;
};
MotionWorkspace& ThreadMotionWorkspace() {
  thread_local MotionWorkspace workspace;
  return workspace;
}

// The cost at p's (R, t), the rows' IRLS weights c and the rows with c != 0. False when a point is at or
// behind the camera or the cost is not finite.
bool MotionCost(const MotionRowsSoA& m, const MotionKernelParams& p, const RobustLoss& loss, MotionBuffers* b,
                double* cost_out) {
  double* s = b->s.data();
  double* c = b->c.data();
  if (MotionSquaredResiduals(m, p, s) > 0) return false;
  double cost = 0.0;
  b->num_active = 0;
  for (int i = 0; i < m.n; ++i) {
    double rho[3];
    loss.Evaluate(s[i], rho);
    cost += m.w2[i] * rho[0];
    c[i] = m.w2[i] * rho[1];
    b->active[b->num_active] = i;
    b->num_active += c[i] != 0.0;
  }
  for (int i = m.n; i < m.padded; ++i) c[i] = 0.0;
  *cost_out = 0.5 * cost;
  return std::isfinite(*cost_out);
}

// H and g at p from MotionCost's weights there; false when not finite.
bool MotionNormal(const MotionRowsSoA& m, const MotionKernelParams& p, const MotionBuffers& b,
                  MotionSystem* sys) {
  double out[27];
  MotionNormalEquations(m, p, b.c.data(), b.active.data(), b.num_active, out);
  int e = 0;
  for (int u = 0; u < 6; ++u)
    for (int w = u; w < 6; ++w, ++e) sys->H(u, w) = sys->H(w, u) = out[e];
  for (int u = 0; u < 6; ++u) sys->g(u) = out[21 + u];
  return sys->H.allFinite() && sys->g.allFinite();
}

}  // namespace

namespace {

// Motion only, as the driver's problem: the current (q, t) and its system, the trial's.
struct MotionProblem {
  const MotionRowsSoA& m;
  const StereoRig& rig;
  const Eigen::Matrix3d& W;
  const RobustLoss& loss;
  MotionBuffers& buffers;
  Eigen::Quaterniond q, q_new;
  Eigen::Vector3d t, t_new;
  MotionSystem current, trial;
  Vector6d step;

  double Cost() const { return current.cost; }
  double GradientMax() const { return current.g.lpNorm<Eigen::Infinity>(); }
  StepInfo Step(double radius) {
    Matrix6d A = current.H;
    for (int k = 0; k < 6; ++k) A(k, k) += Damping(current.H(k, k)) / radius;
    step = A.ldlt().solve(-current.g);
    StepInfo info;
    info.finite = step.allFinite();
    if (!info.finite) return info;
    info.norm = step.norm();
    info.x_norm = std::sqrt(1.0 + t.squaredNorm());
    info.predicted = -(current.g.dot(step) + 0.5 * step.dot(current.H * step));
    return info;
  }
  // H and g only where the cost went down (a step that raises it is rejected whatever they are): a trial that
  // cannot be evaluated, or whose system is not finite, has an infinite cost.
  double TrialCost() {
    Perturb(q, t, step, &q_new, &t_new);
    const MotionKernelParams at = MakeMotionKernelParams(q_new.toRotationMatrix(), t_new, W, rig);
    if (!MotionCost(m, at, loss, &buffers, &trial.cost) ||
        (trial.cost < current.cost && !MotionNormal(m, at, buffers, &trial)))
      trial.cost = std::numeric_limits<double>::infinity();
    return trial.cost;
  }
  void Accept() {
    q = q_new;
    t = t_new;
    std::swap(current, trial);
  }
};

}  // namespace

namespace {

// One solve on rows already in kernel form, with the caller's buffers (m.padded).
SolverSummary SolveMotionOn(const MotionRowsSoA& m, const StereoRig& rig, const Eigen::Matrix3d& W,
                            const RobustLoss& loss, const SolverSettings& settings, MotionBuffers& buffers,
                            Rigid3* motion) {
  SolverSummary summary;
  MotionProblem p{m, rig, W, loss, buffers, motion->rotation, {}, motion->translation, {}, {}, {}, {}};
  const MotionKernelParams start = MakeMotionKernelParams(p.q.toRotationMatrix(), p.t, W, rig);
  if (!MotionCost(m, start, loss, &buffers, &p.current.cost) ||
      !MotionNormal(m, start, buffers, &p.current)) {
    Finish(&summary, Termination::kFailure, "the start puts a point at or behind the camera");
    return summary;
  }
  LevenbergMarquardt(p, settings, &summary);
  if (summary.usable) *motion = Rigid3(p.q, p.t);
  return summary;
}

}  // namespace

// The rows once per solve, in the kernels' form (kernels/motion_kernel.h).
// Rows with their own whitening get W_i = row_whitening W per row (the kernels' per-row form).
SolverSummary SolveMotionLevenbergMarquardt(const std::vector<RefineRow>& rows, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss,
                                     const SolverSettings& settings, Rigid3* motion) {
  MotionWorkspace& ws = ThreadMotionWorkspace();
  MotionRowsOf(rows, W, &ws.rows);
  ws.buffers.Resize(ws.rows.padded);
  return SolveMotionOn(ws.rows, rig, W, loss, settings, ws.buffers, motion);
}

SolverSummary SolveMotionPropagatedLevenbergMarquardt(std::vector<RefineRow>* rows, const StereoRig& rig,
                                               const Eigen::Matrix3d& W, const RobustLoss& loss,
                                               const SolverSettings& settings, int max_rounds, Rigid3* motion,
                                               bool* settled) {
  *settled = false;
  for (RefineRow& row : *rows) row.whitened = true;
  MotionWorkspace& ws = ThreadMotionWorkspace();
  MotionRowsSoA& m = ws.rows;
  MotionRowsOf(*rows, W, &m);  // once: each round rewrites only the rows' whitening
  MotionBuffers& buffers = ws.buffers;
  buffers.Resize(m.padded);
  RowWhitenings& whitening = ws.whitening;
  whitening.Resize(m.n);
  double* const* U = whitening.U;
  const bool plain = W.isIdentity(0.0);
  SolverSummary s;
  for (int round = 0; round < max_rounds && !*settled; ++round) {
    PropagatedWhitener(rig, *motion, W).Apply(m.X.data(), m.Y.data(), m.Z.data(), &whitening);
    for (int i = 0; i < m.n; ++i) {  // W_i = U_i W (row-major)
      const double u[3][3] = {{U[0][i], U[1][i], U[2][i]}, {0, U[3][i], U[4][i]}, {0, 0, U[5][i]}};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          m.row_w[3 * r + c][i] = plain ? u[r][c] : u[r][0] * W(0, c) + u[r][1] * W(1, c) + u[r][2] * W(2, c);
    }
    const Rigid3 before = *motion;
    s = SolveMotionOn(m, rig, W, loss, settings, buffers, motion);
    if (!s.usable) return s;
    // The rows' whitening is already that of the motion, to 1e-7.
    *settled = TranslationDistance(*motion, before) + RotationDistance(*motion, before) < 1e-7;
  }
  for (int i = 0; i < m.n; ++i) (*rows)[i].row_whitening = whitening(i);  // the last solve's, for the covariance
  return s;
}

bool MotionInformation(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                       const RobustLoss& loss, const Rigid3& motion, Matrix6d* H, double* weighted_r2,
                       int* residuals) {
  MotionWorkspace& ws = ThreadMotionWorkspace();
  const MotionRowsSoA& m = ws.rows;
  MotionRowsOf(rows, W, &ws.rows);
  for (int i = 0; i < m.n; ++i)
    if (!(m.Z[i] > kMinDepth)) return false;
  MotionBuffers& b = ws.buffers;
  b.Resize(m.padded);
  const MotionKernelParams p = MakeMotionKernelParams(motion.R(), motion.translation, W, rig);
  MotionSystem sys;
  if (!MotionCost(m, p, loss, &b, &sys.cost)) return false;
  MotionNormal(m, p, b, &sys);  // a system that is not finite gives a NaN covariance downstream
  const double* s = b.s.data();
  const double* c = b.c.data();
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < m.n; ++i) {
    sum += c[i] * s[i];
    count += c[i] > 0 ? 3 : 0;
  }
  *H = sys.H;
  *weighted_r2 = sum;
  *residuals = count;
  return true;
}

void BundleWorkspace::Resize(size_t n) {
  const int padded = static_cast<int>((n + 3) / 4 * 4);
  current.Resize(padded);
  trial.Resize(padded);
  for (std::vector<double>& v : pinv) v.resize(padded);  // BundleReduce writes every padded row
  trial_points.resize(n);
}

void FillBundleRows(const std::vector<RefineRow>& rows, BundleRowsSoA* m) {
  m->n = static_cast<int>(rows.size());
  m->padded = (m->n + 3) / 4 * 4;
  for (std::vector<double>* v : {&m->ul0, &m->ur0, &m->v0, &m->ul1, &m->ur1, &m->v1, &m->w2})
    v->resize(m->padded);
  for (int i = 0; i < m->padded; ++i) {
    const RefineRow& row = rows[i < m->n ? i : 0];  // padding: copies of row 0 with weight 0
    m->ul0[i] = row.z_prev.x(), m->ur0[i] = row.z_prev.y(), m->v0[i] = row.z_prev.z();
    m->ul1[i] = row.z_curr.x(), m->ur1[i] = row.z_curr.y(), m->v1[i] = row.z_curr.z();
    m->w2[i] = i < m->n ? row.weight * row.weight : 0.0;
  }
}

namespace {

struct BundleTotals {
  Matrix6d Hmm;
  Vector6d gm;
  double cost = 0.0;
};

bool EvaluateBundle(const BundleRowsSoA& soa, const StereoRig& rig, const Eigen::Matrix3d& W,
                    const RobustLoss& loss, bool joint, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                    const std::vector<Eigen::Vector3d>& points, BundleTotals* totals,
                    BundleBlocksSoA* blocks) {
  BundleSums sums;
  if (!BundleNormalEquations(soa, MakeMotionKernelParams(R, t, W, rig), loss, joint, points.data(), blocks,
                             &sums))
    return false;
  int e = 0;
  for (int u = 0; u < 6; ++u)
    for (int w = u; w < 6; ++w, ++e) totals->Hmm(u, w) = totals->Hmm(w, u) = sums.mm[e];
  for (int u = 0; u < 6; ++u) totals->gm(u) = sums.mm[21 + u];
  totals->cost = sums.cost;
  return std::isfinite(totals->cost);
}

}  // namespace

bool BundleInformation(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                       const RobustLoss& loss, bool joint, const Rigid3& motion,
                       const std::vector<Eigen::Vector3d>& points, Matrix6d* H, double* weighted_r2,
                       int* residual_dof) {
  const size_t n = rows.size();
  if (points.size() != n) return false;
  // This thread's buffers, kept between calls (issue 38; about 150 KB at N = 1000, which glibc returned to the
  // system after each pair): FillBundleRows and BundleNormalEquations write every padded row.
  thread_local BundleRowsSoA soa;
  thread_local BundleBlocksSoA b;
  FillBundleRows(rows, &soa);
  b.Resize(soa.padded);
  BundleSums sums;
  if (!BundleNormalEquations(soa, MakeMotionKernelParams(motion.R(), motion.translation, W, rig), loss, joint,
                             points.data(), &b, &sums))
    return false;
  int e = 0;
  for (int u = 0; u < 6; ++u)
    for (int w = u; w < 6; ++w, ++e) (*H)(u, w) = (*H)(w, u) = sums.mm[e];
  for (int i = 0; i < soa.n; ++i) {  // a row with no weight in either view has zero blocks: nothing to remove
    const Eigen::Matrix<double, 6, 3> Hmp = b.Hmp(i);
    if (!Hmp.isZero(0.0)) H->noalias() -= Hmp * b.Hpp(i).ldlt().solve(Hmp.transpose());
  }
  *weighted_r2 = sums.weighted_r2;
  *residual_dof = sums.residual_dof;
  return true;
}

namespace {

// Two-view BA, as the driver's problem: the motion and points, their totals and the rows' blocks
// (ws->current), the trial's (ws->trial, ws->trial_points).
struct BundleProblem {
  const StereoRig& rig;
  const Eigen::Matrix3d& W;
  const RobustLoss& loss;
  bool joint;
  BundleWorkspace& ws;
  std::vector<Eigen::Vector3d>& points;
  Eigen::Quaterniond q, q_new;
  Eigen::Vector3d t, t_new;
  BundleTotals current, trial;
  Vector6d dm;

  int Padded() const { return ws.rows.padded; }
  double Cost() const { return current.cost; }
  double GradientMax() const {
    double g = current.gm.lpNorm<Eigen::Infinity>();
    for (const std::vector<double>& gp : ws.current.gp)
      for (int i = 0; i < Padded(); ++i) g = std::max(g, std::abs(gp[i]));  // padding rows: 0
    return g;
  }
  // The reduced system S dm = -b: the damped point blocks eliminated row by row (refine/bundle_kernel.h), and
  // the points' steps by back-substitution into ws.trial_points.
  StepInfo Step(double radius) {
    double reduced[27];
    BundleReduce(ws.current, Padded(), radius, &ws.pinv, reduced);
    Matrix6d S = current.Hmm;
    for (int k = 0; k < 6; ++k) S(k, k) += Damping(current.Hmm(k, k)) / radius;
    int e = 0;
    for (int u = 0; u < 6; ++u)
      for (int w = u; w < 6; ++w, ++e) {
        S(u, w) += reduced[e];
        if (w != u) S(w, u) = S(u, w);
      }
    Vector6d b = current.gm;
    for (int u = 0; u < 6; ++u) b(u) += reduced[21 + u];
    dm = S.ldlt().solve(-b);
    const BundleStepSums sums = BundleBackSubstitute(ws.current, ws.pinv, static_cast<int>(points.size()),
                                                     dm.data(), points.data(), ws.trial_points.data());
    const double step2 = dm.squaredNorm() + sums.step2, x2 = 1.0 + t.squaredNorm() + sums.x2;
    const double g_dot = current.gm.dot(dm) + sums.g_dot, dHd = dm.dot(current.Hmm * dm) + sums.dHd;
    return StepInfoOf(step2, x2, g_dot, dHd);
  }
  double TrialCost() {
    Perturb(q, t, dm, &q_new, &t_new);
    if (!EvaluateBundle(ws.rows, rig, W, loss, joint, q_new.toRotationMatrix(), t_new, ws.trial_points,
                        &trial, &ws.trial))
      trial.cost = std::numeric_limits<double>::infinity();
    return trial.cost;
  }
  void Accept() {
    q = q_new;
    t = t_new;
    points.swap(ws.trial_points);
    std::swap(ws.current, ws.trial);
    std::swap(current, trial);
  }
};

}  // namespace

SolverSummary SolveBundleLevenbergMarquardt(const std::vector<RefineRow>& rows, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss, bool joint,
                                     const SolverSettings& settings, Rigid3* motion,
                                     std::vector<Eigen::Vector3d>* points, BundleWorkspace* ws) {
  SolverSummary summary;
  const size_t n = rows.size();
  if (points->size() != n) {
    points->resize(n);
    for (size_t i = 0; i < n; ++i) (*points)[i] = rows[i].point;
  }
  ws->Resize(n);
  FillBundleRows(rows, &ws->rows);
  BundleProblem p{rig, W,  loss, joint, *ws, *points, motion->rotation, {}, motion->translation,
                  {},  {}, {},   {}};
  if (!EvaluateBundle(ws->rows, rig, W, loss, joint, p.q.toRotationMatrix(), p.t, *points, &p.current,
                      &ws->current)) {
    Finish(&summary, Termination::kFailure, "the start puts a point at or behind a camera");
    return summary;
  }
  LevenbergMarquardt(p, settings, &summary);
  if (summary.usable) *motion = Rigid3(p.q, p.t);
  return summary;
}

}  // namespace noisevo
