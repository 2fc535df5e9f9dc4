#include <CLI/CLI.hpp>
#include <memory>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/kitti_metric.h"
#include "sim/eval/statistics.h"
#include "sim/eval/trajectory_metrics.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"
#include "tools/io/sequence_folder.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

nlohmann::json PairJson(int k, const PairEstimate& p) {
  nlohmann::json j;
  j["pair"] = k;
  j["success"] = p.success;
  if (!p.success) j["failure"] = p.failure;
  j["inliers"] = p.init.inliers.size();
  j["inliers_refined"] = p.refine.inliers.size();
  if (std::isfinite(p.init.threshold_px)) j["threshold_px"] = p.init.threshold_px;
  if (std::isfinite(p.init.log10_nfa)) j["log10_nfa"] = p.init.log10_nfa;
  if (std::isfinite(p.init.gamma)) j["gamma"] = p.init.gamma;
  j["rows_rejected"] = p.init.rows_rejected;
  j["iterations"] = p.init.iterations;  // minimal samples drawn
  j["refine_iterations"] = p.refine.iterations;
  j["refine_cost"] = p.refine.cost;
  j["init_ms"] = p.init_ms;
  j["refine_ms"] = p.refine_ms;
  if (p.window.frames > 0) {  // a window strategy
    const WindowReport& w = p.window;
    nlohmann::json wj = {{"solved", w.solved},
                         {"frames", w.frames},
                         {"points", w.points},
                         {"observations", w.observations},
                         {"inliers", w.inliers},
                         {"iterations", w.iterations},
                         {"reclassifications", w.reclassifications},
                         {"termination", w.termination},
                         {"ms", w.ms}};
    if (!w.solved) wj["failure"] = w.failure;
    if (w.em_iterations > 0) wj["em_iterations"] = w.em_iterations, wj["sigma"] = Matrix3Json(w.sigma);
    j["window"] = wj;
  }
  const Vector6d xi = p.curr_from_prev.ToTangent();
  j["curr_from_prev"] = {xi(0), xi(1), xi(2), xi(3), xi(4), xi(5)};
  return j;
}

}  // namespace

nlohmann::json AgainstTruth(const std::vector<Rigid3>& world_from_cam_truth, const VoResult& result) {
  std::vector<Rigid3> estimates;
  for (const auto& pair : result.pairs) estimates.push_back(pair.curr_from_prev);
  const eval::PairErrors errors = eval::ErrorsAgainstTruth(world_from_cam_truth, estimates);
  const eval::SampleStats t = eval::Describe(errors.trans_mm), r = eval::Describe(errors.rot_deg);
  const auto ci = [](const eval::SampleStats& s) {
    return s.n > 1 ? nlohmann::json(s.ci) : nlohmann::json(nullptr);
  };
  nlohmann::json j;
  j["pairs"] = t.n;
  j["trans_err_mm_mean"] = t.mean;
  j["trans_err_mm_ci95"] = ci(t);
  j["rot_err_deg_mean"] = r.mean;
  j["rot_err_deg_ci95"] = ci(r);
  // The KITTI lengths when the path is long enough; otherwise 1/8, 1/4 and 1/2 of the path, those that span
  // the longest step (eval::KittiOdometryError evaluates no shorter one). No length left: the metric is null,
  // with the reason.
  const double path = eval::TrajectoryDistances(world_from_cam_truth).back();
  const double step = eval::LongestStep(world_from_cam_truth);
  std::vector<double> lengths;
  for (double L : path >= 200 ? eval::KittiLengths() : std::vector<double>{path / 8, path / 4, path / 2})
    if (eval::SpansAStep(L, step)) lengths.push_back(L);
  if (world_from_cam_truth.size() == result.world_from_cam.size()) {
    j["path_m"] = path;
    j["kitti_lengths_m"] = lengths;
    j["kitti_segments"] = 0;
    const eval::KittiResult k = lengths.empty()
                                    ? eval::KittiResult{}
                                    : eval::KittiOdometryError(world_from_cam_truth, result.world_from_cam, lengths);
    j["kitti_segments"] = k.segments;
    if (k.segments > 0) {
      j["kitti_t_err_percent"] = k.t_err_percent, j["kitti_r_err_deg_per_m"] = k.r_err_deg_per_m;
    } else {
      j["kitti_t_err_percent"] = nullptr, j["kitti_r_err_deg_per_m"] = nullptr;
      char why[160];
      std::snprintf(why, sizeof why, "the %.3g m path in steps of up to %.3g m holds no segment that spans a step",
                    path, step);
      j["kitti_null_reason"] = path > 0 ? why : "the ground truth does not move";
    }
  }
  return j;
}

void PrintAgainstTruth(const nlohmann::json& j) {
  const auto ci = [&](const char* key) { return j[key].is_null() ? NAN : j[key].get<double>(); };
  std::printf(
      "  against the ground truth, per pair (%d): translation %.2f +- %.2f mm, rotation %.4f +- %.4f deg "
      "(mean, 95%% CI)\n",
      j["pairs"].get<int>(), j["trans_err_mm_mean"].get<double>(), ci("trans_err_mm_ci95"),
      j["rot_err_deg_mean"].get<double>(), ci("rot_err_deg_ci95"));
  if (j.contains("kitti_null_reason"))
    std::printf("  KITTI metric: none (%s)\n", j["kitti_null_reason"].get<std::string>().c_str());
  else if (j.contains("kitti_t_err_percent")) {
    const auto& L = j["kitti_lengths_m"];
    std::printf("  KITTI metric (lengths %.3g..%.3g m, path %.1f m): %.3f %%, %.5f deg/m over %d segments\n",
                L.front().get<double>(), L.back().get<double>(), j["path_m"].get<double>(),
                j["kitti_t_err_percent"].get<double>(), j["kitti_r_err_deg_per_m"].get<double>(),
                j["kitti_segments"].get<int>());
  }
}

nlohmann::json VoReportJson(const std::string& source, const EstimatorFlags& estimator,
                            const VoResult& result) {
  nlohmann::json j;
  j["sequence"] = source;
  j["init"] = ToString(estimator.options.init.method);
  j["refine"] = ToString(estimator.options.refine.strategy);
  j["seed"] = estimator.seed;
  j["options"] = OptionsJson(estimator.options);
  j["residual_noise"] = j["options"]["residual_noise"];  // the table's effective value: auto resolved
  if (!estimator.protocol.empty()) j["protocol"] = estimator.protocol;  // its options are in "options"
  j["failed_pairs"] = result.failed_pairs;
  j["pairs"] = nlohmann::json::array();
  for (size_t k = 0; k < result.pairs.size(); ++k)
    j["pairs"].push_back(PairJson(static_cast<int>(k + 1), result.pairs[k]));
  return j;
}

int RunVoCommand(const VoFlags& flags) {
  if (!flags.kitti_root.empty() && !flags.sequence.empty())
    throw io::InputError("vo: give --sequence or --kitti, not both");
  if (flags.sequence.empty())
    throw io::InputError("vo: give --sequence DIR, --kitti ROOT --seq NN or --tsukuba ROOT");
  const fs::path dir = flags.sequence;
  if (!fs::is_directory(dir)) throw io::InputError(dir.string() + ": not a folder");
  const VoConfig config = ToVoConfig(flags.estimator);
  StereoRig rig = io::ReadSequenceRig(dir);
  ApplyImageSize(flags.estimator.image_size, &rig);
  std::vector<Rigid3> truth;
  if (fs::exists(dir / "poses.txt")) truth = io::ReadPoses((dir / "poses.txt").string());
  const int pairs = io::CountSequencePairs(dir);
  if (pairs < 1) throw io::InputError((dir / "matches").string() + ": no matches/000001.csv");
  if (!truth.empty() && static_cast<int>(truth.size()) != pairs + 1)
    throw io::InputError((dir / "poses.txt").string() + ": " + std::to_string(truth.size()) + " poses for " +
                         std::to_string(pairs) + " pairs (expected pairs + 1)");
  Progress progress("vo", pairs);
  const VoResult result = RunVo(
      pairs + 1,
      [&](int k) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.csv", k);
        return io::ReadMatches((dir / "matches" / name).string()).matches;
      },
      rig, config, [&](int k) { progress.Update(k); });
  progress.Finish();
  io::WriteFileAtomic(flags.out, io::FormatPoses(result.world_from_cam));
  nlohmann::json against;
  if (!truth.empty()) against = AgainstTruth(truth, result);
  if (!flags.report.empty()) {
    nlohmann::json j = VoReportJson(fs::absolute(dir).string(), flags.estimator, result);
    if (!truth.empty()) j["against_truth"] = against;
    io::WriteFileAtomic(flags.report, j.dump(1) + "\n");
  }
  double ms = 0;
  for (const PairEstimate& p : result.pairs) ms += p.init_ms + p.refine_ms + p.window.ms;
  std::printf("vo: %d pairs, %d failed (constant velocity used), %.2f ms per pair (%s + %s)\n", pairs,
              result.failed_pairs, ms / pairs, ToString(config.init.method),
              ToString(config.refine.strategy));
  if (!truth.empty()) PrintAgainstTruth(against);
  std::printf("  wrote %s%s%s\n", flags.out.c_str(), flags.report.empty() ? "" : " and ",
              flags.report.c_str());
  return 0;
}

Command AddVoCommand(CLI::App* app) {
  struct Flags {
    VoFlags vo;
    EstimatorFlagBinding binding;
    FrontendFlags frontend;
    std::vector<CLI::Option*> frontend_flags;  // read by --kitti and --tsukuba only
    CLI::Option* seq = nullptr;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("vo", "run stereo VO pair by pair over a sequence; writes the estimated poses");
  cmd->add_option("--sequence", f->vo.sequence, "sequence folder (CONVENTIONS.md: calib.txt, matches/)");
  cmd->add_option("--kitti", f->vo.kitti_root, "KITTI Odometry root (with --seq)");
  f->seq = cmd->add_option("--seq", f->vo.seq, "KITTI sequence number, e.g. 00");
  cmd->add_option("--out", f->vo.out, "estimated poses file (KITTI format)")->required();
  cmd->add_option("--report", f->vo.report, "also write a per-pair JSON report here");
  AddEstimatorFlags(cmd, &f->vo.estimator, &f->binding);
  cmd->add_option("--tsukuba", f->frontend.tsukuba_root,
                  "New Tsukuba root (illumination/..., groundtruth/camera_track.txt)");
  CLI::Option* illumination =
      cmd->add_option("--illumination", f->frontend.illumination, "New Tsukuba illumination")->capture_default_str();
  f->frontend_flags = AddFrontendFlags(cmd, &f->frontend.options);
  f->frontend_flags.push_back(
      cmd->add_option("--first", f->frontend.first, "--kitti, --tsukuba: first frame")->capture_default_str());
  f->frontend_flags.push_back(
      cmd->add_option("--last", f->frontend.last, "--kitti, --tsukuba: last frame (-1: the last)")
          ->capture_default_str());
  f->frontend_flags.push_back(illumination);
  return {cmd, [f] {
            // One source, and no flag that only another source reads (it would be ignored).
            const VoFlags& vo = f->vo;
            const int sources = !vo.sequence.empty() + !vo.kitti_root.empty() + !f->frontend.tsukuba_root.empty();
            if (sources > 1) throw io::InputError("vo: give one of --sequence, --kitti ROOT --seq NN or --tsukuba ROOT");
            if (!vo.sequence.empty())
              for (const CLI::Option* o : f->frontend_flags)
                if (o->count() > 0)
                  throw io::InputError(o->get_name() +
                                       ": applies to --kitti and --tsukuba (a sequence folder is taken whole, "
                                       "with its matches)");
            if (f->seq->count() > 0 && vo.kitti_root.empty()) throw io::InputError("--seq: applies to --kitti");
            f->binding.Apply();
            return vo.kitti_root.empty() && f->frontend.tsukuba_root.empty() ? RunVoCommand(vo)
                                                                              : RunVoKitti(vo, f->frontend);
          }};
}

}  // namespace noisevo::cli
