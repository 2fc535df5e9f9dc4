#include "sim/inlier_noise.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <string>

namespace noisevo::sim {

double GaussianMixtureInformation(double f, double k);

InlierNoise::InlierNoise(const NoiseOptions& options, const StereoRig& rig)
    : o_(options), rig_(rig), sigma_(options.Covariance()) {
  if (o_.distribution == NoiseDistribution::kGaussianMixture)
    mixture_information_ = GaussianMixtureInformation(o_.mixture_fraction, o_.mixture_factor);
  // A = P^T L_ldlt sqrt(D): a square root that also works for a semi-definite (e.g. zero) covariance.
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(sigma_);
  sqrt_ = ldlt.transpositionsP().transpose() * Eigen::Matrix3d(ldlt.matrixL()) *
          ldlt.vectorD().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

double InlierNoise::Scale(const Eigen::Vector3d& clean, double frame_factor) const {
  double scale = frame_factor;
  if (o_.radial_gain > 0) {
    const double r_max = 0.5 * std::hypot(rig_.width, rig_.height);
    const double r = std::hypot(clean.x() - rig_.cx, clean.z() - rig_.cy) / r_max;
    scale *= 1.0 + o_.radial_gain * r * r;
  }
  return scale;
}

Eigen::Vector3d InlierNoise::Draw(const Eigen::Vector3d& clean, double frame_factor, Rng& rng) const {
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  switch (o_.distribution) {
    case NoiseDistribution::kGaussian:
      w << rng.Normal(), rng.Normal(), rng.Normal();
      break;
    case NoiseDistribution::kStudentT:
      w << rng.Normal(), rng.Normal(), rng.Normal();
      w /= std::sqrt(rng.ChiSquare(o_.student_t_dof) / o_.student_t_dof);
      break;
    case NoiseDistribution::kLaplace: {
      const double b = std::sqrt(0.5);  // unit variance: 2 b^2 = 1
      w << rng.Laplace(b), rng.Laplace(b), rng.Laplace(b);
      break;
    }
    case NoiseDistribution::kGaussianMixture: {
      const double k = rng.Bernoulli(o_.mixture_fraction) ? o_.mixture_factor : 1.0;
      w << rng.Normal(), rng.Normal(), rng.Normal();
      w *= k;
      break;
    }
  }
  return Scale(clean, frame_factor) * (sqrt_ * w);
}

Eigen::Matrix3d InlierNoise::Covariance(const Eigen::Vector3d& clean, double frame_factor) const {
  const double s = Scale(clean, frame_factor);
  double variance_factor = 1.0;
  if (o_.distribution == NoiseDistribution::kStudentT)
    variance_factor = o_.student_t_dof / (o_.student_t_dof - 2.0);
  if (o_.distribution == NoiseDistribution::kGaussianMixture)
    variance_factor = 1.0 - o_.mixture_fraction + o_.mixture_fraction * o_.mixture_factor * o_.mixture_factor;
  return s * s * variance_factor * sigma_;
}

double InlierNoise::InformationFactor() const {
  switch (o_.distribution) {
    case NoiseDistribution::kGaussian:
      return 1.0;
    case NoiseDistribution::kLaplace:
      return 2.0;
    case NoiseDistribution::kStudentT:
      return (o_.student_t_dof + 3.0) / (o_.student_t_dof + 5.0);
    case NoiseDistribution::kGaussianMixture:
      return mixture_information_;
  }
  return 1.0;
}

// Fisher information factor of the 3-d Gaussian scale mixture p(x) = (1 - f) phi(x) + f k^-3 phi(x / k) in
// whitened coordinates: grad log p = -x h(r), h(r) = [(1 - f) phi(r) + f k^-5 phi(r / k)] / p(r), so J = E[h^2
// r^2] / 3 I. The expectation over r (a chi(3) radius under each component) by midpoint quadrature; exact
// to ~1e-8 (it returns 1 for f = 0 or k = 1).
double GaussianMixtureInformation(double f, double k) {
  // h = 1/k^2 + (1 - 1/k^2) / (1 + b/a) with b/a = f k^-3 / (1 - f) exp(r^2 (1 - 1/k^2) / 2), in logs so that
  // neither component's density underflows (and f = 0 or 1 give 1 and 1/k^2 exactly).
  const double log_prior = std::log(f) - 3.0 * std::log(k) - std::log1p(-f);
  auto h = [&](double r) {
    const double ratio = std::exp(log_prior + 0.5 * r * r * (1.0 - 1.0 / (k * k)));
    return 1.0 / (k * k) + (1.0 - 1.0 / (k * k)) / (1.0 + ratio);
  };
  auto chi3 = [](double r) { return std::sqrt(2.0 / M_PI) * r * r * std::exp(-0.5 * r * r); };
  auto expectation = [&](double scale) {  // E[h(r)^2 r^2], r = scale * chi(3)
    const int steps = 20000;
    const double top = 12.0, dr = top / steps;
    double sum = 0;
    for (int i = 0; i < steps; ++i) {
      const double u = (i + 0.5) * dr, r = scale * u;
      const double hr = h(r);
      sum += hr * hr * r * r * chi3(u) * dr;
    }
    return sum;
  };
  return ((f < 1 ? (1 - f) * expectation(1.0) : 0.0) + (f > 0 ? f * expectation(k) : 0.0)) / 3.0;
}

Eigen::Matrix3d InlierNoise::InverseInformation(const Eigen::Vector3d& clean, double frame_factor) const {
  const double s = Scale(clean, frame_factor);
  return s * s / InformationFactor() * sigma_;
}

std::string InlierNoise::BoundName() const {
  switch (o_.distribution) {
    case NoiseDistribution::kGaussian:
      return "gaussian";
    case NoiseDistribution::kLaplace:
      return "laplace";
    case NoiseDistribution::kStudentT: {
      char buf[48];
      std::snprintf(buf, sizeof buf, "student_t(nu=%g)", o_.student_t_dof);
      return buf;
    }
    case NoiseDistribution::kGaussianMixture: {
      char buf[64];
      std::snprintf(buf, sizeof buf, "gaussian_mixture(f=%g;k=%g)", o_.mixture_fraction, o_.mixture_factor);
      return buf;
    }
  }
  return "?";
}

}  // namespace noisevo::sim
