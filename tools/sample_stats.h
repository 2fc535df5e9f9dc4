// Mean, median, RMSE, standard deviation and the 95% CI half-width of a sample: what the sweep's summary.csv and
// `vo`'s errors against a ground truth report.
#pragma once

#include <vector>

namespace noisevo::cli {

// Two-sided 95% Student-t quantile t_{0.975, dof}, from Boost.Math (no approximation); NaN for dof <= 0.
double T975(int dof);

struct SampleStats {
  int n = 0;
  double mean = 0, median = 0, rmse = 0;
  double sd = 0;  // NaN for n < 2
  double ci = 0;  // half-width of the mean's 95% CI, T975(n - 1) sd / sqrt(n); NaN for n < 2
};
SampleStats Describe(std::vector<double> v);

}  // namespace noisevo::cli
