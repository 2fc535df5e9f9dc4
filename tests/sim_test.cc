// Known-answer and statistical tests of the simulator. Every statistical bound is derived in a comment; seeds
// are fixed so a failure replays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "estimators/geometry/so3.h"
#include "estimators/geometry/two_view_point.h"
#include "sim/calibration_error.h"
#include "sim/inlier_noise.h"
#include "sim/simulator.h"
#include "sim/trajectory.h"

namespace noisevo::sim {
namespace {

Scenario Quiet(SceneType scene = SceneType::kRandom) {
  Scenario s;
  s.trajectory.frames = 6;
  s.scene.type = scene;
  s.scene.points_per_pair = 500;
  s.noise.sigma_px = 0.0;
  s.outliers.rate = 0.0;
  return s;
}

// Per-axis noise (measured - clean) of the inlier rows of a few pairs, prev and curr together.
std::vector<Eigen::Vector3d> InlierNoise(const SequenceSimulator& sim, int pairs) {
  std::vector<Eigen::Vector3d> e;
  for (int k = 1; k <= pairs; ++k) {
    const SimulatedPair p = sim.SimulatePair(k);
    for (size_t i = 0; i < p.matches.size(); ++i) {
      if (!p.truth[i].inlier) continue;
      e.push_back(p.matches[i].prev - p.truth[i].clean_prev);
      e.push_back(p.matches[i].curr - p.truth[i].clean_curr);
    }
  }
  return e;
}

TEST(Simulator, ZeroNoiseRowsReprojectExactlyUnderTheTrueMotion) {
  for (TrajectoryType traj : {TrajectoryType::kCar, TrajectoryType::kHandheld}) {
    for (SceneType scene : {SceneType::kRandom, SceneType::kStreet}) {
      Scenario s = Quiet(scene);
      s.trajectory.type = traj;
      if (traj == TrajectoryType::kHandheld) {
        s.rig = TsukubaRig();
        s.scene.min_depth_m = 1.0;
        s.scene.max_depth_m = 8.0;
        s.scene.left_facade_m = s.scene.right_facade_m = 3.0;
        s.scene.camera_height_m = 1.0;
      }
      const SequenceSimulator sim(s);
      for (int k = 1; k < sim.num_frames(); ++k) {
        const SimulatedPair p = sim.SimulatePair(k);
        ASSERT_EQ(p.matches.size(), 500u);
        for (size_t i = 0; i < p.matches.size(); ++i) {
          const StereoMatch& m = p.matches[i];
          ASSERT_TRUE(p.truth[i].inlier);
          EXPECT_LT((m.prev - s.rig.Project(p.truth[i].point_prev)).norm(), 1e-9);
          Eigen::Vector3d Y;
          ASSERT_TRUE(s.rig.Triangulate(m.prev, &Y));
          EXPECT_LT((m.curr - s.rig.Project(p.curr_from_prev * Y)).norm(), 1e-9);
          // Seen in both images of both frames, inside the depth range.
          EXPECT_TRUE(s.rig.InBothImages(m.prev) && s.rig.InBothImages(m.curr));
          EXPECT_GE(Y.z(), s.scene.min_depth_m - 1e-9);
          EXPECT_LE((p.curr_from_prev * Y).z(), s.scene.max_depth_m + 1e-9);
        }
      }
    }
  }
}

TEST(Simulator, TheMotionIsTheTrajectorysRelativePose) {
  const SequenceSimulator sim(Quiet());
  for (int k = 1; k < sim.num_frames(); ++k) {
    const Rigid3 expected = sim.world_from_cam()[k].Inverse() * sim.world_from_cam()[k - 1];
    EXPECT_LT(RotationDistance(sim.SimulatePair(k).curr_from_prev, expected), 1e-15);
  }
}

TEST(Simulator, StreetPointsLieOnTheRoadOrAFacade) {
  const Scenario s = Quiet(SceneType::kStreet);
  const SequenceSimulator sim(s);
  const SimulatedPair p = sim.SimulatePair(1);
  int road = 0;
  for (const MatchTruth& t : p.truth) {
    const Eigen::Vector3d& Y = t.point_prev;
    const bool on_road = std::abs(Y.y() - s.scene.camera_height_m) < 1e-9;
    const bool on_facade =
        std::abs(Y.x() + s.scene.left_facade_m) < 1e-9 || std::abs(Y.x() - s.scene.right_facade_m) < 1e-9;
    EXPECT_TRUE(on_road || on_facade) << Y.transpose();
    road += on_road;
  }
  EXPECT_GT(road, 0);
  EXPECT_LT(road, 500);
}

TEST(Simulator, MatchDistancesHaveTheirTwoDistributionsAndChangeNothingElse) {
  // N(33, 18) for inliers and N(71, 30) for outliers (rounded, clipped to [0, 486]), 5000 rows at 30% outliers:
  // the means are measured back within 4 standard errors, the sds within 8% (the clip at 0 shrinks the
  // inliers' by about 1%).
  Scenario s;
  s.trajectory.frames = 3;
  s.scene.points_per_pair = 5000;
  const SimulatedPair plain = SequenceSimulator(s).SimulatePair(1);
  s.match_distance.enabled = true;
  const SimulatedPair with = SequenceSimulator(s).SimulatePair(1);
  ASSERT_EQ(plain.matches.size(), with.matches.size());
  double sum[2] = {0, 0}, sum2[2] = {0, 0};
  int count[2] = {0, 0};
  for (size_t i = 0; i < with.matches.size(); ++i) {
    EXPECT_EQ(with.matches[i].prev, plain.matches[i].prev);  // its own random stream
    EXPECT_EQ(with.matches[i].curr, plain.matches[i].curr);
    EXPECT_TRUE(std::isnan(plain.matches[i].distance));
    const double d = with.matches[i].distance;
    EXPECT_EQ(d, std::round(d));
    EXPECT_GE(d, 0);
    const int k = with.truth[i].inlier ? 0 : 1;
    sum[k] += d, sum2[k] += d * d, ++count[k];
  }
  const double mean[2] = {33, 71}, sd[2] = {18, 30};
  for (int k = 0; k < 2; ++k) {
    const double m = sum[k] / count[k], v = std::sqrt(sum2[k] / count[k] - m * m);
    EXPECT_NEAR(m, mean[k], 4 * sd[k] / std::sqrt(count[k]) + 0.3) << k;
    EXPECT_NEAR(v, sd[k], 0.08 * sd[k]) << k;
  }
}

TEST(Simulator, GaussianSigmaIsMeasuredBackWithinAChiSquareBound) {
  // n zero-mean samples of N(0, sigma^2): n s^2 / sigma^2 ~ chi2(n), so s^2 / sigma^2 has mean 1 and sd
  // sqrt(2/n). With n = 2 * 6 * 2000 = 24000 per axis, sd = 0.0091; we allow 4.5 sd (two-sided p ~ 7e-6) on
  // the variance.
  Scenario s = Quiet();
  s.scene.points_per_pair = 2000;
  s.trajectory.frames = 7;
  s.noise.sigma_px = 0.5;
  const auto e = InlierNoise(SequenceSimulator(s), 6);
  const double n = static_cast<double>(e.size());
  ASSERT_GE(n, 10000);
  for (int axis = 0; axis < 3; ++axis) {
    double ss = 0, sum = 0;
    for (const auto& v : e) ss += v(axis) * v(axis), sum += v(axis);
    EXPECT_NEAR(ss / n / 0.25, 1.0, 4.5 * std::sqrt(2.0 / n)) << "axis " << axis;
    EXPECT_NEAR(sum / n, 0.0, 4.5 * 0.5 / std::sqrt(n)) << "axis " << axis;
  }
}

TEST(Simulator, GaussianMixtureNoiseHasItsVarianceAndABracketedInformation) {
  // 25% of the measurements at 5x sigma: Var = (1 - f + f k^2) sigma^2 = 7 sigma^2; the sample variance of n
  // values has sd sqrt((E x^4 - (E x^2)^2) / n), E x^4 = 3 sigma^4 (1 - f + f k^4). 4.5 sd allowed.
  Scenario s = Quiet();
  s.scene.points_per_pair = 2000;
  s.trajectory.frames = 7;
  s.noise.distribution = NoiseDistribution::kGaussianMixture;
  s.noise.sigma_px = 0.3;
  const double f = s.noise.mixture_fraction, k = s.noise.mixture_factor, s2 = 0.09;
  const auto e = InlierNoise(SequenceSimulator(s), 6);
  const double n = static_cast<double>(e.size());
  const double m2 = (1 - f + f * k * k) * s2, m4 = 3 * s2 * s2 * (1 - f + f * std::pow(k, 4));
  for (int axis = 0; axis < 3; ++axis) {
    double ss = 0;
    for (const auto& v : e) ss += v(axis) * v(axis);
    EXPECT_NEAR(ss / n, m2, 4.5 * std::sqrt((m4 - m2 * m2) / n)) << "axis " << axis;
  }
  const noisevo::sim::InlierNoise noise(s.noise, s.rig);
  EXPECT_NEAR(noise.Covariance(Eigen::Vector3d(600, 560, 180), 1.0)(0, 0), m2, 1e-12);
  // The Fisher information factor: at least that of the Gaussian with the same variance (1 / 7: the
  // Gaussian carries the least information for its variance) and at most that of knowing each measurement's
  // component ((1 - f) + f / k^2); exactly 1 without a mixture and 1/k^2 with every measurement at k.
  const double J = noise.InformationFactor();
  std::printf("mixture f = %.2f, k = %.0f: information factor %.4f (bracket %.4f, %.4f)\n", f, k, J,
              1 / (1 - f + f * k * k), 1 - f + f / (k * k));
  EXPECT_GT(J, 1 / (1 - f + f * k * k));
  EXPECT_LT(J, 1 - f + f / (k * k));
  NoiseOptions o = s.noise;
  o.mixture_fraction = 0.0;
  EXPECT_NEAR(noisevo::sim::InlierNoise(o, s.rig).InformationFactor(), 1.0, 1e-6);
  o.mixture_fraction = 1.0;
  EXPECT_NEAR(noisevo::sim::InlierNoise(o, s.rig).InformationFactor(), 1 / (k * k), 1e-6);
  o.mixture_fraction = 0.3;
  o.mixture_factor = 1.0;
  EXPECT_NEAR(noisevo::sim::InlierNoise(o, s.rig).InformationFactor(), 1.0, 1e-6);
  EXPECT_EQ(noise.BoundName(), "gaussian_mixture(f=0.25;k=5)");
}

TEST(Simulator, AnisotropicNoiseReproducesItsCovariance) {
  // Sample covariance entry S_ij of n zero-mean Gaussian vectors: variance (Sigma_ii Sigma_jj + Sigma_ij^2) /
  // n.
  Scenario s = Quiet();
  s.scene.points_per_pair = 2000;
  s.trajectory.frames = 7;
  Eigen::Matrix3d C;
  C << 0.25, 0.20, 0.02, 0.20, 0.30, 0.03, 0.02, 0.03, 0.64;
  s.noise.covariance_px2 = C;
  const auto e = InlierNoise(SequenceSimulator(s), 6);
  const double n = static_cast<double>(e.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& v : e) S += v * v.transpose();
  S /= n;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(S(i, j), C(i, j), 4.5 * std::sqrt((C(i, i) * C(j, j) + C(i, j) * C(i, j)) / n))
          << i << "," << j;
}

// Median of |e| over one axis: the sample median of n draws has sd sqrt(1/4n) / g(m), g the density of |e| at
// m.
double MedianAbs(const std::vector<Eigen::Vector3d>& e, int axis) {
  std::vector<double> a;
  for (const auto& v : e) a.push_back(std::abs(v(axis)));
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return a[a.size() / 2];
}

TEST(Simulator, StudentTNoiseHasItsScale) {
  // Each component is sigma * t_nu. For nu = 3: median |t_3| = t_{3, 0.75} = 0.7648923, the t_3 density there
  // is 0.367553 (1 + x^2/3)^-2 = 0.25738, so |e| has density g = 2 * 0.25738 / sigma at its median sigma *
  // 0.7648923.
  Scenario s = Quiet();
  s.scene.points_per_pair = 2000;
  s.trajectory.frames = 7;
  s.noise.distribution = NoiseDistribution::kStudentT;
  s.noise.student_t_dof = 3.0;
  s.noise.sigma_px = 0.5;
  const auto e = InlierNoise(SequenceSimulator(s), 6);
  const double n = static_cast<double>(e.size());
  const double g = 2 * 0.25738 / 0.5;
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(MedianAbs(e, axis), 0.5 * 0.7648923, 4.5 * std::sqrt(0.25 / n) / g) << axis;
}

TEST(Simulator, LaplaceNoiseHasItsScale) {
  // Component = sigma * Laplace(b = 1/sqrt 2): variance sigma^2, median |e| = sigma b ln 2, density of |e| at
  // its median = exp(-ln 2) / (sigma b) = 1 / (2 sigma b).
  Scenario s = Quiet();
  s.scene.points_per_pair = 2000;
  s.trajectory.frames = 7;
  s.noise.distribution = NoiseDistribution::kLaplace;
  s.noise.sigma_px = 0.5;
  const auto e = InlierNoise(SequenceSimulator(s), 6);
  const double n = static_cast<double>(e.size());
  const double b = 0.5 / std::sqrt(2.0);
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(MedianAbs(e, axis), b * std::log(2.0), 4.5 * std::sqrt(0.25 / n) * (2 * b)) << axis;
}

TEST(Simulator, RadialGainAndEpisodesScaleTheNoiseAsDocumented) {
  // Dividing each noise vector by its documented scale s(u, v) * s_frame must leave unit-sigma Gaussian
  // noise: for rows of one pair and for tracked rows (their noise drawn from the track's own stream per frame),
  // each alone.
  for (bool tracked : {false, true}) {
  SCOPED_TRACE(tracked ? "tracked rows" : "rows of one pair");
  Scenario s = Quiet();
  s.tracks.enabled = tracked;
  s.scene.points_per_pair = 2000;
  s.trajectory.frames = 7;
  s.noise.sigma_px = 0.5;
  s.noise.radial_gain = 2.0;
  s.noise.episode_probability = 0.4;
  s.noise.episode_factor = 3.0;
  const SequenceSimulator sim(s);
  const double r_max = 0.5 * std::hypot(s.rig.width, s.rig.height);
  double ss = 0;
  long n = 0;
  int episodes = 0;
  for (int k = 1; k < sim.num_frames(); ++k) {
    const SimulatedPair p = sim.SimulatePair(k);
    episodes += p.episode_curr;
    for (size_t i = 0; i < p.matches.size(); ++i) {
      if ((p.truth[i].track >= 0) != tracked) continue;
      for (int frame = 0; frame < 2; ++frame) {
        const Eigen::Vector3d clean = frame ? p.truth[i].clean_curr : p.truth[i].clean_prev;
        const Eigen::Vector3d meas = frame ? p.matches[i].curr : p.matches[i].prev;
        const double r = std::hypot(clean.x() - s.rig.cx, clean.z() - s.rig.cy) / r_max;
        const bool episode = frame ? p.episode_curr : p.episode_prev;
        const double scale = (1 + 2.0 * r * r) * (episode ? 3.0 : 1.0);
        ss += ((meas - clean) / scale).squaredNorm();
        n += 3;
      }
    }
  }
  EXPECT_GT(episodes, 0);
  EXPECT_GT(n, 3000);
  EXPECT_NEAR(ss / n / 0.25, 1.0, 4.5 * std::sqrt(2.0 / n));
  // An episode is a property of a frame: pair k's current frame is pair k+1's previous one.
  for (int k = 1; k + 1 < sim.num_frames(); ++k)
    EXPECT_EQ(sim.SimulatePair(k).episode_curr, sim.SimulatePair(k + 1).episode_prev);
  }
}

TEST(Simulator, OutlierFractionIsBinomial) {
  // Each row is an outlier with probability p: the count over N rows is Binomial(N, p), sd sqrt(N p (1 - p)).
  for (double rate : {0.1, 0.3, 0.6}) {
    Scenario s = Quiet();
    s.outliers.rate = rate;
    s.outliers.weight_uniform = 1;
    s.outliers.weight_near_miss = 1;
    s.outliers.weight_wrong_disparity = 1;
    s.outliers.weight_cluster = 1;
    s.scene.points_per_pair = 2000;
    const SequenceSimulator sim(s);
    long outliers = 0, rows = 0;
    long per_kind[5] = {0, 0, 0, 0, 0};
    for (int k = 1; k < sim.num_frames(); ++k) {
      const SimulatedPair p = sim.SimulatePair(k);
      for (const MatchTruth& t : p.truth) {
        outliers += !t.inlier;
        ++rows;
        ++per_kind[static_cast<int>(t.kind)];
        EXPECT_EQ(t.inlier, t.kind == OutlierKind::kNone);
      }
    }
    EXPECT_NEAR(outliers, rate * rows, 4.5 * std::sqrt(rows * rate * (1 - rate))) << rate;
    // The four kinds share the outliers equally: each Binomial(outliers, 1/4).
    for (int kind = 1; kind <= 4; ++kind)
      EXPECT_NEAR(per_kind[kind], outliers / 4.0, 4.5 * std::sqrt(outliers * 0.25 * 0.75)) << kind;
  }
}

TEST(Simulator, OutlierKindsDisplaceAsSpecified) {
  Scenario s = Quiet();
  s.outliers.rate = 0.5;
  s.outliers.weight_uniform = 1;
  s.outliers.weight_near_miss = 1;
  s.outliers.weight_wrong_disparity = 1;
  s.outliers.weight_cluster = 1;
  const SequenceSimulator sim(s);
  const Rigid3 object = ClusterObjectMotion(s.outliers);
  int seen[5] = {0, 0, 0, 0, 0};
  for (int k = 1; k < sim.num_frames(); ++k) {
    const SimulatedPair p = sim.SimulatePair(k);
    for (size_t i = 0; i < p.matches.size(); ++i) {
      const StereoMatch& m = p.matches[i];
      const MatchTruth& t = p.truth[i];
      ++seen[static_cast<int>(t.kind)];
      EXPECT_GT(m.prev.x() - m.prev.y(), 0);
      EXPECT_GT(m.curr.x() - m.curr.y(), 0);
      const Eigen::Vector3d d = m.curr - t.clean_curr;
      switch (t.kind) {
        case OutlierKind::kNone:
        case OutlierKind::kUniform:
          EXPECT_LT((m.prev - t.clean_prev).norm(), 1e-9);
          break;
        case OutlierKind::kNearMiss: {
          const double r = std::hypot(d.x(), d.z());
          EXPECT_GE(r, s.outliers.near_miss_min_px - 1e-9);
          EXPECT_LE(r, s.outliers.near_miss_max_px + 1e-9);
          EXPECT_NEAR(d.x(), d.y(), 1e-9);  // the same shift in both images
          break;
        }
        case OutlierKind::kWrongDisparity: {
          const Eigen::Vector3d dp = m.prev - t.clean_prev;
          const double off = std::abs(dp.y()) + std::abs(d.y());
          EXPECT_GE(off, s.outliers.wrong_disparity_min_px - 1e-9);
          EXPECT_LE(off, s.outliers.wrong_disparity_max_px + 1e-9);
          EXPECT_LT(std::abs(dp.x()) + std::abs(d.x()) + std::abs(dp.z()) + std::abs(d.z()), 1e-9);
          break;
        }
        case OutlierKind::kCluster:
          // Consistent with the object's own rigid motion, not the camera's.
          EXPECT_LT((m.curr - s.rig.Project(p.curr_from_prev * (object * t.point_prev))).norm(), 1e-9);
          break;
      }
    }
  }
  for (int kind = 0; kind <= 4; ++kind) EXPECT_GT(seen[kind], 0) << kind;
}

// Mean reprojection error under the true motion (two-view point, nominal rig) of the inliers in the outer 20%
// and the central 20% of image columns, with their standard errors.
struct BorderCentre {
  double border, centre, border_se, centre_se;
};

BorderCentre MeasureBorderCentre(const Scenario& s, int pairs) {
  const SequenceSimulator sim(s);
  std::vector<double> b, c;
  for (int k = 1; k <= pairs; ++k) {
    const SimulatedPair p = sim.SimulatePair(k);
    for (size_t i = 0; i < p.matches.size(); ++i) {
      if (!p.truth[i].inlier) continue;
      const TwoViewPoint tv = RefinePointTwoView(s.rig, p.curr_from_prev, p.matches[i]);
      if (!tv.ok) continue;
      const double u = p.matches[i].curr.x() / s.rig.width;
      if (u < 0.1 || u > 0.9) b.push_back(tv.residual.norm());
      if (u > 0.4 && u < 0.6) c.push_back(tv.residual.norm());
    }
  }
  auto mean_se = [](const std::vector<double>& v, double* se) {
    double m = 0, q = 0;
    for (double x : v) m += x;
    m /= v.size();
    for (double x : v) q += (x - m) * (x - m);
    *se = std::sqrt(q / (v.size() - 1) / v.size());
    return m;
  };
  BorderCentre r;
  r.border = mean_se(b, &r.border_se);
  r.centre = mean_se(c, &r.centre_se);
  return r;
}

TEST(Simulator, CalibrationBiasMakesBorderErrorsGrow) {
  // The kitti_border_bias scenario's bias: residual radial distortion k1 = -0.08 and a 0.02 deg yaw of the
  // right camera.
  Scenario s;
  s.trajectory.frames = 11;
  s.outliers.rate = 0.0;
  s.noise.sigma_px = 0.5;
  s.bias.k1 = -0.08;
  s.bias.right_rotation_deg = Eigen::Vector3d(0, 0.02, 0);
  const BorderCentre biased = MeasureBorderCentre(s, 10);
  EXPECT_GE(biased.border, 2.0 * biased.centre) << biased.border << " vs " << biased.centre;
  // Without bias both means estimate the same E|r| (the residual has 3 dof everywhere): they agree within 4.5
  // standard errors of their difference.
  s.bias = CalibrationBias();
  const BorderCentre exact = MeasureBorderCentre(s, 10);
  EXPECT_NEAR(exact.border, exact.centre, 4.5 * std::hypot(exact.border_se, exact.centre_se));
}

TEST(Simulator, SameSeedSameDataDifferentSeedDifferentData) {
  Scenario s;
  s.trajectory.frames = 4;
  const SequenceSimulator a(s), b(s);
  s.seed = 2;
  const SequenceSimulator c(s);
  // Pairs are independent of the order they are made in.
  const SimulatedPair a3 = a.SimulatePair(3);
  const SimulatedPair b1 = b.SimulatePair(1);
  const SimulatedPair b3 = b.SimulatePair(3);
  ASSERT_EQ(a3.matches.size(), b3.matches.size());
  for (size_t i = 0; i < a3.matches.size(); ++i) {
    EXPECT_EQ(a3.matches[i].prev, b3.matches[i].prev);
    EXPECT_EQ(a3.matches[i].curr, b3.matches[i].curr);
  }
  const SimulatedPair c3 = c.SimulatePair(3);
  EXPECT_NE(a3.matches[0].prev, c3.matches[0].prev);
  EXPECT_NE(b1.matches[0].prev, b3.matches[0].prev);
  // A different trial of the same pair is a different draw of the same motion.
  const SimulatedPair a3t = a.SimulatePair(3, 1);
  EXPECT_NE(a3.matches[0].prev, a3t.matches[0].prev);
  EXPECT_LT(RotationDistance(a3.curr_from_prev, a3t.curr_from_prev), 1e-15);
}

TEST(Trajectory, CarMovesAtItsSpeedAndHandheldByItsStep) {
  TrajectoryOptions car;
  car.frames = 30;
  car.speed_mps = 12.0;
  car.frame_rate_hz = 10.0;
  const auto poses = MakeTrajectory(car, 1);
  double max_yaw = 0;
  for (int k = 1; k < car.frames; ++k) {
    EXPECT_NEAR((poses[k].translation - poses[k - 1].translation).norm(), 1.2, 1e-12);
    max_yaw = std::max(max_yaw, RotationDistance(poses[k], poses[k - 1]));
  }
  // 15 deg/s peak yaw rate at 10 Hz: at most 1.5 deg/frame, plus jitter.
  EXPECT_LT(max_yaw * 180 / M_PI, 1.8);
  EXPECT_GT(max_yaw * 180 / M_PI, 1.0);
  TrajectoryOptions hand;
  hand.type = TrajectoryType::kHandheld;
  hand.frames = 30;
  const auto h = MakeTrajectory(hand, 1);
  for (int k = 1; k < hand.frames; ++k) {
    EXPECT_NEAR((h[k].translation - h[k - 1].translation).norm(), 0.01, 1e-12);
    EXPECT_NEAR(RotationDistance(h[k], h[k - 1]) * 180 / M_PI, 0.2, 1e-9);
  }
}

TEST(Scenario, RangeChecksNameTheKey) {
  Scenario s;
  s.noise.sigma_px = -1;
  EXPECT_EQ(FindScenarioIssue(s)->key, "noise.sigma_px");
  s = Scenario();
  s.scene.max_depth_m = 1.0;
  EXPECT_EQ(FindScenarioIssue(s)->key, "scene.max_depth_m");
  s = Scenario();
  s.outliers.rate = 1.5;
  EXPECT_EQ(FindScenarioIssue(s)->key, "outliers.rate");
  EXPECT_THROW(SequenceSimulator{s}, std::invalid_argument);
  EXPECT_FALSE(FindScenarioIssue(Scenario()).has_value());
}

TEST(Simulator, ImpossibleSceneIsAClearErrorNotAHang) {
  Scenario s;
  s.scene.min_depth_m = 59.0;  // 1 m of depth range while the car moves 1 m per frame: almost nothing is kept
  s.scene.max_depth_m = 59.5;
  s.scene.type = SceneType::kRandom;
  s.trajectory.frames = 3;
  s.trajectory.speed_mps = 100;
  const SequenceSimulator sim(s);
  EXPECT_THROW(sim.SimulatePair(1), std::invalid_argument);  // a user error: exit 2 on the command line
}

TEST(TrueStereoCamera, KnownAnswersForEachBiasTerm) {
  // Hand-computed projections of Y = (2, -1, 10) m through the default rig (f = 718.856, c = (607.1928,
  // 185.2157), B = 0.537 m) with one bias term at a time. x = 0.2, y = -0.1, r^2 = 0.05.
  const StereoRig rig;
  const Eigen::Vector3d Y(2, -1, 10);
  const double x = 0.2, y = -0.1, r2 = 0.05;
  auto project = [&](const CalibrationBias& b) { return TrueStereoCamera(rig, b).Project(Y); };
  // No bias: the nominal rig exactly.
  EXPECT_EQ(project(CalibrationBias{}), rig.Project(Y));
  // Focal, principal point, baseline: the same formula with the true values.
  CalibrationBias b;
  b.focal_px = 2.0;
  b.cx_px = -1.5;
  b.cy_px = 0.75;
  b.baseline_m = 0.01;
  const double f = rig.f + 2.0, cx = rig.cx - 1.5, cy = rig.cy + 0.75, B = rig.baseline + 0.01;
  Eigen::Vector3d z = project(b);
  EXPECT_NEAR(z.x(), f * x + cx, 1e-9);
  EXPECT_NEAR(z.y(), f * (2.0 - B) / 10.0 + cx, 1e-9);
  EXPECT_NEAR(z.z(), f * y + cy, 1e-9);
  // k1, k2 in both cameras: g = 1 + k1 r^2 + k2 r^4 on each camera's own normalised point.
  CalibrationBias d;
  d.k1 = -0.08;
  d.k2 = 0.01;
  z = project(d);
  const double gl = 1 + d.k1 * r2 + d.k2 * r2 * r2;
  const double xr = (2.0 - rig.baseline) / 10.0, r2r = xr * xr + y * y;
  const double gr = 1 + d.k1 * r2r + d.k2 * r2r * r2r;
  EXPECT_NEAR(z.x(), rig.f * x * gl + rig.cx, 1e-9);
  EXPECT_NEAR(z.y(), rig.f * xr * gr + rig.cx, 1e-9);
  EXPECT_NEAR(z.z(), rig.f * y * gl + rig.cy, 1e-9);
  // A right-camera rotation of 0.1 deg about y: the right ray (2 - B, -1, 10) turns by 0.1 deg; the left view
  // and the row (taken from the left image) are untouched.
  CalibrationBias rot;
  rot.right_rotation_deg = Eigen::Vector3d(0, 0.1, 0);
  z = project(rot);
  const double a = 0.1 * M_PI / 180.0;
  const double xb = 2.0 - rig.baseline;
  const Eigen::Vector3d Yr(std::cos(a) * xb + std::sin(a) * 10.0, -1.0,
                           -std::sin(a) * xb + std::cos(a) * 10.0);
  EXPECT_NEAR(z.x(), rig.Project(Y).x(), 1e-9);
  EXPECT_NEAR(z.y(), rig.f * Yr.x() / Yr.z() + rig.cx, 1e-9);
  EXPECT_NEAR(z.z(), rig.Project(Y).z(), 1e-9);
  // Roughly f * a = 1.25 px of extra disparity error: the size the docs quote for 0.1 deg.
  EXPECT_NEAR(z.y() - rig.Project(Y).y(), rig.f * a * (1 + xb * xb / 100), 0.01);
  // Sees: in front, inside both images, positive disparity.
  Eigen::Vector3d seen;
  EXPECT_TRUE(TrueStereoCamera(rig, b).Sees(Y, &seen));
  EXPECT_FALSE(TrueStereoCamera(rig, b).Sees(Eigen::Vector3d(0, 0, -5), &seen));
  EXPECT_FALSE(TrueStereoCamera(rig, b).Sees(Eigen::Vector3d(100, 0, 5), &seen));
}

TEST(TrueStereoCamera, EachCameraHasItsOwnErrors) {
  // Issue 24: per-camera f, cx, cy, k1, k2 on top of the shared errors. The same hand-computed point.
  const StereoRig rig;
  const Eigen::Vector3d Y(2, -1, 10);
  const double x = 0.2, y = -0.1, r2 = 0.05;
  const double xr = (2.0 - rig.baseline) / 10.0, r2r = xr * xr + y * y;
  // Right-only k1: the left view and the row are untouched, uR is distorted by the right camera's own g.
  CalibrationBias right_k1;
  right_k1.right.k1 = 0.01;
  const Eigen::Vector4d both = TrueStereoCamera(rig, right_k1).ProjectBoth(Y);
  EXPECT_NEAR(both[0], rig.f * x + rig.cx, 1e-9);
  EXPECT_NEAR(both[1], rig.f * xr * (1 + 0.01 * r2r) + rig.cx, 1e-9);
  EXPECT_NEAR(both[2], rig.f * y + rig.cy, 1e-9);
  EXPECT_NEAR(both[3], rig.f * y * (1 + 0.01 * r2r) + rig.cy, 1e-9);  // vR moves: vL - vR breaks
  // The same k1 on both cameras, given per camera, is the shared k1 exactly.
  CalibrationBias shared, per_camera;
  shared.k1 = -0.02;
  per_camera.left.k1 = per_camera.right.k1 = -0.02;
  EXPECT_EQ(TrueStereoCamera(rig, shared).ProjectBoth(Y), TrueStereoCamera(rig, per_camera).ProjectBoth(Y));
  // Own intrinsics add to the shared ones: left f and cx, right cy.
  CalibrationBias own;
  own.focal_px = 1.0;
  own.left.focal_px = 2.0;
  own.left.cx_px = -0.5;
  own.right.cy_px = 0.25;
  own.left.k2 = 0.003;
  const Eigen::Vector4d z = TrueStereoCamera(rig, own).ProjectBoth(Y);
  const double gl = 1 + 0.003 * r2 * r2;
  EXPECT_NEAR(z[0], (rig.f + 3.0) * x * gl + rig.cx - 0.5, 1e-9);
  EXPECT_NEAR(z[1], (rig.f + 1.0) * xr + rig.cx, 1e-9);
  EXPECT_NEAR(z[2], (rig.f + 3.0) * y * gl + rig.cy, 1e-9);
  EXPECT_NEAR(z[3], (rig.f + 1.0) * y + rig.cy + 0.25, 1e-9);
  EXPECT_FALSE(own.IsZero());
  EXPECT_TRUE(CalibrationBias{}.IsZero());
}

}  // namespace
}  // namespace noisevo::sim

namespace noisevo::sim {
namespace {

// The calibration-error math of euroc-stats (sim/calibration_error.h) on cases with a closed form.
TEST(CalibrationError, ResidualDistortionAndTheSimulatorEquivalent) {
  // A distortion-free lens rectified with k1 = d: what is left is -d to first order (r' = r (1 - d r^2 + 3 d^2
  // r^4 + ...)), so a small d gives a = -d, b = 3 d^2 within the fit's truncation.
  const Eigen::Vector2d ab = ResidualDistortion(0.0, 0.0, 1e-4, 0.8);
  EXPECT_NEAR(ab[0], -1e-4, 1e-7);
  EXPECT_NEAR(ab[1], 0.0, 1e-6);
  // On EuRoC's strongly distorted lens the corners carry about half as much again as the first order -d r^2
  // (docs/real-data.md): the lens's own slope 1 + 3 k1 r^2 + 5 k2 r^4 is below 1 there.
  const Eigen::Vector2d strong = ResidualDistortion(-0.28, 0.07, 0.01, 0.8);
  const double corner = strong[0] * 0.64 + strong[1] * 0.64 * 0.64;
  EXPECT_GT(corner / (-0.01 * 0.64), 1.3);
  CalibrationError e;
  EXPECT_TRUE(e.IsZero());
  EXPECT_EQ(e.Describe(), "none");
  e.roll_deg = 0.05;
  e.cx_px = 0.5;
  e.k1_right = 0.002;
  EXPECT_FALSE(e.IsZero());
  EXPECT_EQ(e.Describe(), "roll_deg=0.05,cx_px=0.5,k1_right=0.002");
  const RawLens left{-0.28, 0.07, 458.0, 457.0}, right{-0.28, 0.08, 457.0, 456.0};
  const CalibrationBias b = SimulatorEquivalent(e, left, right, 0.8);
  // A believed roll turns the rectified right camera back; cx_px moves the right image: -dx / fu about y.
  EXPECT_NEAR(b.right_rotation_deg.z(), -0.05, 1e-15);
  EXPECT_NEAR(b.right_rotation_deg.y(), -0.5 / 457.0 * 180.0 / M_PI, 1e-15);
  EXPECT_EQ(b.right_rotation_deg.x(), 0.0);
  EXPECT_EQ(b.k1, 0.0);  // no shared k1 error
  EXPECT_EQ(b.left.k1, 0.0);
  EXPECT_NEAR(b.right.k1, ResidualDistortion(-0.28, 0.08, 0.002, 0.8)[0], 1e-18);
}

}  // namespace
}  // namespace noisevo::sim
