#include "estimators/solvers/polynomial.h"

#include <algorithm>
#include <cmath>

namespace noisevo {
namespace {

// Newton steps on p(x) = sum c[i] x^(n-i); stops when the step no longer shrinks the residual.
void Polish(const double* c, int n, double* x) {
  for (int it = 0; it < 4; ++it) {
    double p = c[0], dp = 0.0;
    for (int i = 1; i <= n; ++i) {
      dp = dp * *x + p;
      p = p * *x + c[i];
    }
    if (dp == 0.0 || !std::isfinite(p)) return;
    const double step = p / dp;
    const double next = *x - step;
    if (!std::isfinite(next)) return;
    *x = next;
    if (std::abs(step) <= 1e-15 * std::abs(*x)) return;
  }
}

}  // namespace

int SolveQuadratic(double a, double b, double c, double roots[2]) {
  if (a == 0.0) {
    if (b == 0.0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return 0;
  // q = -(b + sign(b) sqrt(disc)) / 2 avoids subtracting nearly equal numbers.
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q == 0.0) {  // b = 0 and c = 0
    roots[0] = roots[1] = 0.0;
    return 2;
  }
  roots[0] = q / a;
  roots[1] = c / q;
  return 2;
}

int SolveCubic(double a, double b, double c, double d, double roots[3]) {
  if (a == 0.0) return SolveQuadratic(b, c, d, roots);
  const double coeffs[4] = {a, b, c, d};
  b /= a;
  c /= a;
  d /= a;
  // Depressed cubic t^3 + p t + q = 0 with x = t - b/3.
  const double b3 = b / 3.0;
  const double p = c - b * b3;
  const double q = 2.0 * b3 * b3 * b3 - b3 * c + d;
  int n;
  if (p == 0.0) {
    roots[0] = std::cbrt(-q) - b3;
    n = 1;
  } else {
    const double disc = q * q / 4.0 + p * p * p / 27.0;
    if (disc > 0.0) {
      const double s = std::sqrt(disc);
      roots[0] = std::cbrt(-q / 2.0 + s) + std::cbrt(-q / 2.0 - s) - b3;
      n = 1;
    } else {
      // Three real roots: the trigonometric form.
      const double m = 2.0 * std::sqrt(-p / 3.0);
      const double arg = std::clamp(3.0 * q / (p * m), -1.0, 1.0);
      const double theta = std::acos(arg) / 3.0;
      for (int k = 0; k < 3; ++k) roots[k] = m * std::cos(theta - 2.0 * M_PI * k / 3.0) - b3;
      n = 3;
    }
  }
  for (int i = 0; i < n; ++i) Polish(coeffs, 3, &roots[i]);
  return n;
}

int SolveQuartic(double a, double b, double c, double d, double e, double roots[4]) {
  if (a == 0.0) return SolveCubic(b, c, d, e, roots);
  const double coeffs[5] = {a, b, c, d, e};
  b /= a;
  c /= a;
  d /= a;
  e /= a;
  // Depressed quartic y^4 + p y^2 + q y + r = 0 with x = y - b/4.
  const double b4 = b / 4.0;
  const double bb = b * b;
  const double p = c - 3.0 * bb / 8.0;
  const double q = d - b * c / 2.0 + bb * b / 8.0;
  const double r = e - b * d / 4.0 + bb * c / 16.0 - 3.0 * bb * bb / 256.0;
  int n = 0;
  if (std::abs(q) < 1e-14 * (1.0 + std::abs(p) + std::abs(r))) {
    // Biquadratic: z = y^2.
    double z[2];
    const int nz = SolveQuadratic(1.0, p, r, z);
    for (int i = 0; i < nz; ++i) {
      if (z[i] < 0.0) continue;
      const double s = std::sqrt(z[i]);
      roots[n++] = s - b4;
      roots[n++] = -s - b4;
    }
  } else {
    // Ferrari: y^4 + p y^2 + q y + r = (y^2 + m)^2 - (2m - p) (y - q / (2 (2m - p)))^2 for a root m of the
    // resolvent 8 m^3 - 4 p m^2 - 8 r m + (4 p r - q^2) = 0 with 2m - p > 0 (one always exists when q != 0).
    double m_roots[3];
    const int nm = SolveCubic(8.0, -4.0 * p, -8.0 * r, 4.0 * p * r - q * q, m_roots);
    double m = m_roots[0];
    for (int i = 1; i < nm; ++i)
      if (m_roots[i] > m) m = m_roots[i];
    const double w2 = 2.0 * m - p;
    if (w2 <= 0.0) return 0;
    const double w = std::sqrt(w2);
    // (y^2 + m)^2 = (w y - q/(2w))^2  =>  y^2 -+ w y + m +- q/(2w) = 0
    double y[2];
    int ny = SolveQuadratic(1.0, -w, m + q / (2.0 * w), y);
    for (int i = 0; i < ny; ++i) roots[n++] = y[i] - b4;
    ny = SolveQuadratic(1.0, w, m - q / (2.0 * w), y);
    for (int i = 0; i < ny; ++i) roots[n++] = y[i] - b4;
  }
  for (int i = 0; i < n; ++i) Polish(coeffs, 4, &roots[i]);
  return n;
}

}  // namespace noisevo
