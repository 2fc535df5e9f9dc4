// The noise models of hypothesise-and-test, as scorers: residuals in, a Support out, and IsLeftBetter to
// compare two.
//
// A scorer sees only the buffer of residuals of one hypothesis (squared norms, and the components where the
// model needs a covariance), never the geometry, so adding a noise model touches no loop (COLMAP's support
// measurers). The one exception is a speed-up with the same result: RANSAC and MSAC can also compute the
// residuals themselves (ScoreMotion) and stop once a hypothesis cannot beat the best. Each keeps its own
// scratch buffers, sized once, so scoring allocates nothing. Equations are the paper's (eq. labels in
// ../shared/paper/noise-models-stereo-vo.tex). Weights, when on, are the mean-normalised LIBVISO2 weights
// (eq. viso_weight) multiplying each row's cost; classification into inliers never uses them.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/robust/noise_model.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/report.h"

namespace noisevo {

struct ResidualView {
  const double* sq = nullptr;  // squared norms |e_i|^2
  const double* eu = nullptr;  // components, when the scorer asks for them
  const double* er = nullptr;
  const double* ev = nullptr;
  const double* w = nullptr;  // per-row cost weights, or null
  int n = 0;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

// What RANSAC and MSAC share: a threshold T on |e| (d = 3), inliers |e| < T, the same Support. Not virtual:
// the loop is a template over the scorer.
class ThresholdScorer {
 public:
  static constexpr bool kNeedsComponents = false;
  struct Support {
    double cost = kInf;
    int num_inliers = 0;
  };
  explicit ThresholdScorer(double threshold_px) : t2_(threshold_px * threshold_px), t_(threshold_px) {}
  static bool IsLeftBetter(const Support& a, const Support& b) { return a.cost < b.cost; }
  void OnNewBest(const Support&) {}
  double InlierRatio(const Support& s, int n) const { return static_cast<double>(s.num_inliers) / n; }
  // Inliers and the threshold of the final classification.
  double Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const;
  void Describe(const Support& s, InitReport* report) const { report->score = s.cost; }
  double threshold_sq() const { return t2_; }

 protected:
  double t2_, t_;
};

// RANSAC (eq. ransac_rho): rho = 0 if |e|^2 < T^2 else 1; the cost is the (weighted) number of outliers.
class RansacScorer : public ThresholdScorer {
 public:
  using ThresholdScorer::ThresholdScorer;
  Support Score(const ResidualView& r);
  // The residuals of a hypothesis into sq[0..n) and its Support in one pass; false, with sq and *support
  // partly filled, once its partial cost reaches best.cost: it cannot be better (threshold_sums.h). A
  // complete Support has the same bits as Score on the same rows.
  bool ScoreMotion(const PreparedMatches& m, const Rigid3& curr_from_prev, const Support& best, double* sq,
                   Support* support) const;
  FittedNoiseModel Fitted(const Support&, double) const { return TopHat{t_}; }
};

// MSAC (eq. msac_rho): rho = |e|^2 if |e|^2 < T^2 else T^2 (truncated quadratic).
class MsacScorer : public ThresholdScorer {
 public:
  using ThresholdScorer::ThresholdScorer;
  Support Score(const ResidualView& r);
  // As RansacScorer::ScoreMotion.
  bool ScoreMotion(const PreparedMatches& m, const Rigid3& curr_from_prev, const Support& best, double* sq,
                   Support* support) const;
  FittedNoiseModel Fitted(const Support&, double) const { return TruncatedQuadratic{t_}; }
};

// MLESAC (eq. mlesac): rho = -log[gamma N(e; 0, Sigma) + (1 - gamma) / nu], Gaussian normalisation kept, nu =
// W H D the volume of (uL, v, disparity) space. gamma is found per hypothesis by EM from 0.5 (Torr &
// Zisserman 2000): z_i = gamma p_i / (gamma p_i + (1 - gamma)/nu), gamma <- mean z_i, until |change| < 1e-4
// or `em_iterations`. Inliers: posterior z_i > 1/2.
class MlesacScorer {
 public:
  static constexpr bool kNeedsComponents = true;
  struct Support {
    double cost = kInf;  // negative log-likelihood
    double gamma = 0.5;
    int num_inliers = 0;
  };
  MlesacScorer(const Eigen::Matrix3d& sigma, double volume_nu, int em_iterations, int n);
  Support Score(const ResidualView& r);
  static bool IsLeftBetter(const Support& a, const Support& b) { return a.cost < b.cost; }
  void OnNewBest(const Support&) {}
  double InlierRatio(const Support& s, int) const { return s.gamma; }
  double Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const;
  void Describe(const Support& s, InitReport* report) const;
  FittedNoiseModel Fitted(const Support& s, double) const { return GaussianUniform{sigma_, s.gamma, nu_}; }

 private:
  // ratio_i = p_in(e_i) / p_out, from the Mahalanobis distances.
  void Ratios(const ResidualView& r, double* ratio) const;
  Eigen::Matrix3d sigma_inv_;
  Eigen::Matrix3d sigma_;
  double log_ratio_offset_;  // log nu - log((2 pi)^(3/2) |Sigma|^(1/2))
  double log_nu_;
  double nu_;  // the outlier volume itself, as the fitted model reports it
  int em_iterations_;
  std::vector<double> ratio_;
};

// AMLESAC (Konouchine et al. 2005): MLESAC whose inlier covariance Sigma is also estimated by EM, per
// hypothesis, from (gamma, Sigma) = (0.5, Sigma_0): E-step z_i as MLESAC; M-step gamma = mean z, Sigma = sum
// z e e^T / sum z, with its eigenvalues floored at min_sigma_px^2 (a sample's own points fit it exactly and
// would otherwise collapse Sigma). Every hypothesis runs the full EM (`em_iterations`, default 10): the most
// accurate and the most expensive choice (docs/performance.md has its cost).
class AmlesacScorer {
 public:
  static constexpr bool kNeedsComponents = true;
  struct Support {
    double cost = kInf;
    double gamma = 0.5;
    Eigen::Matrix3d sigma = Eigen::Matrix3d::Identity();
    int num_inliers = 0;
    // Rows with posterior > 1/2 under the starting sigma0 and gamma = 1/2 (the EM's first E-step): the support
    // at the nominal noise, which the hypothesis cannot inflate.
    int nominal_inliers = 0;
  };
  AmlesacScorer(const Eigen::Matrix3d& sigma0, double volume_nu, int em_iterations, double min_sigma_px,
                int n);
  Support Score(const ResidualView& r);
  static bool IsLeftBetter(const Support& a, const Support& b) { return a.cost < b.cost; }
  void OnNewBest(const Support&) {}
  // The adaptive stopping rule's w: gamma, but never more than the nominal support. A wrong hypothesis (one on
  // a moving cluster) can fit itself a sigma large enough to call most rows inliers (gamma 0.82 with
  // sigma^2 = 670 px^2 on kitti_calibrated), and gamma^4 then stopped the loop after 12 samples.
  double InlierRatio(const Support& s, int n) const {
    return std::min(s.gamma, static_cast<double>(s.nominal_inliers) / n);
  }
  double Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const;
  void Describe(const Support& s, InitReport* report) const;
  FittedNoiseModel Fitted(const Support& s, double) const { return GaussianUniform{s.sigma, s.gamma, nu_}; }

 private:
  Eigen::Matrix3d sigma0_;
  double log_nu_;
  double nu_;  // the outlier volume itself, as the fitted model reports it
  int em_iterations_;
  double min_var_;
  std::vector<double> ratio_;
};

// AC-RANSAC (eqs. ac_ransac_cost, ac_ransac; Moisan & Stival 2004, Moulon et al. 2012): for the residual
// radii sorted e_(1) <= ... <= e_(N),
//   log10 NFA(q) = log10(N - Ns) + log10 C(N, q) + log10 C(q, Ns) + (q - Ns) (log10 alpha0 + d log10(e_(q) +
//   eps)),
// d = 3, alpha0 = 4 pi / (3 W H D), eps = DBL_EPSILON, q = Ns+1 .. N; a hypothesis's NFA is its minimum over
// q and the q reaching it gives the adaptive threshold e_(q). A model is meaningful when log10 NFA <
// log10(epsilon) = 0. As in OpenMVG's acransac_nfa_internal: log-combinatorial tables built once, the
// sample's own points counted in the sort, one model per sample (the fourth point picks one P3P solution).
// One addition: radii below kResolutionPx = 1e-6 px count as 1e-6 px. On exact data the inliers' residuals
// are solver round-off spread over 1e-13..1e-8 px, and since NFA(q) charges every one of the q rows the
// largest radius e_(q), the minimum would cut off the exact inliers with the largest round-off; no real
// feature noise is anywhere near 1e-6 px, so real data is unaffected. Speed, with the same result as the full
// computation: a hypothesis can beat the best NFA so far at q only if e_(q)^2 < bound(q), a table rebuilt
// when the best improves; so only residuals below max_q bound(q) can matter (their ranks are unchanged by
// dropping the larger ones), only those are sorted (two 11-bit radix passes on their float bits and an
// insertion pass: exact order, linear time), the test is comparisons, and logarithms are taken only for a
// hypothesis that will become the new best.
class AcRansacScorer {
 public:
  static constexpr bool kNeedsComponents = false;
  static constexpr double kResolutionPx = 1e-6;
  struct Support {
    double log10_nfa = kInf;
    double threshold = kInf;  // e_(q*)
    int num_inliers = 0;      // q*
  };
  AcRansacScorer(int n, int sample_size, double alpha0, double max_threshold_px);
  Support Score(const ResidualView& r);
  static bool IsLeftBetter(const Support& a, const Support& b) { return a.log10_nfa < b.log10_nfa; }
  void OnNewBest(const Support& s);
  double InlierRatio(const Support& s, int n) const { return static_cast<double>(s.num_inliers) / n; }
  double Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const;
  void Describe(const Support& s, InitReport* report) const {
    report->score = s.log10_nfa;
    report->log10_nfa = s.log10_nfa;
  }
  // `threshold`: the one Classify found, the radius of the minimal NFA.
  FittedNoiseModel Fitted(const Support& s, double threshold) const {
    return AContrario{threshold, s.log10_nfa};
  }
  // log10 NFA(q) for one sorted radius e_(q); exposed for tests.
  double Log10Nfa(int q, double radius) const;
  // The full minimum over q of sorted radii (no pruning); exposed for tests.
  Support Evaluate(const double* sorted_radii, int count) const;

 private:
  void RebuildBounds(double best_log10_nfa);
  void SortedSquares(const ResidualView& r);

  int n_, ns_;
  double log_alpha0_, loge0_, max_sq_;
  std::vector<double> logc_n_, logc_k_;  // log10 C(n, q), log10 C(q, ns)
  std::vector<double> bound_sq_;         // a hypothesis can beat the best at q only if e_(q)^2 < bound_sq_[q]
  double max_bound_sq_ = kInf;           // max over q of bound_sq_
  std::vector<std::uint64_t> keys_, tmp_;
  std::vector<double> sorted_sq_;
  int sorted_count_ = 0;
};

}  // namespace noisevo
