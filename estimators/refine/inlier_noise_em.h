// BA + inlier noise (paper, Refinement 3): the motion, the points and a full 3x3 inlier covariance Sigma of
// a Cauchy (multivariate t, nu = 1) noise model, fitted by expectation-maximisation with the points
// marginalised.
//
// The model. A row's two-view measurement z = (z_prev, z_curr) (d = 6) is pi(Y) and pi(X Y) plus noise n
// with n | tau ~ N(0, Sigma_6 / tau), Sigma_6 = blockdiag(Sigma, Sigma), tau ~ Gamma(nu/2, nu/2): the
// multivariate t with nu = 1, i.e. the paper's Cauchy rho = log(1 + e^T Sigma^-1 e) (eq. cauchy). One 3x3
// Sigma over (uL, uR, v) serves both frames: it is the same camera pair and the same detector, and the two
// detections are independent, so the frame-to-frame block of a 6x6 would be zero; and a 6x6 is not
// identifiable here: along the three directions a row's point absorbs, the data say nothing about it.
//
// Why the points are marginalised (a restricted, REML, likelihood). Each row has its own point: 3 of its 6
// residual degrees of freedom go into fitting it. The joint maximum over points and Sigma is the
// Neyman-Scott problem: it sees only the 3 that are left, so it estimates Sigma at about half its value
// (and a free Sigma can shrink along any direction a point can fit, which is what the old implementation
// had to bound). Integrating each point out under a flat prior (linearised about its best two-view fit)
// gives the restricted likelihood, which has none of that.
//
// EM. With tau and each point's posterior N(Y_hat, V / tau), V = (B^T Sigma^-1 B + A^T Sigma^-1 A)^-1 (B, A
// the point Jacobians of the two views):
//   E  m_i = e_prev^T Sigma^-1 e_prev + e_curr^T Sigma^-1 e_curr at the fitted point, and E[tau_i] =
//      (nu + 3) / (nu + m_i): 3 = 6 - 3, the residual's dimension once the point is integrated out;
//   M  Sigma = (1 / 2N) sum_i w_i^2 [E[tau_i] (e_prev e_prev^T + e_curr e_curr^T) + B V B^T + A V A^T],
//      N = sum w_i^2: the B V B^T + A V A^T terms put back the spread the point absorbed (exact for the
//      linearised model; the motion's own 6 dof among 3N are left out);
//   and the motion and points: for a fixed Sigma the likelihood's motion and points are the minimum of
//      sum_i w_i^2 log(1 + m_i) (the IRLS weights (nu + 3) / (nu + m_i) are proportional to log's), which is
//      two-view BA with one whitened d = 6 residual per row and the Cauchy loss: the refinement core's
//      (refine/pair_lm.h, or Ceres).
// Sigma and the motion are iterated to a fixed point (relative change of Sigma below 1e-6 and the BA at it
// converged), parameter-expanded (PX-EM: the scale of tau fitted and divided out, the same fixed point) and
// accelerated by SQUAREM (the same fixed point again).
// Under Gaussian noise of covariance C the fit converges to kappa C with kappa the multivariate t scale of a
// Gaussian in dimension 3: E[4x / (3 (kappa + x))] = 1, x ~ chi2(3), kappa = 0.5808.
//
// The prior (a MAP, not ML, Sigma). An inverse-Wishart prior of `prior_rows` pseudo-rows, each both frames
// at covariance prior_sigma_px^2 I (weighted by the rows' mean w^2), enters the M step as
//   Sigma = (S + 2 a prior_sigma_px^2 I) / (2 (N or tau_sum) + 2 a),  a = prior_rows * mean w^2.
// Why: the t likelihood of a free 3x3 scatter has no maximum when too much of the rows' weight lies near a
// subspace (Kent & Tyler 1991): with few rows (real KITTI 01 pairs keep 60-90 inliers) and the LIBVISO2
// weights (w^2 from 1 to 400, so a handful of central rows carry most of the weight) the EM drove an
// eigenvalue to 0 and never converged on 4 of 01's 50 pairs. The prior makes the fixed point exist for any
// data, and a direction without noise ends at about prior_sigma_px^2 * prior_rows / N instead of 0. Its
// pull on a real estimate is a relative prior_rows / (N + prior_rows): 1.4% at 70 rows, 0.1% at 1000.
//
// Guards. Fewer than kMinNoiseRows rows, an estimate that is not a finite positive-definite matrix, or one
// that does not converge in max_em_iterations (Sigma shrinking along a direction without noise) is a failure
// with its reason. A Sigma below (kNoiseFloorPx)^2 in every direction is exact data: the fit stops
// there (the motion is already exact); the test `BundleNoise.NoiseFloorNeverBindsOnTheShippedScenarios`
// shows it does not bind on real noise.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/stereo_rig.h"
#include "estimators/refine/pair_lm.h"

namespace noisevo {

constexpr int kMinNoiseRows = 8;         // 3 residual dof per row against Sigma's 6 and the motion's 6
constexpr double kNoiseFloorPx = 1e-6;  // below it in every direction the data are exact

struct InlierNoiseSettings {
  // EM converges linearly at the rate of the fraction of missing information. On synthetic pairs of 1000 rows
  // that is about 0.85 (22-57 iterations); on the real highway pairs of KITTI 01 (about 70 rows with heavy
  // tails) it is 0.974, and the fit needs about 330 iterations to the tolerance below: 1000 covers rates to 0.986.
  int max_em_iterations = 1000;
  double sigma_tolerance = 1e-6;  // change of Sigma between EM iterations, |W (Sigma' - Sigma) W^T|_F
  // false: the joint (unrestricted) fixed point, points not integrated out, E[tau] = (nu + 6)/(nu + m) and no
  // B V B^T terms. Only a test turns it off, to show the Neyman-Scott bias it has.
  bool restricted = true;
  bool parameter_expanded = true;  // PX-EM: the same fixed point, fewer iterations
  // SQUAREM (Varadhan & Roland 2008) on Sigma: each pair of EM steps is extrapolated along its own path. The
  // same fixed point and tolerance (convergence is tested on plain EM steps only); about 2-3x fewer
  // iterations, since plain EM here converges linearly at about 0.85 per iteration (docs/refinement.md).
  bool accelerate = true;
  // BA iterations per EM iteration (a generalised EM: each M step improves rather than maximises; the same
  // fixed point); the final solve at the converged Sigma runs to convergence.
  int bundle_iterations_per_em = 1;
  // The t's degrees of freedom: 1, the paper's Cauchy (default); any nu > 0 fixed; 0: fitted by ECME with the
  // rest (Liu & Rubin 1995: nu maximises the observed likelihood at each Sigma), in [0.2, 1000] (1000:
  // Gaussian in all but name).
  double dof = 1.0;
  // The inverse-Wishart prior above: one pseudo-row at a tenth of a pixel, below every localisation error
  // measured here (0.28 px at the least, docs/real-data.md). prior_rows = 0 is the plain ML fit.
  double prior_rows = 1.0;
  double prior_sigma_px = 0.1;
};

struct InlierNoiseFit {
  bool ok = false;
  std::string failure;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double nu = 1.0;  // the degrees of freedom used (fitted when settings.dof is 0)
  int em_iterations = 0;  // EM steps (each one BA step and one M step)
  bool at_floor = false;  // stopped at the noise floor (exact data)
  SolverSummary bundle;   // the last BA solve (at the final Sigma)
};

// Solves two-view BA for a whitening W (r = W e), with the Cauchy loss on each row's d = 6 residual, from
// and into (motion, points); `max_iterations` 0: the caller's own limit.
// The loss is rho(s) = nu log(1 + s/nu) (the Cauchy for nu = 1).
using CauchyBundleSolve = std::function<SolverSummary(const Eigen::Matrix3d& W, double nu, int max_iterations,
                                                      Rigid3* motion, std::vector<Eigen::Vector3d>* points)>;

// `motion` is the start; points are started at each row's two-view point under it. On success `motion` and
// `points` hold the fit.
InlierNoiseFit FitInlierNoise(const std::vector<RefineRow>& rows, const StereoRig& rig,
                              const CauchyBundleSolve& solve, const InlierNoiseSettings& settings,
                              Rigid3* motion, std::vector<Eigen::Vector3d>* points);

// One M step for Sigma at a fixed motion and points (the E step inside), for tests.
// With `nu_update`, also ECME's nu: the nu maximising the rows' observed likelihood at this Sigma (its m and
// w2 are buffers).
struct NuUpdate {
  double nu = 1.0;
  std::vector<double> m, w2;
};
// `prior_rows` and `prior_sigma_px` are InlierNoiseSettings' prior (0 rows: none).
Eigen::Matrix3d InlierNoiseMStep(const std::vector<RefineRow>& rows, const StereoRig& rig, const Rigid3& motion,
                                 const std::vector<Eigen::Vector3d>& points, const Eigen::Matrix3d& sigma,
                                 double nu, bool restricted, bool parameter_expanded, double prior_rows,
                                 double prior_sigma_px, NuUpdate* nu_update = nullptr);

// W with W^T W = Sigma^-1 (so |W e|^2 = e^T Sigma^-1 e): L^T for Sigma^-1 = L L^T.
Eigen::Matrix3d WhiteningOf(const Eigen::Matrix3d& sigma);

}  // namespace noisevo
