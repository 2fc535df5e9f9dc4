// The simulated twin of a real sequence as a library (noisevo twin is its command line; docs/real-sequences.md#the-
// twin): the fit (geometry, noise, calibration, the ground truth's own error), the scenario it makes, the runs of
// estimator configurations on the real pairs and on the twin's trials, out-of-sample validation on consecutive
// parts, and the gap study against a reference scenario, all with typed results. No file is read or written
// here: the caller gives the real sequence, and a TwinStore when the scenario must go through its files.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/calibration_fit.h"
#include "sim/eval/noise_fit.h"
#include "sim/eval/truth_error.h"
#include "sim/eval/twin_fit.h"
#include "sim/scenario.h"

namespace noisevo::eval {

// A real sequence's temporal matches in memory (with their feature tracks), its rig and its ground truth
// (rebased: the first frame is the identity; empty when the dataset has none).
struct RealSequence {
  std::string source;
  StereoRig rig;
  std::vector<Rigid3> truth;
  std::vector<std::vector<StereoMatch>> pairs;  // pairs[k - 1]: frames k-1 -> k
  // vL - vR and uL of every mutual stereo match (before the epipolar test) of every `row_every`-th frame: the
  // rectification's roll and pitch (eval::FitRowOffset). Empty for a matches folder.
  std::vector<double> row_dv, row_ul;
  std::vector<int> row_frame;  // the frame of each (0: the first frame taken)
};

// Pairs [first, first + count) of a sequence, with their poses (first .. first + count, rebased so that the first
// is the identity: the replayed trajectory starts there, and the twin's world points are in its frame) and the
// rectification rows of their frames.
RealSequence PartOf(const RealSequence& real, int first, int count);

// An estimator configuration and the name results give it ("msac/ba+viso2").
struct TwinConfig {
  std::string name;
  VoConfig vo;
};

// Per-pair errors of a run against a truth: mean translation (mm) and rotation (deg) error, and the mean step
// ratio |t_est| / |t_true| over the pairs that move (> 1 cm); each pair's translation error (eval::ErrorsAgainstTruth,
// vo's per-pair errors).
struct TwinErrors {
  double trans_mm = 0, rot_deg = 0, step_ratio = NAN;
  int failed = 0;
  std::vector<double> pair_trans_mm;
};
TwinErrors TwinErrorsOf(const std::vector<Rigid3>& world_from_cam_truth, const VoResult& run);

// What a twin carries to frames it was not fitted on (--from, --validate): its noise and its calibration (the
// border disparity error, the baseline, the rectification's roll and pitch, the physical model's parameters), and
// its ground-truth error model. The geometry, the outlier mix and the rows are always those of the frames it
// predicts.
struct TwinModel {
  std::string source;  // the twin folder, or the part, it was fitted on
  sim::NoiseOptions noise;
  sim::CalibrationBias bias;
  double truth_trans_sd_mm = 0, truth_rot_sd_deg = 0;  // per pair and axis
};

enum class TwinCalibrationMode { kFit, kPhysical, kNone };

// A scenario's files, for a caller that keeps them (noisevo twin writes twin.yaml, poses.txt and twin_points.csv
// and simulates what they give back). `folder` is "" for the whole sequence's twin and "parts/NAME" for a part's.
struct TwinStore {
  // The replayed poses and the points (s->trajectory.replay_world_from_cam, s->scene.points) written and read
  // back in place; unset: kept as they are.
  std::function<void(const std::string& folder, sim::Scenario* s)> round_trip;
  // The finished scenario (its twin.yaml); unset: not kept.
  std::function<void(const std::string& folder, const sim::Scenario& s)> write;
};

// How the long loops report progress: a reporter for `total` jobs of `what` ("twin", "twin calibration").
using ProgressFactory = std::function<std::function<void(long done)>(const std::string& what, long total)>;

struct TwinSettings {
  std::uint64_t seed = 1;  // the twin's and the estimators' (each job seeded from (seed, frame, trial))
  int trials = 20;
  double cut_px = 3.0;
  TwinCalibrationMode calibration = TwinCalibrationMode::kPhysical;
  bool noiseless = false;  // the geometry alone: exact rows, no outliers, the nominal calibration
  int threads = 1;
  // The estimate the rows are classified about and the calibration's two step ratios (msac/ba, msac/ba+viso2).
  TwinConfig reference, reference_viso2;
  ProgressFactory progress;  // may be empty
};

// The calibration's fit (the grid of border and step scale against the real step ratios; its result).
struct TwinGridCell {
  double border_px = 0, step_scale = 1, step_ratio = NAN, step_ratio_viso2 = NAN, loss = NAN;
};
struct TwinCalibration {
  std::string mode;  // "fit", "physical", "none", "none (noiseless)", "from SOURCE", or a physical fallback's note
  double real_step_ratio = NAN, real_step_ratio_viso2 = NAN;
  std::vector<TwinGridCell> grid;  // empty when not fitted
  bool physical_fitted = false;    // TwinPart::physical holds the candidates
  double border_px = 0, step_scale = 1, baseline_m = 0;
};

// The twin of some frames: their geometry (rows, tracks, outliers; from the reference's estimate on them), and the
// noise, calibration and ground-truth error fitted on them, or a given model's.
struct TwinPart {
  VoResult reference_run;  // the reference on the real pairs: the motion the rows are classified about
  TwinGeometry geometry;
  TwinNoise noise, closed_form;  // noise.noise is the scenario's, fitted or given
  std::vector<TwinNoiseCandidate> noise_candidates;
  RowOffset row_offset;
  PhysicalCalibration physical;  // the rows' own calibration, each pair's motion free (calibration_fit.h)
  TwinCalibration calibration;
  TwinErrors real_reference, real_reference_viso2;
  // The ground truth's own error: the reference's spread on the real pairs beyond what its twin (the estimator
  // alone, on the same geometry, noise and calibration, against an exact truth) makes, and beyond its covariances
  // (an upper bound).
  TruthErrorEstimate truth_error, truth_error_covariance;
  // The ground-truth error model the twin predicts against: its own estimate, or the given model's.
  double truth_trans_sd_mm = 0, truth_rot_sd_deg = 0;
  sim::Scenario scenario;

  TwinModel Model(const std::string& source) const {
    return {source, scenario.noise, scenario.bias, truth_trans_sd_mm, truth_rot_sd_deg};
  }
};

// A fit that the real sequence cannot support (too few inlier rows for the noise): the caller's input error.
struct TwinInputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// The twin of `real` (its poses the ground truth, rebased). `given`: another twin's model instead of the fit.
// `folder`: the TwinStore folder of this part. Throws TwinInputError when the noise cannot be fitted, and
// std::invalid_argument when the scenario it makes is not valid.
TwinPart BuildTwinPart(const RealSequence& real, const TwinSettings& settings, const TwinModel* given,
                       const TwinStore& store = {}, const std::string& folder = "");

// Every configuration on the part's real pairs (index c * (1 + trials)) and on its twin's trials 0 .. trials - 1
// (the indices after it). A twin trial's errors are against a ground truth drawn from the part's ground-truth
// error model (the prediction of what the real column measures); `exact`, when given, gets them against the
// twin's exact truth (the estimator alone). `real_poses`, when given, gets each configuration's real trajectory.
std::vector<TwinErrors> RunTwinConfigs(const RealSequence& real, const TwinPart& part,
                                       const std::vector<TwinConfig>& configs, const TwinSettings& settings,
                                       std::vector<std::vector<Rigid3>>* real_poses = nullptr,
                                       std::vector<TwinErrors>* exact = nullptr);

// --validate K: the sequence cut into K consecutive parts; each part's twin is fitted on it (folder
// "parts/FIRST-LAST") and predicts every part, itself (in sample) and the others (out of sample: its model on
// their geometry, refitting nothing; folder "parts/PREDICTED_from_FITTED").
struct ValidationRow {
  std::string config, fitted, predicted;
  bool in_sample = false;
  double real_trans_mm = 0, real_rot_deg = 0, twin_trans_mm = 0, twin_trans_ci = NAN, twin_rot_deg = 0, ratio = NAN;
};
struct CalibrationAgreement {
  std::string candidate;
  bool parts_agree = false;
  double worst_ratio = 0;  // the largest |difference| / its 95% bound over every two parts
};
struct Validation {
  std::vector<std::string> names;  // the parts' "FIRST-LAST"
  std::vector<TwinPart> fitted;    // each part's own twin
  std::vector<ValidationRow> rows;  // per (fitted, predicted) and configuration
  std::vector<CalibrationAgreement> agreement;  // per physical candidate
};
constexpr int kMinValidatePairs = 5;  // a part's real error is a mean over its pairs
// std::invalid_argument when a part would have fewer than kMinValidatePairs pairs.
Validation ValidateTwin(const RealSequence& real, int parts, const std::vector<TwinConfig>& configs,
                        const TwinSettings& settings, const TwinStore& store = {});

// The gap study: the reference scenario's own prediction, and the twin with one factor at a time taken from it
// (its noise, calibration, outliers, rows per pair, depths), and the twin without the correlation along its tracks.
// `same(a, b)`: whether two scenarios are the same (their files; a factor whose variant is the twin itself is the
// twin unchanged). twin_mm[c]: the twin's trials' errors of configuration c against its exact truth.
struct GapCell {
  double trans_mm = 0, ci = NAN, share_of_gap = NAN;  // share NaN: no gap its CI separates from 0
};
struct GapStudy {
  std::vector<std::string> variants;       // "reference", then "twin_with_reference_noise", ...
  std::vector<std::vector<GapCell>> cells;  // [variant][config]
  std::vector<double> twin_mean;            // [config]: the mean of twin_mm[c]
};
GapStudy RunGapStudy(sim::Scenario reference, const sim::Scenario& twin, const std::vector<TwinConfig>& configs,
                     const std::vector<std::vector<double>>& twin_mm, const TwinSettings& settings,
                     const std::function<bool(const sim::Scenario&, const sim::Scenario&)>& same);

}  // namespace noisevo::eval
