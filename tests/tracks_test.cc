// Feature tracks across frames (sim/scenario.h TrackOptions): consecutive pairs share observations exactly, the
// tracks' lengths follow the configured geometric law where nothing cuts them, the rows stay the scenario's
// (count, outlier share, noise), and everything is deterministic in (seed, frame, trial).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "sim/simulator.h"

namespace noisevo::sim {
namespace {

Scenario Tracked(double mean_length) {
  Scenario s;  // KITTI rig; a hand-held camera in a random scene: points rarely leave the view
  s.trajectory.type = TrajectoryType::kHandheld;
  s.trajectory.frames = 40;
  s.trajectory.step_m = 0.01;
  s.trajectory.rot_step_deg = 0.05;
  s.scene.type = SceneType::kRandom;
  s.scene.min_depth_m = 4;
  s.scene.max_depth_m = 40;
  s.scene.points_per_pair = 400;
  s.noise.sigma_px = 0.5;
  s.outliers.rate = 0.2;
  s.tracks.enabled = true;
  s.tracks.mean_length = mean_length;
  return s;
}

TEST(Tracks, ConsecutivePairsShareEachTrackedObservationExactly) {
  const SequenceSimulator sim(Tracked(8));
  const SimulatedPair a = sim.SimulatePair(10), b = sim.SimulatePair(11);
  std::map<std::int64_t, Eigen::Vector3d> curr_of_a;
  for (size_t i = 0; i < a.matches.size(); ++i)
    if (a.truth[i].track >= 0) curr_of_a[a.truth[i].track] = a.matches[i].curr;
  int shared = 0;
  for (size_t i = 0; i < b.matches.size(); ++i) {
    const auto it = curr_of_a.find(b.truth[i].track);
    if (b.truth[i].track < 0 || it == curr_of_a.end()) continue;
    ++shared;
    EXPECT_EQ(b.matches[i].prev, it->second);  // the frame-10 measurement, noise and all, bit for bit
  }
  // Of the ~320 inliers of pair 10, a track of mean length 8 continues into pair 11 with probability 6/7.
  EXPECT_GT(shared, 200);
  EXPECT_EQ(static_cast<int>(a.matches.size()), 400);
}

TEST(Tracks, LengthsFollowTheGeometricLawWhenNothingCutsThem) {
  // Count, for every track, the pairs it appears in over the whole sequence: its length is that + 1. Tracks
  // born in the first and last cap frames are cut by the sequence ends, so only births in the middle count.
  const double m = 5;
  const SequenceSimulator sim(Tracked(m));
  std::map<std::int64_t, int> pairs_of;
  for (int k = 1; k < sim.num_frames(); ++k)
    for (const SequenceSimulator::Track& t : sim.TracksOfPair(k)) ++pairs_of[t.id];
  double sum = 0, sum_sq = 0;
  int n = 0;
  const int cap = static_cast<int>(std::ceil(4 * m));
  for (const auto& [id, count] : pairs_of) {
    const int birth = static_cast<int>(id >> 20);
    if (birth < 1 || birth + cap >= sim.num_frames()) continue;
    sum += count + 1, sum_sq += (count + 1.0) * (count + 1.0), ++n;
  }
  ASSERT_GT(n, 500);
  // E[L] = m for L - 2 ~ Geometric(1 / (m - 1)) capped at 4m (a 1.7% truncation at m = 5: E = 4.93); sd of L is
  // sqrt((m - 2)(m - 1)) = 3.5, so the mean of n > 500 has SE < 0.16; leaving the view shortens a few.
  // Bounded at 4 standard errors of the sample (about 0.2 at n = 4365; measured 4.903, 0.5 SE off).
  const double mean = sum / n, se = std::sqrt((sum_sq / n - mean * mean) / (n - 1));
  std::printf("mean track length %.3f +- %.3f (SE) over %d tracks\n", mean, se, n);
  EXPECT_LT(se, 0.08);
  EXPECT_NEAR(mean, 4.93, 4 * se);
}

TEST(Tracks, RowsKeepTheScenariosCountOutlierShareAndNoise) {
  const SequenceSimulator sim(Tracked(8));
  int rows = 0, outliers = 0, tracked = 0;
  double sq = 0;
  int sq_n = 0;
  for (int k = 1; k < 30; ++k) {
    const SimulatedPair p = sim.SimulatePair(k);
    rows += static_cast<int>(p.matches.size());
    for (size_t i = 0; i < p.matches.size(); ++i) {
      if (!p.truth[i].inlier) {
        ++outliers;
        continue;
      }
      tracked += p.truth[i].track >= 0;
      sq += (p.matches[i].prev - p.truth[i].clean_prev).squaredNorm();
      sq_n += 3;
    }
  }
  EXPECT_EQ(rows, 29 * 400);
  // Binomial(11600, 0.2): sd 43; 4 sd.
  EXPECT_NEAR(outliers, 0.2 * rows, 4 * std::sqrt(rows * 0.2 * 0.8));
  EXPECT_GT(tracked, 0.9 * (rows - outliers));  // almost every inlier comes from a track
  // sigma^2 = 0.25 per coordinate over ~28000 draws: chi-square relative sd sqrt(2 / n) < 1%; 4%.
  EXPECT_NEAR(sq / sq_n, 0.25, 0.01);
}

TEST(Tracks, DeterministicInSeedFrameAndTrial) {
  const SequenceSimulator a(Tracked(8)), b(Tracked(8));
  const SimulatedPair a5 = a.SimulatePair(5, 2);
  b.SimulatePair(3, 2);  // order does not matter
  const SimulatedPair b5 = b.SimulatePair(5, 2);
  ASSERT_EQ(a5.matches.size(), b5.matches.size());
  for (size_t i = 0; i < a5.matches.size(); ++i) {
    EXPECT_EQ(a5.matches[i].prev, b5.matches[i].prev);
    EXPECT_EQ(a5.matches[i].curr, b5.matches[i].curr);
  }
  const SimulatedPair other = a.SimulatePair(5, 3);
  EXPECT_NE(a5.matches[0].prev, other.matches[0].prev);
}

TEST(Tracks, OffByDefaultAndChecked) {
  Scenario s;
  EXPECT_FALSE(s.tracks.enabled);
  s.tracks.enabled = true;
  s.tracks.mean_length = 1.5;
  EXPECT_NE(CheckScenario(s).find("tracks.mean_length"), std::string::npos);
  s.tracks.mean_length = 2;  // a million rows a pair with tracks of 2 frames: 2.1 million births a frame
  s.scene.points_per_pair = 1000000;
  EXPECT_NE(CheckScenario(s).find("2^20 track births"), std::string::npos);
  s.tracks.mean_length = 5.2;
  EXPECT_EQ(CheckScenario(s), "");
}

}  // namespace
}  // namespace noisevo::sim
