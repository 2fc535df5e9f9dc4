// Weighted least-squares motion on prepared rows: the non-minimal fit that local optimisation (LO-RANSAC)
// and MAGSAC++'s IRLS polish call.
//
//   minimise over X = (R, t):  sum_i w_i |z_i - pi(R Y_i + t)|^2      (w_i >= 0; rows with w_i = 0 are skipped)
//
// Levenberg-Marquardt from `start` on the left tangent (X <- (Exp(w), dt) X), the same Jacobian as ERODE and
// the refinement core (d pi / d Y_curr [-[Y_curr]x | I]). Few rows and few iterations: it runs once per new
// best model, never per hypothesis, so its small scratch allocation is not in a hot loop.
#pragma once

#include "estimators/geometry/rigid3.h"
#include "estimators/robust/prepared_matches.h"

namespace noisevo {

struct WeightedFit {
  Rigid3 curr_from_prev;
  double cost = 0.0;  // sum w_i |e_i|^2 at curr_from_prev
  int iterations = 0;
  bool ok = false;  // false: fewer than 3 weighted rows in front of the camera, or no finite step
};

// `weights`: m.size() values (m.weight is not applied: the caller folds it in when it wants it).
WeightedFit FitMotionWeighted(const PreparedMatches& m, const Rigid3& start, const double* weights,
                              int max_iterations);

}  // namespace noisevo
