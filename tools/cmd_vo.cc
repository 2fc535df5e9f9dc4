#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "estimators/vo/stereo_vo.h"
#include "tools/commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

// The image size of a sequence folder written by noisevo: scenario.yaml's rig (calib.txt has none).
void ImageSizeFromScenario(const fs::path& dir, StereoRig* rig) {
  const fs::path scenario = dir / "scenario.yaml";
  if (!fs::exists(scenario)) return;
  try {
    const YAML::Node rig_node = YAML::LoadFile(scenario.string())["rig"];
    if (rig_node && rig_node["width"] && rig_node["height"]) {
      rig->width = rig_node["width"].as<int>();
      rig->height = rig_node["height"].as<int>();
    }
  } catch (const YAML::Exception& e) {
    throw io::InputError(scenario.string() + ": not a readable scenario: " + e.what());
  }
}

int CountPairs(const fs::path& dir) {
  int k = 1;
  char name[32];
  while (true) {
    std::snprintf(name, sizeof name, "%06d.csv", k);
    if (!fs::exists(dir / "matches" / name)) return k - 1;
    ++k;
  }
}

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
  j["refine_iterations"] = p.refine.iterations;
  j["refine_cost"] = p.refine.cost;
  j["init_ms"] = p.init_ms;
  j["refine_ms"] = p.refine_ms;
  const Vector6d xi = p.curr_from_prev.ToTangent();
  j["curr_from_prev"] = {xi(0), xi(1), xi(2), xi(3), xi(4), xi(5)};
  return j;
}

}  // namespace

nlohmann::json VoReportJson(const std::string& source, const EstimatorFlags& estimator, const VoResult& result) {
  nlohmann::json j;
  j["sequence"] = source;
  j["init"] = estimator.init;
  j["refine"] = estimator.refine;
  j["seed"] = estimator.seed;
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
  VoConfig config;
  config.init = ToInitOptions(flags.estimator);
  config.refine = ToRefineOptions(flags.estimator);
  config.seed = flags.estimator.seed;
  StereoRig rig = io::ReadCalib((dir / "calib.txt").string());
  ImageSizeFromScenario(dir, &rig);
  ApplyImageSize(flags.estimator.image_size, &rig);
  std::vector<Rigid3> truth;
  if (fs::exists(dir / "poses.txt")) truth = io::ReadPoses((dir / "poses.txt").string());
  const int pairs = CountPairs(dir);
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
  if (!flags.report.empty())
    io::WriteFileAtomic(flags.report, VoReportJson(fs::absolute(dir).string(), flags.estimator, result).dump(1) + "\n");
  double ms = 0, rot = 0, trans = 0;
  for (const PairEstimate& p : result.pairs) ms += p.init_ms + p.refine_ms;
  std::printf("vo: %d pairs, %d failed (constant velocity used), %.2f ms per pair (%s + %s)\n", pairs,
              result.failed_pairs, ms / pairs, flags.estimator.init.c_str(), flags.estimator.refine.c_str());
  if (!truth.empty()) {
    for (int k = 1; k <= pairs; ++k) {
      const Rigid3 true_motion = truth[k].Inverse() * truth[k - 1];
      rot += RotationDistance(result.pairs[k - 1].curr_from_prev, true_motion) * 180.0 / M_PI;
      trans += TranslationDistance(result.pairs[k - 1].curr_from_prev, true_motion);
    }
    std::printf("  against poses.txt: mean per-pair error %.4f deg, %.4f m\n", rot / pairs, trans / pairs);
  }
  std::printf("  wrote %s%s%s\n", flags.out.c_str(), flags.report.empty() ? "" : " and ",
              flags.report.c_str());
  return 0;
}

}  // namespace noisevo::cli
