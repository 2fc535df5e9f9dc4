// eval::FitCalibration and FitPhysicalCalibration (sim/eval/calibration_fit.h): known calibration errors put into
// the simulator's true rig come back from the rows, within their bootstrap CIs; a ground truth with its own
// per-pair error does not move the free-motion fit; degenerate input is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/geometry/random.h"
#include "estimators/geometry/so3.h"
#include "sim/eval/calibration_fit.h"
#include "sim/eval/truth_error.h"
#include "sim/simulator.h"

namespace noisevo {
namespace {

using P = eval::CalibrationParameter;

struct Sequence {
  StereoRig rig;
  std::vector<Rigid3> truth;
  std::vector<std::vector<StereoMatch>> pairs;
};

// A KITTI-like drive of `pairs` pairs, sigma 0.5 px, 10% outliers, with the given calibration error.
Sequence Simulate(const sim::CalibrationBias& bias, int pairs, std::uint64_t seed) {
  sim::Scenario s;
  s.seed = seed;
  s.trajectory.frames = pairs + 1;
  s.scene.points_per_pair = 400;
  s.outliers.rate = 0.1;
  s.bias = bias;
  const sim::SequenceSimulator simulator(s);
  Sequence q;
  q.rig = s.rig;
  q.truth = simulator.world_from_cam();
  for (int k = 1; k <= pairs; ++k) q.pairs.push_back(simulator.SimulatePair(k).matches);
  return q;
}

// |estimate - truth| within 4 bootstrap sds (and the truth inside a CI twice as wide as the 95% one).
void ExpectRecovered(const eval::CalibrationEstimate& e, int j, double truth, const char* what) {
  ASSERT_TRUE(e.ok) << e.failure;
  EXPECT_NEAR(e.value[j], truth, 4 * e.sd[j]) << what << " sd " << e.sd[j];
  const double half = e.ci95[j][1] - e.ci95[j][0];
  EXPECT_GT(truth, e.ci95[j][0] - half / 2) << what;
  EXPECT_LT(truth, e.ci95[j][1] + half / 2) << what;
}

TEST(CalibrationFit, RecoversAKnownOffsetAndBorderWithTheMotionFree) {
  sim::CalibrationBias bias;
  bias.right.cx_px = 0.6;
  bias.border_disparity_px = 1.5;
  const Sequence q = Simulate(bias, 30, 11);
  eval::CalibrationFitOptions o;
  o.free_motion = true;
  const eval::CalibrationEstimate e =
      eval::FitCalibration(q.rig, q.truth, q.pairs, {"offset+border", {P::kRightCx, P::kBorder}}, o);
  ExpectRecovered(e, 0, 0.6, "right_cx_px");
  ExpectRecovered(e, 1, 1.5, "border_disparity_px");
  EXPECT_LT(e.sd[0], 0.1);
  EXPECT_LT(e.sd[1], 0.2);
  // The corrected rows' residual is the noise's: about 0.5 px per coordinate over 3 of 6 degrees of freedom.
  EXPECT_LT(e.rms_after_px, e.rms_before_px);
  EXPECT_NEAR(e.rms_after_px, 0.5 / std::sqrt(2.0), 0.06);
  const sim::CalibrationBias back = e.AsBias(q.rig);
  EXPECT_DOUBLE_EQ(back.right.cx_px, e.value[0]);
  EXPECT_DOUBLE_EQ(back.border_disparity_px, e.value[1]);
}

TEST(CalibrationFit, RecoversABaselineErrorAgainstAnExactTruth) {
  sim::CalibrationBias bias;
  bias.baseline_m = 0.01 * StereoRig{}.baseline;  // 1%
  bias.border_disparity_px = 1.0;
  const Sequence q = Simulate(bias, 30, 12);
  const eval::CalibrationEstimate e = eval::FitCalibration(
      q.rig, q.truth, q.pairs, {"border+baseline", {P::kBorder, P::kBaseline}}, eval::CalibrationFitOptions{});
  ExpectRecovered(e, 0, 1.0, "border_disparity_px");
  ExpectRecovered(e, 1, 0.01, "baseline_rel");
  EXPECT_NEAR(e.AsBias(q.rig).baseline_m, bias.baseline_m, 4 * e.sd[1] * q.rig.baseline);
}

TEST(CalibrationFit, NoErrorGivesNone) {
  const Sequence q = Simulate(sim::CalibrationBias{}, 20, 13);
  eval::CalibrationFitOptions o;
  o.free_motion = true;
  const eval::CalibrationEstimate e =
      eval::FitCalibration(q.rig, q.truth, q.pairs, {"offset+border", {P::kRightCx, P::kBorder}}, o);
  ExpectRecovered(e, 0, 0.0, "right_cx_px");
  ExpectRecovered(e, 1, 0.0, "border_disparity_px");
}

// A ground truth with a per-pair error of 10 mm and 0.02 deg per axis (real GPS/INS scale): against it the
// motion-fixed fit's border moves by many of its sds, the free-motion fit recovers the known value.
TEST(CalibrationFit, TheGroundTruthsOwnErrorDoesNotEnterTheFreeMotionFit) {
  sim::CalibrationBias bias;
  bias.border_disparity_px = 1.5;
  bias.right.cx_px = 0.3;
  Sequence q = Simulate(bias, 30, 14);
  std::vector<Rigid3> noisy{q.truth.front()};
  for (size_t k = 1; k < q.truth.size(); ++k) {
    const Rigid3 step = q.truth[k].Inverse() * q.truth[k - 1];
    const Rigid3 drawn = eval::PerturbMotion(step, 0.010, 0.02 * M_PI / 180, 5, static_cast<int>(k), 0);
    noisy.push_back(noisy.back() * drawn.Inverse());
  }
  const eval::CalibrationModel model{"offset+border", {P::kRightCx, P::kBorder}};
  eval::CalibrationFitOptions o;
  o.free_motion = true;
  const eval::CalibrationEstimate free_fit = eval::FitCalibration(q.rig, noisy, q.pairs, model, o);
  ExpectRecovered(free_fit, 0, 0.3, "right_cx_px");
  ExpectRecovered(free_fit, 1, 1.5, "border_disparity_px");
  o.free_motion = false;
  const eval::CalibrationEstimate fixed_fit = eval::FitCalibration(q.rig, noisy, q.pairs, model, o);
  ASSERT_TRUE(fixed_fit.ok) << fixed_fit.failure;
  EXPECT_GT(fixed_fit.rms_after_px, 1.2 * free_fit.rms_after_px);  // the truth's error is in its residuals
}

// A known rectification roll and pitch (what the stereo rows measure) moves uR too; given as known, it is taken
// out of the rows first and the border term comes back unbiased.
TEST(CalibrationFit, AKnownRectificationErrorIsTakenOutFirst) {
  sim::CalibrationBias bias;
  bias.border_disparity_px = 1.5;
  bias.right_rotation_deg = Eigen::Vector3d(0.05, 0.0, -0.08);  // pitch, yaw, roll
  const Sequence q = Simulate(bias, 30, 17);
  eval::CalibrationFitOptions o;
  o.free_motion = true;
  const eval::CalibrationModel model{"offset+border", {P::kRightCx, P::kBorder}};
  const eval::CalibrationEstimate plain = eval::FitCalibration(q.rig, q.truth, q.pairs, model, o);
  o.known.right_rotation_deg = bias.right_rotation_deg;
  const eval::CalibrationEstimate corrected = eval::FitCalibration(q.rig, q.truth, q.pairs, model, o);
  ExpectRecovered(corrected, 0, 0.0, "right_cx_px");
  ExpectRecovered(corrected, 1, 1.5, "border_disparity_px");
  ASSERT_TRUE(plain.ok);
  EXPECT_LT(corrected.rms_after_px, plain.rms_after_px);
}

TEST(CalibrationFit, PhysicalCalibrationKeepsAStableCandidate) {
  sim::CalibrationBias bias;
  bias.border_disparity_px = 2.0;
  const Sequence q = Simulate(bias, 24, 15);
  const eval::PhysicalCalibration pc = eval::FitPhysicalCalibration(q.rig, q.truth, q.pairs, {});
  ASSERT_TRUE(pc.halves_judged);
  ASSERT_EQ(pc.whole.size(), eval::CalibrationCandidates().size());
  ASSERT_NE(pc.Kept(), nullptr);
  // The border alone explains it: no larger candidate lowers the residual by 1%.
  EXPECT_EQ(pc.Kept()->model.name, "border");
  EXPECT_TRUE(pc.stable[pc.kept]);
  ExpectRecovered(*pc.Kept(), 0, 2.0, "border_disparity_px");
  // 2 px at the border is a right-camera yaw of 2 / (f (cx / f)^2) rad.
  EXPECT_NEAR(eval::BorderAsRightYawDeg(2.0, q.rig), 2.0 / (q.rig.f * std::pow(q.rig.cx / q.rig.f, 2)) * 180 / M_PI,
              1e-12);
}

TEST(CalibrationFit, RefusesWhatTheRowsCannotDetermine) {
  const Sequence q = Simulate(sim::CalibrationBias{}, 6, 16);
  eval::CalibrationFitOptions o;
  o.free_motion = true;
  const eval::CalibrationEstimate scale =
      eval::FitCalibration(q.rig, q.truth, q.pairs, {"baseline", {P::kBaseline}}, o);
  EXPECT_FALSE(scale.ok);
  EXPECT_NE(scale.failure.find("baseline_rel"), std::string::npos) << scale.failure;
  const std::vector<std::vector<StereoMatch>> empty(q.pairs.size());
  const eval::CalibrationEstimate none = eval::FitCalibration(q.rig, q.truth, empty, {"border", {P::kBorder}}, o);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.failure.find("0 rows"), std::string::npos) << none.failure;
  EXPECT_THROW(eval::FitCalibration(q.rig, {q.truth.front()}, q.pairs, {"border", {P::kBorder}}, o),
               std::invalid_argument);
  EXPECT_THROW(eval::FitCalibration(q.rig, q.truth, q.pairs, {"none", {}}, o), std::invalid_argument);
}

}  // namespace
}  // namespace noisevo
