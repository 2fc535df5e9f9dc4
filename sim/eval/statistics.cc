#include "sim/eval/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

namespace noisevo::eval {

double Median(std::vector<double> v) {
  // NaN has no place in an order (nth_element's result would be unspecified): a sample holding one has no median,
  // as numpy's np.median says.
  if (v.empty() || std::any_of(v.begin(), v.end(), [](double x) { return std::isnan(x); }))
    return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double SortedQuantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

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
  s.median = Median(std::move(v));
  return s;
}

}  // namespace noisevo::eval
