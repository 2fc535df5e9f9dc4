#include <algorithm>
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "sim/eval/kitti_metric.h"
#include "sim/eval/trajectory_metrics.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"

namespace noisevo::cli {

int RunEvaluate(const std::string& gt_path, const std::string& est_path, const std::string& lengths_text) {
  std::vector<double> lengths;
  if (!eval::ParseLengths(lengths_text, &lengths))
    throw io::InputError("--lengths: expected kitti, paper, tsukuba or positive metres L1,L2,..., got '" +
                         lengths_text + "'");
  const std::vector<Rigid3> gt = io::ReadPoses(gt_path);
  const std::vector<Rigid3> est = io::ReadPoses(est_path);
  if (gt.size() != est.size())
    throw io::InputError(est_path + ": " + std::to_string(est.size()) + " poses, but " + gt_path + " has " +
                         std::to_string(gt.size()));
  if (gt.size() < 2) throw io::InputError(gt_path + ": fewer than 2 poses");
  const eval::KittiResult k = eval::KittiOdometryError(gt, est, lengths);
  // No segment is no score: a 0.0 would read as a perfect one.
  if (k.segments == 0) {
    const double path = eval::TrajectoryDistances(gt).back(), step = eval::LongestStep(gt);
    char buf[256];
    if (!(path > 0))
      std::snprintf(buf, sizeof buf, "the ground truth does not move (a 0 m path): the KITTI metric needs a path; "
                                     "ATE and RPE need none");
    else if (path / 2 < step)
      std::snprintf(buf, sizeof buf, "the %.2f m path holds no segment of these lengths, and none would be meaningful: "
                                     "a length must span its longest step (%.3g m) and fit in the path",
                    path, step);
    else
      std::snprintf(buf, sizeof buf, "the %.2f m path holds no segment of these lengths (a length must be at least its "
                                     "longest step, %.3g m, and fit in the path); e.g. --lengths %.3g,%.3g",
                    path, step, std::max(step, path / 4), path / 2);
    throw io::InputError("--lengths '" + lengths_text + "': " + buf);
  }
  const eval::TrajectoryErrors t = eval::CompareTrajectories(gt, est);
  nlohmann::json j;
  j["t_err_percent"] = k.t_err_percent;
  j["r_err_deg_per_m"] = k.r_err_deg_per_m;
  j["segments"] = k.segments;
  j["lengths"] = lengths_text;
  j["per_length"] = nlohmann::json::array();
  for (const auto& pl : k.per_length)
    j["per_length"].push_back({{"length_m", pl.length},
                               {"segments", pl.segments},
                               {"shorter_than_a_step", pl.shorter_than_a_step},
                               // null, not 0, for a length with no segment
                               {"t_err_percent", pl.segments ? nlohmann::json(pl.t_err_percent) : nullptr},
                               {"r_err_deg_per_m", pl.segments ? nlohmann::json(pl.r_err_deg_per_m) : nullptr}});
  j["frames"] = gt.size();
  j["path_length_m"] = eval::TrajectoryDistances(gt).back();
  j["ate_rmse_m"] = t.ate_rmse_m;
  j["ate_mean_m"] = t.ate_mean_m;
  j["ate_max_m"] = t.ate_max_m;
  j["rpe_trans_rmse_m"] = t.rpe_trans_rmse_m;
  j["rpe_rot_rmse_deg"] = t.rpe_rot_rmse_deg;
  std::cout << j.dump(2) << "\n";
  return 0;
}

Command AddEvaluateCommand(CLI::App* app) {
  struct Flags {
    std::string gt, est, lengths = "kitti";
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd =
      app->add_subcommand("evaluate", "KITTI odometry metric (and ATE/RPE) of estimated poses; prints JSON");
  cmd->add_option("--gt", f->gt, "ground-truth poses (KITTI format)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--est", f->est, "estimated poses (KITTI format), same frame count")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--lengths", f->lengths,
                  "segment lengths: kitti (100..800 m), paper (100, 150, ..., 800 m), "
                  "tsukuba (0.05, 0.1, 0.5, 1, ..., 4 m) or L1,L2,... in m")
      ->capture_default_str();
  return {cmd, [f] { return RunEvaluate(f->gt, f->est, f->lengths); }};
}

}  // namespace noisevo::cli
