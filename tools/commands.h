// The subcommands of the noisevo program. Each returns the exit status; bad input throws io::InputError (exit
// 2).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "estimators/refine/refine.h"
#include "estimators/robust/initialise.h"
#include "estimators/vo/stereo_vo.h"
#include "tools/frontend/renderer.h"
#include "tools/frontend/stereo_frontend.h"

namespace noisevo::cli {

int RunSimulate(const std::string& scenario_path, const std::string& out, std::optional<std::uint64_t> seed);
int RunDemo(const std::string& out);

// The estimator options every estimating command shares (estimate, vo, sweep).
struct EstimatorFlags {
  std::string init = "msac";
  std::string refine = "none";
  std::string solver = "gao";
  std::string weights = "none";
  std::string classification = "two_view";  // paper: the initialiser's inliers are kept through refinement
  std::string backend = "gauss_newton";     // refinement solver: gauss_newton (dedicated) or ceres
  std::string refine_cost = "fitted";       // fitted (the initialiser's noise model) or squared (LS on its inliers)
  double noise_dof = 1.0;                   // ba_noise: the t's nu (1: Cauchy, the paper; 0: fitted)
  std::string noise_em = "squarem";         // ba_noise: the EM, SQUAREM-accelerated or plain (the same fixed point)
  std::optional<double> threshold_px;
  std::optional<int> iterations;  // default 1000 (the paper), 200 for viso2 (LIBVISO2)
  std::uint64_t seed = 1;
  double sigma_px = 1.0;
  double min_depth_m = 1.0;
  bool adaptive = false;
  std::string stopping = "standard";  // the adaptive rule: standard or exact
  double confidence = 0.999;
  bool orsa = false;
  bool local_optimisation = false;  // LO-RANSAC for ransac, msac, acransac
  std::string sampling = "uniform";   // or prosac (by the rows' descriptor distance)
  bool sprt = false;                  // SPRT early rejection
  std::string residual_noise = "isotropic";  // or propagated (robust/residual_noise.h)
  double sigma_max_px = 8.0;        // MAGSAC++
  double erode_b_px = 1.0;
  std::optional<double> acransac_max_threshold_px;
  std::string image_size;  // "WxH"; calib.txt has none
};

// Check the flags and turn them into library options; throw InputError naming the option.
InitOptions ToInitOptions(const EstimatorFlags& flags);
RefineOptions ToRefineOptions(const EstimatorFlags& flags);
// "WxH" into the rig's image size (nothing when empty); each side a whole number in [1, kMaxImageSidePx].
constexpr int kMaxImageSidePx = 100000;
void ApplyImageSize(const std::string& text, StereoRig* rig);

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
// The per-pair errors against a ground truth (mean and 95% CI) and the KITTI metric (its lengths, or 1/8, 1/4, 1/2
// of a path shorter than 200 m), as JSON; and printed as two lines.
nlohmann::json AgainstTruth(const std::vector<Rigid3>& world_from_cam_truth, const VoResult& result);
void PrintAgainstTruth(const nlohmann::json& against);
// The per-pair JSON report of `vo --report` (every input: sequence folder, KITTI or Tsukuba).
nlohmann::json VoReportJson(const std::string& source, const EstimatorFlags& estimator, const VoResult& result);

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
int RunTemporalStats(const std::vector<std::string>& images, const frontend::FrontendOptions& options);
int RunRender(const std::string& scenario, const std::string& out, const frontend::RenderOptions& options,
              std::optional<std::uint64_t> seed);
int RunFrontendNoise(const FrontendFlags& flags, const std::string& out_csv);

// Real noise on the EuRoC pairs, with known calibration errors injected at rectification (tools/cmd_real_noise.cc).
struct EurocStatsFlags {
  std::string root, csv, temporal_csv, injection_csv, vo_csv;
  std::vector<std::string> inject;  // "k1=0.01,roll_deg=0.05", one a run
  std::vector<std::string> vo;      // "msac/ba": VO configurations to run on the pairs under each calibration
  int first = 0, last = -1;
  double cut_px = 5.0;
  frontend::FrontendOptions options;
};
int RunEurocStats(const EurocStatsFlags& flags);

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
