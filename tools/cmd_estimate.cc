#include <algorithm>
#include <charconv>
#include <chrono>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <type_traits>
#include <variant>

#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"

namespace noisevo::cli {
namespace {

void PutIfFinite(nlohmann::json& j, const char* key, double v) {
  if (std::isfinite(v)) j[key] = v;
}

}  // namespace

nlohmann::json EstimateJson(const std::vector<StereoMatch>& matches, const StereoRig& rig,
                            const EstimatorFlags& flags) {
  const VoConfig config = ToPairConfig(flags);
  InitOptions options = config.init;
  options.reclassified_after = ReclassifiesFromItsOwnMotion(config.refine);  // as EstimatePair
  const RefineOptions& refine_options = config.refine;
  // PROSAC can never succeed without a ranking: the user's input, so exit 2 (not a failed estimate).
  if (options.sampling == Sampling::kProsac) {
    const auto unknown = std::count_if(matches.begin(), matches.end(),
                                       [](const StereoMatch& m) { return !std::isfinite(m.distance); });
    if (unknown > 0)
      throw io::InputError(
          "--sampling prosac: " + std::to_string(unknown) + " of " + std::to_string(matches.size()) +
          " rows have no descriptor distance (the matches file's 'distance' column; empty or nan "
          "is unknown)");
  }
  auto start = std::chrono::steady_clock::now();
  const InitReport r = Initialise(matches, rig, options);
  const double init_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  start = std::chrono::steady_clock::now();
  const RefineReport f = Refine(matches, rig, r, refine_options);
  const double refine_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const bool success = r.success && f.success;
  const Rigid3 motion = f.success ? f.curr_from_prev : r.curr_from_prev;

  nlohmann::json j;
  j["success"] = success;
  if (!success) j["failure"] = r.success ? f.failure : r.failure;
  j["method"] = ToString(r.method);
  j["solver"] = r.solver;
  j["refine"] = ToString(f.strategy);
  j["R"] = Matrix3Json(motion.R());
  j["t"] = {motion.translation.x(), motion.translation.y(), motion.translation.z()};
  j["inliers"] = r.inliers;
  j["threshold_px"] =
      std::isfinite(r.threshold_px) ? nlohmann::json(r.threshold_px) : nlohmann::json(nullptr);
  j["iterations"] = r.iterations;
  j["hypotheses"] = r.hypotheses;
  j["lo_runs"] = r.lo_runs;
  j["sprt_rejections"] = r.sprt_rejections;
  j["early_exits"] = r.early_exits;
  PutIfFinite(j, "score", r.score);
  PutIfFinite(j, "gamma", r.gamma);
  PutIfFinite(j, "log10_nfa", r.log10_nfa);
  if (r.sigma.allFinite()) j["sigma_px2"] = Matrix3Json(r.sigma);
  j["rows"] = matches.size();
  j["rows_used"] = r.rows_used;
  j["rows_rejected"] = r.rows_rejected;
  j["weights"] = options.viso2_weights ? "viso2" : "none";
  j["residual_noise"] = ToString(r.residual_noise);  // what was scored (the report's, auto resolved)
  j["seed"] = flags.seed;
  j["options"] = OptionsJson(flags.options);
  if (!flags.protocol.empty()) j["protocol"] = flags.protocol;  // its options are in "options"
  if ((f.success || f.diverged) && f.strategy != RefineStrategy::kNone) {
    nlohmann::json g;
    g["cost"] = f.cost;
    // The divergence test (docs/refinement.md#divergence): rows supporting the start and the refined motion.
    g["support_start"] = f.support_start >= 0 ? nlohmann::json(f.support_start) : nlohmann::json(nullptr);
    g["support_refined"] = f.support_refined;
    g["diverged"] = f.diverged;
    g["rows"] = f.rows.size();
    g["inliers"] = f.inliers;  // after refinement (two-view re-classification unless --classification paper)
    g["reclassifications"] = f.reclassifications;
    g["noise_model"] = KindName(f.noise_model);
    g["iterations"] = f.iterations;
    g["initial_cost"] = f.initial_cost;
    g["final_cost"] = f.final_cost;
    g["termination"] = f.termination;
    g["backend"] = ToString(f.backend);
    if (f.strategy == RefineStrategy::kBundleNoise) {
      g["em_iterations"] = f.em_iterations;
      g["noise_dof"] = f.noise_dof;
      g["noise_em"] = refine_options.accelerate_noise ? "squarem" : "plain";
    }
    if (f.sigma.allFinite()) g["sigma_px2"] = Matrix3Json(f.sigma);
    if (f.motion_covariance.allFinite()) {
      nlohmann::json c = nlohmann::json::array();
      for (int a = 0; a < 6; ++a) {
        nlohmann::json row = nlohmann::json::array();
        for (int b = 0; b < 6; ++b) row.push_back(f.motion_covariance(a, b));
        c.push_back(row);
      }
      g["motion_covariance"] = c;  // tangent (w, t): rad and m
    }
    j["refinement"] = g;
  }
  j["time_ms"] = {{"init", init_ms}, {"refine", refine_ms}};
  return j;
}

int RunEstimate(const std::string& calib, const std::string& matches_path, const EstimatorFlags& flags) {
  ToPairConfig(flags);  // option errors first, before any file is read
  StereoRig rig = io::ReadCalib(calib);
  ApplyImageSize(flags.image_size, &rig);
  const io::MatchesTable table = io::ReadMatches(matches_path);
  if (table.matches.empty()) throw io::InputError(matches_path + ": no data rows");
  const nlohmann::json j = EstimateJson(table.matches, rig, flags);
  const bool success = j["success"].get<bool>();
  std::cout << j.dump(2) << "\n";
  if (!success)
    std::fprintf(stderr, "noisevo: estimate failed: %s\n", j["failure"].get<std::string>().c_str());
  return 0;
}

Command AddEstimateCommand(CLI::App* app) {
  struct Flags {
    std::string calib, matches;
    EstimatorFlags estimator;
    EstimatorFlagBinding binding;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("estimate", "estimate one pair's motion from a matches file; prints JSON");
  cmd->add_option("--calib", f->calib, "KITTI calib.txt (P0, P1)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--matches", f->matches, "matches CSV")->required()->check(CLI::ExistingFile);
  AddEstimatorFlags(cmd, &f->estimator, &f->binding);
  return {cmd, [f] {
            f->binding.Apply();
            return RunEstimate(f->calib, f->matches, f->estimator);
          }};
}

}  // namespace noisevo::cli
