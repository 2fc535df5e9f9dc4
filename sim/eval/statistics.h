// The summary numbers of a sample, one implementation each, for the sweeps' summary.csv, `vo`'s errors against a
// ground truth, the twin, the image statistics and the noise fit (and Python's noisevo.describe):
//   SortedQuantile  a quantile of sorted values (numpy's linear);
//   Median      the middle value; an even count's is the mean of the two middle ones (numpy's np.median); NaN
//               when empty or when a value is NaN;
//   Describe    n, mean, median, RMSE, sd and the 95% CI half-width of the mean by Student's t: the convention
//               for a mean over Monte-Carlo trials (docs/evaluation.md#medians-and-confidence-intervals). Over the pairs of a
//               real sequence the convention is the paired bootstrap (tools/real_study.py), because a pair's
//               errors are not independent draws of one distribution.
#pragma once

#include <vector>

namespace noisevo::eval {

double Median(std::vector<double> v);

// The q-quantile (0 <= q <= 1) of values sorted ascending, linear between order statistics (numpy's default);
// 0 when empty. The noise fit's quantiles and the bootstraps' percentile CIs.
double SortedQuantile(const std::vector<double>& sorted, double q);

// Two-sided 95% Student-t quantile t_{0.975, dof}, from Boost.Math (no approximation); NaN for dof <= 0.
double T975(int dof);

struct SampleStats {
  int n = 0;
  double mean = 0, median = 0, rmse = 0;  // 0 for an empty sample (n says so)
  double sd = 0;  // NaN for n < 2
  double ci = 0;  // half-width of the mean's 95% CI, T975(n - 1) sd / sqrt(n); NaN for n < 2
};
SampleStats Describe(std::vector<double> v);

}  // namespace noisevo::eval
