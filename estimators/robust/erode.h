// ERODE (Moreno et al. 2013; paper eq. pseudo_huber): no sampling. The motion minimising the pseudo-Huber
// cost
//   rho(e) = 2 b^2 (sqrt(1 + |e|^2 / b^2) - 1)
// of the d = 3 stereo residuals, from a single starting point (the identity: "the camera motion between
// consecutive frames is small"), by iteratively reweighted Levenberg-Marquardt: IRLS weights rho'(|e|^2) = (1
// + |e|^2/b^2)^-1/2, a left-multiplied update X <- (Exp(w), dt) X, and the Jacobian d pi / d Y_curr
// [-[Y_curr]x | I]. Inliers are then the rows with |e| < T. The paper finds that ERODE fails when the true
// motion is far from the start (KITTI-like motion). On our synthetic data with uniform outliers it does not:
// it converges from the identity up to metres and tens of degrees per frame. What defeats it is structure
// in the outliers (a vehicle moving with the camera captures the identity start): docs/noise-models.md and
// the Erode tests.
#pragma once

#include "estimators/geometry/rigid3.h"
#include "estimators/kernels/prepared_matches.h"

namespace noisevo {

struct PseudoHuberResult {
  Rigid3 curr_from_prev;
  double cost = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Weighted by m.weight when m.weighted (LIBVISO2 weights).
PseudoHuberResult MinimisePseudoHuber(const PreparedMatches& m, const Rigid3& start, double b,
                                      int max_iterations);

}  // namespace noisevo
