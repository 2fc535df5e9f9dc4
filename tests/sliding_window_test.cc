// The sliding window in the VO loop (vo/sliding_window.h, RunVo with --refine window / window_noise): exact
// data stays exact, a window of two frames and a window without tracks both reduce to two-view BA (each
// pair's points are seen in its two frames only), tracks lower the drift on a simulated sequence, and a
// failed pair leaves the window's poses as the pairs gave them.
#include "estimators/vo/sliding_window.h"

#include <gtest/gtest.h>

#include <functional>

#include <cmath>
#include <map>
#include <set>

#include "estimators/geometry/rigid3.h"
#include "estimators/geometry/so3.h"
#include "estimators/refine/levenberg_marquardt.h"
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

// MSAC + `strategy` over the simulated sequence, each pair's rows first given to `edit(k, rows)` (if any).
VoResult RunEdited(const sim::SequenceSimulator& simulator, const sim::Scenario& s, RefineStrategy strategy,
                   int window_frames, const std::function<void(int, std::vector<StereoMatch>&)>& edit) {
  VoConfig config;
  config.init.method = InitMethod::kMsac;
  config.refine.strategy = strategy;
  config.refine.window_frames = window_frames;
  return RunVo(
      simulator.num_frames(),
      [&](int k) {
        std::vector<StereoMatch> m = simulator.SimulatePair(k).matches;
        if (edit) edit(k, m);
        return m;
      },
      s.rig, config);
}

VoResult RunOn(const sim::SequenceSimulator& simulator, const sim::Scenario& s, RefineStrategy strategy,
               int window_frames = 5, bool drop_tracks = false) {
  return RunEdited(simulator, s, strategy, window_frames, [&](int, std::vector<StereoMatch>& m) {
    if (drop_tracks)
      for (StereoMatch& r : m) r.track = -1;
  });
}

// The error of a pose in the (w, t) tangent: R = Exp(w) R_true, t = Exp(w) t_true + dt.
Vector6d PoseError(const Rigid3& estimate, const Rigid3& truth) {
  const Eigen::Quaterniond dq = estimate.rotation * truth.rotation.conjugate();
  Vector6d e;
  e << LogQuaternion(dq), estimate.translation - dq * truth.translation;
  return e;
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

// The window's trajectory is two-view BA's on the same sequence: every window solved, every pose within
// `t_tol` m and `rot_tol` rad.
void ExpectTheWindowIsTwoViewBa(std::uint64_t seed, int window_frames, bool drop_tracks, double t_tol,
                                double rot_tol) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 10, seed);
  const sim::SequenceSimulator simulator(s);
  const VoResult ba = RunOn(simulator, s, RefineStrategy::kBundle, window_frames, drop_tracks);
  const VoResult window = RunOn(simulator, s, RefineStrategy::kWindow, window_frames, drop_tracks);
  ASSERT_EQ(ba.failed_pairs, 0);
  for (const PairEstimate& p : window.pairs) ASSERT_TRUE(p.window.solved) << p.window.failure;
  const auto [t, rot] = Distance(ba.world_from_cam, window.world_from_cam);
  EXPECT_LT(t, t_tol);
  EXPECT_LT(rot, rot_tol);
}

// A window of two frames holds one pair: its minimum is the pair's two-view BA, where the window starts.
TEST(SlidingWindow, WindowOfTwoIsTwoViewBa) { ExpectTheWindowIsTwoViewBa(5, 2, false, 1e-7, 1e-9); }

// Without tracks every point is seen by one pair only, so the window's problem separates into its pairs'
// two-view BAs (the gauge fixed at the pair's first frame): the window gives the chained two-view BA.
TEST(SlidingWindow, WithoutTracksTheWindowIsChainedTwoViewBa) {
  ExpectTheWindowIsTwoViewBa(7, 5, true, 1e-6, 1e-8);
}

// Tracks tie the pairs together: over 8 sequences of 15 pairs (300 rows, Gaussian 0.5 px, 30% outliers) the
// window (K = 5) lowers the mean per-pair error of two-view BA, and window_noise that of BA + inlier noise
// (measured: 7.3% and 15%; the two runs share their data, so the difference is far above its noise).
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

// The Cramer-Rao bound (trace, m^2) of pair j's relative translation (frames j-1 -> j) from the inlier rows
// of pairs first+1 .. last, their tracks joined as the window joins them, the points marginalised, frame
// `first` the gauge; the relative motion's error carried from (pose j-1, pose j)'s by central differences in
// their tangents. Gaussian noise sigma on every coordinate.
double RelativeTranslationBound(const StereoRig& rig, const std::vector<sim::SimulatedPair>& sim_pairs,
                                const std::vector<Rigid3>& truth, double sigma, int first, int last, int j) {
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
  EXPECT_TRUE(
      WindowInformation(obs, rig, Eigen::Matrix3d::Identity() / sigma, RobustLoss::Squared(), state, &info));
  const Eigen::MatrixXd cov = info.inverse();
  // The relative motion's error against (pose j-1, pose j)'s, by central differences in their tangents.
  const int a = j - 1 - first, b = j - first;
  const Rigid3 rel = state.cam_from_ref[b] * state.cam_from_ref[a].Inverse();
  Eigen::Matrix<double, 6, 12> J;
  for (int d = 0; d < 12; ++d) {
    const double h = 1e-6;
    Vector6d step = Vector6d::Zero();
    step(d % 6) = h;
    Rigid3 plus[2] = {state.cam_from_ref[a], state.cam_from_ref[b]}, minus[2] = {plus[0], plus[1]};
    Rigid3& p = plus[d / 6];
    Rigid3& m = minus[d / 6];
    lm::Perturb(p.rotation, p.translation, step, &p.rotation, &p.translation);
    lm::Perturb(m.rotation, m.translation, -step, &m.rotation, &m.translation);
    J.col(d) = (PoseError(plus[1] * plus[0].Inverse(), rel) - PoseError(minus[1] * minus[0].Inverse(), rel)) /
               (2 * h);
  }
  Eigen::Matrix<double, 12, 12> C = Eigen::Matrix<double, 12, 12>::Zero();  // pose 0 (the gauge) is exact
  for (int u = 0; u < 2; ++u)
    for (int v = 0; v < 2; ++v)
      if ((u ? b : a) > 0 && (v ? b : a) > 0)
        C.block<6, 6>(6 * u, 6 * v) = cov.block<6, 6>(6 * ((u ? b : a) - 1), 6 * ((v ? b : a) - 1));
  return (J * C * J.transpose()).block<3, 3>(3, 3).trace();
}

// The window's Cramer-Rao bound on the relative motion, against the pair's. Pair j's output motion comes from
// the window whose newest frame is j + lag (K = 5, lag 1: frames j-3 .. j+1, fewer at the sequence's ends):
// its bound is that window's Fisher information (all its tracks, points marginalised, the oldest frame the
// gauge) inverted and carried to the relative motion j-1 -> j; the pair's is the same for pair j's rows
// alone. On Gaussian noise both estimators sit at their bounds, so the measured ratio of the windowed to the
// two-view RMS error is the bounds' ratio: the window's gain is what the information allows.
TEST(SlidingWindow, ItsGainIsWhatItsCramerRaoBoundAllows) {
  const double sigma = 0.5;
  const int K = 5, lag = SlidingWindow::OutputLag(K);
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
    const VoResult window = RunOn(simulator, s, RefineStrategy::kWindow, K);
    const auto bound = [&](int first, int last, int j) {
      return RelativeTranslationBound(s.rig, sim_pairs, truth, sigma, first, last, j);
    };
    for (int j = 1; j < frames; ++j) {
      const int newest = std::min(j + lag, frames - 1);
      bound_pair += bound(j - 1, j, j);
      bound_window += bound(std::max(0, newest - K + 1), newest, j);
      const Rigid3 true_motion = truth[j].Inverse() * truth[j - 1];
      err_pair += std::pow(TranslationDistance(ba.pairs[j - 1].curr_from_prev, true_motion), 2);
      err_window += std::pow(TranslationDistance(window.pairs[j - 1].curr_from_prev, true_motion), 2);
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
  EXPECT_NEAR(measured_ratio, bound_ratio, 0.05);
}

// The bound on a pair's relative translation with P frames before it and F after (docs/refinement.md's
// table): frames on either side lower it, the middle of five frames more than their end, and no window gains
// more than the information of the whole sequence. 6 sequences of 26 frames, the pairs 9 .. 17 (8 frames
// either side).
TEST(SlidingWindow, TheBoundByFramesBeforeAndAfterThePair) {
  const double sigma = 0.5;
  const std::vector<std::pair<int, int>> placements = {{0, 0}, {0, 1}, {1, 0}, {0, 3}, {1, 2},
                                                       {2, 1}, {3, 0}, {4, 3}, {8, 8}};
  std::vector<double> sum(placements.size(), 0.0);
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const sim::Scenario s = TrackedKitti(sigma, 0.0, 26, seed);
    const sim::SequenceSimulator simulator(s);
    std::vector<sim::SimulatedPair> sim_pairs(simulator.num_frames());
    for (int k = 1; k < simulator.num_frames(); ++k) sim_pairs[k] = simulator.SimulatePair(k);
    for (int j = 9; j + 8 < simulator.num_frames(); ++j, ++n)
      for (size_t i = 0; i < placements.size(); ++i)
        sum[i] += RelativeTranslationBound(s.rig, sim_pairs, simulator.world_from_cam(), sigma,
                                           j - 1 - placements[i].first, j + placements[i].second, j);
  }
  std::vector<double> rms(placements.size());
  for (size_t i = 0; i < placements.size(); ++i) {
    rms[i] = 1e3 * std::sqrt(sum[i] / n);
    std::printf("frames before %d, after %d: RMS bound %.3f mm (%.3f of two-view BA's)\n",
                placements[i].first, placements[i].second, rms[i], rms[i] / rms[0]);
  }
  for (size_t i = 1; i < placements.size(); ++i) EXPECT_LT(rms[i], rms[0]);
  EXPECT_LT(rms[5], rms[3]);        // (2, 1), the middle of K = 5, below (0, 3), its end
  EXPECT_LT(rms[8], rms[5]);        // more frames: lower still
  EXPECT_GT(rms[8], 0.8 * rms[0]);  // but a window gains at most ~13% per pair on these tracks
}

// A track id that does not name one feature (here every row of every pair claims track 0, as a buggy front
// end might) joins nothing: a point continues only through the identical frame-k measurement, so the window
// stays two-view BA's chain (the ids were first trusted alone, and this gave a 45% KITTI error instead of
// 0.03%).
TEST(SlidingWindow, TrackIdsThatNameNoOneFeatureJoinNothing) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 10, 7);
  const sim::SequenceSimulator simulator(s);
  const VoResult one_id = RunEdited(simulator, s, RefineStrategy::kWindow, 5, [](int, std::vector<StereoMatch>& m) {
    for (StereoMatch& r : m) r.track = 0;
  });
  const VoResult no_tracks = RunOn(simulator, s, RefineStrategy::kWindow, 5, true);
  for (const PairEstimate& p : one_id.pairs) ASSERT_TRUE(p.window.solved) << p.window.failure;
  const auto [t, rot] = Distance(one_id.world_from_cam, no_tracks.world_from_cam);
  EXPECT_LT(t, 1e-6);
  EXPECT_LT(rot, 1e-8);
}

// A pair that fails brings no observations; the window after it holds fewer than four observations in its
// newest frame, so it reports why and leaves the poses as the pairs gave them.
TEST(SlidingWindow, AFailedPairLeavesThePosesAndSaysWhy) {
  const sim::Scenario s = TrackedKitti(0.5, 0.3, 8, 9);
  const sim::SequenceSimulator simulator(s);
  const VoResult r = RunEdited(simulator, s, RefineStrategy::kWindow, 5, [](int k, std::vector<StereoMatch>& m) {
    if (k == 4) m.resize(3);
  });
  EXPECT_EQ(r.failed_pairs, 1);
  EXPECT_FALSE(r.pairs[3].window.solved);
  EXPECT_NE(r.pairs[3].window.failure.find("pair 4"), std::string::npos) << r.pairs[3].window.failure;
  EXPECT_TRUE(r.pairs[4].window.solved) << r.pairs[4].window.failure;
  for (int k = 1; k < 8; ++k) EXPECT_TRUE(r.world_from_cam[k].translation.allFinite());
  // The failed pair links nothing, so no later window spans it (its motion would be free there: a window of
  // frames 3..7 once drifted 4.9 m along it on real KITTI 01). Every other pair is as good as without the gap.
  const VoResult whole = RunOn(simulator, s, RefineStrategy::kWindow);
  const std::vector<Rigid3>& truth = simulator.world_from_cam();
  for (int k = 1; k < 8; ++k) {
    if (k == 4) continue;
    const Rigid3 true_motion = truth[k].Inverse() * truth[k - 1];
    const double gap_error = TranslationDistance(r.pairs[k - 1].curr_from_prev, true_motion);
    const double whole_error = TranslationDistance(whole.pairs[k - 1].curr_from_prev, true_motion);
    EXPECT_LT(gap_error, 2 * whole_error + 0.002) << "pair " << k;
  }
}

}  // namespace
}  // namespace noisevo
