// RANSAC's and MSAC's fused scoring (robust/residuals.h, robust/threshold_sums.h): a complete pass has the
// same bits as the residual kernel followed by the scorer's own sums; a pass stops only when its hypothesis
// cannot beat the bound; and the hypothesise-and-test loop with the early stop returns the same best model,
// support and iteration count as the loop that scores every row, for fixed and adaptive budgets, weighted
// or not.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "estimators/robust/hypothesise_and_test.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/residual_noise.h"
#include "estimators/robust/residuals.h"
#include "estimators/robust/scorers.h"
#include "estimators/solvers/minimal_solvers.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

using testing::KittiLike;

// The same scorer without ScoreMotion: the loop then computes every residual and scores the full buffer.
template <typename Inner>
class FullPass {
 public:
  static constexpr bool kNeedsComponents = Inner::kNeedsComponents;
  using Support = typename Inner::Support;
  explicit FullPass(double t) : inner_(t) {}
  Support Score(const ResidualView& r) { return inner_.Score(r); }
  static bool IsLeftBetter(const Support& a, const Support& b) { return Inner::IsLeftBetter(a, b); }
  void OnNewBest(const Support& s) { inner_.OnNewBest(s); }
  double InlierRatio(const Support& s, int n) const { return inner_.InlierRatio(s, n); }
  double Classify(const ResidualView& r, const Support& s, std::vector<char>* in) const {
    return inner_.Classify(r, s, in);
  }

 private:
  Inner inner_;
};
static_assert(ScoresMotion<MsacScorer> && ScoresMotion<RansacScorer>);
static_assert(!ScoresMotion<FullPass<MsacScorer>> && !ScoresMotion<MlesacScorer>);

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Hypotheses of every quality: the truth, small and large perturbations of it, and P3P from random samples
// (most of them with an outlier).
std::vector<Rigid3> Hypotheses(const PreparedMatches& m, const Rigid3& truth) {
  std::vector<Rigid3> out{truth};
  Rng rng = Rng::For(7, 0, 0, RngPurpose::kSampler);
  for (double scale : {1e-3, 1e-2, 1e-1}) {
    Rigid3 x = truth;
    x.translation += scale * Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    out.push_back(x);
  }
  // Every point behind the camera (turned half round), and a motion that is not a number.
  Rigid3 behind = truth;
  behind.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY())) * truth.rotation;
  out.push_back(behind);
  Rigid3 nan = truth;
  nan.translation.x() = std::numeric_limits<double>::quiet_NaN();
  out.push_back(nan);
  const SampleSequence samples(3, m.size(), 4, 60);
  for (int it = 0; it < samples.iterations(); ++it) {
    Rigid3 x;
    if (GaoP3PSolver::Solve(m, samples.sample(it), &x) > 0) out.push_back(x);
  }
  return out;
}

// `whitened`: the rows carry the residual's propagated noise model (robust/residual_noise.h), at the truth.
template <typename Scorer>
void ExpectFusedMatchesFullPass(bool weighted, bool whitened = false) {
  const sim::Scenario s = KittiLike(0.5, 0.3, 997);  // 997: a tail of rows past the last multiple of four
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  PreparedMatches m = PrepareMatches(p.matches, s.rig, weighted);
  if (whitened) SetPropagatedWhitening(&m, p.curr_from_prev);
  ASSERT_EQ(m.weighted, weighted);
  ResidualBuffers full(m.size());
  std::vector<double> fused(m.size());
  Scorer scorer(2.0);
  int stopped = 0, complete = 0;
  for (const Rigid3& x : Hypotheses(m, p.curr_from_prev)) {
    ComputeSquaredResiduals(m, x, full.sq.data());
    const typename Scorer::Support expected = scorer.Score(full.View(m));
    // No bound: always complete, the same bits and the same residuals.
    typename Scorer::Support got;
    ASSERT_TRUE(scorer.ScoreMotion(m, x, typename Scorer::Support{}, fused.data(), &got));
    EXPECT_TRUE(SameBits(got.cost, expected.cost)) << got.cost << " vs " << expected.cost;
    EXPECT_EQ(got.num_inliers, expected.num_inliers);
    for (int i = 0; i < m.size(); ++i) ASSERT_TRUE(SameBits(fused[i], full.sq[i])) << "row " << i;
    // Bounds around the cost: a pass may stop only at a bound the full cost reaches.
    for (double factor : {0.3, 0.9, 1.0, 1.1}) {
      typename Scorer::Support bound;
      bound.cost = factor * expected.cost;
      if (scorer.ScoreMotion(m, x, bound, fused.data(), &got)) {
        ++complete;
        EXPECT_TRUE(SameBits(got.cost, expected.cost));
        EXPECT_EQ(got.num_inliers, expected.num_inliers);
      } else {
        ++stopped;
        EXPECT_GE(expected.cost, bound.cost);
      }
    }
  }
  // Both outcomes occur: bounds well below the cost stop early, bounds above it never do.
  EXPECT_GT(stopped, 50);
  EXPECT_GT(complete, 50);
}

// Fewer rows than one vector group or one block, and none at all: the tail alone, the same bits.
TEST(FusedScore, TinyAndEmptyRowSetsMatchTheFullPass) {
  const sim::Scenario s = KittiLike(0.5, 0.3, 40);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  for (int rows : {0, 1, 3, 4, 5, 33}) {
    for (bool weighted : {false, true}) {
      const std::vector<StereoMatch> some(p.matches.begin(), p.matches.begin() + rows);
      const PreparedMatches m = PrepareMatches(some, s.rig, weighted);
      ResidualBuffers full(m.size());
      std::vector<double> fused(m.size() + 1);
      MsacScorer msac(2.0);
      RansacScorer ransac(2.0);
      ComputeSquaredResiduals(m, p.curr_from_prev, full.sq.data());
      const auto msac_full = msac.Score(full.View(m));
      const auto ransac_full = ransac.Score(full.View(m));
      MsacScorer::Support msac_fused;
      RansacScorer::Support ransac_fused;
      SCOPED_TRACE(std::to_string(m.size()) + " rows" + (weighted ? ", weighted" : ""));
      ASSERT_TRUE(msac.ScoreMotion(m, p.curr_from_prev, {}, fused.data(), &msac_fused));
      ASSERT_TRUE(ransac.ScoreMotion(m, p.curr_from_prev, {}, fused.data(), &ransac_fused));
      EXPECT_TRUE(SameBits(msac_fused.cost, msac_full.cost));
      EXPECT_EQ(msac_fused.num_inliers, msac_full.num_inliers);
      EXPECT_TRUE(SameBits(ransac_fused.cost, ransac_full.cost));
      EXPECT_EQ(ransac_fused.num_inliers, ransac_full.num_inliers);
      if (m.size() == 0) {
        EXPECT_EQ(msac_fused.cost, 0.0);
      }
    }
  }
}

TEST(FusedScore, MsacMatchesTheFullPass) { ExpectFusedMatchesFullPass<MsacScorer>(false); }
TEST(FusedScore, MsacWeightedMatchesTheFullPass) { ExpectFusedMatchesFullPass<MsacScorer>(true); }
TEST(FusedScore, RansacMatchesTheFullPass) { ExpectFusedMatchesFullPass<RansacScorer>(false); }
TEST(FusedScore, RansacWeightedMatchesTheFullPass) { ExpectFusedMatchesFullPass<RansacScorer>(true); }
TEST(FusedScore, MsacWhitenedMatchesTheFullPass) {
  ExpectFusedMatchesFullPass<MsacScorer>(false, true);  // the four-lane whitened kernel
  ExpectFusedMatchesFullPass<MsacScorer>(true, true);   // the blocked one, weighted
  ExpectFusedMatchesFullPass<RansacScorer>(false, true);
}

template <typename Scorer>
void ExpectSameLoopResult(bool weighted, bool adaptive) {
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SequenceSimulator simulator(s);
  int early = 0, hypotheses = 0;
  for (int k = 1; k <= 4; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    const PreparedMatches m = PrepareMatches(p.matches, s.rig, weighted);
    const SampleSequence samples(k, m.size(), 4, 1000);
    LoopOptions o;
    o.adaptive = adaptive;
    o.confidence = 0.99999;
    ResidualBuffers b1(m.size()), b2(m.size());
    Scorer fused(2.0);
    FullPass<Scorer> full(2.0);
    const auto a = HypothesiseAndTest<GaoP3PSolver>(m, samples, fused, o, &b1);
    const auto b = HypothesiseAndTest<GaoP3PSolver>(m, samples, full, o, &b2);
    SCOPED_TRACE("pair " + std::to_string(k));
    ASSERT_TRUE(a.found && b.found);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.hypotheses, b.hypotheses);
    EXPECT_TRUE(SameBits(a.support.cost, b.support.cost));
    EXPECT_EQ(a.support.num_inliers, b.support.num_inliers);
    EXPECT_EQ((a.best.R() - b.best.R()).norm(), 0.0);
    EXPECT_EQ((a.best.translation - b.best.translation).norm(), 0.0);
    EXPECT_EQ(b.early_exits, 0);
    early += a.early_exits;
    hypotheses += a.hypotheses;
  }
  // Nearly every hypothesis comes from a sample with an outlier and stops early (measured: 99% of them).
  EXPECT_GT(early, hypotheses * 9 / 10);
}

TEST(FusedScore, MsacLoopSameResultFixedBudget) { ExpectSameLoopResult<MsacScorer>(false, false); }
TEST(FusedScore, MsacLoopSameResultAdaptive) { ExpectSameLoopResult<MsacScorer>(false, true); }
TEST(FusedScore, MsacWeightedLoopSameResult) { ExpectSameLoopResult<MsacScorer>(true, false); }
TEST(FusedScore, RansacLoopSameResult) { ExpectSameLoopResult<RansacScorer>(false, false); }
TEST(FusedScore, RansacWeightedLoopSameResultAdaptive) { ExpectSameLoopResult<RansacScorer>(true, true); }

}  // namespace
}  // namespace noisevo
