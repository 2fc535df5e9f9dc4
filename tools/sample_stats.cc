#include "tools/sample_stats.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

namespace noisevo::cli {

double T975(int dof) {
  if (dof <= 0) return NAN;
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), 0.975);
}

SampleStats Describe(std::vector<double> v) {
  SampleStats s;
  const int n = static_cast<int>(v.size());
  s.n = n;
  if (n == 0) return s;
  for (double x : v) s.mean += x / n, s.rmse += x * x / n;
  s.rmse = std::sqrt(s.rmse);
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  // One sample has no spread to measure: its sd and CI are undefined (NaN: "nan" in a CSV, null in JSON),
  // never 0, which would read as an exact, significant mean.
  s.sd = n > 1 ? std::sqrt(s.sd / (n - 1)) : NAN;
  s.ci = n > 1 ? T975(n - 1) * s.sd / std::sqrt(n) : NAN;
  std::sort(v.begin(), v.end());
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
}

}  // namespace noisevo::cli
