#include "sim/eval/noise_fit.h"

#include "sim/eval/statistics.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace noisevo::eval {
namespace {

// P(|d| < x) under one family with parameters p = (s, f, k) (f, k: mixture only).
double CoreCdf(sim::NoiseDistribution family, const double* p, double x) {
  const double s = p[0];
  switch (family) {
    case sim::NoiseDistribution::kGaussian:
      return std::erf(x / (2.0 * s));  // d ~ N(0, 2 s^2)
    case sim::NoiseDistribution::kLaplace: {
      const double b = s / std::sqrt(2.0), c = x / b;
      return 1.0 - 0.5 * (2.0 + c) * std::exp(-c);  // P(|d| > c b) = (2 + c) e^-c / 2
    }
    case sim::NoiseDistribution::kGaussianMixture:
      return (1.0 - p[1]) * std::erf(x / (2.0 * s)) + p[1] * std::erf(x / (2.0 * p[2] * s));
    case sim::NoiseDistribution::kStudentT:
      break;
  }
  return 0.0;
}

// The q-quantile of |d| given |d| < cut (bisection: the CDF is increasing).
double CoreQuantile(sim::NoiseDistribution family, const double* p, double cut, double q) {
  const double target = q * CoreCdf(family, p, cut);
  double lo = 0.0, hi = cut;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (CoreCdf(family, p, mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The model's robust sigma, q95 and q99 of the core against the measured ones, as log ratios. Parameters:
// x[0] = log s, and for the mixture x[1] = logit f, x[2] = log(k - 1).
template <int kParameters>
struct QuantileMismatch {
  sim::NoiseDistribution family;
  double cut;
  double measured[3];

  static void Parameters(const double* x, double* p) {
    p[0] = std::exp(x[0]);
    p[1] = 0.0, p[2] = 1.0;
    if constexpr (kParameters == 3) p[1] = 1.0 / (1.0 + std::exp(-x[1])), p[2] = 1.0 + std::exp(x[2]);
  }
  void Model(const double* x, double* out) const {
    double p[3];
    Parameters(x, p);
    out[0] = 1.4826 * CoreQuantile(family, p, cut, 0.5);
    out[1] = CoreQuantile(family, p, cut, 0.95);
    out[2] = CoreQuantile(family, p, cut, 0.99);
  }
  bool operator()(const double* x, double* residual) const {
    double model[3];
    Model(x, model);
    for (int i = 0; i < 3; ++i) residual[i] = std::log(std::max(model[i], 1e-12) / measured[i]);
    return true;
  }
};

template <int kParameters>
NoiseFit Fit(sim::NoiseDistribution family, const DifferenceStatistics& m, double cut, std::vector<double> x) {
  using Mismatch = QuantileMismatch<kParameters>;
  auto* functor = new Mismatch{family, cut, {m.robust_sigma, m.q95, m.q99}};
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::NumericDiffCostFunction<Mismatch, ceres::CENTRAL, 3, kParameters>(functor),
                           nullptr, x.data());
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  options.logging_type = ceres::SILENT;  // the command prints one line; Ceres' log never reaches the terminal
  options.minimizer_progress_to_stdout = false;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  double p[3], model[3];
  Mismatch::Parameters(x.data(), p);
  functor->Model(x.data(), model);
  NoiseFit fit;
  fit.distribution = family;
  fit.sigma_px = p[0];
  if (family == sim::NoiseDistribution::kGaussianMixture) fit.mixture_fraction = p[1], fit.mixture_factor = p[2];
  fit.cut_px = cut;
  fit.mass_beyond_cut = 1.0 - CoreCdf(family, p, cut);
  fit.core = m.core;
  fit.parameters = kParameters;
  fit.model_robust_sigma = model[0], fit.model_q95 = model[1], fit.model_q99 = model[2];
  fit.misfit = 0;
  const double measured[3] = {m.robust_sigma, m.q95, m.q99};
  for (int i = 0; i < 3; ++i) fit.misfit = std::max(fit.misfit, std::abs(model[i] / measured[i] - 1.0));
  fit.converged = summary.IsSolutionUsable() && std::isfinite(fit.misfit);
  return fit;
}

double Logit(double p) { return std::log(p / (1.0 - p)); }

}  // namespace

DifferenceStatistics MeasureDifferences(const std::vector<double>& d, double cut_px) {
  DifferenceStatistics s;
  s.n = static_cast<int>(d.size());
  if (d.empty()) return s;
  // The median of the plausible matches first (a gross error must not move the centre), then the core about it.
  std::vector<double> plausible;
  for (double x : d)
    if (std::abs(x) < cut_px) plausible.push_back(x);
  s.median = plausible.empty() ? 0.0 : Median(plausible);  // 0: no centre to measure about (core 0)
  std::vector<double> dev;
  for (double x : d)
    if (std::abs(x - s.median) < cut_px) dev.push_back(std::abs(x - s.median));
  s.core = static_cast<int>(dev.size());
  s.gross_rate = 1.0 - static_cast<double>(dev.size()) / static_cast<double>(d.size());
  std::sort(dev.begin(), dev.end());
  s.robust_sigma = 1.4826 * SortedQuantile(dev, 0.5);
  s.q95 = SortedQuantile(dev, 0.95);
  s.q99 = SortedQuantile(dev, 0.99);
  return s;
}

DifferenceStatistics BootstrapStandardErrors(const std::vector<double>& d, double cut_px, int resamples,
                                             unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, d.empty() ? 0 : d.size() - 1);
  std::vector<DifferenceStatistics> all;
  std::vector<double> r(d.size());
  for (int b = 0; b < resamples && !d.empty(); ++b) {
    for (double& x : r) x = d[pick(rng)];
    all.push_back(MeasureDifferences(r, cut_px));
  }
  auto sd = [&](double DifferenceStatistics::*field) {
    double m = 0, m2 = 0;
    for (const auto& s : all) m += s.*field;
    m /= std::max<size_t>(1, all.size());
    for (const auto& s : all) m2 += (s.*field - m) * (s.*field - m);
    return all.size() > 1 ? std::sqrt(m2 / static_cast<double>(all.size() - 1)) : 0.0;
  };
  DifferenceStatistics e;
  e.n = static_cast<int>(d.size());
  e.median = sd(&DifferenceStatistics::median);
  e.robust_sigma = sd(&DifferenceStatistics::robust_sigma);
  e.q95 = sd(&DifferenceStatistics::q95);
  e.q99 = sd(&DifferenceStatistics::q99);
  e.gross_rate = sd(&DifferenceStatistics::gross_rate);
  return e;
}

RowOffset FitRowOffset(const std::vector<double>& d, const std::vector<double>& u, double u0, double cut_px) {
  RowOffset r;
  r.u0 = u0;
  if (d.size() != u.size()) throw std::invalid_argument("FitRowOffset: d and u differ in length");
  // Least absolute deviations by iteratively reweighted least squares (weights 1 / max(|residual|, 0.01 px)).
  std::vector<size_t> used;
  for (size_t i = 0; i < d.size(); ++i)
    if (std::abs(d[i]) < cut_px && std::isfinite(u[i])) used.push_back(i);
  r.used = static_cast<int>(used.size());
  if (used.size() < 3) return r;
  double a = 0, b = 0;
  for (int iter = 0; iter < 50; ++iter) {
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i : used) {
      const double x = u[i] - u0, res = d[i] - (a + b * x);
      const double w = 1.0 / std::max(std::abs(res), 0.01);
      sw += w, sx += w * x, sy += w * d[i], sxx += w * x * x, sxy += w * x * d[i];
    }
    const double det = sw * sxx - sx * sx;
    if (!(std::abs(det) > 0)) break;
    const double na = (sxx * sy - sx * sxy) / det, nb = (sw * sxy - sx * sy) / det;
    const bool done = std::abs(na - a) < 1e-7 && std::abs(nb - b) < 1e-10;
    a = na, b = nb;
    if (done) break;
  }
  r.intercept_px = a;
  r.slope = b;
  return r;
}

std::string NoiseFit::Name() const {
  char buf[96];
  switch (distribution) {
    case sim::NoiseDistribution::kGaussian:
      return "gaussian";
    case sim::NoiseDistribution::kLaplace:
      return "laplace";
    case sim::NoiseDistribution::kStudentT:
      return "student_t";
    case sim::NoiseDistribution::kGaussianMixture:
      std::snprintf(buf, sizeof buf, "gaussian_mixture(f=%.3g;k=%.3g)", mixture_fraction, mixture_factor);
      return buf;
  }
  return "?";
}

std::vector<NoiseFit> FitDifferenceNoise(const std::vector<double>& d, double cut_px, double tolerance) {
  if (!(cut_px > 0)) throw std::invalid_argument("fit-noise: the cut must be > 0");
  std::vector<double> finite;
  for (double v : d)
    if (std::isfinite(v)) finite.push_back(v);
  const DifferenceStatistics m = MeasureDifferences(finite, cut_px);
  // Centred on the median: the fit is of the spread; the offset is the row-offset fit's (or the median's).
  std::vector<double> x;
  for (double v : finite)
    if (std::abs(v - m.median) < cut_px) x.push_back(v - m.median);
  if (x.size() < 20) throw std::invalid_argument("fit-noise: fewer than 20 finite differences inside the cut");
  if (!(m.robust_sigma > 0)) throw std::invalid_argument("fit-noise: the differences have no spread");
  const double s0 = std::max(1e-3, m.robust_sigma / std::sqrt(2.0));
  // A family reproduces a statistic when it is within the relative tolerance or within 3 bootstrap standard
  // errors of the measured value (a small sample cannot tell closer).
  const DifferenceStatistics se = BootstrapStandardErrors(x, cut_px, 200, 7);
  auto within = [&](const NoiseFit& f) {
    const double model[3] = {f.model_robust_sigma, f.model_q95, f.model_q99};
    const double measured[3] = {m.robust_sigma, m.q95, m.q99}, error[3] = {se.robust_sigma, se.q95, se.q99};
    for (int i = 0; i < 3; ++i)
      if (std::abs(model[i] - measured[i]) > std::max(tolerance * measured[i], 3.0 * error[i])) return false;
    return true;
  };
  std::vector<NoiseFit> fits = {
      Fit<1>(sim::NoiseDistribution::kGaussian, m, cut_px, {std::log(s0)}),
      Fit<1>(sim::NoiseDistribution::kLaplace, m, cut_px, {std::log(s0)}),
      Fit<3>(sim::NoiseDistribution::kGaussianMixture, m, cut_px, {std::log(s0 * 0.8), Logit(0.1), std::log(4.0)}),
  };
  // The simplest family that reproduces the three statistics within `tolerance` comes first (the three
  // parameters of the mixture can match any three quantiles of a heavy tail); then by misfit.
  for (NoiseFit& f : fits) f.reproduces = f.converged && within(f);
  std::stable_sort(fits.begin(), fits.end(), [&](const NoiseFit& a, const NoiseFit& b) {
    if (a.converged != b.converged) return a.converged;
    const bool ga = a.reproduces, gb = b.reproduces;
    if (ga != gb) return ga;
    if (ga && a.parameters != b.parameters) return a.parameters < b.parameters;
    return a.misfit < b.misfit;
  });
  return fits;
}

}  // namespace noisevo::eval
