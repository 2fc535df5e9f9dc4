// Local optimisation of a new best model (LO-RANSAC: Chum, Matas & Kittler 2003; the "LO+" form of Lebeda,
// Matas & Chum, "Fixing the Locally Optimized RANSAC", BMVC 2012), an option of every threshold scorer
// (RANSAC, MSAC, AC-RANSAC; InitOptions::local_optimisation).
//
// Called by the hypothesise-and-test loop each time a minimal-sample hypothesis becomes the best so far:
//   1. I = the model's inliers at its threshold T (the scorer's own classification: T fixed, or found by
//      AC-RANSAC);
//   2. inner RANSAC: `inner_samples` non-minimal samples of min(|I| / 2, max_inner_size) rows of I, each fitted
//      by least squares (robust/weighted_fit.h) from the model, each scored by the scorer; the best is kept;
//   3. iterative least squares from it: `ils_steps` fits on the inliers at a threshold falling linearly from
//      K T to T (K = threshold_multiplier), each scored; the best of everything replaces the model if the
//      scorer prefers it.
// Every step is bounded, so the cost is a fixed number of small fits per new best; since the locally
// optimised model is hard to beat, new bests (and so LO calls) become rare (docs/noise-models.md has the
// counts). Random draws come from the stream (seed, 2, 0, kSampler), apart from the main samples.
#pragma once

#include <algorithm>
#include <vector>

#include "estimators/geometry/random.h"
#include "estimators/kernels/prepared_matches.h"
#include "estimators/robust/residuals.h"
#include "estimators/robust/scorers.h"
#include "estimators/robust/weighted_fit.h"

namespace noisevo {

struct LocalOptimisationOptions {
  bool enabled = false;
  int inner_samples = 10;             // Lebeda et al.'s r = 10
  int max_inner_size = 28;            // 7 N_s rows per inner sample, at most half the inliers
  int ils_steps = 4;                  // iterative least squares from K T down to T
  double threshold_multiplier = 3.0;  // K
  int fit_iterations = 5;             // Levenberg-Marquardt iterations per least-squares fit
};

// Reused across the calls of one loop: nothing here grows after the first call. `rows` holds the loop's rows
// in the fit kernels' form (robust/weighted_fit.h), made at the first call: the rows (and their whitening) do
// not change within one loop.
struct LocalOptimisationScratch {
  explicit LocalOptimisationScratch(int n) { inliers.reserve(n); }
  MotionRowsSoA rows;
  bool rows_made = false;
  std::vector<int> inliers, subset;
  std::vector<char> mask;
};

// Improves (*best, *support) in place when the scorer prefers a locally optimised model; returns the number
// of least-squares fits made. `residuals(X)` fills `view` for a motion (the loop's buffers, overwritten).
template <typename Scorer, typename ResidualsFn>
int LocallyOptimise(const PreparedMatches& m, Scorer& scorer, const ResidualView& view, ResidualsFn residuals,
                    const LocalOptimisationOptions& o, Rng* rng, LocalOptimisationScratch* s, Rigid3* best,
                    typename Scorer::Support* support) {
  const int n = m.size();
  residuals(*best);
  const double threshold = scorer.Classify(view, *support, &s->mask);
  s->inliers.clear();
  for (int i = 0; i < n; ++i)
    if (s->mask[i]) s->inliers.push_back(i);
  const int ni = static_cast<int>(s->inliers.size());
  if (ni < 8 || !(threshold > 0)) return 0;  // too few inliers for a non-minimal sample of more than 4
  int fits = 0;
  Rigid3 candidate_best = *best;
  typename Scorer::Support candidate_support = *support;
  bool improved = false;
  // Scores a candidate motion; keeps it when the scorer prefers it.
  auto consider = [&](const Rigid3& X) {
    residuals(X);
    const typename Scorer::Support sup = scorer.Score(view);
    if (Scorer::IsLeftBetter(sup, candidate_support)) {
      candidate_best = X;
      candidate_support = sup;
      improved = true;
    }
  };
  if (!s->rows_made) {
    s->rows = MotionRowsOfPrepared(m);
    s->rows_made = true;
  }
  // Least squares on `rows` weighted by the rows' own weights (LIBVISO2's, or 1).
  auto fit_on = [&](const std::vector<int>& rows, const Rigid3& start, WeightedFit* out) {
    *out = FitMotionWeighted(s->rows, m.rig, start, m.weight.data(), rows, o.fit_iterations);
    ++fits;
    return out->ok;
  };
  // 2. Inner RANSAC on non-minimal samples of the inliers (partial Fisher-Yates: distinct rows).
  const int size = std::min(o.max_inner_size, ni / 2);
  WeightedFit fit;
  for (int r = 0; r < o.inner_samples; ++r) {
    s->subset = s->inliers;
    for (int j = 0; j < size; ++j)
      std::swap(s->subset[j], s->subset[j + rng->UniformInt(static_cast<std::uint64_t>(ni - j))]);
    s->subset.resize(size);
    if (fit_on(s->subset, *best, &fit)) consider(fit.curr_from_prev);
  }
  // 3. Iterative least squares from the best so far, the threshold shrinking from K T to T.
  Rigid3 X = candidate_best;
  for (int step = 0; step < o.ils_steps; ++step) {
    const double k = o.ils_steps > 1 ? o.threshold_multiplier -
                                           (o.threshold_multiplier - 1.0) * step / (o.ils_steps - 1)
                                     : 1.0;
    const double t2 = k * k * threshold * threshold;
    residuals(X);
    s->subset.clear();
    for (int i = 0; i < n; ++i)
      if (view.sq[i] < t2) s->subset.push_back(i);
    if (static_cast<int>(s->subset.size()) < 8 || !fit_on(s->subset, X, &fit)) break;
    X = fit.curr_from_prev;
    consider(X);
  }
  if (improved) {
    *best = candidate_best;
    *support = candidate_support;
  }
  return fits;
}

}  // namespace noisevo
