// The hypothesise-and-test loop (robust/hypothesise_and_test.h) with a mock minimal solver and a mock scorer,
// on samples the test chooses: the loop's bookkeeping (iterations, hypotheses, failed solves, new bests, the
// sample hash) and its adaptive stopping rule against their closed forms, independently of any real solver.
#include "estimators/robust/hypothesise_and_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "estimators/kernels/prepared_matches.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

// The mock solver: no solution when the sample's first index is a multiple of 7; the true motion when every
// index of the sample is a true inlier; else the true motion moved 1 m sideways (explains no row).
struct MockSolver {
  static constexpr int kSampleSize = 4;
  static inline const std::vector<char>* inlier = nullptr;  // by prepared row
  static inline Rigid3 truth;
  static inline int calls = 0;
  static int Solve(const PreparedMatches&, const int* sample, Rigid3* out) {
    ++calls;
    if (sample[0] % 7 == 0) return 0;
    bool clean = true;
    for (int j = 0; j < kSampleSize; ++j) clean &= (*inlier)[sample[j]] != 0;
    *out = truth;
    if (!clean) out->translation.x() += 1.0;
    return 1;
  }
};

// The mock scorer: support = the rows with |e|^2 < 1e-6 px^2 (exact data: the true inliers under the truth);
// a support is better when it has more rows. Counts its new bests.
struct MockScorer {
  static constexpr bool kNeedsComponents = false;
  struct Support {
    int num_inliers = -1;
  };
  int new_bests = 0;
  Support Score(const ResidualView& r) const {
    Support s{0};
    for (int i = 0; i < r.n; ++i) s.num_inliers += r.sq[i] < 1e-6;
    return s;
  }
  static bool IsLeftBetter(const Support& a, const Support& b) { return a.num_inliers > b.num_inliers; }
  void OnNewBest(const Support&) { ++new_bests; }
  double InlierRatio(const Support& s, int n) const { return static_cast<double>(s.num_inliers) / n; }
  double Classify(const ResidualView& r, const Support&, std::vector<char>* inlier) const {
    inlier->assign(r.n, 0);
    for (int i = 0; i < r.n; ++i) (*inlier)[i] = r.sq[i] < 1e-6;
    return 1e-3;
  }
};

struct Fixture {
  sim::SimulatedPair pair;
  PreparedMatches m;
  std::vector<char> inlier;
  std::vector<int> in, out;  // prepared rows that are inliers, outliers
  explicit Fixture(double outlier_rate = 0.4, int rows = 200) {
    const sim::SequenceSimulator simulator(testing::KittiLike(0.0, outlier_rate, rows, 3));
    pair = simulator.SimulatePair(1);
    m = PrepareMatches(pair.matches, simulator.scenario().rig, false);
    for (int j = 0; j < m.size(); ++j) {
      inlier.push_back(pair.truth[m.row[j]].inlier);
      (inlier.back() ? in : out).push_back(j);
    }
    MockSolver::inlier = &inlier;
    MockSolver::truth = pair.curr_from_prev;
    MockSolver::calls = 0;
  }
  // A sample of inliers or with one outlier, its first index chosen not to fail unless `fail`.
  std::vector<int> Sample(bool clean, bool fail, int salt) const {
    std::vector<int> s;
    for (int j = 0; j < 4; ++j) s.push_back(in[(salt * 4 + j) % in.size()]);
    if (!clean) s[1] = out[salt % out.size()];
    // The first index decides a failure: swap in a row whose index is (or is not) a multiple of 7.
    for (int r : clean ? in : out)
      if ((r % 7 == 0) == fail && std::find(s.begin(), s.end(), r) == s.end()) {
        s[0] = r;
        break;
      }
    return s;
  }
  // `count` samples, the one at `clean_at` clean and every other with an outlier (none fails to solve).
  SampleSequence Samples(int count, int clean_at) const {
    std::vector<int> indices;
    for (int it = 0; it < count; ++it) {
      const std::vector<int> s = Sample(it == clean_at, false, it);
      indices.insert(indices.end(), s.begin(), s.end());
    }
    return SampleSequence(4, indices);
  }
};

TEST(HypothesiseAndTest, CountsIterationsHypothesesFailuresAndNewBestsAsTheSamplesSay) {
  Fixture f;
  ASSERT_GT(f.in.size(), 20u);
  ASSERT_GT(f.out.size(), 20u);
  // 12 samples: failed solves at 1 and 6, a clean one at 4 and 9 (a tie: not a new best), the rest dirty.
  const bool clean[] = {false, false, false, true, true, false, false, false, false, true, false, false};
  const bool fail[] = {false, true, false, false, false, false, true, false, false, false, false, false};
  std::vector<int> indices;
  std::uint64_t hash = 1469598103934665603ull;
  for (int it = 0; it < 12; ++it) {
    // Sample 3 is clean but fails to solve; 4 and 9 are clean and solve.
    const std::vector<int> s = f.Sample(clean[it], fail[it] || it == 3, it);
    indices.insert(indices.end(), s.begin(), s.end());
    hash = HashIndices(s.data(), 4, hash);
  }
  const SampleSequence samples(4, indices);
  MockScorer scorer;
  ResidualBuffers buffers(f.m.size());
  const LoopResult<MockScorer> r = HypothesiseAndTest<MockSolver>(f.m, samples, scorer, LoopOptions{}, &buffers);
  EXPECT_EQ(r.iterations, 12);
  EXPECT_EQ(MockSolver::calls, 12);
  EXPECT_EQ(r.hypotheses, 12 - 3);  // samples 1, 3 and 6 gave no solution
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.support.num_inliers, static_cast<int>(f.in.size()));  // the true motion explains every inlier
  EXPECT_LT((r.best.translation - f.pair.curr_from_prev.translation).norm(), 1e-12);
  // New bests: the first dirty hypothesis (0 rows), then the clean one at 4; the tie at 9 is not better.
  EXPECT_EQ(scorer.new_bests, 2);
  EXPECT_EQ(r.sample_hash, hash);
  EXPECT_EQ(r.lo_runs, 0);
  EXPECT_EQ(r.sprt_rejections, 0);
}

TEST(HypothesiseAndTest, TheAdaptiveRuleStopsWhereItsClosedFormSays) {
  Fixture f;
  const int n = f.m.size(), budget = 5000;
  const double w = static_cast<double>(f.in.size()) / n;
  for (double confidence : {0.9, 0.99, 0.999}) {
    // The first clean sample at iteration j: the loop runs max(j + 1, ceil(log(1 - p) / log(1 - w^4))).
    for (int j : {0, 10, 400}) {
      const SampleSequence samples = f.Samples(budget, j);
      MockScorer scorer;
      ResidualBuffers buffers(n);
      LoopOptions o;
      o.adaptive = true;
      o.confidence = confidence;
      const LoopResult<MockScorer> r = HypothesiseAndTest<MockSolver>(f.m, samples, scorer, o, &buffers);
      const int k = static_cast<int>(std::ceil(std::log(1 - confidence) / std::log(1 - std::pow(w, 4))));
      EXPECT_EQ(r.iterations, std::max(j + 1, k)) << "p = " << confidence << ", first clean sample " << j;
      EXPECT_EQ(r.support.num_inliers, static_cast<int>(f.in.size()));
      // The exact rule (without replacement) needs at least as many.
      o.stopping = StoppingRule::kExact;
      MockScorer exact_scorer;
      const LoopResult<MockScorer> e = HypothesiseAndTest<MockSolver>(f.m, samples, exact_scorer, o, &buffers);
      const int in = static_cast<int>(f.in.size());
      const double all = static_cast<double>(in) * (in - 1) * (in - 2) * (in - 3) / (n * (n - 1.0) * (n - 2) * (n - 3));
      const int k_exact = static_cast<int>(std::ceil(std::log(1 - confidence) / std::log(1 - all)));
      EXPECT_EQ(e.iterations, std::max(j + 1, k_exact));
      EXPECT_GE(k_exact, k);
    }
  }
  // No clean sample at all: the whole budget, never an early stop on a bad hypothesis.
  const SampleSequence samples = f.Samples(300, -1);
  MockScorer scorer;
  ResidualBuffers buffers(n);
  LoopOptions o;
  o.adaptive = true;
  EXPECT_EQ(HypothesiseAndTest<MockSolver>(f.m, samples, scorer, o, &buffers).iterations, 300);
}

// With SPRT a good model survives its test with probability 1 - 1/A, so the adaptive rule needs w^4 (1 - 1/A)
// (robust/sprt.h): more samples than without SPRT for the same support, never fewer. At 70% outliers (w^4 ~
// 0.008, about 850 samples at p = 0.999) a survival of 1 - 1/A ~ 0.97-0.99 is 10-30 samples more; with A >= 2
// (survival >= 1/2) never more than twice as many.
TEST(HypothesiseAndTest, UnderSprtTheAdaptiveRuleCountsTheGoodModelsSurvival) {
  Fixture f(0.7, 300);
  const int n = f.m.size(), budget = 20000;
  for (int j : {0, 5}) {
    const SampleSequence samples = f.Samples(budget, j);
    LoopOptions o;
    o.adaptive = true;
    o.confidence = 0.999;
    MockScorer plain_scorer;
    ResidualBuffers buffers(n);
    const LoopResult<MockScorer> plain = HypothesiseAndTest<MockSolver>(f.m, samples, plain_scorer, o, &buffers);
    o.sprt = true;
    o.sprt_threshold_px = 1e-3;  // exact data: the true motion's rows are consistent, the shifted one's not
    MockScorer sprt_scorer;
    const LoopResult<MockScorer> sprt = HypothesiseAndTest<MockSolver>(f.m, samples, sprt_scorer, o, &buffers);
    ASSERT_TRUE(sprt.found);
    EXPECT_EQ(sprt.support.num_inliers, static_cast<int>(f.in.size()));  // the clean sample survived
    EXPECT_GT(sprt.sprt_rejections, 0);
    EXPECT_GT(sprt.iterations, plain.iterations) << "first clean sample " << j;
    EXPECT_LE(sprt.iterations, 2 * plain.iterations + 1) << "first clean sample " << j;
  }
}

}  // namespace
}  // namespace noisevo
