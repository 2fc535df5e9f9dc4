// PROSAC (Chum & Matas, "Matching with PROSAC - progressive sample consensus", CVPR 2005): minimal samples
// drawn from progressively larger sets of the best-ranked rows, so that a good model appears early when the
// ranking (here the descriptor distance, StereoMatch::distance) says something about being an inlier; and
// its termination rule, which stops once some top-ranked set is explained.
//
// Sampling: rows ranked u_1, u_2, ... by ascending distance (ties by row index). With T_N = 200000 (the
// paper's) and T_m = T_N C(m, m) / C(N, m), T_{n+1} = T_n (n + 1) / (n + 1 - m), T'_m = 1, T'_{n+1} = T'_n +
// ceil(T_{n+1} - T_n): sample t uses the set U_n of the n best rows, n growing by one when t > T'_n; a sample
// is the row u_n and m - 1 rows drawn from U_{n-1}, or m rows from U_n once t > T'_n at n = N (then it is
// RANSAC's uniform sampling). Precomputed into a SampleSequence, so the loop is unchanged.
//
// Termination (with adaptive termination on): for each n, I_n = the best model's inliers among U_n must pass
// the non-randomness test I_n >= m + (n - m) beta + z_0.95 sqrt((n - m) beta (1 - beta)) (beta = 0.05, the
// chance that a row supports a wrong model; normal approximation of the paper's binomial), and the
// iterations needed are k_n = max(T'_n, log(1 - p) / log(1 - P_n)), P_n the exact all-inlier probability of a
// sample from U_n (hypothise_and_test.h); the loop stops after min_n k_n samples.
#pragma once

#include <cstdint>
#include <vector>

#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/sampler.h"

namespace noisevo {

constexpr double kProsacGrowthSamples = 200000;  // T_N
constexpr double kProsacBeta = 0.05;

// Usable rows by ascending distance (ties by index). Empty when a row has no finite distance.
std::vector<int> ProsacOrder(const PreparedMatches& m);

// The PROSAC sample sequence over `order` (N = order.size() >= sample_size), from the stream (seed, 4, 0,
// kSampler).
SampleSequence ProsacSequence(std::uint64_t seed, const std::vector<int>& order, int sample_size,
                              int iterations);

// T'_n for n = 0 .. N (0 below the sample size): the sample at which PROSAC's set reaches U_n.
std::vector<double> ProsacGrowth(int n, int sample_size);

// min_n k_n as above, in [done, budget]; `inlier_in_order[j]` says whether the j-th best-ranked row is an
// inlier of the best model.
int ProsacIterations(const std::vector<char>& inlier_in_order, const std::vector<double>& growth,
                     int sample_size, double confidence, int done, int budget);

}  // namespace noisevo
