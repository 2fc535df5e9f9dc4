// Fitting the simulator's inlier-noise model to measured feature errors (noisevo fit-noise; docs/real-data.md).
//
// What real data measures is a difference of two independent detections, d = e1 - e2: vL - vR of a rectified
// stereo pair (the true value is 0, up to a calibration offset), or the same feature found in two frames after
// the motion between them is removed. The fit is of the per-image error e, whose family is one of the
// simulator's (sim/inlier_noise.h), through the density of the difference:
//   gaussian(s):          d ~ N(0, 2 s^2)
//   laplace(s):           e ~ Laplace(b = s / sqrt 2) (variance s^2), f_d(x) = (1 + |x|/b) exp(-|x|/b) / (4b)
//   gaussian_mixture(s, f, k): e ~ (1 - f) N(0, s^2) + f N(0, k^2 s^2), the scale drawn once for both
//                         detections (the simulator draws one per measurement (uL, uR, v): a coarse-octave
//                         feature is coarse in both images), so d ~ (1 - f) N(0, 2 s^2) + f N(0, 2 k^2 s^2)
// The fit is of the core, |d - median| < cut (the gross errors beyond it are counted, not modelled), by matching
// quantiles: the parameters whose core distribution, P(|d| < x) / P(|d| < cut), has the measured robust sigma,
// q95 and q99 (least squares on their log ratios, Ceres with central differences; a 1-parameter family matches
// them as well as it can). The fit is the simplest family that reproduces all three, each within a tolerance (3%
// relative by default) or 3 bootstrap standard errors, else the closest: what a scenario made from it must do is reproduce those statistics. The family's own mass
// beyond the cut is reported, so that a scenario's outlier rate adds only what the family does not put there.
// (Student-t is not fitted: the difference of two t variables has no closed-form distribution.)
#pragma once

#include <string>
#include <vector>

#include "sim/scenario.h"

namespace noisevo::eval {

// Robust statistics of measured differences, the ones a fitted scenario must reproduce (docs/real-data.md).
// The core is |d - median| < cut_px; robust sigma = 1.4826 MAD of the core; q95, q99: quantiles of
// |d - median| over the core; gross: the share of all samples outside the core.
struct DifferenceStatistics {
  int n = 0, core = 0;
  double median = 0, robust_sigma = 0, q95 = 0, q99 = 0, gross_rate = 0;
};
DifferenceStatistics MeasureDifferences(const std::vector<double>& d, double cut_px);

// The same statistics over `resamples` bootstrap resamples (seeded): their standard deviations, the
// uncertainty of each measured value from the finite number of matches.
DifferenceStatistics BootstrapStandardErrors(const std::vector<double>& d, double cut_px, int resamples,
                                             unsigned seed);

// A row offset that grows along the image columns, d = intercept + slope (u - u0), fitted by least absolute
// deviations (IRLS) over |d| < cut_px. A rectification roll of the right camera by theta (about its optical
// axis) gives slope = -theta; a pitch phi gives intercept = f phi (sim/true_camera.cc's conventions).
struct RowOffset {
  double intercept_px = 0, slope = 0, u0 = 0;
  int used = 0;
};
RowOffset FitRowOffset(const std::vector<double>& d, const std::vector<double>& u, double u0, double cut_px);

struct NoiseFit {
  sim::NoiseDistribution distribution = sim::NoiseDistribution::kGaussian;
  double sigma_px = 0;  // per-image scale s: the standard deviation of one detection's error (mixture: its core)
  double mixture_fraction = 0, mixture_factor = 1;  // gaussian_mixture only
  double cut_px = 0;
  double mass_beyond_cut = 0;  // P(|d| >= cut) under the fitted family
  int core = 0;                // samples fitted
  double model_robust_sigma = 0, model_q95 = 0, model_q99 = 0;  // the fitted family's statistics
  double misfit = 0;        // the largest |model / measured - 1| of the three
  bool reproduces = false;  // each within the tolerance or 3 bootstrap SEs of the measured value
  int parameters = 0;
  bool converged = false;
  std::string Name() const;  // "laplace", "gaussian_mixture(f=0.2,k=3.1)", ...
};

// One fit per family, best first, of the samples with |d - median| < cut_px. At least 20 of them are
// needed (else std::invalid_argument).
std::vector<NoiseFit> FitDifferenceNoise(const std::vector<double>& d, double cut_px, double tolerance = 0.03);

}  // namespace noisevo::eval
