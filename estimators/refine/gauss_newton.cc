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

using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;

constexpr double kMinDepth = 1e-9;  // as the Ceres costs: a point at or behind a camera fails the evaluation
constexpr int kMaxInvalidSteps = 5;

// e = z - pi(Y) and W dpi/dY (rows uL, uR, v). Y.z() must be positive.
inline void Residual(const StereoRig& rig, const Eigen::Vector3d& Y, const Eigen::Vector3d& z,
                     const Eigen::Matrix3d& W, Eigen::Vector3d* r, Eigen::Matrix3d* WJ) {
  const double iz = 1.0 / Y.z();
  const double fx = rig.f * iz, fb = rig.f * rig.baseline * iz;
  const double ul = fx * Y.x() + rig.cx;
  const Eigen::Vector3d e(z.x() - ul, z.y() - (ul - fb), z.z() - (fx * Y.y() + rig.cy));
  Eigen::Matrix3d J;
  J << fx, 0.0, -fx * Y.x() * iz,  //
      fx, 0.0, -(fx * Y.x() - fb) * iz, 0.0, fx, -fx * Y.y() * iz;
  *r = W * e;
  *WJ = W * J;
}

// dr/d(w, t) of r = W (z - pi(Y_curr)) under the left perturbation: row i is [(a_i x Y_curr)^T, -a_i^T]
// with a_i the i-th row of W dpi/dY.
inline Mat36 MotionJacobian(const Eigen::Matrix3d& WJ, const Eigen::Vector3d& Yc) {
  Mat36 A;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d a = WJ.row(i).transpose();
    A.block<1, 3>(i, 0) = a.cross(Yc).transpose();
    A.block<1, 3>(i, 3) = -a.transpose();
  }
  return A;
}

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
MotionRowsSoA MotionRowsOf(const std::vector<RefineRow>& rows) {
  MotionRowsSoA m;
  m.n = static_cast<int>(rows.size());
  m.padded = (m.n + 3) / 4 * 4;
  for (std::vector<double>* v : {&m.X, &m.Y, &m.Z, &m.ul, &m.ur, &m.v, &m.w2}) v->resize(m.padded);
  for (int i = 0; i < m.padded; ++i) {
    const RefineRow& row = rows[i < m.n ? i : 0];  // padding: copies of row 0 with weight 0
    m.X[i] = row.point.x(), m.Y[i] = row.point.y(), m.Z[i] = row.point.z();
    m.ul[i] = row.z_curr.x(), m.ur[i] = row.z_curr.y(), m.v[i] = row.z_curr.z();
    m.w2[i] = i < m.n ? row.weight * row.weight : 0.0;
  }
  return m;
}

// H, g and the cost at (R, t); s and c are the rows' squared residuals and IRLS weights (buffers of
// m.padded). False when a point is at or behind the camera.
bool EvaluateMotion(const MotionRowsSoA& m, const StereoRig& rig, const Eigen::Matrix3d& W,
                    const RobustLoss& loss, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double* s,
                    double* c, MotionSystem* sys) {
  const MotionKernelParams p = MakeMotionKernelParams(R, t, W, rig);
  if (MotionSquaredResiduals(m, p, s) > 0) return false;
  double cost = 0.0;
  for (int i = 0; i < m.n; ++i) {
    double rho[3];
    loss.Evaluate(s[i], rho);
    cost += m.w2[i] * rho[0];
    c[i] = m.w2[i] * rho[1];
  }
  for (int i = m.n; i < m.padded; ++i) c[i] = 0.0;
  double out[27];
  MotionNormalEquations(m, p, c, out);
  int e = 0;
  for (int u = 0; u < 6; ++u)
    for (int w = u; w < 6; ++w, ++e) sys->H(u, w) = sys->H(w, u) = out[e];
  for (int u = 0; u < 6; ++u) sys->g(u) = out[21 + u];
  sys->cost = 0.5 * cost;
  return std::isfinite(sys->cost) && sys->H.allFinite() && sys->g.allFinite();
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
  const MotionRowsSoA m = MotionRowsOf(rows);  // the solve's only allocations: these and the two buffers
  std::vector<double> s(m.padded), c(m.padded);
  MotionSystem current, trial;
  if (!EvaluateMotion(m, rig, W, loss, q.toRotationMatrix(), t, s.data(), c.data(), &current)) {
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
    if (!EvaluateMotion(m, rig, W, loss, q_new.toRotationMatrix(), t_new, s.data(), c.data(), &trial))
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

void BundleWorkspace::Resize(size_t n) {
  for (Blocks* b : {&current, &trial}) {
    b->Hmp.resize(n);
    b->Hpp.resize(n);
    b->gp.resize(n);
  }
  K.resize(n);
  Pinv.resize(n);
  step.resize(n);
  trial_points.resize(n);
}

namespace {

struct BundleTotals {
  Matrix6d Hmm;
  Vector6d gm;
  double cost = 0.0;
};

bool EvaluateBundle(const std::vector<RefineRow>& rows, const StereoRig& rig, const Eigen::Matrix3d& W,
                    const RobustLoss& loss, bool joint, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                    const std::vector<Eigen::Vector3d>& points, BundleTotals* totals,
                    BundleWorkspace::Blocks* blocks) {
  totals->Hmm.setZero();
  totals->gm.setZero();
  double cost = 0.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const RefineRow& row = rows[i];
    const Eigen::Vector3d& Y = points[i];
    const Eigen::Vector3d Yc = R * Y + t;
    if (!(Y.z() > kMinDepth) || !(Yc.z() > kMinDepth)) return false;
    Eigen::Vector3d r0, r1;
    Eigen::Matrix3d WJ0, WJ1;
    Residual(rig, Y, row.z_prev, W, &r0, &WJ0);
    Residual(rig, Yc, row.z_curr, W, &r1, &WJ1);
    const double s0 = r0.squaredNorm(), s1 = r1.squaredNorm();
    const double w2 = row.weight * row.weight;
    double c0, c1, rho[3];
    if (joint) {
      loss.Evaluate(s0 + s1, rho);
      cost += w2 * rho[0];
      c0 = c1 = w2 * rho[1];
    } else {
      loss.Evaluate(s0, rho);
      cost += w2 * rho[0];
      c0 = w2 * rho[1];
      loss.Evaluate(s1, rho);
      cost += w2 * rho[0];
      c1 = w2 * rho[1];
    }
    // dr0/dY = -W J(Y); dr1/d(w, t) = A; dr1/dY = -W J(Yc) R.
    const Mat36 A = MotionJacobian(WJ1, Yc);
    const Eigen::Matrix3d Ap = -WJ1 * R;
    totals->Hmm.noalias() += c1 * A.transpose() * A;
    totals->gm.noalias() += c1 * A.transpose() * r1;
    blocks->Hmp[i].noalias() = c1 * A.transpose() * Ap;
    blocks->Hpp[i].noalias() = c0 * WJ0.transpose() * WJ0;
    blocks->Hpp[i].noalias() += c1 * Ap.transpose() * Ap;
    blocks->gp[i].noalias() = -c0 * WJ0.transpose() * r0;
    blocks->gp[i].noalias() += c1 * Ap.transpose() * r1;
  }
  totals->cost = 0.5 * cost;
  return std::isfinite(totals->cost);
}

}  // namespace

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
  Eigen::Quaterniond q = motion->rotation;
  Eigen::Vector3d t = motion->translation;
  Eigen::Matrix3d R = q.toRotationMatrix();
  BundleTotals current, trial;
  if (!EvaluateBundle(rows, rig, W, loss, joint, R, t, *points, &current, &ws->current)) {
    Finish(&summary, false, "FAILURE", "the start puts a point at or behind a camera");
    return summary;
  }
  summary.initial_cost = summary.final_cost = current.cost;
  summary.iterations = 1;
  auto gradient_max = [&] {
    double g = current.gm.lpNorm<Eigen::Infinity>();
    for (size_t i = 0; i < n; ++i) g = std::max(g, ws->current.gp[i].lpNorm<Eigen::Infinity>());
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
    // Reduced system S dm = -b: the damped point blocks eliminated row by row.
    const BundleWorkspace::Blocks& B = ws->current;
    Matrix6d S = current.Hmm;
    for (int k = 0; k < 6; ++k) S(k, k) += Damping(current.Hmm(k, k)) / region.radius;
    Vector6d b = current.gm;
    for (size_t i = 0; i < n; ++i) {
      Eigen::Matrix3d P = B.Hpp[i];
      for (int k = 0; k < 3; ++k) P(k, k) += Damping(B.Hpp[i](k, k)) / region.radius;
      ws->Pinv[i] = P.inverse();
      ws->K[i].noalias() = B.Hmp[i] * ws->Pinv[i];
      S.noalias() -= ws->K[i] * B.Hmp[i].transpose();
      b.noalias() -= ws->K[i] * B.gp[i];
    }
    const Vector6d dm = S.ldlt().solve(-b);
    double step2 = dm.squaredNorm(), x2 = 1.0 + t.squaredNorm();
    double g_dot = current.gm.dot(dm), dHd = dm.dot(current.Hmm * dm);
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d dp = -ws->Pinv[i] * (B.gp[i] + B.Hmp[i].transpose() * dm);
      ws->step[i] = dp;
      step2 += dp.squaredNorm();
      x2 += (*points)[i].squaredNorm();
      g_dot += B.gp[i].dot(dp);
      dHd += 2.0 * dm.dot(B.Hmp[i] * dp) + dp.dot(B.Hpp[i] * dp);
    }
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
    for (size_t i = 0; i < n; ++i) ws->trial_points[i] = (*points)[i] + ws->step[i];
    // A point at or behind a camera: the step is rejected (an infinite cost), as in Ceres.
    if (!EvaluateBundle(rows, rig, W, loss, joint, R_new, t_new, ws->trial_points, &trial, &ws->trial))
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
