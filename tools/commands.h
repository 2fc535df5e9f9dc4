// The subcommands of the noisevo program. Each returns the exit status; bad input throws io::InputError (exit
// 2).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "estimators/options/estimator_options.h"
#include "tools/estimator_flags.h"
#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "estimators/vo/stereo_vo.h"
#include "sim/eval/twin/twin.h"
#include "tools/frontend/renderer.h"
#include "tools/frontend/stereo_frontend.h"

namespace noisevo::cli {

int RunSimulate(const std::string& scenario_path, const std::string& out, std::optional<std::uint64_t> seed);
int RunDemo(const std::string& out);

// `noisevo options`: the option table, as text, json or markdown (docs/command-line.md holds the markdown).
int RunOptions(const std::string& format);
std::string OptionsMarkdown();
nlohmann::json OptionsTableJson();

int RunEstimate(const std::string& calib, const std::string& matches, const EstimatorFlags& flags);
// The JSON `estimate` prints, for rows already read (the Python module calls it too: the same numbers).
// Throws io::InputError for bad flags.
nlohmann::json EstimateJson(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                            const EstimatorFlags& flags);

struct VoFlags {
  std::string sequence;    // a sequence folder (CONVENTIONS.md)
  std::string kitti_root;  // or a KITTI Odometry root ...
  std::string seq;         // ... and its sequence number
  std::string out;         // estimated poses (KITTI format)
  std::string report;      // optional per-pair JSON
  EstimatorFlags estimator;
};
int RunVoCommand(const VoFlags& flags);
// The per-pair errors against a ground truth (mean and 95% CI) and the KITTI metric (its lengths, or 1/8,
// 1/4, 1/2 of a path shorter than 200 m), as JSON; and printed as two lines.
nlohmann::json AgainstTruth(const std::vector<Rigid3>& world_from_cam_truth, const VoResult& result);
void PrintAgainstTruth(const nlohmann::json& against);
// The per-pair JSON report of `vo --report` (every input: sequence folder, KITTI or Tsukuba).
nlohmann::json VoReportJson(const std::string& source, const EstimatorFlags& estimator,
                            const VoResult& result);

// The image front end (tools/frontend): its options, the real-image commands.
struct FrontendFlags {
  std::string kitti_root, seq, out;
  std::string tsukuba_root, illumination = "daylight";  // instead of kitti_root and seq
  int first = 0, last = -1;
  frontend::FrontendOptions options;
};
int RunMatches(const FrontendFlags& flags);
int RunVoKitti(const VoFlags& vo, const FrontendFlags& frontend);
int RunStereoStats(const std::string& left, const std::string& right, const std::string& out_csv,
                   const frontend::FrontendOptions& options);
int RunTemporalStats(const std::vector<std::string>& images, const frontend::FrontendOptions& options,
                     double track_max_px);
int RunRender(const std::string& scenario, const std::string& out, const frontend::RenderOptions& options,
              std::optional<std::uint64_t> seed);
int RunFrontendNoise(const FrontendFlags& flags, const std::string& out_csv);

// A real sequence's temporal matches in memory, its rig and its ground truth (sim/eval/twin/twin.h).
using RealMatches = eval::RealSequence;
// The front end over a KITTI (or New Tsukuba) sequence, frames [first, last].
RealMatches LoadFrontendMatches(const FrontendFlags& flags, int row_every, bool require_truth = false);

// `noisevo twin`: the simulated twin of a real sequence (tools/cmd_twin.cc, docs/real-sequences.md#the-twin).
struct TwinFlags {
  FrontendFlags frontend;  // --kitti ROOT --seq NN [--first --last], or ...
  std::string sequence;    // ... a matches folder with poses.txt (noisevo matches, or simulate)
  std::string out;
  std::vector<std::string> configs;  // init/refine[+viso2]
  int trials = 20;
  int threads = 0;  // 0: every core
  std::uint64_t seed = 1;
  double cut_px = 3.0;
  // physical: the rows' calibration (stable between halves) and the step scale solved for; fit: the border
  // disparity error and the step scale on a grid against the step ratios; none: as given
  std::string calibration = "physical";
  bool noiseless = false;           // the geometry alone: exact rows, no outliers, the nominal calibration
  std::string reference;            // a scenario: the gap study (its prediction, one factor at a time from it)
  std::string from;                 // another twin's folder: its noise and calibration, refitting neither
  int validate_parts = 0;           // K >= 2: fitted on each of K consecutive parts, predicting the others
};
int RunTwin(const TwinFlags& flags);

// Real noise on the EuRoC pairs, with known calibration errors injected at rectification
// (tools/cmd_euroc_stats.cc; the simulator equivalent in sim/calibration_error.h).
struct EurocStatsFlags {
  std::string root, csv, temporal_csv, injection_csv, vo_csv;
  std::vector<std::string> inject;  // "k1=0.01,roll_deg=0.05", one a run
  std::vector<std::string> vo;      // "msac/ba": VO configurations to run on the pairs under each calibration
  int first = 0, last = -1;
  double cut_px = 5.0;
  frontend::FrontendOptions options;
};
int RunEurocStats(const EurocStatsFlags& flags);
// --cut of fit-noise and euroc-stats, checked before any file is read: a number of px in (0, 1000].
void CheckCutPx(double cut_px);

// The simulator's noise model fitted to measured differences, written as a scenario.
struct FitNoiseFlags {
  std::string stereo_csv, temporal_csv, base, out, report, name, note;
  std::string column = "dv";  // the difference to fit: dv (vL - vR), or e.g. e_disparity of frontend-noise
  double cut_px = 5.0;
  std::string command_line;  // for the scenario's header
};
int RunFitNoise(const FitNoiseFlags& flags);

int RunEvaluate(const std::string& gt, const std::string& est, const std::string& lengths);

int RunSweepCommand(const std::string& path, const std::string& out, int threads, const std::string& shard);
// Parses and checks a sweep file whole (exit 2 naming its line when it is bad); runs nothing.
int RunSweepCheck(const std::string& path);
int RunMergeCommand(const std::vector<std::string>& dirs, const std::string& out);
// The demo sweep compiled into the program (scenarios/sweeps/demo.yaml).
const std::string& EmbeddedDemoSweepYaml();

}  // namespace noisevo::cli
