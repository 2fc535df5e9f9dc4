#include "sim/inlier_noise.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <string>

namespace noisevo::sim {

InlierNoise::InlierNoise(const NoiseOptions& options, const StereoRig& rig)
    : o_(options), rig_(rig), sigma_(options.Covariance()) {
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
  }
  return Scale(clean, frame_factor) * (sqrt_ * w);
}

Eigen::Matrix3d InlierNoise::Covariance(const Eigen::Vector3d& clean, double frame_factor) const {
  const double s = Scale(clean, frame_factor);
  const double variance_factor =
      o_.distribution == NoiseDistribution::kStudentT ? o_.student_t_dof / (o_.student_t_dof - 2.0) : 1.0;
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
  }
  return 1.0;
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
  }
  return "?";
}

}  // namespace noisevo::sim
