#include "estimators/robust/scorers.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "estimators/robust/residuals.h"
#include "estimators/robust/threshold_sums.h"

namespace noisevo {
namespace {

// A literal, not std::log(2 pi): GCC folds that call at -O3 but not at -O0, and glibc's log and the folded
// value may differ in the last bit (the determinism test compares such builds).
constexpr double kLog2Pi = 1.8378770664093454836;

// Mahalanobis distance e^T S e for a symmetric S, from the components.
inline double Mahalanobis(const Eigen::Matrix3d& S, double a, double b, double c) {
  return S(0, 0) * a * a + S(1, 1) * b * b + S(2, 2) * c * c +
         2.0 * (S(0, 1) * a * b + S(0, 2) * a * c + S(1, 2) * b * c);
}

// The radius at which the posterior of being an inlier is 1/2, for a covariance summarised by |Sigma|^(1/6):
// gamma p_in = (1 - gamma) / nu.
double PosteriorHalfRadius(const Eigen::Matrix3d& sigma, double gamma, double log_nu) {
  const double log_det = std::log(sigma.determinant());
  const double off = log_nu - 1.5 * kLog2Pi - 0.5 * log_det;
  const double m = 2.0 * (off - std::log((1.0 - gamma) / gamma));
  return m > 0 ? std::exp(log_det / 6.0) * std::sqrt(m) : 0.0;
}

// ratio_i = p_in(e_i) / p_out = exp(-m_i / 2 + offset) for the Gaussian (inverse covariance S_inv) and the
// uniform; offset = log nu - log((2 pi)^(3/2) |Sigma|^(1/2)). Points behind the camera get 0.
void GaussianUniformRatios(const ResidualView& r, const Eigen::Matrix3d& S_inv, double offset,
                           double* ratio) {
  for (int i = 0; i < r.n; ++i) {
    const double m = !InFront(r.sq[i]) ? kInf : Mahalanobis(S_inv, r.eu[i], r.er[i], r.ev[i]);
    ratio[i] = std::exp(-0.5 * m + offset);
  }
}

// The mixture's negative log-likelihood, -log[gamma p_in + (1 - gamma)/nu] = log nu - log(gamma r + 1 -
// gamma), summed (weighted), and the rows whose posterior of being an inlier exceeds 1/2.
void MixtureCost(const ResidualView& r, const double* ratio, double gamma, double log_nu, double* cost,
                 int* inliers) {
  const double odds = (1.0 - gamma) / gamma;
  *cost = 0.0;
  *inliers = 0;
  for (int i = 0; i < r.n; ++i) {
    *cost += (r.w ? r.w[i] : 1.0) * (log_nu - std::log(gamma * ratio[i] + 1.0 - gamma));
    *inliers += ratio[i] > odds;
  }
}

double ThresholdClassify(const ResidualView& r, double t2, std::vector<char>* inlier) {
  inlier->assign(r.n, 0);
  for (int i = 0; i < r.n; ++i) (*inlier)[i] = r.sq[i] < t2;
  return std::sqrt(t2);
}

}  // namespace

// ---------------------------------------------------------------- RANSAC, MSAC
RansacScorer::Support RansacScorer::Score(const ResidualView& r) {
  OutlierCount sums(r.n);
  sums.Add(r.sq, r.w, 0, r.n, t2_);
  return {sums.Cost(), sums.Inliers()};
}

bool RansacScorer::ScoreMotion(const PreparedMatches& m, const Rigid3& curr_from_prev, const Support& best,
                               double* sq, Support* support) const {
  return OutlierCostOfMotion(m, curr_from_prev, t2_, best.cost, sq, &support->cost, &support->num_inliers);
}

double ThresholdScorer::Classify(const ResidualView& r, const Support&, std::vector<char>* inlier) const {
  ThresholdClassify(r, t2_, inlier);
  return t_;
}

namespace {

// MSAC's hot loop (threshold_sums.h), compiled for x86-64-v3 and the baseline like the residual kernel; the
// same bits in both compilations.
__attribute__((target_clones("arch=x86-64-v3", "default"))) double TruncatedSum(const double* __restrict sq,
                                                                                const double* __restrict w,
                                                                                int n, double t2,
                                                                                int* inliers) {
  TruncatedLanes lanes(n);
  lanes.Add(sq, w, 0, n, t2);
  *inliers = lanes.Inliers();
  return lanes.Cost();
}

}  // namespace

MsacScorer::Support MsacScorer::Score(const ResidualView& r) {
  Support s;
  s.cost = TruncatedSum(r.sq, r.w, r.n, t2_, &s.num_inliers);
  return s;
}

bool MsacScorer::ScoreMotion(const PreparedMatches& m, const Rigid3& curr_from_prev, const Support& best,
                             double* sq, Support* support) const {
  return TruncatedCostOfMotion(m, curr_from_prev, t2_, best.cost, sq, &support->cost, &support->num_inliers);
}

// ---------------------------------------------------------------- MLESAC
MlesacScorer::MlesacScorer(const Eigen::Matrix3d& sigma, double volume_nu, int em_iterations, int n)
    : sigma_inv_(sigma.inverse()),
      sigma_(sigma),
      log_nu_(std::log(volume_nu)),
      nu_(volume_nu),
      em_iterations_(em_iterations),
      ratio_(n) {
  log_ratio_offset_ = log_nu_ - 1.5 * kLog2Pi - 0.5 * std::log(sigma.determinant());
}

void MlesacScorer::Ratios(const ResidualView& r, double* ratio) const {
  GaussianUniformRatios(r, sigma_inv_, log_ratio_offset_, ratio);
}

MlesacScorer::Support MlesacScorer::Score(const ResidualView& r) {
  double* ratio = ratio_.data();
  Ratios(r, ratio);
  // EM for gamma alone: the responsibilities z_i = gamma r_i / (gamma r_i + 1 - gamma).
  double gamma = 0.5;
  for (int it = 0; it < em_iterations_; ++it) {
    double sum = 0.0;
    for (int i = 0; i < r.n; ++i) sum += gamma * ratio[i] / (gamma * ratio[i] + 1.0 - gamma);
    const double next = std::clamp(sum / r.n, 1e-6, 1.0 - 1e-6);
    const bool done = std::abs(next - gamma) < 1e-4;
    gamma = next;
    if (done) break;
  }
  Support s;
  s.gamma = gamma;
  MixtureCost(r, ratio, gamma, log_nu_, &s.cost, &s.num_inliers);
  return s;
}

double MlesacScorer::Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const {
  std::vector<double> ratio(r.n);
  Ratios(r, ratio.data());
  inlier->assign(r.n, 0);
  const double odds = (1.0 - s.gamma) / s.gamma;
  for (int i = 0; i < r.n; ++i) (*inlier)[i] = ratio[i] > odds;
  return PosteriorHalfRadius(sigma_, s.gamma, log_nu_);
}

void MlesacScorer::Describe(const Support& s, InitReport* report) const {
  report->score = s.cost;
  report->gamma = s.gamma;
}

// ---------------------------------------------------------------- AMLESAC
AmlesacScorer::AmlesacScorer(const Eigen::Matrix3d& sigma0, double volume_nu, int em_iterations,
                             double min_sigma_px, int n)
    : sigma0_(sigma0),
      log_nu_(std::log(volume_nu)),
      nu_(volume_nu),
      em_iterations_(em_iterations),
      min_var_(min_sigma_px * min_sigma_px),
      ratio_(n) {}

AmlesacScorer::Support AmlesacScorer::Score(const ResidualView& r) {
  double gamma = 0.5;
  Eigen::Matrix3d sigma = sigma0_;
  double* ratio = ratio_.data();
  auto compute_ratios = [&](const Eigen::Matrix3d& S) {
    GaussianUniformRatios(r, S.inverse(), log_nu_ - 1.5 * kLog2Pi - 0.5 * std::log(S.determinant()), ratio);
  };
  int nominal_inliers = -1;
  for (int it = 0; it < em_iterations_; ++it) {
    compute_ratios(sigma);
    if (it == 0) nominal_inliers = static_cast<int>(std::count_if(ratio, ratio + r.n, [](double x) { return x > 1.0; }));
    double sz = 0, s00 = 0, s01 = 0, s02 = 0, s11 = 0, s12 = 0, s22 = 0;
    for (int i = 0; i < r.n; ++i) {
      const double z = gamma * ratio[i] / (gamma * ratio[i] + 1.0 - gamma);
      if (!(z > 0)) continue;  // also skips points behind the camera
      const double a = r.eu[i], b = r.er[i], c = r.ev[i];
      sz += z;
      s00 += z * a * a, s01 += z * a * b, s02 += z * a * c, s11 += z * b * b, s12 += z * b * c,
          s22 += z * c * c;
    }
    if (!(sz > 3.0)) break;  // fewer than ~3 inliers cannot support a covariance
    Eigen::Matrix3d next;
    next << s00, s01, s02, s01, s11, s12, s02, s12, s22;
    next /= sz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(next);
    if (eig.eigenvalues().minCoeff() < min_var_)
      next = eig.eigenvectors() * eig.eigenvalues().cwiseMax(min_var_).asDiagonal() *
             eig.eigenvectors().transpose();
    const double next_gamma = std::clamp(sz / r.n, 1e-6, 1.0 - 1e-6);
    const bool done = std::abs(next_gamma - gamma) < 1e-4 && (next - sigma).norm() < 1e-4 * sigma.norm();
    gamma = next_gamma;
    sigma = next;
    if (done) break;
  }
  compute_ratios(sigma);
  if (nominal_inliers < 0) nominal_inliers = static_cast<int>(std::count_if(ratio, ratio + r.n, [](double x) { return x > 1.0; }));
  Support s;
  s.gamma = gamma;
  s.sigma = sigma;
  s.nominal_inliers = nominal_inliers;
  MixtureCost(r, ratio, gamma, log_nu_, &s.cost, &s.num_inliers);
  return s;
}

double AmlesacScorer::Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const {
  std::vector<double> ratio(r.n);
  GaussianUniformRatios(r, s.sigma.inverse(), log_nu_ - 1.5 * kLog2Pi - 0.5 * std::log(s.sigma.determinant()),
                        ratio.data());
  const double odds = (1.0 - s.gamma) / s.gamma;
  inlier->assign(r.n, 0);
  for (int i = 0; i < r.n; ++i) (*inlier)[i] = ratio[i] > odds;
  return PosteriorHalfRadius(s.sigma, s.gamma, log_nu_);
}

void AmlesacScorer::Describe(const Support& s, InitReport* report) const {
  report->score = s.cost;
  report->gamma = s.gamma;
  report->sigma = s.sigma;
}

// ---------------------------------------------------------------- AC-RANSAC
AcRansacScorer::AcRansacScorer(int n, int sample_size, double alpha0, double max_threshold_px)
    : n_(n),
      ns_(sample_size),
      log_alpha0_(std::log10(alpha0)),
      loge0_(std::log10(static_cast<double>(n - sample_size))),
      max_sq_(max_threshold_px * max_threshold_px),
      logc_n_(n + 1),
      logc_k_(n + 1),
      bound_sq_(n + 1),
      keys_(n),
      tmp_(n),
      sorted_sq_(n) {
  // log10 C(n, q) and log10 C(q, ns), built incrementally as OpenMVG's makelogcombi_n / makelogcombi_k do.
  logc_n_[0] = 0.0;
  for (int q = 1; q <= n; ++q)
    logc_n_[q] = logc_n_[q - 1] + std::log10(static_cast<double>(n - q + 1)) - std::log10(q);
  for (int q = 0; q <= n; ++q) {
    if (q < ns_) {
      logc_k_[q] = -kInf;
    } else if (q == ns_) {
      logc_k_[q] = 0.0;
    } else {
      logc_k_[q] =
          logc_k_[q - 1] + std::log10(static_cast<double>(q)) - std::log10(static_cast<double>(q - ns_));
    }
  }
  RebuildBounds(0.0);  // log10(epsilon) with epsilon = 1: only meaningful models count
}

double AcRansacScorer::Log10Nfa(int q, double radius) const {
  return loge0_ + logc_n_[q] + logc_k_[q] +
         (q - ns_) * (log_alpha0_ + 3.0 * std::log10(radius + DBL_EPSILON));
}

void AcRansacScorer::RebuildBounds(double best) {
  for (int q = 0; q <= n_; ++q) {
    if (q <= ns_) {
      bound_sq_[q] = -1.0;
      continue;
    }
    const double level = ((best - loge0_ - logc_n_[q] - logc_k_[q]) / (q - ns_) - log_alpha0_) / 3.0;
    const double radius = std::pow(10.0, level) - DBL_EPSILON;
    bound_sq_[q] = radius > 0 ? radius * radius : -1.0;
  }
  max_bound_sq_ = *std::max_element(bound_sq_.begin(), bound_sq_.end());
}

void AcRansacScorer::OnNewBest(const Support& s) { RebuildBounds(s.log10_nfa); }

AcRansacScorer::Support AcRansacScorer::Evaluate(const double* sorted_radii, int count) const {
  Support best;
  for (int q = ns_ + 1; q <= count; ++q) {
    const double nfa = Log10Nfa(q, sorted_radii[q - 1]);
    if (nfa < best.log10_nfa) {
      best.log10_nfa = nfa;
      best.threshold = sorted_radii[q - 1];
      best.num_inliers = q;
    }
  }
  return best;
}

void AcRansacScorer::SortedSquares(const ResidualView& r) {
  // Keys: the top 22 bits of the float of |e|^2 (sign is 0, so the bits order as the values), index below.
  int count = 0;
  const double keep_below = std::min(max_sq_ * (1 + 1e-15), max_bound_sq_);
  for (int i = 0; i < r.n; ++i) {
    const double s = r.sq[i];
    if (!(s < keep_below)) continue;  // also drops NaN and points behind the camera
    const float f = static_cast<float>(s);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    keys_[count++] = (static_cast<std::uint64_t>(bits >> 9) << 32) | static_cast<std::uint32_t>(i);
  }
  sorted_count_ = count;
  if (count < 64) {  // small: insertion sort of the values directly
    for (int i = 0; i < count; ++i) sorted_sq_[i] = r.sq[keys_[i] & 0xffffffffu];
    std::sort(sorted_sq_.begin(), sorted_sq_.begin() + count);
    return;
  }
  // Two LSD radix passes of 11 bits: bits 32-42, then 43-53.
  std::uint32_t hist[2][2048] = {};
  for (int i = 0; i < count; ++i) {
    ++hist[0][(keys_[i] >> 32) & 2047];
    ++hist[1][(keys_[i] >> 43) & 2047];
  }
  for (auto& h : hist) {
    std::uint32_t total = 0;
    for (auto& c : h) {
      const std::uint32_t x = c;
      c = total;
      total += x;
    }
  }
  for (int i = 0; i < count; ++i) tmp_[hist[0][(keys_[i] >> 32) & 2047]++] = keys_[i];
  for (int i = 0; i < count; ++i) keys_[hist[1][(tmp_[i] >> 43) & 2047]++] = tmp_[i];
  // Exact values, then an insertion pass for the order within a 22-bit key (nearly sorted: linear in
  // practice).
  for (int i = 0; i < count; ++i) sorted_sq_[i] = r.sq[keys_[i] & 0xffffffffu];
  for (int i = 1; i < count; ++i) {
    const double x = sorted_sq_[i];
    int j = i;
    while (j > 0 && sorted_sq_[j - 1] > x) {
      sorted_sq_[j] = sorted_sq_[j - 1];
      --j;
    }
    sorted_sq_[j] = x;
  }
}

AcRansacScorer::Support AcRansacScorer::Score(const ResidualView& r) {
  SortedSquares(r);
  const int count = sorted_count_;
  // Can any q beat the best NFA so far? Only comparisons here.
  bool candidate = false;
  constexpr double kFloorSq = kResolutionPx * kResolutionPx;
  for (int q = ns_ + 1; q <= count && !candidate; ++q)
    candidate = std::max(sorted_sq_[q - 1], kFloorSq) < bound_sq_[q];
  if (!candidate) return Support{};
  for (int i = 0; i < count; ++i) sorted_sq_[i] = std::max(std::sqrt(sorted_sq_[i]), kResolutionPx);
  return Evaluate(sorted_sq_.data(), count);
}

double AcRansacScorer::Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const {
  inlier->assign(r.n, 0);
  // The same arithmetic as the scoring (square roots of the squares), so the q* rows are exactly the inliers.
  for (int i = 0; i < r.n; ++i) (*inlier)[i] = InFront(r.sq[i]) && std::sqrt(r.sq[i]) <= s.threshold;
  return s.threshold;
}

}  // namespace noisevo
