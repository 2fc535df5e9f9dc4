#include "tools/io/sequence_folder.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "estimators/geometry/so3.h"
#include "estimators/geometry/two_view_point.h"
#include <yaml-cpp/yaml.h>

#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"
#include "tools/io/scenario_yaml.h"

namespace noisevo::io {
namespace fs = std::filesystem;

std::vector<double> TrueMotionReprojectionErrors(const sim::SimulatedPair& pair, const StereoRig& nominal) {
  std::vector<double> errors;
  errors.reserve(pair.matches.size());
  for (const StereoMatch& m : pair.matches) {
    const TwoViewPoint p = RefinePointTwoView(nominal, pair.curr_from_prev, m);
    errors.push_back(p.ok ? p.residual.norm() : std::numeric_limits<double>::quiet_NaN());
  }
  return errors;
}

SequenceSummary WriteSequence(const sim::SequenceSimulator& simulator, const fs::path& out) {
  StagedDirectory staged(out, "scenario.yaml");
  const fs::path dir = staged.path();
  fs::create_directory(dir / "matches");
  const StereoRig& rig = simulator.nominal_rig();
  SequenceSummary summary;
  summary.frames = simulator.num_frames();
  double noise_sq = 0;
  long noise_n = 0;
  std::vector<double> inlier_errors;
  double border_sum = 0, centre_sum = 0;
  long border_n = 0, centre_n = 0;
  for (int k = 1; k < simulator.num_frames(); ++k) {
    const sim::SimulatedPair pair = simulator.SimulatePair(k);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.csv", k);
    WriteFileAtomic(dir / "matches" / name, FormatSimulatedMatches(pair));
    summary.path_length_m += pair.curr_from_prev.translation.norm();
    summary.mean_rotation_deg_per_frame += LogQuaternion(pair.curr_from_prev.rotation).norm() * 180.0 / M_PI;
    const std::vector<double> errors = TrueMotionReprojectionErrors(pair, rig);
    for (size_t i = 0; i < pair.matches.size(); ++i) {
      ++summary.rows;
      if (!pair.truth[i].inlier) continue;
      ++summary.inliers;
      noise_sq += (pair.matches[i].prev - pair.truth[i].clean_prev).squaredNorm() +
                  (pair.matches[i].curr - pair.truth[i].clean_curr).squaredNorm();
      noise_n += 6;
      if (!std::isfinite(errors[i])) continue;
      inlier_errors.push_back(errors[i]);
      const double u = pair.matches[i].curr.x() / rig.width;
      if (u < 0.1 || u > 0.9) border_sum += errors[i], ++border_n;
      if (u > 0.4 && u < 0.6) centre_sum += errors[i], ++centre_n;
    }
  }
  const int pairs = std::max(1, simulator.num_frames() - 1);
  summary.mean_rotation_deg_per_frame /= pairs;
  summary.inlier_noise_rms_px = noise_n ? std::sqrt(noise_sq / noise_n) : 0.0;
  if (!inlier_errors.empty()) {
    auto mid = inlier_errors.begin() + inlier_errors.size() / 2;
    std::nth_element(inlier_errors.begin(), mid, inlier_errors.end());
    summary.reprojection_median_px = *mid;
  }
  if (border_n && centre_n && centre_sum > 0)
    summary.reprojection_border_over_centre = (border_sum / border_n) / (centre_sum / centre_n);

  WriteFileAtomic(dir / "calib.txt", FormatCalib(rig));
  WriteFileAtomic(dir / "poses.txt", FormatPoses(simulator.world_from_cam()));
  WriteFileAtomic(dir / "scenario.yaml", ScenarioToYaml(simulator.scenario()));
  staged.Commit();
  return summary;
}

StereoRig ReadSequenceRig(const fs::path& dir) {
  StereoRig rig = ReadCalib((dir / "calib.txt").string());
  const fs::path scenario = dir / "scenario.yaml";
  if (!fs::exists(scenario)) return rig;
  try {
    const YAML::Node rig_node = YAML::LoadFile(scenario.string())["rig"];
    if (rig_node && rig_node["width"] && rig_node["height"]) {
      rig.width = rig_node["width"].as<int>();
      rig.height = rig_node["height"].as<int>();
    }
  } catch (const YAML::Exception& e) {
    throw InputError(scenario.string() + ": not a readable scenario: " + e.what());
  }
  return rig;
}

int CountSequencePairs(const fs::path& dir) {
  // Every matches/NNNNNN.csv present (six digits, k >= 1): a gap in 1..max is an error naming the first missing
  // file, so that no pair after it is dropped silently.
  const fs::path matches = dir / "matches";
  if (!fs::is_directory(matches)) throw InputError(matches.string() + ": not a folder");
  int count = 0, last = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(matches)) {
    const std::string name = entry.path().filename().string();
    if (name.size() != 10 || name.compare(6, 4, ".csv") != 0 ||
        !std::all_of(name.begin(), name.begin() + 6, [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const int k = std::stoi(name.substr(0, 6));
    if (k == 0) throw InputError((matches / name).string() + ": pair files start at 000001.csv");
    ++count;
    last = std::max(last, k);
  }
  if (count == last) return count;
  char name[32];
  for (int k = 1; k <= last; ++k) {
    std::snprintf(name, sizeof name, "%06d.csv", k);
    if (!fs::exists(matches / name)) {
      char have[32];
      std::snprintf(have, sizeof have, "%06d.csv", last);
      throw InputError((matches / name).string() + ": missing (the folder has pair files up to " + have + ")");
    }
  }
  return count;
}

}  // namespace noisevo::io
