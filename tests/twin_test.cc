// The twin of a sequence (sim/eval/twin_fit.h) and the points scene it is simulated in (sim/scenario.h ScenePoint):
// a noiseless points scene gives the exact projections and the exact motion, tracks share their observations
// bit for bit, the twin's geometry of a noiseless sequence is its truth, and a noise family the twin is simulated
// with comes back from the twin's fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/twin_fit.h"
#include "sim/simulator.h"
#include "sim/trajectory.h"

namespace noisevo {
namespace {

// A 30-frame KITTI-like car sequence with feature tracks: the "real" sequence the twins are made of.
sim::Scenario Base(double sigma, double rate) {
  sim::Scenario s;
  s.trajectory.frames = 30;
  s.scene.points_per_pair = 500;
  s.noise.sigma_px = sigma;
  s.outliers.rate = rate;
  s.outliers.weight_near_miss = 1;
  s.outliers.weight_wrong_disparity = 1;
  s.tracks.enabled = true;
  return s;
}

struct Sequence {
  std::vector<Rigid3> world_from_cam;
  std::vector<std::vector<StereoMatch>> pairs;
  std::vector<sim::SimulatedPair> simulated;
  std::vector<Rigid3> motions;
};

Sequence Simulate(const sim::SequenceSimulator& sim, std::uint64_t trial = 0) {
  Sequence q;
  q.world_from_cam = sim.world_from_cam();
  for (int k = 1; k < sim.num_frames(); ++k) {
    q.simulated.push_back(sim.SimulatePair(k, trial));
    q.pairs.push_back(q.simulated.back().matches);
    q.motions.push_back(q.simulated.back().curr_from_prev);
  }
  return q;
}

// The base sequence's rows as a points scene: its inliers' true points and tracks, its outliers' points with
// their kinds.
sim::Scenario PointsScenario(const sim::SequenceSimulator& base, const sim::NoiseOptions& noise,
                             bool with_outliers = true) {
  sim::Scenario s = base.scenario();
  s.trajectory.type = sim::TrajectoryType::kReplay;
  s.trajectory.replay_world_from_cam = base.world_from_cam();
  s.trajectory.frames = base.num_frames();
  s.tracks.enabled = false;
  s.scene.type = sim::SceneType::kPoints;
  s.noise = noise;
  std::map<std::int64_t, Eigen::Vector3d> track_point;  // a track's rows share one point (its first row's)
  for (int k = 1; k < base.num_frames(); ++k) {
    const sim::SimulatedPair p = base.SimulatePair(k);
    for (const sim::MatchTruth& t : p.truth) {
      if (t.kind == sim::OutlierKind::kCluster || (!t.inlier && !with_outliers)) continue;
      const std::int64_t track = t.inlier ? t.track : -1;
      Eigen::Vector3d world = base.world_from_cam()[k - 1] * t.point_prev;
      if (track >= 0) world = track_point.emplace(track, world).first->second;
      s.scene.points.push_back({k, track, world, t.kind});
    }
  }
  return s;
}

TEST(PointsScene, NoiselessRowsAreTheExactProjectionsAndGiveTheExactMotion) {
  const sim::SequenceSimulator base(Base(0.5, 0.2));
  sim::NoiseOptions none;
  none.sigma_px = 0;
  // Without the outliers: a near miss of 2 px sits inside MSAC's threshold and moves the estimate by a mm.
  const sim::SequenceSimulator twin(PointsScenario(base, none, false));
  const sim::TrueStereoCamera& camera = twin.camera();
  int tracked = 0;
  for (int k = 1; k < twin.num_frames(); ++k) {
    const sim::SimulatedPair p = twin.SimulatePair(k);
    const sim::SimulatedPair b = base.SimulatePair(k);
    ASSERT_EQ(static_cast<long>(p.matches.size()), std::count_if(b.truth.begin(), b.truth.end(), [](const sim::MatchTruth& t) {
                return t.inlier;
              }));  // every row of the file, in its order
    for (size_t i = 0, j = 0; i < p.matches.size(); ++i, ++j) {
      while (!b.truth[j].inlier) ++j;
      ASSERT_TRUE(p.truth[i].inlier);
      const Eigen::Vector3d Y = p.truth[i].point_prev;
      EXPECT_LT((p.matches[i].prev - camera.Project(Y)).norm(), 1e-9);
      EXPECT_LT((p.matches[i].curr - camera.Project(p.curr_from_prev * Y)).norm(), 1e-6);
      EXPECT_LT((Y - b.truth[j].point_prev).norm(), 1e-9);
      tracked += p.matches[i].track >= 0;
    }
  }
  EXPECT_GT(tracked, 1000);
  VoConfig config;
  config.init.method = InitMethod::kMsac;
  config.refine.strategy = RefineStrategy::kBundle;
  const VoResult r = RunVo(
      twin.num_frames(), [&](int k) { return twin.SimulatePair(k).matches; }, twin.nominal_rig(), config);
  for (int k = 1; k < twin.num_frames(); ++k) {
    const Rigid3 truth = sim::CurrFromPrev(twin.world_from_cam(), k);
    EXPECT_LT(TranslationDistance(r.pairs[k - 1].curr_from_prev, truth), 1e-9) << "pair " << k;
    EXPECT_LT(RotationDistance(r.pairs[k - 1].curr_from_prev, truth), 1e-10) << "pair " << k;
  }
}

TEST(PointsScene, ATracksFrameKMeasurementIsTheSameInBothPairsAndTrialsDiffer) {
  const sim::SequenceSimulator base(Base(0.5, 0.2));
  sim::NoiseOptions noise;
  noise.sigma_px = 0.5;
  const sim::SequenceSimulator twin(PointsScenario(base, noise));
  for (std::uint64_t trial : {0, 1}) {
    const sim::SimulatedPair a = twin.SimulatePair(10, trial), b = twin.SimulatePair(11, trial);
    std::map<std::int64_t, Eigen::Vector3d> curr;
    for (const StereoMatch& m : a.matches)
      if (m.track >= 0) curr[m.track] = m.curr;
    int shared = 0;
    for (const StereoMatch& m : b.matches) {
      if (m.track < 0 || !curr.count(m.track)) continue;
      EXPECT_EQ(m.prev, curr[m.track]);  // bit for bit: the track's stream for frame 10
      ++shared;
    }
    EXPECT_GT(shared, 100);
  }
  EXPECT_NE(twin.SimulatePair(10, 0).matches[0].curr, twin.SimulatePair(10, 1).matches[0].curr);
}

TEST(PointsScene, APointBehindACameraOrAPairOutsideTheTrajectoryIsRefused) {
  const sim::SequenceSimulator base(Base(0.5, 0.2));
  sim::Scenario s = PointsScenario(base, sim::NoiseOptions{});
  s.scene.points[3].pair = s.trajectory.frames;  // pairs are 1 .. frames - 1
  EXPECT_NE(sim::CheckScenario(s).find("scene.points_file"), std::string::npos);
  EXPECT_THROW(sim::SequenceSimulator{s}, std::invalid_argument);
  s = PointsScenario(base, sim::NoiseOptions{});
  s.scene.points[3].world = base.world_from_cam()[s.scene.points[3].pair - 1] * Eigen::Vector3d(0, 0, -5);
  try {
    const sim::SequenceSimulator refused(s);
    ADD_FAILURE() << "a point behind the camera was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 4"), std::string::npos) << e.what();
  }
  s.scene.points.clear();
  EXPECT_NE(sim::CheckScenario(s).find("scene.points_file"), std::string::npos);
}

TEST(TwinGeometry, TheTwinOfANoiselessSequenceIsItsTruth) {
  sim::Scenario b = Base(0.0, 0.2);
  b.outliers.weight_near_miss = b.outliers.weight_wrong_disparity = 0;  // uniform: far from any inlier's geometry
  const sim::SequenceSimulator base(b);
  const Sequence q = Simulate(base);
  const eval::TwinGeometry g = eval::BuildTwinGeometry(base.nominal_rig(), q.world_from_cam, q.pairs, q.motions, {});
  int rows = 0, inliers = 0;
  std::map<std::int64_t, int> pairs_of_track;
  for (const sim::SimulatedPair& p : q.simulated)
    for (const sim::MatchTruth& t : p.truth) {
      ++rows;
      inliers += t.inlier;
      if (t.inlier && t.track >= 0) ++pairs_of_track[t.track];
    }
  int tracks = 0;
  for (const auto& [id, n] : pairs_of_track) tracks += n >= 2;
  EXPECT_EQ(g.rows, rows);
  EXPECT_EQ(g.dropped, 0);
  // Exact rows: every inlier within the cut; an outlier within it would have to land on its own epipolar
  // geometry by chance.
  EXPECT_GE(g.inliers, inliers);
  EXPECT_LE(g.inliers, inliers + 3);
  // A simulated track can skip a pair (sim/simulator.h); the twin's then restarts it, as the window does.
  EXPECT_GE(g.tracks, tracks);
  EXPECT_LE(g.tracks, tracks + tracks / 100);
  EXPECT_LT(g.median_residual_estimated_px, 1e-6);
  // A track's rows give one point, bit for bit (the points file refuses anything else).
  std::map<std::int64_t, Eigen::Vector3d> point_of_track;
  for (const sim::ScenePoint& sp : g.points)
    if (sp.track >= 0) {
      EXPECT_EQ(point_of_track.emplace(sp.track, sp.world).first->second, sp.world);
    }
  // Every inlier's point is the truth's (the rows are kept in order: none was dropped).
  ASSERT_EQ(static_cast<int>(g.points.size()), rows);
  size_t i = 0;
  for (size_t p = 0; p < q.simulated.size(); ++p)
    for (const sim::MatchTruth& t : q.simulated[p].truth) {
      const sim::ScenePoint& sp = g.points[i++];
      EXPECT_EQ(sp.pair, static_cast<int>(p) + 1);
      if (t.inlier) {
        EXPECT_LT((sp.world - q.world_from_cam[p] * t.point_prev).norm(), 1e-6);
      }
    }
}

// The outliers' kinds come back from their residual's shape under the true motion: a sequence with one kind of
// outlier only and exact inliers. A wrong disparity moves uR alone, so its two-view residual is mostly in the uR
// components; a near miss moves the whole match a few px; a uniform one lands anywhere. An outlier within the cut
// is an inlier to the twin, as to any estimator (measured: 56% of the near misses, 16% of the wrong disparities):
// of the rest, the share given their own kind (measured 0.97, 1.00, 0.65; the wrong disparities' others are
// near misses, 26%, and uniform, 8%), within a margin of a few points.
TEST(TwinGeometry, EachOutlierKindComesBackFromItsResidualsShape) {
  for (sim::OutlierKind kind : {sim::OutlierKind::kUniform, sim::OutlierKind::kNearMiss, sim::OutlierKind::kWrongDisparity}) {
    sim::Scenario b = Base(0.0, 0.3);
    b.outliers.weight_uniform = kind == sim::OutlierKind::kUniform;
    b.outliers.weight_near_miss = kind == sim::OutlierKind::kNearMiss;
    b.outliers.weight_wrong_disparity = kind == sim::OutlierKind::kWrongDisparity;
    b.outliers.weight_cluster = 0;
    const sim::SequenceSimulator base(b);
    const Sequence q = Simulate(base);
    const eval::TwinGeometry g = eval::BuildTwinGeometry(base.nominal_rig(), q.world_from_cam, q.pairs, q.motions, {});
    int outliers = 0;
    for (const sim::SimulatedPair& p : q.simulated)
      for (const sim::MatchTruth& t : p.truth) outliers += !t.inlier;
    const int as_kind = kind == sim::OutlierKind::kUniform    ? g.uniform
                        : kind == sim::OutlierKind::kNearMiss ? g.near_miss
                                                              : g.wrong_disparity;
    const int found = g.uniform + g.near_miss + g.wrong_disparity;
    std::printf("%s: %d outliers, the twin's %d uniform, %d near miss, %d wrong disparity\n", sim::ToString(kind),
                outliers, g.uniform, g.near_miss, g.wrong_disparity);
    ASSERT_GT(outliers, 100);
    const double share = static_cast<double>(as_kind) / found;
    if (kind == sim::OutlierKind::kUniform) {
      EXPECT_GE(found, 0.95 * outliers);  // far from their rows' geometry: outside the cut
      EXPECT_GE(share, 0.93);
    } else if (kind == sim::OutlierKind::kNearMiss) {
      EXPECT_GE(share, 0.97);
    } else {
      EXPECT_GE(share, 0.58);
      EXPECT_GE(g.wrong_disparity, 2 * g.uniform);
    }
  }
}

// The twin simulated with a known noise (a family, a radial gain), its geometry rebuilt from the simulated rows and
// its noise fitted again: the family, the centre's sigma and the gain come back.
struct FamilyCase {
  sim::NoiseDistribution distribution;
  double sigma, gain, fraction, factor;
  const char* family;
};

TEST(TwinNoise, AFittedFamilyComesBackFromATwinSimulatedWithIt) {
  const sim::SequenceSimulator base(Base(0.3, 0.1));
  for (const FamilyCase& c : {FamilyCase{sim::NoiseDistribution::kGaussian, 0.3, 1.0, 0, 1, "gaussian"},
                              FamilyCase{sim::NoiseDistribution::kLaplace, 0.4, 0.0, 0, 1, "laplace"},
                              FamilyCase{sim::NoiseDistribution::kGaussianMixture, 0.15, 2.0, 0.15, 4.5,
                                         "gaussian_mixture"}}) {
    SCOPED_TRACE(c.family);
    sim::NoiseOptions noise;
    noise.distribution = c.distribution;
    noise.sigma_px = c.sigma;
    noise.radial_gain = c.gain;
    noise.mixture_fraction = c.fraction;
    noise.mixture_factor = c.factor;
    const sim::SequenceSimulator twin(PointsScenario(base, noise));
    const Sequence q = Simulate(twin, 7);
    const eval::TwinGeometry g = eval::BuildTwinGeometry(twin.nominal_rig(), q.world_from_cam, q.pairs, q.motions, {});
    const eval::TwinNoise start = eval::FitTwinNoise(twin.nominal_rig(), g, 3.0);
    const eval::TwinNoiseCalibration calibrated = eval::CalibrateTwinNoise(twin.scenario(), g, start, {}, 1);
    const eval::TwinNoise& fit = calibrated.chosen;
    EXPECT_EQ(fit.family.distribution, c.distribution) << fit.family.Name();
    EXPECT_NEAR(fit.noise.sigma_px, c.sigma, 0.1 * c.sigma);
    EXPECT_NEAR(fit.noise.radial_gain, c.gain, 0.25 + 0.15 * c.gain);
    if (c.distribution == sim::NoiseDistribution::kGaussianMixture) {
      EXPECT_NEAR(fit.noise.mixture_fraction, c.fraction, 0.05);
      EXPECT_NEAR(fit.noise.mixture_factor, c.factor, 1.0);
    }
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::sqrt((*fit.noise.covariance_px2)(i, i)), c.sigma, 0.15 * c.sigma);
  }
}

}  // namespace
}  // namespace noisevo
