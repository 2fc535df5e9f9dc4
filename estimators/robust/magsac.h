// MAGSAC++ (Barath, Noskova, Ivashechkin & Matas, "MAGSAC++, a fast, reliable and accurate robust
// estimator", CVPR 2020): threshold-free scoring by marginalising the inlier noise scale sigma over
// [0, sigma_max], then an IRLS polish with the same marginal weights.
//
// Model (d = k = 3, our residual (uL, uR, v)): given sigma, an inlier's |e| follows sigma times a chi
// distribution with k degrees of freedom, truncated at its 99% quantile kq sigma (kq^2 = chi2_3(0.99) = 11.34);
// sigma ~ U(0, sigma_max). The IRLS weight is the marginal density of |e| (the paper's eq. 6),
//   w(r) = C(k) 2^((k-1)/2) / sigma_max * [Gamma((k-1)/2, r^2 / (2 sigma_max^2)) - Gamma((k-1)/2, kq^2/2)],
// for r < kq sigma_max and 0 beyond, C(k) = 1 / (2^(k/2) Gamma(k/2)); the loss is its integral rho(r) =
// int_0^r x w(x) dx (eq. 7), constant beyond the cut. For k = 3 both close: Gamma(1, x) = exp(-x) and
// gamma(2, x) = 1 - exp(-x)(1 + x). Here rho is taken as a function of s = |e|^2 and scaled so that
// rho'(0) = 1, as every other loss of the project (estimators/refine/losses.h), with x = s / (2 sigma_max^2),
// G0 = exp(-kq^2 / 2):
//   rho(s)  = 4 / (1 - G0) * [sigma_max^2 / 2 * (1 - exp(-x)(1 + x)) + s / 4 * (exp(-x) - G0)],  s < kq^2 sigma_max^2
//   rho'(s) = (exp(-x) - G0) / (1 - G0)                     (the IRLS weight, 1 at 0 and 0 at the cut)
// The score of a hypothesis is sum_i rho(s_i) (lower is better). Its fitted noise model is the loss itself
// (MagsacPlusPlus{sigma_max}), which refinement minimises on every row, as MSAC's truncated quadratic.
#pragma once

#include <cmath>
#include <vector>

#include "estimators/geometry/rigid3.h"
#include "estimators/robust/noise_model.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/report.h"
#include "estimators/robust/scorers.h"

namespace noisevo {

// The marginal loss of MAGSAC++ for d = 3 residuals, in s = |e|^2.
struct MagsacLoss {
  double sigma2 = 0;   // sigma_max^2
  double g0 = 0;       // exp(-kq^2 / 2)
  double s_cut = 0;    // (kq sigma_max)^2
  double outlier = 0;  // rho(s) for s >= s_cut
  double scale = 0;    // 4 / (1 - g0)

  static MagsacLoss For(double sigma_max_px);
  // kq = sqrt(chi2_3(0.99)), from Boost.Math's chi-squared quantile.
  static double SigmaQuantile();
  double Rho(double s) const {
    if (!(s < s_cut)) return outlier;  // NaN and behind-camera rows are outliers
    const double x = s / (2.0 * sigma2), ex = std::exp(-x);
    return scale * (0.5 * sigma2 * (1.0 - ex * (1.0 + x)) + 0.25 * s * (ex - g0));
  }
  // rho(s), rho'(s), rho''(s).
  void Evaluate(double s, double rho[3]) const {
    if (!(s < s_cut)) {
      rho[0] = outlier, rho[1] = 0.0, rho[2] = 0.0;
      return;
    }
    const double x = s / (2.0 * sigma2), ex = std::exp(-x);
    rho[0] = scale * (0.5 * sigma2 * (1.0 - ex * (1.0 + x)) + 0.25 * s * (ex - g0));
    rho[1] = 0.25 * scale * (ex - g0);
    rho[2] = -0.25 * scale * ex / (2.0 * sigma2);
  }
  double Weight(double s) const { return s < s_cut ? 0.25 * scale * (std::exp(-s / (2.0 * sigma2)) - g0) : 0.0; }
};

class MagsacPlusPlusScorer {
 public:
  static constexpr bool kNeedsComponents = false;
  struct Support {
    double cost = kInf;  // sum rho(s_i), weighted by the LIBVISO2 weights when on
    int num_inliers = 0;  // rows below the cut kq sigma_max
  };
  explicit MagsacPlusPlusScorer(double sigma_max_px);
  // sum rho(s_i), rho read from a table of kTableSize intervals over [0, s_cut) with linear interpolation
  // (relative error below 1e-5, enough to rank hypotheses; classification, the polish and refinement use
  // the closed form). Stops adding once the sum passes the best so far (rho >= 0): such a hypothesis cannot
  // win.
  Support Score(const ResidualView& r);
  static constexpr int kTableSize = 2048;
  static bool IsLeftBetter(const Support& a, const Support& b) { return a.cost < b.cost; }
  void OnNewBest(const Support& s) { best_cost_ = s.cost; }
  double InlierRatio(const Support& s, int n) const { return static_cast<double>(s.num_inliers) / n; }
  // Inliers: the rows with a positive weight (|e| < kq sigma_max); returns that cut.
  double Classify(const ResidualView& r, const Support& s, std::vector<char>* inlier) const;
  void Describe(const Support& s, InitReport* report) const { report->score = s.cost; }
  FittedNoiseModel Fitted(const Support&, double) const { return MagsacPlusPlus{sigma_max_}; }
  const MagsacLoss& loss() const { return loss_; }

 private:
  MagsacLoss loss_;
  double sigma_max_;
  double best_cost_ = kInf;
  double to_index_;            // kTableSize / s_cut
  std::vector<double> table_;  // rho at s = j s_cut / kTableSize, j = 0 .. kTableSize
};

// MAGSAC++'s final IRLS polish ("sigma-consensus++"): up to `iterations` rounds of weights w_i = rho'(s_i)
// (times the row's LIBVISO2 weight when on) and a weighted least-squares fit, each kept only if it lowers
// the MAGSAC++ score. `score` is that of `best`; both are updated.
void PolishMagsac(const PreparedMatches& m, MagsacPlusPlusScorer& scorer, int iterations, Rigid3* best,
                  MagsacPlusPlusScorer::Support* score);

}  // namespace noisevo
