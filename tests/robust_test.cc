// The robust initialisers on simulated data with exact truth (the simulator is a test dependency only; the
// estimators never see it). Fixed seeds; every bound is stated with the measurement it guards.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "estimators/robust/hypothesise_and_test.h"
#include "estimators/robust/initialise.h"
#include "estimators/robust/sampler.h"
#include "estimators/robust/scorers.h"
#include "estimators/robust/viso2.h"
#include "sim/simulator.h"
#include "tests/test_scenarios.h"

namespace noisevo {
namespace {

constexpr double kDeg = 180.0 / M_PI;
const InitMethod kSampling[] = {InitMethod::kRansac, InitMethod::kMsac, InitMethod::kMlesac,
                                InitMethod::kAmlesac, InitMethod::kAcRansac};

using testing::KittiLike;
using testing::TrueInliers;
using testing::TsukubaLike;

// RMS per coordinate of the true inliers' residuals under a motion.
double InlierResidualRms(const sim::SimulatedPair& p, const StereoRig& rig, const Rigid3& motion) {
  double s = 0;
  int n = 0;
  for (size_t i = 0; i < p.matches.size(); ++i) {
    if (!p.truth[i].inlier) continue;
    Eigen::Vector3d Y;
    if (!rig.Triangulate(p.matches[i].prev, &Y)) continue;
    s += (p.matches[i].curr - rig.Project(motion * Y)).squaredNorm();
    n += 3;
  }
  return std::sqrt(s / n);
}

TEST(Initialise, NoiseFreeDataGivesTheExactMotionAndExactlyTheTrueInliers) {
  for (double rate : {0.0, 0.3, 0.6}) {
    const sim::Scenario s = KittiLike(0.0, rate);
    const sim::SequenceSimulator simulator(s);
    for (int k : {1, 5}) {
      const sim::SimulatedPair p = simulator.SimulatePair(k);
      const std::vector<int> truth = TrueInliers(p);
      for (InitMethod method : kSampling) {
        for (MinimalSolver solver :
             {MinimalSolver::kGaoP3P, MinimalSolver::kLambdaTwist, MinimalSolver::kStereo3D}) {
          if (solver != MinimalSolver::kGaoP3P && method != InitMethod::kMsac) continue;
          InitOptions o;
          o.method = method;
          o.solver = solver;
          o.seed = k;
          const InitReport r = Initialise(p.matches, s.rig, o);
          SCOPED_TRACE(std::string(ToString(method)) + "/" + ToString(solver) + " rate " +
                       std::to_string(rate));
          ASSERT_TRUE(r.success) << r.failure;
          EXPECT_LT(RotationDistance(r.curr_from_prev, p.curr_from_prev) * kDeg, 1e-6);
          EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6);
          EXPECT_EQ(r.inliers, truth);
        }
      }
    }
  }
}

TEST(Initialise, GaussianNoiseEveryScorerNearTheTruthAndItsNoiseParameters) {
  // sigma = 0.5 px, 30% outliers, N = 1000, ten KITTI-like pairs (1 m/frame). A minimal-sample hypothesis (no
  // refinement) measured 0.05-0.09 deg and 1.3-1.8 cm of mean error for every scorer; the bounds allow 2x
  // that.
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SequenceSimulator simulator(s);
  for (InitMethod method : kSampling) {
    double rot = 0, trans = 0;
    for (int k = 1; k <= 10; ++k) {
      const sim::SimulatedPair p = simulator.SimulatePair(k);
      InitOptions o;
      o.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
      o.method = method;
      o.seed = k;
      const InitReport r = Initialise(p.matches, s.rig, o);
      ASSERT_TRUE(r.success) << r.failure;
      rot += RotationDistance(r.curr_from_prev, p.curr_from_prev) * kDeg / 10;
      trans += TranslationDistance(r.curr_from_prev, p.curr_from_prev) / 10;
      const double true_ratio = static_cast<double>(TrueInliers(p).size()) / p.matches.size();
      if (method == InitMethod::kMlesac) {
        EXPECT_NEAR(r.gamma, true_ratio, 0.03) << "pair " << k;
      }
      if (method == InitMethod::kAmlesac) {
        EXPECT_NEAR(r.gamma, true_ratio, 0.03) << "pair " << k;
        // EM estimates the covariance of the inliers' residuals under the hypothesis it scores.
        const double own = InlierResidualRms(p, s.rig, r.curr_from_prev);
        EXPECT_NEAR(std::sqrt(r.sigma.trace() / 3), own, 0.02 * own) << "pair " << k;
      }
    }
    EXPECT_LT(rot, 0.18) << ToString(method);
    EXPECT_LT(trans, 0.036) << ToString(method);
  }
}

TEST(Initialise, AmlesacRecoversTheInlierNoise) {
  // The inlier noise AMLESAC sees is the residual noise, not the pixel noise: the triangulation error of
  // frame k-1 adds to it (sigma = 0.5 px gives 0.72 px RMS here, 0.95 px under KITTI-like forward motion).
  // Truth: the RMS of the true inliers' residuals under the true motion. At Tsukuba-like motion the best
  // minimal-sample hypothesis adds about 6% to it (at KITTI-like motion 5-15%, as its translation error is
  // larger next to the noise). Per pair the ratio estimate / truth measured 1.00-1.105 (the chosen
  // hypothesis's own error); its mean over ten pairs must be within 10% of 1.
  const sim::Scenario s = TsukubaLike(0.5, 0.3);
  const sim::SequenceSimulator simulator(s);
  double ratio = 0;
  for (int k = 1; k <= 10; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    InitOptions o;
    o.method = InitMethod::kAmlesac;
    o.adaptive = false;  // the best of the paper's 1000 hypotheses (adaptive, ~100: measured 1.32, not 1.0)
    o.seed = k;
    const InitReport r = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(r.success) << r.failure;
    ratio += std::sqrt(r.sigma.trace() / 3) / InlierResidualRms(p, s.rig, p.curr_from_prev) / 10;
    EXPECT_NEAR(r.gamma, static_cast<double>(TrueInliers(p).size()) / p.matches.size(), 0.03);
  }
  RecordProperty("amlesac_sigma_over_truth", std::to_string(ratio));
  EXPECT_NEAR(ratio, 1.0, 0.10);
}

TEST(Initialise, AcRansacThresholdFollowsSigma) {
  double previous = 0;
  for (double sigma : {0.25, 0.5, 1.0, 2.0}) {
    const sim::Scenario s = KittiLike(sigma, 0.3);
    const sim::SequenceSimulator simulator(s);
    double threshold = 0;
    for (int k = 1; k <= 5; ++k) {
      InitOptions o;
      o.method = InitMethod::kAcRansac;
      o.seed = k;
      const InitReport r = Initialise(simulator.SimulatePair(k).matches, s.rig, o);
      ASSERT_TRUE(r.success) << r.failure;
      EXPECT_LT(r.log10_nfa, 0.0);
      threshold += r.threshold_px / 5;
    }
    EXPECT_GT(threshold, previous) << "sigma " << sigma;
    previous = threshold;
  }
}

TEST(AcRansac, Log10NfaOfAHandWorkedExample) {
  // N = 6 rows, Ns = 4, alpha0 = 1e-3, sorted radii (0, 0, 0, 0, 1, 2) px, d = 3, eps = DBL_EPSILON.
  //   q = 5: log10(N - Ns) + log10 C(6,5) + log10 C(5,4) + 1 * (log10 1e-3 + 3 log10 1)
  //        = log10 2 + log10 6 + log10 5 - 3 = 0.301030 + 0.778151 + 0.698970 - 3 = -1.221849
  //   q = 6: log10 2 + log10 C(6,6) + log10 C(6,4) + 2 * (-3 + 3 log10 2)
  //        = 0.301030 + 0 + 1.176091 + 2 * (-2.096910) = -2.716699
  // so the minimum is at q = 6, threshold 2 px, log10 NFA = log10(2 * 15) - 6 + 6 log10 2.
  const AcRansacScorer scorer(6, 4, 1e-3, kInf);
  EXPECT_NEAR(scorer.Log10Nfa(5, 1.0), std::log10(2.0) + std::log10(6.0) + std::log10(5.0) - 3.0, 1e-12);
  EXPECT_NEAR(scorer.Log10Nfa(5, 1.0), -1.221849, 1e-6);
  EXPECT_NEAR(scorer.Log10Nfa(6, 2.0), -2.716699, 1e-6);
  const double radii[6] = {0, 0, 0, 0, 1, 2};
  const AcRansacScorer::Support best = scorer.Evaluate(radii, 6);
  EXPECT_EQ(best.num_inliers, 6);
  EXPECT_EQ(best.threshold, 2.0);
  EXPECT_NEAR(best.log10_nfa, std::log10(30.0) - 6.0 + 6.0 * std::log10(2.0), 1e-12);
}

TEST(AcRansac, PrunedSearchFindsExactlyTheBestOfTheFullComputation) {
  // Brute force: every hypothesis of the same sample sequence, its NFA over all q, no pruning, no radix sort.
  const sim::Scenario s = KittiLike(0.7, 0.4);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(3);
  const PreparedMatches m = PrepareMatches(p.matches, s.rig, false);
  InitOptions o;
  o.residual_noise = ResidualNoise::kIsotropic;  // the paper's model
  o.method = InitMethod::kAcRansac;
  o.iterations = 300;
  o.adaptive = false;  // all 300, as the brute force draws them
  o.seed = 9;
  const InitReport r = Initialise(m, m.size(), o);
  ASSERT_TRUE(r.success);
  const AcRansacScorer reference(m.size(), 4, 4 * M_PI / (3 * OutlierVolume(s.rig, o.min_depth_m)), kInf);
  const SampleSequence samples(o.seed, m.size(), 4, o.Iterations());
  std::vector<double> sq(m.size());
  double best = kInf, best_threshold = 0;
  for (int it = 0; it < o.Iterations(); ++it) {
    Rigid3 h;
    if (!GaoP3PSolver::Solve(m, samples.sample(it), &h)) continue;
    ComputeResiduals<false>(m, h, sq.data());
    std::vector<double> radii;
    for (double x : sq)
      if (x < kBehindCamera) radii.push_back(std::max(std::sqrt(x), AcRansacScorer::kResolutionPx));
    std::sort(radii.begin(), radii.end());
    const auto support = reference.Evaluate(radii.data(), static_cast<int>(radii.size()));
    if (support.log10_nfa < best) best = support.log10_nfa, best_threshold = support.threshold;
  }
  EXPECT_NEAR(r.log10_nfa, best, 1e-9);
  EXPECT_NEAR(r.threshold_px, best_threshold, 1e-12);
}

TEST(Erode, ItsMotionIsALocalMinimumOfThePseudoHuberCost) {
  // eq. pseudo_huber, written out here: rho(e) = 2 b^2 (sqrt(1 + |e|^2 / b^2) - 1) summed over every usable row
  // (behind the camera: the row's value at 1e6 px^2, the estimator's own convention does not matter for a
  // minimum no row changes side of). ERODE's motion on a noisy pair with 30% outliers must be a minimum: every
  // step of 1e-5 rad or 1e-5 m along each tangent direction raises the cost. An IRLS weight of another loss
  // (Cauchy's 1 / (1 + s / b^2), say) converges to that loss's minimum, where these steps lower it.
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(3);
  InitOptions o;
  o.method = InitMethod::kErode;
  const InitReport r = Initialise(p.matches, s.rig, o);
  ASSERT_TRUE(r.success) << r.failure;
  const double b = o.erode_b_px;
  const auto cost = [&](const Rigid3& X) {
    double c = 0;
    for (const StereoMatch& m : p.matches) {
      Eigen::Vector3d Y;
      if (!s.rig.Triangulate(m.prev, &Y)) continue;
      const Eigen::Vector3d Yc = X * Y;
      const double e2 = Yc.z() > 0 ? (m.curr - s.rig.Project(Yc)).squaredNorm() : 1e6;
      c += 2 * b * b * (std::sqrt(1 + e2 / (b * b)) - 1);
    }
    return c;
  };
  const double at = cost(r.curr_from_prev);
  for (int axis = 0; axis < 6; ++axis)
    for (double sign : {-1.0, 1.0}) {
      Vector6d xi = Vector6d::Zero();
      xi(axis) = sign * 1e-5;
      const Rigid3 step(ExpQuaternion(xi.head<3>()), xi.tail<3>());
      EXPECT_GT(cost(step * r.curr_from_prev), at) << "axis " << axis << " sign " << sign;
    }
}

TEST(Erode, ExactForSmallMotionWithoutOutliers) {
  const sim::Scenario s = TsukubaLike(0.0, 0.0);
  const sim::SequenceSimulator simulator(s);
  for (int k = 1; k <= 3; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    InitOptions o;
    o.method = InitMethod::kErode;
    const InitReport r = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_LT(RotationDistance(r.curr_from_prev, p.curr_from_prev) * kDeg, 1e-6);
    EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6);
    EXPECT_EQ(r.inliers, TrueInliers(p));
  }
}

// Mean translation and rotation error of ERODE and of MSAC over `pairs` pairs.
struct Versus {
  double erode_t = 0, erode_r = 0, msac_t = 0, msac_r = 0;
};
Versus ErodeVersusMsac(const sim::Scenario& s, int pairs) {
  const sim::SequenceSimulator simulator(s);
  Versus v;
  for (int k = 1; k <= pairs; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    InitOptions o;
    o.seed = k;
    o.adaptive = false;  // the paper's comparison of initialisers: MSAC's best of 1000 hypotheses
    o.method = InitMethod::kErode;
    const InitReport e = Initialise(p.matches, s.rig, o);
    o.method = InitMethod::kMsac;
    const InitReport m = Initialise(p.matches, s.rig, o);
    v.erode_t += TranslationDistance(e.curr_from_prev, p.curr_from_prev);
    v.erode_r += RotationDistance(e.curr_from_prev, p.curr_from_prev);
    v.msac_t += TranslationDistance(m.curr_from_prev, p.curr_from_prev);
    v.msac_r += RotationDistance(m.curr_from_prev, p.curr_from_prev);
  }
  return v;
}

TEST(Erode, WorseThanMsacAtKittiLikeMotionWithinTwiceAtTsukubaLike) {
  // KITTI-like: 1 m and 3 deg per frame, 30% outliers of which half are a vehicle driving ahead at the
  // camera's own speed (it looks static from the identity start). Measured over 20 pairs: ERODE's translation
  // error 1.83x MSAC's.
  sim::Scenario kitti = KittiLike(0.5, 0.3);
  kitti.trajectory.frames = 21;
  kitti.trajectory.yaw_rate_mean_deg_s = 30;
  kitti.trajectory.yaw_rate_amplitude_deg_s = 0;
  kitti.outliers.weight_cluster = 1;
  kitti.outliers.cluster_radius_px = 150;
  kitti.outliers.cluster_translation_m = Eigen::Vector3d(0, 0, 1);
  kitti.outliers.cluster_rotation_deg = -3;
  const Versus k = ErodeVersusMsac(kitti, 20);
  EXPECT_GT(k.erode_t, 1.5 * k.msac_t) << k.erode_t / 20 << " vs " << k.msac_t / 20;
  // Tsukuba-like: 1 cm and 0.2 deg per frame, 30% uniform outliers. Measured: translation 1.53x, rotation
  // 0.21x.
  sim::Scenario tsukuba = TsukubaLike(0.5, 0.3);
  tsukuba.trajectory.frames = 21;
  const Versus t = ErodeVersusMsac(tsukuba, 20);
  EXPECT_LT(t.erode_t, 2.0 * t.msac_t);
  EXPECT_LT(t.erode_r, 2.0 * t.msac_r);
}

TEST(Initialise, SameSeedSameReportAndEveryScorerSeesTheSameSamples) {
  const sim::Scenario s = KittiLike(0.5, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  const PreparedMatches m = PrepareMatches(p.matches, s.rig, false);
  InitOptions o;
  o.seed = 42;
  o.adaptive = false;  // every scorer draws all 1000 (the adaptive stop ends each where its support says)
  const std::uint64_t expected = SampleSequence(42, m.size(), 4, o.Iterations()).Hash();
  for (InitMethod method : kSampling) {
    o.method = method;
    const InitReport a = Initialise(p.matches, s.rig, o), b = Initialise(p.matches, s.rig, o);
    EXPECT_EQ(a.sample_hash, expected) << ToString(method);
    EXPECT_EQ(a.curr_from_prev.rotation.coeffs(), b.curr_from_prev.rotation.coeffs());
    EXPECT_EQ(a.curr_from_prev.translation, b.curr_from_prev.translation);
    EXPECT_EQ(a.inliers, b.inliers);
    EXPECT_EQ(a.score, b.score);
  }
  o.seed = 43;
  EXPECT_NE(Initialise(p.matches, s.rig, o).sample_hash, expected);
}

TEST(Initialise, BadInputGivesAFailedReportOrCountedRowsNeverACrash) {
  const sim::Scenario s = KittiLike(0.0, 0.0);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(1);
  for (InitMethod method : {InitMethod::kRansac, InitMethod::kMsac, InitMethod::kMlesac, InitMethod::kAmlesac,
                            InitMethod::kAcRansac, InitMethod::kErode}) {
    InitOptions o;
    o.method = method;
    SCOPED_TRACE(ToString(method));
    // Fewer than N_s = 4 rows.
    const std::vector<StereoMatch> three(p.matches.begin(), p.matches.begin() + 3);
    InitReport r = Initialise(three, s.rig, o);
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.failure.find("too few points"), std::string::npos);
    // Nothing at all.
    EXPECT_FALSE(Initialise(std::vector<StereoMatch>{}, s.rig, o).success);
    // NaN rows and zero-disparity rows are dropped and counted; the rest still give the exact motion.
    std::vector<StereoMatch> dirty(p.matches.begin(), p.matches.begin() + 200);
    dirty[3].curr.x() = NAN;
    dirty[7].prev.z() = INFINITY;
    dirty[11].prev.y() = dirty[11].prev.x();      // zero disparity
    dirty[13].curr.y() = dirty[13].curr.x() + 5;  // negative disparity
    r = Initialise(dirty, s.rig, o);
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_EQ(r.rows_rejected, 4);
    EXPECT_EQ(r.rows_used, 196);
    for (int bad : {3, 7, 11, 13}) EXPECT_EQ(std::count(r.inliers.begin(), r.inliers.end(), bad), 0);
    EXPECT_EQ(r.inliers.size(), 196u);
    EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6);
    // Found by fuzzing: a finite but absurd coordinate (1e308) passed and made the refinement's covariance
    // infinite. Rows beyond 1e7 px are rejected and counted like non-finite ones.
    std::vector<StereoMatch> huge(p.matches.begin(), p.matches.begin() + 50);
    huge[5].curr.z() = 1e308;
    huge[9].prev.x() = -1e300;
    r = Initialise(huge, s.rig, o);
    ASSERT_TRUE(r.success) << r.failure;
    EXPECT_EQ(r.rows_rejected, 2);
    // All rows unusable.
    std::vector<StereoMatch> all_bad(10);
    for (auto& m : all_bad) m.prev = m.curr = Eigen::Vector3d(100, 100, 100);
    r = Initialise(all_bad, s.rig, o);
    EXPECT_FALSE(r.success);
    EXPECT_EQ(r.rows_rejected, 10);
  }
  InitOptions bad;
  bad.threshold_px = -1;
  EXPECT_NE(Initialise(p.matches, s.rig, bad).failure.find("threshold"), std::string::npos);
}

TEST(Initialise, AdaptiveTerminationStopsEarlyAndOrsaKeepsAccuracy) {
  const sim::Scenario s = KittiLike(0.0, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(4);
  InitOptions o;
  o.adaptive = true;
  for (InitMethod method : kSampling) {
    o.method = method;
    const InitReport r = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(r.success);
    // 70% inliers, Ns = 4, p = 0.999: log(0.001) / log(1 - 0.7^4) = 25 samples suffice once the best is
    // found.
    EXPECT_LT(r.iterations, 200) << ToString(method);
    EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6);
  }
  const sim::Scenario noisy = KittiLike(0.5, 0.3);
  const sim::SequenceSimulator simulator(noisy);
  double plain = 0, orsa = 0;
  for (int k = 1; k <= 10; ++k) {
    const sim::SimulatedPair q = simulator.SimulatePair(k);
    InitOptions a;
    a.method = InitMethod::kAcRansac;
    a.seed = k;
    plain += TranslationDistance(Initialise(q.matches, noisy.rig, a).curr_from_prev, q.curr_from_prev);
    a.orsa = true;
    const InitReport r = Initialise(q.matches, noisy.rig, a);
    ASSERT_TRUE(r.success);
    orsa += TranslationDistance(r.curr_from_prev, q.curr_from_prev);
  }
  // ORSA's last 100 samples come from the inliers: it can only find a better NFA, and its motion is as good.
  EXPECT_LT(orsa, 1.2 * plain);
}

TEST(Initialise, Viso2WeightsInScoringKeepExactAnswers) {
  const sim::Scenario s = KittiLike(0.0, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  for (InitMethod method : kSampling) {
    InitOptions o;
    o.method = method;
    o.viso2_weights = true;
    const InitReport r = Initialise(p.matches, s.rig, o);
    ASSERT_TRUE(r.success);
    EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6) << ToString(method);
    EXPECT_EQ(r.inliers, TrueInliers(p));
  }
  // The weight is (|uL - u0| / u0 + 0.05)^-1: 20 at the principal point, 1/1.05 at uL = 0.
  EXPECT_DOUBLE_EQ(Viso2Weight(607.0, 607.0), 20.0);
  EXPECT_NEAR(Viso2Weight(0.0, 607.0), 1.0 / 1.05, 1e-15);
}

TEST(AdaptiveTermination, ZeroTinyAndFullSupport) {
  const double p = 0.999;
  // Zero support (or NaN): nothing to stop on, the whole budget is kept.
  EXPECT_EQ(AdaptiveIterations(0.0, 4, p, 1, 1000), 1000);
  EXPECT_EQ(AdaptiveIterations(NAN, 4, p, 1, 1000), 1000);
  EXPECT_EQ(AdaptiveIterations(-0.5, 4, p, 1, 1000), 1000);
  // Tiny support: w^4 = 1e-36 vanishes against 1 in double; log(1 - w^4) used to round to 0 and the rule to
  // -inf (undefined behaviour on the int cast), stopping after the first hypothesis. Now the budget stays.
  EXPECT_EQ(AdaptiveIterations(1e-9, 4, p, 1, 1000), 1000);
  EXPECT_EQ(AdaptiveIterations(1e-3, 4, p, 1, 1000), 1000);
  EXPECT_EQ(AdaptiveIterations(1e-300, 4, p, 1, 10000000), 10000000);
  // Full support: the first sample was clean, stop now (but never before the iterations already done).
  EXPECT_EQ(AdaptiveIterations(1.0, 4, p, 1, 1000), 1);
  EXPECT_EQ(AdaptiveIterations(1.0, 4, p, 17, 1000), 17);
  EXPECT_EQ(AdaptiveIterations(1.5, 4, p, 3, 1000), 3);
  // Hand-computed: ceil(log(0.001) / log(1 - 0.5^4)) = 108; ceil(log(0.001) / log(1 - 0.7^4)) = 26.
  EXPECT_EQ(AdaptiveIterations(0.5, 4, p, 1, 1000), 108);
  EXPECT_EQ(AdaptiveIterations(0.7, 4, p, 1, 1000), 26);
  EXPECT_EQ(AdaptiveIterations(0.7, 4, p, 40, 1000), 40);
  EXPECT_EQ(AdaptiveIterations(0.5, 4, p, 1, 100), 100);  // never past the budget
}

TEST(AdaptiveTermination, NeverStopsOnABadFirstHypothesis) {
  // The measured failure: sigma = 0.5 px, 30% outliers, adaptive MSAC stopped after 1-2 hypotheses on half of
  // the cases, with 0 inliers and metres of error, reported as a success. Over 20 pairs every scorer must now
  // find the motion: within 0.1 m and 1 deg (a raw 4-point hypothesis of these rows is up to ~0.3 deg off),
  // with most of the true inliers.
  const sim::Scenario s = KittiLike(0.5, 0.3, 1000, 21);
  const sim::SequenceSimulator simulator(s);
  for (InitMethod method : kSampling) {
    for (int k = 1; k <= 20; ++k) {
      const sim::SimulatedPair p = simulator.SimulatePair(k, 7);
      InitOptions o;
      o.method = method;
      o.adaptive = true;
      o.seed = 1000 + k;
      const InitReport r = Initialise(p.matches, s.rig, o);
      SCOPED_TRACE(std::string(ToString(method)) + " pair " + std::to_string(k));
      ASSERT_TRUE(r.success) << r.failure;
      EXPECT_GT(r.iterations, 1);
      EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 0.1);
      EXPECT_LT(RotationDistance(r.curr_from_prev, p.curr_from_prev) * kDeg, 1.0);
      EXPECT_GT(r.inliers.size(), TrueInliers(p).size() / 2);
    }
  }
}

TEST(Initialise, FewerInliersThanAMinimalSampleIsAFailure) {
  // Every row an independent uniform outlier: no motion explains more than a handful of rows. Whatever the
  // scorer keeps, a report with fewer than N_s = 4 inliers must be a failure, never a success.
  sim::Scenario s = KittiLike(0.5, 1.0, 200);
  const sim::SequenceSimulator simulator(s);
  int failures = 0;
  for (int k = 1; k <= 5; ++k) {
    const sim::SimulatedPair p = simulator.SimulatePair(k);
    for (InitMethod method : {InitMethod::kRansac, InitMethod::kMsac}) {
      for (bool adaptive : {false, true}) {
        InitOptions o;
        o.method = method;
        o.adaptive = adaptive;
        o.threshold_px = 0.05;  // so tight that no hypothesis keeps even its own sample
        o.iterations = 50;
        const InitReport r = Initialise(p.matches, s.rig, o);
        if (r.success) {
          EXPECT_GE(r.inliers.size(), 4u);
        } else {
          ++failures;
          EXPECT_FALSE(r.failure.empty());
        }
      }
    }
  }
  EXPECT_GT(failures, 0);  // the case is really exercised
}

TEST(Initialise, LibraryDefaultIterationsAreTheMethodsOwn) {
  InitOptions o;
  EXPECT_EQ(o.Iterations(), 1000);  // the paper
  o.method = InitMethod::kViso2;
  EXPECT_EQ(o.Iterations(), 200);  // LIBVISO2's, also for a library caller (it was the CLI's only)
  o.iterations = 50;
  EXPECT_EQ(o.Iterations(), 50);
  const sim::Scenario s = KittiLike(0.0, 0.3);
  const sim::SimulatedPair p = sim::SequenceSimulator(s).SimulatePair(2);
  InitOptions v;
  v.method = InitMethod::kViso2;
  EXPECT_EQ(Initialise(p.matches, s.rig, v).iterations, 200);
}

// LIBVISO2's hand-written Jacobian against central differences of its projection, on random rows and motions
// (left perturbation of (R, t)): relative error below 1e-6 per entry block (h = 1e-6 rad or m; the difference's
// truncation error is O(h^2) of a second derivative of order f / Z^2).
TEST(Viso2, ItsJacobianIsTheProjectionsDerivative) {
  const StereoRig rig = noisevo::testing::KittiLike(0.0, 0.0).rig;
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d point(rng.Uniform(-10, 10), rng.Uniform(-3, 3), rng.Uniform(3, 60));
    const Eigen::Vector3d w0(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05));
    const Eigen::Vector3d t0(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.2, 0.2), rng.Uniform(-1.5, 0.5));
    const Rigid3 X(ExpQuaternion(w0), t0);
    const Eigen::Vector3d z(rng.Uniform(0, 1241), rng.Uniform(0, 1241), rng.Uniform(0, 376));
    Eigen::Vector4d e;
    Eigen::Matrix<double, 4, 6> J;
    ASSERT_TRUE(Viso2Residual(rig, X.R(), X.translation, point, z, &e, &J));
    Eigen::Matrix<double, 4, 6> numeric;
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      Vector6d d = Vector6d::Zero();
      d(j) = h;
      const auto moved = [&](const Vector6d& delta) {
        const Eigen::Quaterniond dq = ExpQuaternion(delta.head<3>());
        const Rigid3 Y(dq * X.rotation, dq * X.translation + delta.tail<3>());
        Eigen::Vector4d r;
        EXPECT_TRUE(Viso2Residual(rig, Y.R(), Y.translation, point, z, &r, nullptr));
        return r;
      };
      numeric.col(j) = -(moved(d) - moved(-d)) / (2 * h);  // the projection's derivative: -de
    }
    EXPECT_LT((J - numeric).norm(), 1e-6 * J.norm() + 1e-6) << "trial " << trial << "\n" << J << "\n" << numeric;
    // The residual is measured minus projected, (uL, v, uR, v).
    const Eigen::Vector3d p = rig.Project(X * point);
    EXPECT_NEAR(e(0), z.x() - p.x(), 1e-12);
    EXPECT_NEAR(e(1), z.z() - p.z(), 1e-12);
    EXPECT_NEAR(e(2), z.y() - p.y(), 1e-12);
    EXPECT_EQ(e(1), e(3));
  }
}

// LIBVISO2's inlier test on hand-made rows: |e|^2 over (uL, v, uR, v), v counted twice, strictly below T^2.
TEST(Viso2, ItsInlierTestCountsTheRowResidualTwice) {
  const double t2 = 4.0;  // T = 2 px
  EXPECT_TRUE(Viso2IsInlier(Eigen::Vector4d(1.9, 0, 0, 0), t2));
  EXPECT_FALSE(Viso2IsInlier(Eigen::Vector4d(2.0, 0, 0, 0), t2));        // at T: out
  EXPECT_TRUE(Viso2IsInlier(Eigen::Vector4d(1.2, 0, 1.2, 0), t2));       // 2.88
  EXPECT_FALSE(Viso2IsInlier(Eigen::Vector4d(0, 1.5, 0, 1.5), t2));      // dv = 1.5 twice: 4.5
  EXPECT_TRUE(Viso2IsInlier(Eigen::Vector4d(0, 1.4, 0, 1.4), t2));       // 3.92
  const StereoRig rig = noisevo::testing::KittiLike(0.0, 0.0).rig;
  // Through Viso2Residual: a row 1.5 px off in v alone is an outlier at T = 2 (2 x 1.5^2 = 4.5), one 1.5 px off in
  // uL alone an inlier.
  const Eigen::Vector3d point(1, 0.5, 10), p = rig.Project(point);
  Eigen::Vector4d e;
  ASSERT_TRUE(Viso2Residual(rig, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), point,
                            p + Eigen::Vector3d(0, 0, 1.5), &e, nullptr));
  EXPECT_FALSE(Viso2IsInlier(e, t2));
  ASSERT_TRUE(Viso2Residual(rig, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), point,
                            p + Eigen::Vector3d(1.5, 0, 0), &e, nullptr));
  EXPECT_TRUE(Viso2IsInlier(e, t2));
}

TEST(Viso2, ExactDataGivesTheExactMotionAndNoisyDataItsKnownAccuracy) {
  // Noise-free rows with 30% outliers: LIBVISO2's 3-point Gauss-Newton fits are exact, so the motion is the
  // truth (to the 1e-8 convergence of the final fit) and its inliers are exactly the true inliers (an outlier
  // lands within T = 2 px of its own projection with probability ~ 2e-6 per row). Weighted or not.
  const sim::Scenario s = KittiLike(0.0, 0.3);
  const sim::SequenceSimulator simulator(s);
  for (bool weights : {false, true}) {
    for (int k : {1, 6}) {
      const sim::SimulatedPair p = simulator.SimulatePair(k);
      Viso2Options o;
      o.weights = weights;
      o.seed = k;
      const InitReport r = EstimateViso2(PrepareMatches(p.matches, s.rig, weights), p.matches.size(), o);
      ASSERT_TRUE(r.success) << r.failure;
      EXPECT_EQ(r.iterations, 200);
      EXPECT_LT(TranslationDistance(r.curr_from_prev, p.curr_from_prev), 1e-6);
      EXPECT_LT(RotationDistance(r.curr_from_prev, p.curr_from_prev) * kDeg, 1e-6);
      EXPECT_EQ(r.inliers, TrueInliers(p));
    }
  }
  // Too few rows: a failure naming LIBVISO2's minimum, not a crash.
  const sim::SimulatedPair p = simulator.SimulatePair(2);
  const std::vector<StereoMatch> five(p.matches.begin(), p.matches.begin() + 5);
  const InitReport few = EstimateViso2(PrepareMatches(five, s.rig, false), 5, Viso2Options{});
  EXPECT_FALSE(few.success);
  EXPECT_NE(few.failure.find("needs 6"), std::string::npos);
  // sigma = 0.5 px: the least-squares fit on the inliers is within the few-mm accuracy of 1000 rows (the
  // Cramer-Rao bound of these pairs is about 2 mm in translation; 10 mm is 5 sigma).
  const sim::Scenario noisy = KittiLike(0.5, 0.3);
  const sim::SimulatedPair q = sim::SequenceSimulator(noisy).SimulatePair(3);
  const InitReport r =
      EstimateViso2(PrepareMatches(q.matches, noisy.rig, false), q.matches.size(), Viso2Options{});
  ASSERT_TRUE(r.success);
  EXPECT_LT(TranslationDistance(r.curr_from_prev, q.curr_from_prev), 0.01);
}

}  // namespace
}  // namespace noisevo
