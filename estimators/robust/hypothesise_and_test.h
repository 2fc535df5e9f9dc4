// The hypothesise-and-test loop: a template over the minimal solver and the scorer (the noise model).
//
// For each minimal sample of the shared SampleSequence: solve, compute the residuals of all rows into a
// reused buffer, score, keep the best by the scorer's IsLeftBetter. RANSAC and MSAC score while they compute
// the residuals and stop a hypothesis once its partial cost has reached the best cost (it cannot win: the
// same best model, iterations and support as the full pass, bit for bit; tested). Nothing is allocated per
// hypothesis and no call per row is virtual. Options: the usual adaptive termination, k = log(1 - p) /
// log(1 - w^Ns) with w the best hypothesis's inlier ratio, and ORSA (for AC-RANSAC): once a meaningful model
// exists, the last 10% of the iterations draw their samples from its inliers only (Moisan & Stival 2004).
// Beyond the paper: the exact stopping rule (sampling without replacement), and local optimisation of each
// new best model (robust/local_optimisation.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "estimators/geometry/random.h"
#include "estimators/robust/local_optimisation.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/prosac.h"
#include "estimators/robust/residuals.h"
#include "estimators/robust/sampler.h"
#include "estimators/robust/scorers.h"
#include "estimators/robust/sprt.h"

namespace noisevo {

struct LoopOptions {
  bool adaptive = false;
  StoppingRule stopping = StoppingRule::kStandard;
  double confidence = 0.999;
  bool orsa = false;
  LocalOptimisationOptions lo;
  // SPRT early rejection (robust/sprt.h), rows consistent within sprt_threshold_px.
  bool sprt = false;
  double sprt_threshold_px = 2.0;
  // PROSAC: the rows by rank when the samples are PROSAC's; its termination rule then replaces the adaptive
  // one (robust/prosac.h).
  const std::vector<int>* prosac_order = nullptr;
  std::uint64_t seed = 1;  // for the ORSA samples only; the main samples come from the SampleSequence
  // The propagated residual noise under local optimisation: re-evaluates the rows' whitening (the loop's rows,
  // which the caller owns) at a locally optimised best model. Called once per new best, never per hypothesis.
  std::function<void(const Rigid3&)> rewhiten;
  // The inlier ratio the stopping rule may trust at a new best, when larger than the best's own (the propagated
  // residual noise without a prior: the loop scores at the identity's whitening, where a near point's error is
  // counted as an outlier; this counts under the whitening at the best, on a probe of the rows). Called once per
  // new best, never per hypothesis. Empty: the best's own ratio.
  std::function<double(const Rigid3&)> trusted_ratio;
};

// Residual buffers sized once for n rows.
struct ResidualBuffers {
  explicit ResidualBuffers(int n) : sq(n), eu(n), er(n), ev(n) {}
  void Resize(int n) {
    for (std::vector<double>* b : {&sq, &eu, &er, &ev}) b->resize(n);
  }
  std::vector<double> sq, eu, er, ev;
  ResidualView View(const PreparedMatches& m) const {
    return {sq.data(), eu.data(), er.data(), ev.data(), m.weighted ? m.weight.data() : nullptr, m.size()};
  }
};

template <typename Scorer>
struct LoopResult {
  bool found = false;
  Rigid3 best;
  typename Scorer::Support support;
  int iterations = 0;
  int hypotheses = 0;
  int lo_runs = 0;  // local optimisations run (one per new best)
  int sprt_rejections = 0;  // hypotheses SPRT rejected before scoring
  int early_exits = 0;      // hypotheses whose scoring stopped once they could not beat the best
  std::uint64_t sample_hash = 1469598103934665603ull;
};

// The adaptive stopping rule k = log(1 - p) / log(1 - w^Ns) (Fischler & Bolles; Hartley & Zisserman 4.7.1),
// as an iteration budget in [done, budget]: the loop never stops before `done` and never runs past `budget`.
// 1 - w^Ns is computed as log1p(-w^Ns), so a tiny w (a first hypothesis with almost no support) keeps the
// whole budget instead of rounding log(1 - w^Ns) to 0 and k to -inf; the comparison is made in double, so
// no out-of-range value is ever cast to int.
// The iterations k = ceil(log(1 - p) / log(1 - P)) for P the probability that one sample is all inliers, in
// [done, budget].
inline int IterationsForAllInlierProbability(double all_inliers, double confidence, int done, int budget) {
  if (!(all_inliers > 0)) return budget;  // no support (or NaN): nothing to stop on
  if (all_inliers >= 1.0) return done;    // every row is an inlier: the first sample was clean
  const double log_miss = std::log1p(-all_inliers);     // < 0, and finite since all_inliers < 1
  if (!(log_miss < 0)) return budget;                   // w^Ns below double precision: keep sampling
  const double needed = std::ceil(std::log1p(-confidence) / log_miss);
  if (!(needed < static_cast<double>(budget))) return budget;
  return std::max(done, static_cast<int>(needed));  // needed is in [0, budget) here: the cast is defined
}

inline int AdaptiveIterations(double inlier_ratio, int sample_size, double confidence, int done, int budget) {
  if (!(inlier_ratio > 0)) return budget;
  return IterationsForAllInlierProbability(std::pow(std::min(inlier_ratio, 1.0), sample_size), confidence, done,
                                           budget);
}

// The exact rule ("Fixing the RANSAC Stopping Criterion", Schoenberger, Larsson & Pollefeys, arXiv 2503.07829,
// 2025; COLMAP and PoseLib since): a minimal sample holds Ns distinct rows, so with I inliers among N rows
//   P = C(I, Ns) / C(N, Ns) = prod_{j < Ns} (I - j) / (N - j)   (hypergeometric, not w^Ns),
// which is smaller than w^Ns (w = I / N): the standard rule stops too early, most of all for small N or I.
inline double ExactAllInlierProbability(int num_inliers, int n, int sample_size) {
  if (num_inliers < sample_size || n < sample_size) return 0.0;
  double p = 1.0;
  for (int j = 0; j < sample_size; ++j) p *= static_cast<double>(num_inliers - j) / (n - j);
  return p;
}

inline int ExactAdaptiveIterations(int num_inliers, int n, int sample_size, double confidence, int done,
                                   int budget) {
  return IterationsForAllInlierProbability(ExactAllInlierProbability(std::min(num_inliers, n), n, sample_size),
                                           confidence, done, budget);
}

// A scorer that computes the residuals itself and can stop early (RansacScorer, MsacScorer).
template <typename Scorer>
concept ScoresMotion = requires(const Scorer& s, const PreparedMatches& m, const Rigid3& X,
                                 const typename Scorer::Support& best, double* sq,
                                 typename Scorer::Support* out) {
  { s.ScoreMotion(m, X, best, sq, out) } -> std::same_as<bool>;
};

template <typename Scorer>
inline void Residuals(const PreparedMatches& m, const Rigid3& motion, ResidualBuffers* b) {
  ComputeResiduals<Scorer::kNeedsComponents>(m, motion, b->sq.data(), b->eu.data(), b->er.data(),
                                             b->ev.data());
}

template <typename Solver, typename Scorer>
LoopResult<Scorer> HypothesiseAndTest(const PreparedMatches& m, const SampleSequence& samples, Scorer& scorer,
                                      const LoopOptions& options, ResidualBuffers* buffers) {
  constexpr int k = Solver::kSampleSize;
  LoopResult<Scorer> result;
  const int n = m.size();
  const ResidualView view = buffers->View(m);
  int max_iterations = samples.iterations();
  const int orsa_start = options.orsa ? max_iterations - max_iterations / 10 : max_iterations;
  std::vector<int> pool;  // ORSA: the best model's inliers
  std::vector<char> mask;
  Rng orsa_rng = Rng::For(options.seed, 1, 0, RngPurpose::kSampler);
  int orsa_sample[k];
  std::optional<LocalOptimisationScratch> lo_scratch;
  if (options.lo.enabled) lo_scratch.emplace(n);
  Rng lo_rng = Rng::For(options.seed, 2, 0, RngPurpose::kSampler);
  const auto residuals_of = [&](const Rigid3& X) { Residuals<Scorer>(m, X, buffers); };
  std::optional<Sprt> sprt;
  if (options.sprt) sprt.emplace(m, options.sprt_threshold_px, options.seed);
  std::vector<double> prosac_growth;
  std::vector<char> in_order;
  if (options.prosac_order) prosac_growth = ProsacGrowth(n, k);
  // The best model's rows within the SPRT threshold, as its good-model rate.
  const auto consistent_fraction = [&]() {
    int c = 0;
    for (int i = 0; i < n; ++i) c += buffers->sq[i] < sprt->threshold_sq();
    return static_cast<double>(c) / n;
  };
  for (int it = 0; it < max_iterations; ++it) {
    const int* sample = samples.sample(it);
    if (it >= orsa_start && result.found && static_cast<int>(pool.size()) > k) {
      for (int j = 0; j < k; ++j) {
        bool fresh;
        do {
          orsa_sample[j] = pool[orsa_rng.UniformInt(pool.size())];
          fresh = true;
          for (int i = 0; i < j; ++i) fresh &= orsa_sample[i] != orsa_sample[j];
        } while (!fresh);
      }
      sample = orsa_sample;
    }
    result.sample_hash = HashIndices(sample, k, result.sample_hash);
    ++result.iterations;
    Rigid3 hypothesis;
    if (Solver::Solve(m, sample, &hypothesis) == 0) continue;
    ++result.hypotheses;
    if (sprt && !sprt->Accept(hypothesis, buffers->sq.data())) {
      ++result.sprt_rejections;
      continue;
    }
    typename Scorer::Support support;
    if constexpr (ScoresMotion<Scorer>) {
      // RANSAC, MSAC: residuals and score in one pass, stopped once the hypothesis cannot beat the best (the
      // same best as the full pass: threshold_sums.h). SPRT filled the residuals already.
      if (sprt) {
        support = scorer.Score(view);
      } else if (!scorer.ScoreMotion(m, hypothesis, result.found ? result.support : typename Scorer::Support{},
                                     buffers->sq.data(), &support)) {
        ++result.early_exits;
        continue;
      }
    } else {
      // SPRT filled every squared residual of the hypothesis it accepted; components need the full pass.
      if (!sprt || Scorer::kNeedsComponents) Residuals<Scorer>(m, hypothesis, buffers);
      support = scorer.Score(view);
    }
    if (!(result.found ? Scorer::IsLeftBetter(support, result.support)
                       : Scorer::IsLeftBetter(support, typename Scorer::Support{})))
      continue;
    result.found = true;
    result.best = hypothesis;
    result.support = support;
    scorer.OnNewBest(support);
    if (options.lo.enabled) {
      ++result.lo_runs;
      LocallyOptimise(m, scorer, view, residuals_of, options.lo, &lo_rng, &*lo_scratch, &result.best,
                      &result.support);
      scorer.OnNewBest(result.support);
      if (options.rewhiten) {
        // The whitening re-evaluated at the locally optimised model, which is far closer to the motion than the
        // prior (or the identity, without one); the best is scored again under it, so that later hypotheses and
        // the stopping rule's inlier ratio see the same whitening.
        options.rewhiten(result.best);
        lo_scratch->rows_made = false;  // the fit kernels' rows carry the whitening
        if (sprt) sprt->TakeWhitening(m);
        residuals_of(result.best);
        scorer.OnNewBest(typename Scorer::Support{});  // no best: the scorers' pruning bounds reset
        result.support = scorer.Score(view);
        scorer.OnNewBest(result.support);
      } else {
        residuals_of(result.best);  // LO overwrote the buffer
      }
    }
    if (sprt) sprt->OnNewBest(consistent_fraction());
    const bool prosac_stop = options.adaptive && options.prosac_order;
    if (options.orsa || prosac_stop) scorer.Classify(view, result.support, &mask);
    if (options.orsa) {
      pool.clear();
      for (int i = 0; i < n; ++i)
        if (mask[i]) pool.push_back(i);
    }
    if (prosac_stop) {  // PROSAC's own rule: some top-ranked set is explained
      in_order.resize(n);
      for (int j = 0; j < n; ++j) in_order[j] = mask[(*options.prosac_order)[j]];
      max_iterations =
          ProsacIterations(in_order, prosac_growth, k, options.confidence, it + 1, max_iterations);
    } else if (options.adaptive) {  // never more than the current budget
      double ratio = scorer.InlierRatio(result.support, n);
      if (options.trusted_ratio) ratio = std::max(ratio, options.trusted_ratio(result.best));
      // A good sample must also survive SPRT: P (1 - 1/A).
      const double survival = sprt ? sprt->GoodModelSurvival() : 1.0;
      const double all_inliers =
          options.stopping == StoppingRule::kExact
              ? ExactAllInlierProbability(
                    ratio > 0 ? static_cast<int>(std::lround(std::min(ratio, 1.0) * n)) : 0, n, k)
              : (ratio > 0 ? std::pow(std::min(ratio, 1.0), k) : 0.0);
      max_iterations =
          IterationsForAllInlierProbability(all_inliers * survival, options.confidence, it + 1, max_iterations);
    }
  }
  return result;
}

}  // namespace noisevo
