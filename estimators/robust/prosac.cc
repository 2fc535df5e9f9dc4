#include "estimators/robust/prosac.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "estimators/geometry/random.h"
#include "estimators/robust/hypothesise_and_test.h"

namespace noisevo {

std::vector<int> ProsacOrder(const PreparedMatches& m) {
  std::vector<int> order(m.size());
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < m.size(); ++i)
    if (!std::isfinite(m.distance[i])) return {};
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return m.distance[a] < m.distance[b]; });
  return order;
}

std::vector<double> ProsacGrowth(int n, int sample_size) {
  std::vector<double> growth(n + 1, 0.0);
  if (n < sample_size) return growth;
  double tn = kProsacGrowthSamples;  // T_m = T_N prod_{i < m} (m - i) / (N - i)
  for (int i = 0; i < sample_size; ++i) tn *= static_cast<double>(sample_size - i) / (n - i);
  growth[sample_size] = 1;
  for (int k = sample_size + 1; k <= n; ++k) {
    const double next = tn * k / (k - sample_size);
    growth[k] = growth[k - 1] + std::ceil(next - tn);
    tn = next;
  }
  return growth;
}

SampleSequence ProsacSequence(std::uint64_t seed, const std::vector<int>& order, int sample_size,
                              int iterations) {
  const int n_total = static_cast<int>(order.size());
  const std::vector<double> growth = ProsacGrowth(n_total, sample_size);
  Rng rng = Rng::For(seed, 4, 0, RngPurpose::kSampler);
  std::vector<int> indices(static_cast<size_t>(iterations) * sample_size);
  int n = sample_size;
  for (int t = 1; t <= iterations; ++t) {
    if (t > growth[n] && n < n_total) ++n;
    int* s = indices.data() + static_cast<size_t>(t - 1) * sample_size;
    // t > T'_n at n = N: uniform over all rows; else u_n and m - 1 rows of U_{n-1}.
    const bool uniform = growth[n] < t;
    const int pool = uniform ? n : n - 1;
    const int draw = uniform ? sample_size : sample_size - 1;
    for (int k = 0; k < draw; ++k) {
      bool fresh;
      do {
        s[k] = order[rng.UniformInt(static_cast<std::uint64_t>(pool))];
        fresh = true;
        for (int j = 0; j < k; ++j) fresh &= s[j] != s[k];
      } while (!fresh);
    }
    if (!uniform) s[sample_size - 1] = order[n - 1];
  }
  return SampleSequence(sample_size, std::move(indices));
}

int ProsacIterations(const std::vector<char>& inlier_in_order, const std::vector<double>& growth,
                     int sample_size, double confidence, int done, int budget) {
  const int n_total = static_cast<int>(inlier_in_order.size());
  constexpr double kZ95 = 1.6448536269514722;  // the standard normal's 95% quantile
  int best = budget;
  int inliers = 0;
  double best_p = 0;  // the largest all-inlier probability met so far
  for (int n = 1; n <= n_total; ++n) {
    inliers += inlier_in_order[n - 1] != 0;
    if (n <= sample_size) continue;
    const double mu = (n - sample_size) * kProsacBeta;
    if (inliers < sample_size + mu + kZ95 * std::sqrt(mu * (1 - kProsacBeta))) continue;  // could be chance
    // k_n = max(T'_n, k(P_n)) with T'_n growing in n and k(P) falling in P: a set no likelier to give a clean
    // sample than a smaller one cannot need fewer samples, so only a new largest P_n is worth the logarithms.
    const double p = ExactAllInlierProbability(inliers, n, sample_size);
    if (!(p > best_p)) continue;
    best_p = p;
    const int k = ExactAdaptiveIterations(inliers, n, sample_size, confidence, done, budget);
    best = std::min(best, std::max(k, static_cast<int>(std::min<double>(growth[n], budget))));
  }
  return std::max(done, best);
}

}  // namespace noisevo
