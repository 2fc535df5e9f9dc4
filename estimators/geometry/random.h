// Deterministic random numbers with no global state.
//
// Every stream is made from a key (seed, frame, trial, purpose) by SplitMix64 hashing, so the numbers a pair
// or a trial sees do not depend on the order in which pairs, trials or threads run. The generator is
// xoshiro256**; the distributions are written here (not std::normal_distribution etc., whose output differs
// between standard libraries), so the same key gives the same numbers on every platform.
#pragma once

#include <cstdint>

namespace noisevo {

// Purposes keep the streams of one (seed, frame, trial) apart.
enum class RngPurpose : std::uint64_t {
  kTrajectory = 1,
  kScene = 2,
  kInlierNoise = 3,
  kOutliers = 4,
  kEpisode = 5,
  kSampler = 6,
  kTest = 7,
  kMatchDistance = 8,
  kTracks = 9,      // a frame's track births: lengths and points
  kTrackNoise = 10,  // one observation of one track
  kBootstrap = 11,   // resampling the pairs of a real sequence (eval::EstimateTruthError's CIs)
  kTruthError = 12,  // a ground-truth error drawn from its model (the twin's prediction against it)
};

class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  // The stream for one (seed, frame, trial, purpose).
  static Rng For(std::uint64_t seed, std::uint64_t frame, std::uint64_t trial, RngPurpose purpose);

  std::uint64_t NextU64();
  // Uniform in [0, 1) with 53 random bits.
  double Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  // Uniform integer in [0, n), n > 0, without modulo bias (Lemire's method).
  std::uint64_t UniformInt(std::uint64_t n);
  // Standard normal (Marsaglia's polar method; the spare value is kept).
  double Normal();
  // Gamma(shape k > 0, scale 1) by Marsaglia & Tsang; chi-square with nu dof = 2 Gamma(nu/2).
  double Gamma(double shape);
  double ChiSquare(double dof) { return 2.0 * Gamma(0.5 * dof); }
  // Laplace with scale b: density exp(-|x|/b) / (2b), variance 2 b^2.
  double Laplace(double b);
  bool Bernoulli(double p) { return Uniform01() < p; }

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// SplitMix64 mixing of one word, and of a key.
std::uint64_t SplitMix64(std::uint64_t x);
std::uint64_t HashKey(std::uint64_t seed, std::uint64_t frame, std::uint64_t trial, std::uint64_t purpose);

}  // namespace noisevo
