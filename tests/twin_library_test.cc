// The twin as a library (sim/eval/twin/twin.h) and the Monte-Carlo pool it shares with sweeps
// (sim/eval/monte_carlo.h): a noiseless twin of a simulated sequence gives every configuration the exact motion;
// a fitted twin of a simulated sequence predicts its error; validation has a row per configuration and part pair;
// the pool runs every job once, on any number of threads, and passes on the first failure.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>

#include "sim/eval/monte_carlo.h"
#include "sim/eval/twin/twin.h"
#include "sim/simulator.h"

namespace noisevo {
namespace {

// A simulated "real" sequence: its pairs (trial 0) and its exact poses.
eval::RealSequence Simulated(int frames, double sigma, double rate, std::uint64_t seed) {
  sim::Scenario s;
  s.seed = seed;
  s.trajectory.frames = frames;
  s.scene.points_per_pair = 300;
  s.noise.sigma_px = sigma;
  s.outliers.rate = rate;
  const sim::SequenceSimulator simulator(s);
  eval::RealSequence r;
  r.source = "simulated";
  r.rig = s.rig;
  r.truth = simulator.world_from_cam();
  for (int k = 1; k < frames; ++k) r.pairs.push_back(simulator.SimulatePair(k).matches);
  return r;
}

eval::TwinSettings Settings(int trials) {
  eval::TwinSettings s;
  s.trials = trials;
  s.threads = 2;
  VoConfig ba;
  ba.refine.strategy = RefineStrategy::kBundle;
  s.reference = {"msac/ba", ba};
  VoConfig viso2 = ba;
  viso2.refine.viso2_weights = true;
  s.reference_viso2 = {"msac/ba+viso2", viso2};
  return s;
}

TEST(TwinLibrary, ANoiselessTwinGivesTheExactMotion) {
  const eval::RealSequence real = Simulated(8, 0.5, 0.1, 3);
  eval::TwinSettings settings = Settings(2);
  settings.noiseless = true;
  const eval::TwinPart part = eval::BuildTwinPart(real, settings, nullptr);
  EXPECT_EQ(part.calibration.mode, "none (noiseless)");
  EXPECT_EQ(part.scenario.trajectory.replay_world_from_cam.size(), real.truth.size());
  const std::vector<eval::TwinConfig> configs = {settings.reference};
  std::vector<eval::TwinErrors> exact;
  const std::vector<eval::TwinErrors> e = eval::RunTwinConfigs(real, part, configs, settings, nullptr, &exact);
  ASSERT_EQ(e.size(), 3u);  // the real run and 2 trials
  EXPECT_GT(e[0].trans_mm, 0.1);  // the "real" pairs are noisy
  for (int t = 1; t <= 2; ++t) EXPECT_LT(exact[t].trans_mm, 1e-6) << t;
}

TEST(TwinLibrary, AFittedTwinOfASimulatedSequencePredictsItsError) {
  const eval::RealSequence real = Simulated(14, 0.5, 0.1, 4);
  eval::TwinSettings settings = Settings(6);
  settings.calibration = eval::TwinCalibrationMode::kNone;
  const eval::TwinPart part = eval::BuildTwinPart(real, settings, nullptr);
  EXPECT_NEAR(part.scenario.noise.sigma_px, 0.5, 0.1);
  const std::vector<eval::TwinConfig> configs = {settings.reference};
  const std::vector<eval::TwinErrors> e = eval::RunTwinConfigs(real, part, configs, settings);
  double twin = 0;
  for (int t = 1; t <= 6; ++t) twin += e[t].trans_mm / 6;
  // 13 pairs of one draw against 6 of the twin: the same within a factor 1.6 (a wrong noise or geometry gives 3x).
  EXPECT_GT(twin / e[0].trans_mm, 1 / 1.6);
  EXPECT_LT(twin / e[0].trans_mm, 1.6);
  // The physical calibration of a sequence without calibration error: the kept model's values are within 4 sds of 0.
  ASSERT_TRUE(part.calibration.physical_fitted);
  if (const eval::CalibrationEstimate* k = part.physical.Kept()) {
    for (size_t j = 0; j < k->value.size(); ++j) EXPECT_LT(std::abs(k->value[j]), 4 * k->sd[j]) << k->model.name;
  }
}

TEST(TwinLibrary, ValidationHasARowPerConfigurationAndPartPair) {
  const eval::RealSequence real = Simulated(13, 0.4, 0.1, 5);
  eval::TwinSettings settings = Settings(2);
  settings.calibration = eval::TwinCalibrationMode::kNone;
  const std::vector<eval::TwinConfig> configs = {settings.reference, settings.reference_viso2};
  const eval::Validation v = eval::ValidateTwin(real, 2, configs, settings);
  ASSERT_EQ(v.names, (std::vector<std::string>{"0-6", "6-12"}));
  ASSERT_EQ(v.rows.size(), 2u * 2 * 2);
  for (const eval::ValidationRow& r : v.rows) {
    EXPECT_EQ(r.in_sample, r.fitted == r.predicted);
    EXPECT_GT(r.ratio, 0.4) << r.fitted << " " << r.predicted;
    EXPECT_LT(r.ratio, 2.5) << r.fitted << " " << r.predicted;
  }
  EXPECT_EQ(v.agreement.size(), eval::CalibrationCandidates().size());
  EXPECT_THROW(eval::ValidateTwin(real, 3, configs, settings), std::invalid_argument);  // parts of 4 pairs
}

TEST(MonteCarlo, ThePoolRunsEveryJobOnceOnAnyNumberOfThreads) {
  for (int threads : {1, 2, 7}) {
    std::vector<std::atomic<int>> runs(100);
    eval::ParallelOptions o;
    o.threads = threads;
    long last = -1;
    o.progress = [&](long done) { last = done; };
    eval::ParallelFor(100, o, [&](long i) { ++runs[i]; });
    for (int i = 0; i < 100; ++i) EXPECT_EQ(runs[i], 1) << threads << " " << i;
    EXPECT_EQ(last, 100);
  }
  eval::ParallelFor(0, {}, [](long) { FAIL() << "no job"; });
}

TEST(MonteCarlo, AFailureStopsThePoolAndIsPassedOn) {
  std::atomic<int> after{0};
  eval::ParallelOptions o;
  o.threads = 1;
  EXPECT_THROW(eval::ParallelFor(50, o,
                                 [&](long i) {
                                   if (i == 3) throw std::runtime_error("job 3");
                                   if (i > 3) ++after;
                                 }),
               std::runtime_error);
  EXPECT_EQ(after, 0);  // one worker: nothing after the failure started
  o.stop = [] { return true; };
  std::atomic<int> ran{0};
  eval::ParallelFor(50, o, [&](long) { ++ran; });
  EXPECT_EQ(ran, 0);
}

TEST(MonteCarlo, ATrialsPairsGiveTheSameRunAsTheSimulator) {
  sim::Scenario s;
  s.trajectory.frames = 5;
  s.scene.points_per_pair = 200;
  const sim::SequenceSimulator simulator(s);
  VoConfig config;
  const auto pairs = eval::SimulateTrialPairs(simulator, 3);
  const VoResult a = eval::RunVoOnTrial(simulator, config, 3);
  const VoResult b = eval::RunVoOnTrial(simulator, config, 3, &pairs);
  ASSERT_EQ(a.pairs.size(), 4u);
  for (size_t k = 0; k < a.pairs.size(); ++k) {
    EXPECT_EQ(a.pairs[k].curr_from_prev.translation, b.pairs[k].curr_from_prev.translation);
    EXPECT_EQ(a.pairs[k].curr_from_prev.rotation.coeffs(), b.pairs[k].curr_from_prev.rotation.coeffs());
  }
  std::vector<std::vector<StereoMatch>> real(pairs.begin() + 1, pairs.end());
  const VoResult c = eval::RunVoOnPairs(real, s.rig, config, 3);
  EXPECT_EQ(c.pairs.back().curr_from_prev.translation, a.pairs.back().curr_from_prev.translation);
}

}  // namespace
}  // namespace noisevo
