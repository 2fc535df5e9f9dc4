#include "estimators/robust/sampler.h"

#include <algorithm>

#include "estimators/geometry/random.h"

namespace noisevo {

SampleSequence::SampleSequence(std::uint64_t seed, int n, int sample_size, int iterations)
    : sample_size_(sample_size),
      iterations_(iterations),
      n_(n),
      indices_(static_cast<size_t>(iterations) * sample_size),
      rng_(Rng::For(seed, 0, 0, RngPurpose::kSampler)) {}

void SampleSequence::Draw(int count) const {
  const int end = std::min(iterations_, std::max(count, drawn_ + kChunk));
  for (int it = drawn_; it < end; ++it) {
    int* s = indices_.data() + static_cast<size_t>(it) * sample_size_;
    for (int k = 0; k < sample_size_; ++k) {
      bool fresh;
      do {  // rejection of repeats: sample_size is tiny (3 or 4) against n
        s[k] = static_cast<int>(rng_.UniformInt(static_cast<std::uint64_t>(n_)));
        fresh = true;
        for (int j = 0; j < k; ++j) fresh &= s[j] != s[k];
      } while (!fresh);
    }
  }
  drawn_ = std::max(drawn_, end);
}

std::uint64_t HashIndices(const int* indices, int count, std::uint64_t h) {
  for (int i = 0; i < count; ++i) {
    h ^= static_cast<std::uint64_t>(static_cast<std::uint32_t>(indices[i]));
    h *= 1099511628211ull;
  }
  return h;
}

std::uint64_t SampleSequence::Hash() const {
  if (drawn_ < iterations_) Draw(iterations_);
  return HashIndices(indices_.data(), static_cast<int>(indices_.size()));
}

}  // namespace noisevo
