#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "sim/eval/kitti_metric.h"
#include "sim/eval/trajectory_metrics.h"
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
                               {"t_err_percent", pl.t_err_percent},
                               {"r_err_deg_per_m", pl.r_err_deg_per_m}});
  j["frames"] = gt.size();
  j["path_length_m"] = eval::TrajectoryDistances(gt).back();
  j["ate_rmse_m"] = t.ate_rmse_m;
  j["ate_mean_m"] = t.ate_mean_m;
  j["ate_max_m"] = t.ate_max_m;
  j["rpe_trans_rmse_m"] = t.rpe_trans_rmse_m;
  j["rpe_rot_rmse_deg"] = t.rpe_rot_rmse_deg;
  if (k.segments == 0) j["note"] = "the path is shorter than every segment length: no segment to evaluate";
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace noisevo::cli
