// The sums behind MSAC's and RANSAC's scores, over a range of rows at a time, so that the scorers' own pass
// over a residual buffer (scorers.cc) and the residual kernel that scores while it computes (residuals.cc)
// add the same terms in the same order and give the same bits.
//
// Every term is in [0, T^2] (MSAC) or {0, w_i} (RANSAC): non-negative and finite, also for NaN or
// behind-the-camera rows (`sq < t2` is false). A partial sum therefore never exceeds the full one, in
// floating point too (adding a non-negative number never lowers a sum), and a hypothesis whose partial cost
// has reached the best cost cannot be better: the loop may stop scoring it (hypothesise_and_test.h).
#pragma once

#include <algorithm>

namespace noisevo {

// Both sums have one interface: Add(sq, w, i0, i1, t2) for rows [i0, i1) in ascending order (w null when
// unweighted), Cost() and Inliers() so far. `n` is the number of rows of the whole pass.

// sum_i w_i min(sq_i, t2) (eq. msac_rho) and #{sq_i < t2}, in four partial sums: row i in sum i mod 4
// (floating-point addition is not associative, so the compiler will not split one chain itself). Unweighted
// rows past the last multiple of four (n4) go to sum 0. Each range starts at a multiple of four.
struct TruncatedLanes {
  explicit TruncatedLanes(int n) : n4(n & ~3) {}
  int n4;
  double c[4] = {0, 0, 0, 0};
  int count[4] = {0, 0, 0, 0};

  void Add(const double* __restrict sq, const double* __restrict w, int i0, int i1, double t2) {
    if (w) {
      for (int i = i0; i < i1; ++i) c[i & 3] += w[i] * (sq[i] < t2 ? sq[i] : t2);
      for (int i = i0; i < i1; ++i) count[0] += sq[i] < t2;
      return;
    }
    const int end4 = std::min(i1, n4);
    for (int i = i0; i < end4; i += 4)
      for (int k = 0; k < 4; ++k) {
        c[k] += sq[i + k] < t2 ? sq[i + k] : t2;
        count[k] += sq[i + k] < t2;
      }
    for (int i = std::max(i0, n4); i < i1; ++i) c[0] += sq[i] < t2 ? sq[i] : t2, count[0] += sq[i] < t2;
  }
  double Cost() const { return (c[0] + c[1]) + (c[2] + c[3]); }
  int Inliers() const { return (count[0] + count[1]) + (count[2] + count[3]); }
};

// RANSAC (eq. ransac_rho): the inliers #{sq_i < t2} and, weighted, the outliers' weight sum_i [sq_i >= t2]
// w_i in one chain (unweighted, the cost is the outlier count itself).
struct OutlierCount {
  explicit OutlierCount(int) {}
  int inliers = 0, rows = 0;
  bool weighted = false;
  double weight = 0;

  void Add(const double* __restrict sq, const double* __restrict w, int i0, int i1, double t2) {
    for (int i = i0; i < i1; ++i) inliers += sq[i] < t2;
    if (w) {
      weighted = true;
      for (int i = i0; i < i1; ++i) weight += sq[i] < t2 ? 0.0 : w[i];
    }
    rows += i1 - i0;
  }
  double Cost() const { return weighted ? weight : static_cast<double>(rows - inliers); }
  int Inliers() const { return inliers; }
};

}  // namespace noisevo
