#include "estimators/refine/inlier_noise_em.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "estimators/geometry/two_view_point.h"
#include "estimators/refine/noise_kernel.h"

namespace noisevo {
namespace {

constexpr double kMinNu = 0.2, kMaxNu = 1000.0;

// A robust starting Sigma for the rows' two-view residuals: the diagonal of median absolute residuals (robust
// to the outliers still among the rows); the EM does the rest.
Eigen::Matrix3d RobustStartCovariance(const std::vector<Eigen::Vector3d>& e_prev,
                                      const std::vector<Eigen::Vector3d>& e_curr) {
  const size_t n = e_prev.size();
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  std::vector<double> a(2 * n);
  for (int c = 0; c < 3; ++c) {
    for (size_t i = 0; i < n; ++i) a[2 * i] = std::abs(e_prev[i](c)), a[2 * i + 1] = std::abs(e_curr[i](c));
    std::nth_element(a.begin(), a.begin() + n, a.end());
    // Half of the 6 dof is absorbed by the point: the residuals' spread is about 1/sqrt(2) of the noise's.
    const double mad_sigma = std::max(std::sqrt(2.0) * 1.4826 * a[n], kNoiseFloorPx);
    sigma(c, c) = mad_sigma * mad_sigma;
  }
  return sigma;
}

// ECME's nu step (Liu & Rubin 1995): nu maximises the observed-data likelihood of the rows' Mahalanobis
// distances m_i under a p-variate t of scale Sigma,
//   l(nu) = sum_i w_i^2 [lgamma((nu + p)/2) - lgamma(nu/2) - (p/2) log nu - ((nu + p)/2) log(1 + m_i/nu)],
// by golden-section search on log nu in [kMinNu, kMaxNu]. (The EM step for nu instead crawls towards the
// Gaussian end: about 0.3 per iteration on Gaussian data.)
double MaximiseNu(const std::vector<double>& m, const std::vector<double>& w2, double p) {
  auto l = [&](double log_nu) {
    const double nu = std::exp(log_nu);
    const double c = std::lgamma(0.5 * (nu + p)) - std::lgamma(0.5 * nu) - 0.5 * p * std::log(nu);
    double sum = 0.0;
    for (size_t i = 0; i < m.size(); ++i) sum += w2[i] * (c - 0.5 * (nu + p) * std::log1p(m[i] / nu));
    return sum;
  };
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = std::log(kMinNu), b = std::log(kMaxNu);
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = l(x1), f2 = l(x2);
  for (int it = 0; it < 50; ++it) {
    if (f1 < f2) {
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = l(x2);
    } else {
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = l(x1);
    }
  }
  return std::exp(0.5 * (a + b));
}

}  // namespace

Eigen::Matrix3d WhiteningOf(const Eigen::Matrix3d& sigma) {
  const Eigen::Matrix3d inverse = sigma.inverse();
  return Eigen::Matrix3d(Eigen::LLT<Eigen::Matrix3d>(inverse).matrixL()).transpose();
}

namespace {

// The restricted term B V B^T + A V A^T of one row with V the pseudo-inverse of B^T P B + A^T P A (its
// columns scaled to unit diagonal first): for the rows the noise kernel flags, whose point has (almost) no
// depth information.
Eigen::Matrix3d RestrictedTermPseudoInverse(const StereoRig& rig, const Eigen::Matrix3d& R,
                                            const Eigen::Vector3d& Y, const Eigen::Vector3d& Yc,
                                            const Eigen::Matrix3d& P) {
  Eigen::Matrix3d B = rig.ProjectJacobian(Y);
  Eigen::Matrix3d A = rig.ProjectJacobian(Yc) * R;
  const Eigen::Matrix3d M = B.transpose() * P * B + A.transpose() * P * A;
  const Eigen::Vector3d d = M.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(d.asDiagonal() * M * d.asDiagonal());
  const Eigen::Vector3d lambda = eig.eigenvalues();
  Eigen::Vector3d inverse = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k)
    if (lambda(k) > 1e-12 * lambda(2)) inverse(k) = 1.0 / lambda(k);
  B = B * d.asDiagonal() * eig.eigenvectors();
  A = A * d.asDiagonal() * eig.eigenvectors();
  return B * inverse.asDiagonal() * B.transpose() + A * inverse.asDiagonal() * A.transpose();
}

}  // namespace

Eigen::Matrix3d InlierNoiseMStep(const std::vector<RefineRow>& rows, const StereoRig& rig,
                                 const Rigid3& motion, const std::vector<Eigen::Vector3d>& points,
                                 const Eigen::Matrix3d& sigma, double nu, bool restricted, bool px,
                                 double prior_rows, double prior_sigma_px, NuUpdate* nu_update) {
  const Eigen::Matrix3d P = sigma.inverse();
  const Eigen::Matrix3d R = motion.R();
  const double p = restricted ? 3.0 : 6.0;  // the residual's dimension the tau weights see
  // The E step and the sums of the M step, four rows at a time (refine/noise_kernel.h).
  // This thread's buffers, kept between calls (an EM fit makes tens of M steps a pair; issue 38): FillBundleRows
  // and NoiseStep write every padded row before it is read.
  thread_local BundleRowsSoA soa;
  thread_local std::vector<double> m;
  thread_local std::vector<char> in_front, pinv;
  FillBundleRows(rows, &soa);
  m.resize(soa.padded);
  in_front.resize(soa.padded);
  pinv.resize(soa.padded);
  double P_rows[9];
  for (int k = 0; k < 9; ++k) P_rows[k] = P(k / 3, k % 3);
  NoiseStepSums sums;
  NoiseStep(soa, MakeMotionKernelParams(R, motion.translation, Eigen::Matrix3d::Identity(), rig),
            points.data(), P_rows, nu, p, restricted, m.data(), in_front.data(), pinv.data(), &sums);
  Eigen::Matrix3d S;
  S << sums.S[0], sums.S[1], sums.S[2], sums.S[1], sums.S[3], sums.S[4], sums.S[2], sums.S[4], sums.S[5];
  std::vector<double>* ms = nu_update ? &nu_update->m : nullptr;
  std::vector<double>* ws = nu_update ? &nu_update->w2 : nullptr;
  if (ms) ms->clear(), ws->clear(), ms->reserve(soa.n), ws->reserve(soa.n);
  int used = 0;
  for (int i = 0; i < soa.n; ++i) {
    if (!in_front[i]) continue;
    ++used;
    const double w2 = soa.w2[i];
    if (pinv[i])
      S.noalias() +=
          w2 * RestrictedTermPseudoInverse(rig, R, points[i], R * points[i] + motion.translation, P);
    if (ms) ms->push_back(m[i]), ws->push_back(w2);
  }
  if (nu_update) nu_update->nu = MaximiseNu(*ms, *ws, p);
  // Parameter-expanded EM (Liu, Rubin & Wu 1998): the scale of tau is a free parameter, fitted as the mean
  // E[tau] and divided out. The fixed point is the same (the mean weight is 1 there), reached in far fewer
  // iterations.
  // The inverse-Wishart prior (inlier_noise_em.h): a pseudo-rows of the rows' mean weight, tau = 1.
  const double a = used > 0 ? prior_rows * sums.n / used : 0.0;
  S.diagonal().array() += 2.0 * a * prior_sigma_px * prior_sigma_px;
  return S / (2.0 * ((px ? sums.tau_sum : sums.n) + a));
}

InlierNoiseFit FitInlierNoise(const std::vector<RefineRow>& rows, const StereoRig& rig,
                              const CauchyBundleSolve& solve, const InlierNoiseSettings& settings,
                              Rigid3* motion, std::vector<Eigen::Vector3d>* points) {
  InlierNoiseFit fit;
  if (static_cast<int>(rows.size()) < kMinNoiseRows) {
    fit.failure = "too few rows to estimate the inlier covariance: " + std::to_string(rows.size()) +
                  " (at least " + std::to_string(kMinNoiseRows) + ")";
    return fit;
  }
  // Start: each point fitted to both views at the initial motion, Sigma from those residuals.
  std::vector<Eigen::Vector3d> e_prev(rows.size()), e_curr(rows.size());
  points->resize(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const TwoViewPoint tv = RefinePointTwoView(rig, *motion, {rows[i].z_prev, rows[i].z_curr});
    (*points)[i] = tv.ok ? tv.point : rows[i].point;
    e_prev[i] = rows[i].z_prev - rig.Project((*points)[i]);
    e_curr[i] = rows[i].z_curr - rig.Project(*motion * (*points)[i]);
  }
  Eigen::Matrix3d sigma = RobustStartCovariance(e_prev, e_curr);
  const bool fit_nu = !(settings.dof > 0);
  NuUpdate nu_update;  // its buffers are reused by every EM iteration
  nu_update.m.reserve(rows.size());
  nu_update.w2.reserve(rows.size());
  double nu = fit_nu ? 1.0 : settings.dof;  // a fitted nu starts at the Cauchy
  const double floor2 = kNoiseFloorPx * kNoiseFloorPx;
  bool converged = false;
  int iterations = 0;
  double last_change = 0;
  // One EM iteration from (sigma, nu): a BA step at sigma, then the M step, into (sigma, nu). False on a
  // failure (fit.failure says why); *done when this step's change is within the tolerance, or the data are
  // exact (the noise floor).
  const auto em_step = [&](bool* done) {
    ++iterations;
    fit.bundle = solve(WhiteningOf(sigma), nu, settings.bundle_iterations_per_em, motion, points);
    if (!fit.bundle.usable) {
      fit.failure = "bundle adjustment at the current inlier covariance failed: " + fit.bundle.message;
      return false;
    }
    nu_update.nu = nu;
    const Eigen::Matrix3d next = InlierNoiseMStep(rows, rig, *motion, *points, sigma, nu, settings.restricted,
                                                  settings.parameter_expanded, settings.prior_rows,
                                                  settings.prior_sigma_px, fit_nu ? &nu_update : nullptr);
    const double nu_next = nu_update.nu;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(next);
    if (!next.allFinite() || eig.info() != Eigen::Success) {
      fit.failure = "the inlier covariance estimate is not finite";
      return false;
    }
    const Eigen::Vector3d lambda = eig.eigenvalues();
    if (lambda(2) < floor2) {  // exact data: every direction below the floor
      fit.at_floor = *done = true;
      sigma = floor2 * Eigen::Matrix3d::Identity();
      return true;
    }
    if (!(lambda(0) > 1e-12 * lambda(2))) {
      fit.failure = "the inlier covariance estimate is singular (eigenvalues " + std::to_string(lambda(0)) +
                    ", " + std::to_string(lambda(1)) + ", " + std::to_string(lambda(2)) + " px^2)";
      return false;
    }
    // The change in Sigma's own metric, so that a direction collapsing towards 0 never looks converged.
    const Eigen::Matrix3d W = WhiteningOf(next);
    const double change = (W * (next - sigma) * W.transpose()).norm();
    last_change = change;
    // nu in its natural tail parameter 1/nu: near the Gaussian end the likelihood is flat in nu itself.
    const double nu_change = std::abs(1.0 / nu_next - 1.0 / nu);
    sigma = next;
    nu = nu_next;
    *done = change < settings.sigma_tolerance && nu_change < 1e-4;
    return true;
  };
  while (iterations < settings.max_em_iterations && !converged) {
    const Eigen::Matrix3d sigma0 = sigma;
    if (!em_step(&converged)) return fit;
    if (converged || !settings.accelerate || iterations >= settings.max_em_iterations) continue;
    const Eigen::Matrix3d sigma1 = sigma;
    if (!em_step(&converged)) return fit;
    if (converged) continue;
    // SQUAREM (Varadhan & Roland 2008, scheme S3): from the two steps r = F(S0) - S0 and
    // v = F(F(S0)) - 2 F(S0) + S0, the extrapolation S0 - 2 a r + a^2 v with a = -|r| / |v| (in S0's
    // whitened metric); a = -1 is the plain second step. The step is halved towards it until the result is
    // positive definite above the floor. The next EM step starts from it, and convergence is only ever
    // declared on a plain EM step, so the fixed point and its tolerance are the plain EM's.
    const Eigen::Matrix3d W0 = WhiteningOf(sigma0);
    const Eigen::Matrix3d r = sigma1 - sigma0, v = sigma - 2.0 * sigma1 + sigma0;
    const double r_norm = (W0 * r * W0.transpose()).norm(), v_norm = (W0 * v * W0.transpose()).norm();
    double alpha = v_norm > 0 ? -r_norm / v_norm : -1.0;
    // Within 1e-3 of -1 the plain step (sigma as it is) is as good.
    for (; alpha < -1.0 - 1e-3; alpha = 0.5 * (alpha - 1.0)) {
      const Eigen::Matrix3d extrapolated = sigma0 - 2.0 * alpha * r + alpha * alpha * v;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(extrapolated);
      if (extrapolated.allFinite() && eig.info() == Eigen::Success && eig.eigenvalues()(0) > floor2) {
        sigma = extrapolated;
        break;
      }
    }
  }
  fit.em_iterations = iterations;
  if (!converged) {
    // Either a direction without noise, along which Sigma keeps shrinking, or an EM slower than rate 0.986.
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the inlier covariance did not converge in %d EM iterations (last change %.3g, tolerance %.3g; "
                  "smallest eigenvalue %.6f px^2)",
                  settings.max_em_iterations, last_change, settings.sigma_tolerance,
                  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma).eigenvalues()(0));
    fit.failure = buf;
    fit.sigma = sigma;
    return fit;
  }
  // The motion and points at the final Sigma.
  fit.bundle = solve(WhiteningOf(sigma), nu, 0, motion, points);
  if (!fit.bundle.usable) {
    fit.failure = "bundle adjustment at the final inlier covariance failed: " + fit.bundle.message;
    return fit;
  }
  fit.sigma = sigma;
  fit.nu = nu;
  fit.ok = true;
  return fit;
}

}  // namespace noisevo
