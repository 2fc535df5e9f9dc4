// SPRT early rejection of bad hypotheses (Matas & Chum, "Randomized RANSAC with sequential probability ratio
// test", ICCV 2005; Chum & Matas, "Optimal randomized RANSAC", PAMI 2008). Before a hypothesis is scored on
// every row, its rows are checked one by one in a fixed random order; a row is consistent when |e| < T (T =
// InitOptions::threshold_px). With eps = P(consistent | good model) and delta = P(consistent | bad model),
// the likelihood ratio
//   lambda_j = prod_{i <= j} [consistent ? delta / eps : (1 - delta) / (1 - eps)]
// rejects the hypothesis as soon as lambda_j > A. The threshold A is the fixed point of
//   A = t_M C / m_S + 1 + log A,   C = (1 - delta) log((1 - delta) / (1 - eps)) + delta log(delta / eps)
// (the paper's eq. 9, t_M the cost of a hypothesis in row checks, m_S = 1 model per sample), checked after
// every block of 16 rows (a batched SPRT: the block's residuals vectorise). eps starts at
// 0.1 and becomes the best model's fraction of consistent rows; delta starts at 0.01 and becomes the mean
// fraction of consistent rows among the rejected hypotheses' checked rows. A good model is rejected with
// probability about 1/A, so adaptive termination uses P (1 - 1/A) for the all-inlier probability P.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "estimators/geometry/random.h"
#include "estimators/geometry/rigid3.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/residuals.h"

namespace noisevo {

class Sprt {
 public:
  // One hypothesis costs about as much as checking this many rows (measured: Gao P3P + 4th point 0.37 us,
  // one row's residual about 1.5 ns in the blocked loop below).
  static constexpr double kModelCostInRows = 150.0;
  // Rows are checked in blocks of this many (the ratio test is applied after each block): the block's
  // residuals vectorise, and a rejection costs at most kBlock - 1 extra checks.
  static constexpr int kBlock = 16;

  Sprt(const PreparedMatches& m, double threshold_px, std::uint64_t seed)
      : rig_(m.rig), t2_(threshold_px * threshold_px), n_(m.size()), order_(m.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    Rng rng = Rng::For(seed, 3, 0, RngPurpose::kSampler);
    for (int i = n_ - 1; i > 0; --i) std::swap(order_[i], order_[rng.UniformInt(static_cast<std::uint64_t>(i + 1))]);
    // The rows in that order, contiguous, so that a block is read straight through.
    for (auto* v : {&X_, &Y_, &Z_, &ul_, &ur_, &v_}) v->resize(n_);
    for (int j = 0; j < n_; ++j) {
      const int i = order_[j];
      X_[j] = m.X[i], Y_[j] = m.Y[i], Z_[j] = m.Z[i], ul_[j] = m.ul[i], ur_[j] = m.ur[i], v_[j] = m.v[i];
    }
    TakeWhitening(m);
    Update();
  }

  // The rows' whitening (robust/residual_noise.h) in the same order, again when the loop re-evaluates it.
  void TakeWhitening(const PreparedMatches& m) {
    whitened_ = m.whitened;
    if (!whitened_) return;
    for (auto* v : {&w00_, &w01_, &w02_, &w11_, &w12_, &w22_}) v->resize(n_);
    for (int j = 0; j < n_; ++j) {
      const int i = order_[j];
      w00_[j] = m.w00[i], w01_[j] = m.w01[i], w02_[j] = m.w02[i];
      w11_[j] = m.w11[i], w12_[j] = m.w12[i], w22_[j] = m.w22[i];
    }
  }

  // False when the hypothesis is rejected (then it need not be scored). Each checked row's squared residual
  // goes to sq[i], computed by the same RowResidual as ComputeSquaredResiduals, so
  // an accepted hypothesis, whose rows were all checked, needs no second residual pass.
  bool Accept(const Rigid3& X, double* sq) {
    const RowResidual row(X, rig_);
    double log_lambda = 0;
    int consistent = 0;
    double block[kBlock];
    for (int j0 = 0; j0 < n_; j0 += kBlock) {
      const int len = std::min(kBlock, n_ - j0);
      if (whitened_) {
        for (int k = 0; k < len; ++k) {
          const int j = j0 + k;
          double e0, e1, e2;
          block[k] = row.WhitenedSquared(X_[j], Y_[j], Z_[j], ul_[j], ur_[j], v_[j], w00_[j], w01_[j], w02_[j],
                                         w11_[j], w12_[j], w22_[j], &e0, &e1, &e2);
        }
      } else {
        for (int k = 0; k < len; ++k) {
          const int j = j0 + k;
          double e0, e1, e2;
          block[k] = row.Squared(X_[j], Y_[j], Z_[j], ul_[j], ur_[j], v_[j], &e0, &e1, &e2);
        }
      }
      int c = 0;
      for (int k = 0; k < len; ++k) {
        sq[order_[j0 + k]] = block[k];
        c += block[k] < t2_;
      }
      consistent += c;
      log_lambda += c * log_consistent_ + (len - c) * log_inconsistent_;
      if (log_lambda > log_a_) {
        ++rejections_;
        rejected_checked_ += j0 + len;
        rejected_consistent_ += consistent;
        if (rejections_ % 10 == 0) {  // delta from the rejected models, A with it
          delta_ = std::clamp(static_cast<double>(rejected_consistent_) / rejected_checked_, 1e-4, 0.5 * epsilon_);
          Update();
        }
        return false;
      }
    }
    return true;
  }

  // A new best model with this fraction of rows within T: the good-model rate.
  void OnNewBest(double consistent_fraction) {
    epsilon_ = std::clamp(consistent_fraction, 2.0 * delta_, 0.999);
    Update();
  }

  // The chance that a good model survives: 1 - 1/A.
  double GoodModelSurvival() const { return 1.0 - 1.0 / a_; }
  int rejections() const { return rejections_; }
  double threshold_sq() const { return t2_; }

 private:
  void Update() {
    const double c = (1 - delta_) * std::log((1 - delta_) / (1 - epsilon_)) + delta_ * std::log(delta_ / epsilon_);
    const double k = kModelCostInRows * c;  // m_S = 1
    a_ = k + 1;
    for (int i = 0; i < 20; ++i) a_ = k + 1 + std::log(a_);
    log_a_ = std::log(a_);
    log_consistent_ = std::log(delta_ / epsilon_);
    log_inconsistent_ = std::log((1 - delta_) / (1 - epsilon_));
  }

  StereoRig rig_;
  double t2_;
  int n_;
  std::vector<int> order_;
  std::vector<double> X_, Y_, Z_, ul_, ur_, v_;  // the rows in checking order
  bool whitened_ = false;
  std::vector<double> w00_, w01_, w02_, w11_, w12_, w22_;
  double epsilon_ = 0.1, delta_ = 0.01;
  double a_ = 1, log_a_ = 0, log_consistent_ = 0, log_inconsistent_ = 0;
  int rejections_ = 0;
  long rejected_checked_ = 0, rejected_consistent_ = 0;
};

}  // namespace noisevo
