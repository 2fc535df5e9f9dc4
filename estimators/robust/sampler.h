// The sequence of minimal samples: drawn once from a seed and shared by every scorer, so that differences
// between noise models come from the models alone (the paper: "using the same set of minimal correspondences
// at each iteration").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "estimators/geometry/enum_names.h"
#include "estimators/geometry/random.h"

namespace noisevo {

// When adaptive termination stops drawing (robust/hypothesise_and_test.h has both formulas).
enum class StoppingRule {
  kStandard,  // k = log(1 - p) / log(1 - w^Ns): samples as if drawn with replacement (Fischler & Bolles)
  kExact,     // w^Ns replaced by C(I, Ns) / C(N, Ns), without replacement (Schoenberger, Larsson & Pollefeys 2025)
};
template <>
struct EnumNameTable<StoppingRule> {
  static constexpr std::pair<StoppingRule, const char*> kNames[] = {{StoppingRule::kStandard, "standard"},
                                                                    {StoppingRule::kExact, "exact"}};
};

// How minimal samples are drawn: uniformly (the paper), or PROSAC's progressive sets of the rows with the
// lowest descriptor distance (robust/prosac.h).
enum class Sampling { kUniform, kProsac };
template <>
struct EnumNameTable<Sampling> {
  static constexpr std::pair<Sampling, const char*> kNames[] = {{Sampling::kUniform, "uniform"},
                                                                {Sampling::kProsac, "prosac"}};
};

// The samples are drawn in order from one stream, a chunk at a time as the loop first asks for them: an
// adaptive run that stops after 200 of 1000 samples draws about 200 (the same numbers as drawing all 1000
// up front). Not for concurrent use: each loop has its own sequence.
class SampleSequence {
 public:
  // `iterations` samples of `sample_size` distinct indices in [0, n), uniformly, from the stream (seed,
  // kSampler). n must be >= sample_size.
  SampleSequence(std::uint64_t seed, int n, int sample_size, int iterations);
  // A sequence drawn elsewhere (PROSAC): indices.size() / sample_size samples.
  SampleSequence(int sample_size, std::vector<int> indices)
      : sample_size_(sample_size), iterations_(static_cast<int>(indices.size()) / sample_size),
        indices_(std::move(indices)), rng_(0), drawn_(iterations_) {}

  // Sample `iteration` (< iterations()). The storage for every sample exists from the start, so a pointer
  // returned stays valid while later samples are drawn.
  const int* sample(int iteration) const {
    if (iteration >= drawn_) Draw(iteration + 1);
    return indices_.data() + static_cast<size_t>(iteration) * sample_size_;
  }
  int sample_size() const { return sample_size_; }
  int iterations() const { return iterations_; }
  // FNV-1a over every index: equal hashes mean equal sequences (reports carry it, tests compare it).
  std::uint64_t Hash() const;

 private:
  static constexpr int kChunk = 64;  // samples drawn at a time
  // Draws samples up to at least `count` (a whole chunk, at most iterations()).
  void Draw(int count) const;

  int sample_size_;
  int iterations_;
  int n_ = 0;
  mutable std::vector<int> indices_;
  mutable Rng rng_;
  mutable int drawn_ = 0;
};

// FNV-1a of a run of indices, chained from `h`.
std::uint64_t HashIndices(const int* indices, int count, std::uint64_t h = 1469598103934665603ull);

}  // namespace noisevo
