// The inlier noise of one measurement z = (uL, uR, v): the one type that draws it and that states its
// covariance and its Fisher information, so that the Cramer-Rao bound (sim/eval) cannot drift from the
// sampler.
//
//   e = s * A * w,   A A^T = Sigma (noise.covariance_px2, or sigma_px^2 I),
//   s = s_frame * (1 + radial_gain (r / r_max)^2), r the clean pixel's distance from the principal point,
//   r_max the half diagonal, s_frame = episode_factor in a noisy episode, else 1; w ~ N(0, I) (Gaussian); iid
//   Laplace of unit variance per component, b = 1/sqrt(2) (Laplace); g / sqrt(chi2_nu / nu) with g ~ N(0, I),
//   one chi2 per measurement (multivariate Student-t of scale I).
//
// gaussian_mixture: w ~ N(0, I) with probability 1 - f, else k N(0, I) (f = mixture_fraction, k =
// mixture_factor; one Bernoulli then 3 normals per measurement).
//
// Fisher information of the location of z (d = 3): I = kappa (s^2 Sigma)^-1, with kappa = 1 (Gaussian), 2
// (Laplace: 1/b^2 per unit-variance component, and I_Aw = A^-T I_w A^-1 for any square root A), (nu + d) /
// (nu + d + 2) (Student-t; Lange, Little & Taylor 1989) and, for the mixture, E[h(r)^2 r^2] / 3 by quadrature
// (inlier_noise.cc). The covariance is s^2 Sigma, times nu / (nu - 2) for
// Student-t. The bound of an estimator that sees z is built from I, not from the covariance: for heavy tails
// the two differ (Student-t, nu = 3: the Gaussian of the same covariance has 1/(3 * 0.75) = 0.44 of the
// information).
#pragma once

#include <Eigen/Core>

#include "estimators/geometry/random.h"
#include "estimators/geometry/stereo_rig.h"
#include "sim/scenario.h"

namespace noisevo::sim {

class InlierNoise {
 public:
  InlierNoise(const NoiseOptions& options, const StereoRig& rig);

  // s at a clean measurement, with the frame's factor (episode_factor or 1).
  double Scale(const Eigen::Vector3d& clean, double frame_factor) const;
  // One draw of e (the random calls are the simulator's stream: 3 normals [+ 1 chi-square] or 3 Laplace).
  Eigen::Vector3d Draw(const Eigen::Vector3d& clean, double frame_factor, Rng& rng) const;
  // Cov(e) (px^2).
  Eigen::Matrix3d Covariance(const Eigen::Vector3d& clean, double frame_factor) const;
  // I^-1 (px^2): the covariance of the Gaussian with the same Fisher information, what the bound is built
  // from.
  Eigen::Matrix3d InverseInformation(const Eigen::Vector3d& clean, double frame_factor) const;
  // kappa above.
  double InformationFactor() const;
  // The square root A of Sigma that the draws use.
  const Eigen::Matrix3d& SquareRoot() const { return sqrt_; }
  // Which bound: "gaussian", "laplace", "student_t(nu=3)", "gaussian_mixture(f=0.25;k=5)".
  std::string BoundName() const;

 private:
  NoiseOptions o_;
  StereoRig rig_;
  double mixture_information_ = 1.0;
  Eigen::Matrix3d sigma_, sqrt_;
};

}  // namespace noisevo::sim
