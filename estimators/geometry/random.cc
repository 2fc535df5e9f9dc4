#include "estimators/geometry/random.h"

#include <cmath>

namespace noisevo {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t HashKey(std::uint64_t seed, std::uint64_t frame, std::uint64_t trial, std::uint64_t purpose) {
  std::uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ frame);
  h = SplitMix64(h ^ (trial * 0x9E3779B97F4A7C15ull));
  return SplitMix64(h ^ (purpose << 56));
}

Rng::Rng(std::uint64_t seed) {
  std::uint64_t x = seed;
  for (auto& s : s_) {
    x = SplitMix64(x);
    s = x;
  }
}

Rng Rng::For(std::uint64_t seed, std::uint64_t frame, std::uint64_t trial, RngPurpose purpose) {
  return Rng(HashKey(seed, frame, trial, static_cast<std::uint64_t>(purpose)));
}

// GCC/Clang 128-bit integers (marked as an extension so -Wpedantic accepts them).
__extension__ typedef unsigned __int128 U128;

static inline std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

std::uint64_t Rng::NextU64() {
  const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

std::uint64_t Rng::UniformInt(std::uint64_t n) {
  // Lemire: multiply-shift with rejection of the biased low range.
  U128 m = static_cast<U128>(NextU64()) * n;
  std::uint64_t low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      m = static_cast<U128>(NextU64()) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * Uniform01() - 1.0;
    v = 2.0 * Uniform01() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double k = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * k;
  has_spare_ = true;
  return u * k;
}

double Rng::Gamma(double shape) {
  if (shape < 1.0) {
    // Boost to shape + 1 and scale back: Gamma(k) = Gamma(k + 1) * U^(1/k).
    const double u = Uniform01();
    return Gamma(shape + 1.0) * std::pow(u > 0 ? u : 0x1.0p-53, 1.0 / shape);
  }
  const double d = shape - 1.0 / 3.0;
  const double c = 1.0 / std::sqrt(9.0 * d);
  while (true) {
    double x, v;
    do {
      x = Normal();
      v = 1.0 + c * x;
    } while (v <= 0.0);
    v = v * v * v;
    const double u = Uniform01();
    if (u < 1.0 - 0.0331 * x * x * x * x) return d * v;
    if (u > 0 && std::log(u) < 0.5 * x * x + d * (1.0 - v + std::log(v))) return d * v;
  }
}

double Rng::Laplace(double b) {
  // Inverse CDF on a symmetric uniform: x = -b sign(w) log(1 - 2|w|), w in (-1/2, 1/2).
  double w;
  do {
    w = Uniform01() - 0.5;
  } while (w == -0.5);
  const double mag = -b * std::log(1.0 - 2.0 * std::abs(w));
  return w < 0 ? -mag : mag;
}

}  // namespace noisevo
