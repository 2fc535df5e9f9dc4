// One simulated pair, one estimate: errors against the exact truth, the inlier classification, and the CRLB.
#pragma once

#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"

namespace noisevo::eval {

struct PairMetrics {
  bool success = false;
  double rot_err_deg = 0;        // angle of R_est R_true^T
  double trans_err_m = 0;        // |t_est - t_true|
  double trans_err_percent = 0;  // of the true step length
  Vector6d signed_error =
      Vector6d::Zero();  // tangent (w, t): R_est = Exp(w) R_true, t_est = Exp(w) t_true + dt
  int inliers_found = 0;
  double precision = 0, recall = 0, f1 = 0;  // of the reported inliers against the `inlier` truth
  double threshold_px = 0;
  int iterations = 0;  // minimal samples the initialiser drew (ERODE: its optimiser's iterations)
  double init_ms = 0, refine_ms = 0;
};

PairMetrics EvaluatePair(const sim::SimulatedPair& pair, const PairEstimate& estimate);

// Tangent error (w, t) of an estimate against the truth (the convention of PairMetrics::signed_error).
Vector6d TangentError(const Rigid3& estimate, const Rigid3& truth);

// The CRLB of the pair's motion given its true inliers, their true points and the Fisher information of the
// scenario's inlier noise at each measurement (sim::InlierNoise: the spatial gain and episodes applied, and
// the distribution's own information: 2 (s^2 Sigma)^-1 for Laplace, (nu + 3)/(nu + 5) (s^2 Sigma)^-1 for
// Student-t, not that of a Gaussian with the same covariance). Computed with the nominal rig; with a
// calibration bias the estimators are biased and the bound says nothing about that bias.
Matrix6d PairCramerRaoBound(const sim::Scenario& s, const sim::SimulatedPair& pair);
// Which bound that is, as summary.csv names it: "gaussian", "laplace", "student_t(nu=3)".
std::string CramerRaoBoundName(const sim::Scenario& s);

}  // namespace noisevo::eval
