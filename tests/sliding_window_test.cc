// The sliding window in the VO loop (vo/sliding_window.h, RunVo with --refine window / window_noise): exact
// data stays exact, a window of two frames and a window without tracks both reduce to two-view BA (each
// pair's points are seen in its two frames only), tracks lower the drift on a simulated sequence, and a
// failed pair leaves the window's poses as the pairs gave them.
#include "estimators/vo/sliding_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "estimators/geometry/rigid3.h"
#include "estimators/refine/window_bundle.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

sim::Scenario TrackedKitti(double sigma, double outliers, int frames, std::uint64_t seed) {
  sim::Scenario s = testing::KittiLike(sigma, outliers, 300, frames);
  s.tracks.enabled = true;
  s.seed = seed;
  return s;
}

VoResult RunOn(const sim::SequenceSimulator& simulator, const sim::Scenario& s, RefineStrategy strategy,
               int window_frames = 5, bool drop_tracks = false) {
  VoConfig config;
  config.init.method = InitMethod::kMsac;
  config.refine.strategy = strategy;
  config.refine.window_frames = window_frames;
  return RunVo(
      simulator.num_frames(),
      [&](int k) {
        std::vector<StereoMatch> m = simulator.SimulatePair(k).matches;
        if (drop_tracks)
          for (StereoMatch& r : m) r.track = -1;
        return m;
      },
      s.rig, config);
}

// Largest distance between two trajectories' poses (translation, m; rotation, rad).
std::pair<double, double> Distance(const std::vector<Rigid3>& a, const std::vector<Rigid3>& b) {
  double t = 0, r = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    t = std::max(t, (a[k].translation - b[k].translation).norm());
    r = std::max(r, RotationDistance(a[k], b[k]));
  }
  return {t, r};
}

// Mean per-pair translation error against the truth (m), from each pair's final motion.
double MeanPairError(const VoResult& r, const sim::SequenceSimulator& simulator) {
  double sum = 0;
  const std::vector<Rigid3>& truth = simulator.world_from_cam();
  for (size_t k = 1; k < r.world_from_cam.size(); ++k)
    sum += TranslationDistance(r.pairs[k - 1].curr_from_prev, truth[k].Inverse() * truth[k - 1]);
  return sum / static_cast<double>(r.world_from_cam.size() - 1);
}

TEST(SlidingWindow, ExactDataStaysExact) {
  const sim::Scenario s = TrackedKitti(0.0, 0.3, 12, 3);
  const sim::SequenceSimulator simulator(s);
  for (RefineStrategy strategy : {RefineStrategy::kWindow}) {
    const VoResult r = RunOn(simulator, s, strategy);
    ASSERT_EQ(r.failed_pairs, 0);
    for (const PairEstimate& p : r.pairs) ASSERT_TRUE(p.window.solved) << p.window.failure;
    const auto [t, rot] = Distance(r.world_from_cam, simulator.world_from_cam());
    EXPECT_LT(t, 1e-7);
    EXPECT_LT(rot, 1e-9);
    EXPECT_GT(r.pairs.back().window.frames, 4);
  }
}

// A window of two frames holds one pair: its minimum is the pair's two-view BA, where the window starts.
TEST(SlidingWindow, WindowOfTwoIsTwoViewBa) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 10, 5);
  const sim::SequenceSimulator simulator(s);
  const VoResult ba = RunOn(simulator, s, RefineStrategy::kBundle);
  const VoResult window = RunOn(simulator, s, RefineStrategy::kWindow, 2);
  ASSERT_EQ(ba.failed_pairs, 0);
  for (const PairEstimate& p : window.pairs) ASSERT_TRUE(p.window.solved) << p.window.failure;
  const auto [t, rot] = Distance(ba.world_from_cam, window.world_from_cam);
  EXPECT_LT(t, 1e-7);
  EXPECT_LT(rot, 1e-9);
}

// Without tracks every point is seen by one pair only, so the window's problem separates into its pairs'
// two-view BAs (the gauge fixed at the pair's first frame): the window gives the chained two-view BA.
TEST(SlidingWindow, WithoutTracksTheWindowIsChainedTwoViewBa) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 10, 7);
  const sim::SequenceSimulator simulator(s);
  const VoResult ba = RunOn(simulator, s, RefineStrategy::kBundle, 5, true);
  const VoResult window = RunOn(simulator, s, RefineStrategy::kWindow, 5, true);
  ASSERT_EQ(ba.failed_pairs, 0);
  for (const PairEstimate& p : window.pairs) ASSERT_TRUE(p.window.solved) << p.window.failure;
  const auto [t, rot] = Distance(ba.world_from_cam, window.world_from_cam);
  EXPECT_LT(t, 1e-6);
  EXPECT_LT(rot, 1e-8);
}

// Tracks tie the pairs together: over 8 sequences of 15 pairs (300 rows, Gaussian 0.5 px, 30% outliers) the
// window (K = 5) lowers the mean per-pair error of two-view BA, and window_noise that of BA + inlier noise
// (measured: 5.5% and 8.5%; the two runs share their data, so the difference is far above its noise).
TEST(SlidingWindow, TracksLowerThePairError) {
  double ba = 0, window = 0, ba_noise = 0, window_noise = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const sim::Scenario s = TrackedKitti(0.5, 0.3, 16, seed);
    const sim::SequenceSimulator simulator(s);
    ba += MeanPairError(RunOn(simulator, s, RefineStrategy::kBundle), simulator);
    window += MeanPairError(RunOn(simulator, s, RefineStrategy::kWindow), simulator);
    ba_noise += MeanPairError(RunOn(simulator, s, RefineStrategy::kBundleNoise), simulator);
    window_noise += MeanPairError(RunOn(simulator, s, RefineStrategy::kWindowNoise), simulator);
  }
  std::printf("mean pair error: ba %.2f mm, window %.2f mm; ba_noise %.2f mm, window_noise %.2f mm\n",
              ba / 8e-3, window / 8e-3, ba_noise / 8e-3, window_noise / 8e-3);
  EXPECT_LT(window, 0.97 * ba);
  EXPECT_LT(window_noise, 0.97 * ba_noise);
}

// A track is a chain of temporal matches, and a wrong one joins two scene points: a track id that comes back
// after a pair without it (here pair 5's rows take the ids of tracks that ended in frame 3) starts new
// points, so the window gives exactly what it gives with fresh ids there.
TEST(SlidingWindow, ATrackThatSkippedAPairStartsANewPoint) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 9, 11);
  const sim::SequenceSimulator simulator(s);
  std::vector<std::vector<StereoMatch>> pairs(simulator.num_frames());
  for (int k = 1; k < simulator.num_frames(); ++k) pairs[k] = simulator.SimulatePair(k).matches;
  std::set<std::int64_t> later, ended;  // the tracks of pairs 4.., and those of pair 3 never seen again
  for (int k = 4; k < simulator.num_frames(); ++k)
    for (const StereoMatch& m : pairs[k]) later.insert(m.track);
  for (const StereoMatch& m : pairs[3])
    if (m.track >= 0 && !later.count(m.track)) ended.insert(m.track);
  ASSERT_GT(ended.size(), 20u);
  const auto run = [&](bool reuse_ended) {
    std::vector<std::vector<StereoMatch>> relabelled = pairs;
    auto next = ended.begin();
    for (StereoMatch& m : relabelled[5]) {
      if (m.track < 0) continue;
      m.track = reuse_ended && next != ended.end() ? *next++ : m.track + (std::int64_t{1} << 40);
    }
    VoConfig config;
    config.init.method = InitMethod::kMsac;
    config.refine.strategy = RefineStrategy::kWindow;
    return RunVo(
        simulator.num_frames(), [&](int k) { return relabelled[k]; }, s.rig, config);
  };
  const VoResult fresh = run(false), reused = run(true);
  for (const PairEstimate& p : reused.pairs) ASSERT_TRUE(p.window.solved) << p.window.failure;
  const auto [t, rot] = Distance(fresh.world_from_cam, reused.world_from_cam);
  EXPECT_LT(t, 1e-12);
  EXPECT_LT(rot, 1e-12);
  EXPECT_EQ(fresh.pairs[5].window.points, reused.pairs[5].window.points);
}

// The window's Cramer-Rao bound on the relative motion, against the pair's. Frame k's final estimate comes
// from the window of frames k-1 .. k+3 (frame k-1 its gauge, so that pose is the relative motion k-1 -> k):
// its bound is that window's Fisher information (all its tracks, points marginalised) inverted, the pair's
// the same for pair k's rows alone. On Gaussian noise both estimators sit at their bounds, so the measured
// ratio of the windowed to the two-view RMS error is the bounds' ratio: the window's gain is what the
// information allows.
TEST(SlidingWindow, ItsGainIsWhatItsCramerRaoBoundAllows) {
  const double sigma = 0.5;
  double bound_window = 0, bound_pair = 0, err_window = 0, err_pair = 0;
  int pairs = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const sim::Scenario s = TrackedKitti(sigma, 0.0, 16, seed);
    const sim::SequenceSimulator simulator(s);
    const int frames = simulator.num_frames();
    std::vector<sim::SimulatedPair> sim_pairs(frames);
    for (int k = 1; k < frames; ++k) sim_pairs[k] = simulator.SimulatePair(k);
    const std::vector<Rigid3>& truth = simulator.world_from_cam();
    const VoResult ba = RunOn(simulator, s, RefineStrategy::kBundle);
    const VoResult window = RunOn(simulator, s, RefineStrategy::kWindow);
    // The bound of the relative motion k-1 -> k from frames first .. last (pair k's rows alone when last =
    // k).
    const auto bound = [&](int first, int last) {
      WindowState state;
      for (int f = first; f <= last; ++f) state.cam_from_ref.push_back(truth[f].Inverse() * truth[first]);
      std::vector<WindowObservation> obs;
      std::map<std::int64_t, std::pair<int, int>> track_point;  // track -> (point, last frame)
      for (int k = first + 1; k <= last; ++k) {
        const sim::SimulatedPair& p = sim_pairs[k];
        for (size_t i = 0; i < p.matches.size(); ++i) {
          const sim::MatchTruth& t = p.truth[i];
          const int f = k - 1 - first;
          int point;
          const auto it = track_point.find(t.track);
          if (t.track >= 0 && it != track_point.end() && it->second.second == f) {
            point = it->second.first;
          } else {
            point = static_cast<int>(state.points.size());
            state.points.push_back(truth[first].Inverse() * truth[k - 1] * t.point_prev);
            obs.push_back(WindowObservation{point, f, t.clean_prev, 1.0});
          }
          obs.push_back(WindowObservation{point, f + 1, t.clean_curr, 1.0});
          if (t.track >= 0) track_point[t.track] = {point, f + 1};
        }
      }
      Eigen::MatrixXd info;
      EXPECT_TRUE(WindowInformation(obs, s.rig, Eigen::Matrix3d::Identity() / sigma, RobustLoss::Squared(),
                                    state, &info));
      const Eigen::MatrixXd cov = info.inverse();
      return cov.block<3, 3>(3, 3).trace();  // frame first + 1's translation: the relative motion's
    };
    for (int k = 1; k < frames; ++k) {
      bound_pair += bound(k - 1, k);
      bound_window += bound(k - 1, std::min(k + 3, frames - 1));
      const Rigid3 true_motion = truth[k].Inverse() * truth[k - 1];
      err_pair += std::pow(TranslationDistance(ba.pairs[k - 1].curr_from_prev, true_motion), 2);
      err_window += std::pow(TranslationDistance(window.pairs[k - 1].curr_from_prev, true_motion), 2);
      ++pairs;
    }
  }
  const double bound_ratio = std::sqrt(bound_window / bound_pair),
               measured_ratio = std::sqrt(err_window / err_pair);
  std::printf(
      "%d pairs: RMS translation error two-view %.3f mm (bound %.3f), window %.3f mm (bound %.3f); ratio "
      "%.3f, "
      "bound ratio %.3f\n",
      pairs, 1e3 * std::sqrt(err_pair / pairs), 1e3 * std::sqrt(bound_pair / pairs),
      1e3 * std::sqrt(err_window / pairs), 1e3 * std::sqrt(bound_window / pairs), measured_ratio,
      bound_ratio);
  EXPECT_NEAR(measured_ratio, bound_ratio, 0.06);
}

// A pair that fails brings no observations; the window after it holds fewer than four observations in its
// newest frame, so it reports why and leaves the poses as the pairs gave them.
TEST(SlidingWindow, AFailedPairLeavesThePosesAndSaysWhy) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 8, 9);
  const sim::SequenceSimulator simulator(s);
  VoConfig config;
  config.init.method = InitMethod::kMsac;
  config.refine.strategy = RefineStrategy::kWindow;
  const VoResult r = RunVo(
      simulator.num_frames(),
      [&](int k) {
        auto m = simulator.SimulatePair(k).matches;
        if (k == 4) m.resize(3);
        return m;
      },
      s.rig, config);
  EXPECT_EQ(r.failed_pairs, 1);
  EXPECT_FALSE(r.pairs[3].window.solved);
  EXPECT_NE(r.pairs[3].window.failure.find("frame 4"), std::string::npos) << r.pairs[3].window.failure;
  EXPECT_TRUE(r.pairs[4].window.solved) << r.pairs[4].window.failure;
  for (int k = 1; k < 8; ++k) EXPECT_TRUE(r.world_from_cam[k].translation.allFinite());
}

}  // namespace
}  // namespace noisevo
