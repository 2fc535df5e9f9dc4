// The Levenberg-Marquardt driver shared by the dedicated solvers (refine/pair_lm.h,
// refine/window_bundle.h): Ceres' trust region, its step judgement and terminations, for any problem with the
// interface below.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "estimators/geometry/so3.h"
#include "estimators/refine/pair_lm.h"

namespace noisevo::lm {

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

// A step of a problem, as the driver judges it.
struct StepInfo {
  bool finite = false;     // the linear solve gave a finite step
  double norm = 0.0;       // |dx|
  double x_norm = 0.0;     // the parameter-tolerance scale, sqrt(1 + |x|^2)
  double predicted = 0.0;  // the model's predicted decrease -(g.dx + dx.H.dx / 2)
};

// A step's information from its sums: |dx|^2, |x|^2 (with the 1 of the scale), g.dx and dx.H.dx.
inline StepInfo StepInfoOf(double step2, double x2, double g_dot, double dHd) {
  StepInfo info;
  info.finite = std::isfinite(step2);
  info.norm = std::sqrt(step2);
  info.x_norm = std::sqrt(x2);
  info.predicted = -(g_dot + 0.5 * dHd);
  return info;
}

inline void Finish(SolverSummary* s, Termination termination, const char* message) {
  s->usable = termination != Termination::kFailure;
  s->termination = termination;
  s->message = message;
}

// The one Levenberg-Marquardt loop of both solvers (the trust region above), for a problem P with
//   double Cost() const;           the current point's cost
//   double GradientMax() const;    the max-norm of its gradient
//   StepInfo Step(double radius);  the damped step from it, kept as the trial's step
//   double TrialCost();            the trial's cost, +inf when it cannot be evaluated
//   void Accept();                 the trial becomes the current point
// It fills the summary's termination, iterations and costs; the caller writes the solution back when usable.
template <typename P>
void LevenbergMarquardt(P& p, const SolverSettings& settings, SolverSummary* summary) {
  summary->initial_cost = summary->final_cost = p.Cost();
  summary->iterations = 1;
  const auto done = [&](Termination termination, const char* message) {
    Finish(summary, termination, message);
    summary->final_cost = p.Cost();
  };
  if (p.GradientMax() <= settings.gradient_tolerance)
    return done(Termination::kConvergence, "gradient tolerance reached");
  TrustRegion region;
  int invalid = 0;
  for (int it = 0; it < settings.max_iterations; ++it) {
    ++summary->iterations;
    const StepInfo step = p.Step(region.radius);
    if (!step.finite) {  // the linear solve failed: an invalid step
      region.Reject();
      if (++invalid >= kMaxInvalidSteps)
        return done(Termination::kFailure, "five linear solves in a row failed");
      continue;
    }
    invalid = 0;
    if (step.norm <= settings.parameter_tolerance * (step.x_norm + settings.parameter_tolerance))
      return done(Termination::kConvergence, "parameter tolerance reached");
    // A point at or behind a camera: the step is rejected (an infinite cost), as in Ceres.
    const double trial_cost = p.TrialCost();
    const auto verdict =
        region.Judge(p.Cost() - trial_cost, step.predicted, p.Cost(), settings.function_tolerance);
    if (verdict == TrustRegion::Verdict::kReject) continue;
    if (verdict == TrustRegion::Verdict::kConverged)
      return done(Termination::kConvergence, "function tolerance reached");
    if (verdict == TrustRegion::Verdict::kCollapsed)
      return done(Termination::kConvergence, "trust region below its minimum radius");
    p.Accept();
    if (verdict == TrustRegion::Verdict::kTakeConverged)
      return done(Termination::kConvergence, "function tolerance reached");
    if (p.GradientMax() <= settings.gradient_tolerance)
      return done(Termination::kConvergence, "gradient tolerance reached");
  }
  return done(Termination::kNoConvergence, "maximum number of iterations reached");
}

// The left perturbation of a motion.
inline void Perturb(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, const Vector6d& step,
                    Eigen::Quaterniond* q_out, Eigen::Vector3d* t_out) {
  const Eigen::Quaterniond dq = ExpQuaternion(step.head<3>());
  *q_out = (dq * q).normalized();
  *t_out = dq * t + step.tail<3>();
}

}  // namespace noisevo::lm
