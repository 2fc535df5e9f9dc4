#include "estimators/refine/gauss_newton.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "estimators/geometry/so3.h"
#include "estimators/refine/motion_kernel.h"

namespace noisevo {
namespace {

constexpr double kMinDepth = 1e-9;  // as the Ceres costs: a point at or behind a camera fails the evaluation
constexpr int kMaxInvalidSteps = 5;

inline double Damping(double h) { return std::clamp(h, 1e-6, 1e32); }

// Ceres' Levenberg-Marquardt radius update.
struct TrustRegion {
  double radius = 1e4;
  double decrease = 2.0;
  void Accept(double ratio) {
    // (2 ratio - 1)^3 as products, not std::pow: the same bits in every build (the determinism test
    // compares an -O3 and an -O0 binary).
    const double a = 2.0 * ratio - 1.0;
    radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1.0 - a * a * a));
    decrease = 2.0;
  }
  void Reject() {
    radius /= decrease;
    decrease *= 2.0;
  }
  bool Collapsed() const { return radius < 1e-32; }

  // Ceres' judgement of a step that changed the cost by `change` (current - trial; -inf for a trial that put
  // a point behind a camera) against the model's predicted decrease: take it when it decreased the cost and
  // either achieved 1e-3 of the prediction or changed the cost by at most ftol x cost (then converged); else
  // reject it (converged when the change was that small, or when the radius collapsed). Updates the radius.
  enum class Verdict { kTake, kTakeConverged, kReject, kConverged, kCollapsed };
  Verdict Judge(double change, double predicted, double cost, double function_tolerance) {
    const bool small = std::abs(change) <= function_tolerance * cost;
    if (change > 0.0 && (small || (predicted > 0.0 && change / predicted > 1e-3))) {
      if (small) return Verdict::kTakeConverged;
      Accept(change / predicted);
      return Verdict::kTake;
    }
    if (small) return Verdict::kConverged;
    Reject();
    return Collapsed() ? Verdict::kCollapsed : Verdict::kReject;
  }
};

void Finish(SolverSummary* s, bool usable, const char* termination, const char* message) {
  s->usable = usable;
  s->termination = termination;
  s->message = message;
}

// Motion only: H, g, cost at (R, t).
struct MotionSystem {
  Matrix6d H;
  Vector6d g;
  double cost = 0.0;
};

// The rows once per solve, in the kernels' form (refine/motion_kernel.h).
// Rows with their own whitening get W_i = row_whitening W per row (the kernels' per-row form).
MotionRowsSoA MotionRowsOf(const std::vector<RefineRow>& rows, const Eigen::Matrix3d& W) {
  MotionRowsSoA m;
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
  return m;
}

// A solve's buffers of m.padded: the squared residuals s, the IRLS weights c, and the rows with c != 0.
struct MotionBuffers {
  explicit MotionBuffers(int padded) : s(padded), c(padded), active(padded) {}
  std::vector<double> s, c;
  std::vector<int> active;
  int num_active = 0;
};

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

// The left perturbation of a motion.
void Perturb(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, const Vector6d& step,
             Eigen::Quaterniond* q_out, Eigen::Vector3d* t_out) {
  const Eigen::Quaterniond dq = ExpQuaternion(step.head<3>());
  *q_out = (dq * q).normalized();
  *t_out = dq * t + step.tail<3>();
}

}  // namespace

SolverSummary SolveMotionGaussNewton(const std::vector<RefineRow>& rows, const StereoRig& rig,
                                     const Eigen::Matrix3d& W, const RobustLoss& loss,
                                     const SolverSettings& settings, Rigid3* motion) {
  SolverSummary summary;
  Eigen::Quaterniond q = motion->rotation;
  Eigen::Vector3d t = motion->translation;
  const MotionRowsSoA m = MotionRowsOf(rows, W);  // the solve's only allocations: these and its buffers
  MotionBuffers buffers(m.padded);
  MotionSystem current, trial;
  const MotionKernelParams start = MakeMotionKernelParams(q.toRotationMatrix(), t, W, rig);
  if (!MotionCost(m, start, loss, &buffers, &current.cost) || !MotionNormal(m, start, buffers, &current)) {
    Finish(&summary, false, "FAILURE", "the start puts a point at or behind the camera");
    return summary;
  }
  summary.initial_cost = summary.final_cost = current.cost;
  summary.iterations = 1;
  auto done = [&](bool usable, const char* termination, const char* message) {
    Finish(&summary, usable, termination, message);
    summary.final_cost = current.cost;
    if (usable) *motion = Rigid3(q, t);
    return summary;
  };
  if (current.g.lpNorm<Eigen::Infinity>() <= settings.gradient_tolerance)
    return done(true, "CONVERGENCE", "gradient tolerance reached");
  TrustRegion region;
  int invalid = 0;
  for (int it = 0; it < settings.max_iterations; ++it) {
    ++summary.iterations;
    Matrix6d A = current.H;
    for (int k = 0; k < 6; ++k) A(k, k) += Damping(current.H(k, k)) / region.radius;
    const Vector6d step = A.ldlt().solve(-current.g);
    Eigen::Quaterniond q_new;
    Eigen::Vector3d t_new;
    if (!step.allFinite()) {  // the linear solve failed: an invalid step
      region.Reject();
      if (++invalid >= kMaxInvalidSteps) return done(false, "FAILURE", "five linear solves in a row failed");
      continue;
    }
    invalid = 0;
    if (step.norm() <=
        settings.parameter_tolerance * (std::sqrt(1.0 + t.squaredNorm()) + settings.parameter_tolerance))
      return done(true, "CONVERGENCE", "parameter tolerance reached");
    Perturb(q, t, step, &q_new, &t_new);
    // A point at or behind the camera: the step is rejected (an infinite cost), as in Ceres.
    // H and g only where the cost went down (a step that raises it is rejected whatever they are): a
    // trial that cannot be evaluated, or whose system is not finite, has an infinite cost.
    const MotionKernelParams at = MakeMotionKernelParams(q_new.toRotationMatrix(), t_new, W, rig);
    if (!MotionCost(m, at, loss, &buffers, &trial.cost) ||
        (trial.cost < current.cost && !MotionNormal(m, at, buffers, &trial)))
      trial.cost = std::numeric_limits<double>::infinity();
    const double predicted = -(current.g.dot(step) + 0.5 * step.dot(current.H * step));
    const auto verdict =
        region.Judge(current.cost - trial.cost, predicted, current.cost, settings.function_tolerance);
    if (verdict == TrustRegion::Verdict::kReject) continue;
    if (verdict == TrustRegion::Verdict::kConverged)
      return done(true, "CONVERGENCE", "function tolerance reached");
    if (verdict == TrustRegion::Verdict::kCollapsed)
      return done(true, "CONVERGENCE", "trust region below its minimum radius");
    q = q_new;
    t = t_new;
    std::swap(current, trial);
    if (verdict == TrustRegion::Verdict::kTakeConverged)
      return done(true, "CONVERGENCE", "function tolerance reached");
    if (current.g.lpNorm<Eigen::Infinity>() <= settings.gradient_tolerance)
      return done(true, "CONVERGENCE", "gradient tolerance reached");
  }
  return done(true, "NO_CONVERGENCE", "maximum number of iterations reached");
}

bool MotionInformation(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                       const RobustLoss& loss, const Rigid3& motion, Matrix6d* H, double* weighted_r2,
                       int* residuals) {
  const MotionRowsSoA m = MotionRowsOf(rows, W);
  for (int i = 0; i < m.n; ++i)
    if (!(m.Z[i] > kMinDepth)) return false;
  MotionBuffers b(m.padded);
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
  BundleRowsSoA soa;
  FillBundleRows(rows, &soa);
  BundleBlocksSoA b;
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

SolverSummary SolveBundleGaussNewton(const std::vector<RefineRow>& rows, const StereoRig& rig,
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
  const int padded = ws->rows.padded;
  Eigen::Quaterniond q = motion->rotation;
  Eigen::Vector3d t = motion->translation;
  Eigen::Matrix3d R = q.toRotationMatrix();
  BundleTotals current, trial;
  if (!EvaluateBundle(ws->rows, rig, W, loss, joint, R, t, *points, &current, &ws->current)) {
    Finish(&summary, false, "FAILURE", "the start puts a point at or behind a camera");
    return summary;
  }
  summary.initial_cost = summary.final_cost = current.cost;
  summary.iterations = 1;
  auto gradient_max = [&] {
    double g = current.gm.lpNorm<Eigen::Infinity>();
    for (const std::vector<double>& gp : ws->current.gp)
      for (int i = 0; i < padded; ++i) g = std::max(g, std::abs(gp[i]));  // padding rows: 0
    return g;
  };
  auto done = [&](bool usable, const char* termination, const char* message) {
    Finish(&summary, usable, termination, message);
    summary.final_cost = current.cost;
    if (usable) *motion = Rigid3(q, t);
    return summary;
  };
  if (gradient_max() <= settings.gradient_tolerance)
    return done(true, "CONVERGENCE", "gradient tolerance reached");
  TrustRegion region;
  int invalid = 0;
  for (int it = 0; it < settings.max_iterations; ++it) {
    ++summary.iterations;
    // Reduced system S dm = -b: the damped point blocks eliminated row by row (refine/bundle_kernel.h).
    double reduced[27];
    BundleReduce(ws->current, padded, region.radius, &ws->pinv, reduced);
    Matrix6d S = current.Hmm;
    for (int k = 0; k < 6; ++k) S(k, k) += Damping(current.Hmm(k, k)) / region.radius;
    int e = 0;
    for (int u = 0; u < 6; ++u)
      for (int w = u; w < 6; ++w, ++e) {
        S(u, w) += reduced[e];
        if (w != u) S(w, u) = S(u, w);
      }
    Vector6d b = current.gm;
    for (int u = 0; u < 6; ++u) b(u) += reduced[21 + u];
    const Vector6d dm = S.ldlt().solve(-b);
    const BundleStepSums sums = BundleBackSubstitute(ws->current, ws->pinv, static_cast<int>(n), dm.data(),
                                                     points->data(), ws->trial_points.data());
    const double step2 = dm.squaredNorm() + sums.step2, x2 = 1.0 + t.squaredNorm() + sums.x2;
    const double g_dot = current.gm.dot(dm) + sums.g_dot, dHd = dm.dot(current.Hmm * dm) + sums.dHd;
    if (!std::isfinite(step2)) {  // the linear solve failed: an invalid step
      region.Reject();
      if (++invalid >= kMaxInvalidSteps) return done(false, "FAILURE", "five linear solves in a row failed");
      continue;
    }
    invalid = 0;
    if (std::sqrt(step2) <= settings.parameter_tolerance * (std::sqrt(x2) + settings.parameter_tolerance))
      return done(true, "CONVERGENCE", "parameter tolerance reached");
    Eigen::Quaterniond q_new;
    Eigen::Vector3d t_new;
    Perturb(q, t, dm, &q_new, &t_new);
    const Eigen::Matrix3d R_new = q_new.toRotationMatrix();
    // A point at or behind a camera: the step is rejected (an infinite cost), as in Ceres.
    if (!EvaluateBundle(ws->rows, rig, W, loss, joint, R_new, t_new, ws->trial_points, &trial, &ws->trial))
      trial.cost = std::numeric_limits<double>::infinity();
    const auto verdict = region.Judge(current.cost - trial.cost, -(g_dot + 0.5 * dHd), current.cost,
                                      settings.function_tolerance);
    if (verdict == TrustRegion::Verdict::kReject) continue;
    if (verdict == TrustRegion::Verdict::kConverged)
      return done(true, "CONVERGENCE", "function tolerance reached");
    if (verdict == TrustRegion::Verdict::kCollapsed)
      return done(true, "CONVERGENCE", "trust region below its minimum radius");
    q = q_new;
    t = t_new;
    R = R_new;
    points->swap(ws->trial_points);
    std::swap(ws->current, ws->trial);
    std::swap(current, trial);
    if (verdict == TrustRegion::Verdict::kTakeConverged)
      return done(true, "CONVERGENCE", "function tolerance reached");
    if (gradient_max() <= settings.gradient_tolerance)
      return done(true, "CONVERGENCE", "gradient tolerance reached");
  }
  return done(true, "NO_CONVERGENCE", "maximum number of iterations reached");
}

}  // namespace noisevo
