#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tools/commands.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"

namespace noisevo::cli {
namespace {

void ApplyImageSize(const std::string& text, StereoRig* rig) {
  if (text.empty()) return;
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w <= 0 || h <= 0)
    throw io::InputError("--image-size: expected WIDTHxHEIGHT in px, e.g. 1241x376, got '" + text + "'");
  rig->width = w;
  rig->height = h;
}

void PutIfFinite(nlohmann::json& j, const char* key, double v) {
  if (std::isfinite(v)) j[key] = v;
}

}  // namespace

InitOptions ToInitOptions(const EstimatorFlags& f) {
  InitOptions o;
  if (!ParseInitMethod(f.init, &o.method))
    throw io::InputError("--init: '" + f.init + "' is not one of ransac, msac, mlesac, amlesac, acransac, erode, viso2");
  if (!ParseMinimalSolver(f.solver, &o.solver))
    throw io::InputError("--solver: '" + f.solver + "' is not one of gao, lambdatwist, stereo3d");
  if (f.weights != "none" && f.weights != "viso2")
    throw io::InputError("--weights: '" + f.weights + "' is not one of none, viso2");
  if (f.refine != "none")
    throw io::InputError("--refine: '" + f.refine + "' is not available in this build (only none)");
  o.viso2_weights = f.weights == "viso2";
  if (f.threshold_px) o.threshold_px = *f.threshold_px;
  o.iterations = f.iterations;
  o.seed = f.seed;
  o.mlesac_sigma_px = f.sigma_px;
  o.min_depth_m = f.min_depth_m;
  o.adaptive = f.adaptive;
  o.confidence = f.confidence;
  o.orsa = f.orsa;
  o.erode_b_px = f.erode_b_px;
  if (f.acransac_max_threshold_px) o.acransac_max_threshold_px = *f.acransac_max_threshold_px;
  const std::string why = o.Check();
  if (!why.empty()) throw io::InputError("estimator options: " + why);
  return o;
}

int RunEstimate(const std::string& calib, const std::string& matches_path, const EstimatorFlags& flags) {
  const InitOptions options = ToInitOptions(flags);
  StereoRig rig = io::ReadCalib(calib);
  ApplyImageSize(flags.image_size, &rig);
  const io::MatchesTable table = io::ReadMatches(matches_path);
  if (table.matches.empty()) throw io::InputError(matches_path + ": no data rows");
  const auto start = std::chrono::steady_clock::now();
  const InitReport r = Initialise(table.matches, rig, options);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json j;
  j["success"] = r.success;
  if (!r.success) j["failure"] = r.failure;
  j["method"] = r.method;
  j["solver"] = r.solver;
  const Eigen::Matrix3d R = r.curr_from_prev.R();
  j["R"] = {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}};
  const Eigen::Vector3d& t = r.curr_from_prev.translation;
  j["t"] = {t.x(), t.y(), t.z()};
  j["inliers"] = r.inliers;
  j["threshold_px"] = std::isfinite(r.threshold_px) ? nlohmann::json(r.threshold_px) : nlohmann::json(nullptr);
  j["iterations"] = r.iterations;
  j["hypotheses"] = r.hypotheses;
  PutIfFinite(j, "score", r.score);
  PutIfFinite(j, "gamma", r.gamma);
  PutIfFinite(j, "log10_nfa", r.log10_nfa);
  if (r.sigma.allFinite())
    j["sigma_px2"] = {{r.sigma(0, 0), r.sigma(0, 1), r.sigma(0, 2)},
                      {r.sigma(1, 0), r.sigma(1, 1), r.sigma(1, 2)},
                      {r.sigma(2, 0), r.sigma(2, 1), r.sigma(2, 2)}};
  j["rows"] = table.matches.size();
  j["rows_used"] = r.rows_used;
  j["rows_rejected"] = r.rows_rejected;
  j["weights"] = flags.weights;
  j["seed"] = flags.seed;
  j["time_ms"] = ms;
  std::cout << j.dump(2) << "\n";
  if (!r.success) std::fprintf(stderr, "noisevo: estimate failed: %s\n", r.failure.c_str());
  return 0;
}

}  // namespace noisevo::cli
