// `noisevo twin`: the simulated twin of a real sequence (docs/real-sequences.md#the-twin). The real matches are
// taken once (the front end, or a matches folder); the twin's geometry, noise, outliers and calibration are
// fitted on them against the ground truth (sim/eval/twin_fit.h); every configuration then runs on the real
// matches and on N simulated trials of the twin, and the two are compared pair by pair against the ground truth.
#include <algorithm>
#include <array>
#include <chrono>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "estimators/vo/stereo_vo.h"
#include "sim/eval/calibration_fit.h"
#include "sim/eval/noise_fit.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/statistics.h"
#include "sim/eval/truth_error.h"
#include "sim/eval/twin_fit.h"
#include "sim/simulator.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"
#include "tools/io/matches_csv.h"
#include "tools/io/points_csv.h"
#include "tools/io/scenario_yaml.h"
#include "tools/io/sequence_folder.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

constexpr int kRowEvery = 10;  // frames whose stereo rows measure the rectification's roll and pitch
using Config = eval::TwinConfig;
using eval::kMinValidatePairs;

// A configuration name as results write it (ParseConfigurationName): "msac/ba+viso2" is MSAC under the paper's
// isotropic residual model (a name without +propagated), BA and the LIBVISO2 weights.
Config ParseConfig(const std::string& text, std::uint64_t seed) {
  EstimatorFlags flags;
  flags.seed = seed;
  flags.SetConfigurationName("--configs", text);
  try {
    return {text, ToVoConfig(flags)};
  } catch (const io::InputError& e) {
    throw io::InputError("--configs: '" + text + "': " + e.what());
  }
}

RealMatches LoadMatchesFolder(const std::string& folder) {
  const fs::path dir = folder;
  if (!fs::is_directory(dir)) throw io::InputError(folder + ": not a folder");
  RealMatches real;
  real.source = fs::absolute(dir).string();
  real.rig = io::ReadSequenceRig(dir);  // with scenario.yaml's image size, as vo --sequence reads it
  if (!fs::exists(dir / "poses.txt")) throw io::InputError((dir / "poses.txt").string() + ": the twin needs the ground truth");
  real.truth = io::ReadPoses((dir / "poses.txt").string());
  const int pairs = io::CountSequencePairs(dir);
  if (pairs < 1) throw io::InputError((dir / "matches").string() + ": no matches/000001.csv");
  for (int k = 1; k <= pairs; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.csv", k);
    real.pairs.push_back(io::ReadMatches((dir / "matches" / name).string()).matches);
  }
  return real;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
// An empty CSV field and a JSON null for what is not defined (a CI from one sample, a share of no gap).
std::string FixedOrEmpty(double v, int digits) { return std::isfinite(v) ? Fixed(v, digits) : std::string(); }
nlohmann::json JsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Real against twin per configuration, as grouped bars with the twin's 95% CI (an SVG: no plotting library).
std::string FigureSvg(const std::string& title, const std::vector<std::string>& names, const std::vector<double>& real,
                      const std::vector<double>& twin, const std::vector<double>& ci) {
  const int n = static_cast<int>(names.size());
  const double w = 120.0 * n + 120, h = 380, left = 70, bottom = 300, top = 40;
  double ymax = 1e-9;
  for (int i = 0; i < n; ++i) ymax = std::max({ymax, real[i], twin[i] + (std::isfinite(ci[i]) ? ci[i] : 0)});
  ymax *= 1.15;
  const auto y = [&](double v) { return bottom - (bottom - top) * v / ymax; };
  std::string s = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fixed(w, 0) + "' height='" + Fixed(h, 0) +
                  "' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n";
  s += "<text x='" + Fixed(w / 2, 0) + "' y='20' text-anchor='middle' font-size='13'>" + title + "</text>\n";
  s += "<line x1='" + Fixed(left, 0) + "' y1='" + Fixed(bottom, 0) + "' x2='" + Fixed(w - 20, 0) + "' y2='" +
       Fixed(bottom, 0) + "' stroke='black'/>\n";
  for (int t = 0; t <= 5; ++t) {
    const double v = ymax * t / 5;
    s += "<text x='" + Fixed(left - 6, 0) + "' y='" + Fixed(y(v) + 4, 1) + "' text-anchor='end'>" + Fixed(v, 1) +
         "</text><line x1='" + Fixed(left, 0) + "' y1='" + Fixed(y(v), 1) + "' x2='" + Fixed(w - 20, 0) + "' y2='" +
         Fixed(y(v), 1) + "' stroke='#ddd'/>\n";
  }
  s += "<text x='16' y='" + Fixed((top + bottom) / 2, 0) + "' transform='rotate(-90 16 " + Fixed((top + bottom) / 2, 0) +
       ")' text-anchor='middle'>mean per-pair translation error (mm)</text>\n";
  for (int i = 0; i < n; ++i) {
    const double x0 = left + 30 + 120.0 * i;
    s += "<rect x='" + Fixed(x0, 1) + "' y='" + Fixed(y(real[i]), 1) + "' width='40' height='" +
         Fixed(bottom - y(real[i]), 1) + "' fill='#4878a8'/>\n";
    s += "<rect x='" + Fixed(x0 + 42, 1) + "' y='" + Fixed(y(twin[i]), 1) + "' width='40' height='" +
         Fixed(bottom - y(twin[i]), 1) + "' fill='#e0904a'/>\n";
    if (std::isfinite(ci[i]))
      s += "<line x1='" + Fixed(x0 + 62, 1) + "' y1='" + Fixed(y(twin[i] - ci[i]), 1) + "' x2='" + Fixed(x0 + 62, 1) +
           "' y2='" + Fixed(y(twin[i] + ci[i]), 1) + "' stroke='black'/>\n";
    s += "<text x='" + Fixed(x0 + 41, 1) + "' y='" + Fixed(bottom + 16, 0) + "' text-anchor='middle'>" + names[i] +
         "</text>\n";
  }
  s += "<rect x='" + Fixed(left + 10, 0) + "' y='" + Fixed(h - 40, 0) +
       "' width='12' height='12' fill='#4878a8'/><text x='" + Fixed(left + 26, 0) + "' y='" + Fixed(h - 30, 0) +
       "'>real frames</text><rect x='" + Fixed(left + 130, 0) + "' y='" + Fixed(h - 40, 0) +
       "' width='12' height='12' fill='#e0904a'/><text x='" + Fixed(left + 146, 0) + "' y='" + Fixed(h - 30, 0) +
       "'>twin (mean of the trials, 95% CI)</text>\n</svg>\n";
  return s;
}

}  // namespace


eval::TwinModel LoadTwinModel(const std::string& folder) {
  const fs::path yaml = fs::path(folder) / "twin.yaml";
  if (!fs::is_regular_file(yaml))
    throw io::InputError("--from: " + yaml.string() + ": not found (give the --out folder of a noisevo twin run)");
  const sim::Scenario fitted = io::LoadScenarioFile(yaml.string());  // names the file and line when malformed
  eval::TwinModel model{fs::absolute(folder).lexically_normal().string(), fitted.noise, fitted.bias};
  // The ground-truth error model is twin.json's (a twin written before it had one: none).
  const fs::path json_path = fs::path(folder) / "twin.json";
  if (fs::is_regular_file(json_path)) {
    try {
      std::ifstream in(json_path);
      const nlohmann::json j = nlohmann::json::parse(in);
      if (j.contains("truth_error")) {
        model.truth_trans_sd_mm = j.at("truth_error").at("trans_sd_mm").get<double>();
        model.truth_rot_sd_deg = j.at("truth_error").at("rot_sd_deg").get<double>();
      }
    } catch (const nlohmann::json::exception& e) {
      throw io::InputError("--from: " + json_path.string() + ": " + e.what());
    }
    if (!(model.truth_trans_sd_mm >= 0 && model.truth_rot_sd_deg >= 0 && std::isfinite(model.truth_trans_sd_mm) &&
          std::isfinite(model.truth_rot_sd_deg)))
      throw io::InputError("--from: " + json_path.string() + ": truth_error is not two finite numbers >= 0");
  }
  return model;
}

// The physical calibration's candidates, each on the whole and on each half, their agreement and the one kept.
nlohmann::json PhysicalCalibrationJson(const eval::PhysicalCalibration& pc, const StereoRig& rig) {
  const auto estimate = [](const eval::CalibrationEstimate& e) {
    nlohmann::json j = {{"ok", e.ok}, {"pairs", e.pairs}, {"rows", e.rows}, {"rms_before_px", JsonNumber(e.rms_before_px)},
                        {"rms_after_px", JsonNumber(e.rms_after_px)}};
    if (!e.ok) j["failure"] = e.failure;
    for (size_t p = 0; p < e.value.size(); ++p)
      j[eval::CalibrationParameterName(e.model.parameters[p])] = {
          {"value", e.value[p]}, {"sd", JsonNumber(e.sd[p])}, {"ci95", {JsonNumber(e.ci95[p][0]), JsonNumber(e.ci95[p][1])}}};
    return j;
  };
  nlohmann::json candidates = nlohmann::json::array();
  for (size_t c = 0; c < pc.whole.size(); ++c) {
    nlohmann::json j = {{"name", pc.whole[c].model.name}, {"stable", static_cast<bool>(pc.stable[c])},
                        {"supported", static_cast<bool>(pc.supported[c])},
                        {"halves_worst_ratio", JsonNumber(pc.worst[c])}, {"whole", estimate(pc.whole[c])}};
    if (pc.halves_judged) j["first_half"] = estimate(pc.first_half[c]), j["second_half"] = estimate(pc.second_half[c]);
    candidates.push_back(j);
  }
  nlohmann::json j = {{"motion", "free (each pair's motion profiled out with the points)"},
                      {"halves_judged", pc.halves_judged},
                      {"kept", pc.Kept() ? nlohmann::json(pc.Kept()->model.name) : nlohmann::json(nullptr)},
                      {"candidates", candidates}};
  if (const eval::CalibrationEstimate* k = pc.Kept()) {
    for (size_t p = 0; p < k->value.size(); ++p)
      if (k->model.parameters[p] == eval::CalibrationParameter::kBorder)
        j["border_as_right_yaw_deg"] = eval::BorderAsRightYawDeg(k->value[p], rig);
  }
  return j;
}

// One line: the kept physical calibration with its CIs and its halves' values, or why there is none.
std::string PhysicalCalibrationLine(const eval::PhysicalCalibration& pc) {
  const eval::CalibrationEstimate* k = pc.Kept();
  if (!k) return "no candidate is stable between the halves and supported by its parameters";
  std::string line = k->model.name + " (rms " + Fixed(k->rms_before_px, 3) + " -> " + Fixed(k->rms_after_px, 3) + " px):";
  for (size_t p = 0; p < k->value.size(); ++p) {
    const int digits = std::abs(k->value[p]) < 0.01 ? 5 : 3;
    line += std::string(" ") + eval::CalibrationParameterName(k->model.parameters[p]) + " " + Fixed(k->value[p], digits) +
            " [" + Fixed(k->ci95[p][0], digits) + ", " + Fixed(k->ci95[p][1], digits) + "]";
    if (pc.halves_judged)
      line += " (halves " + Fixed(pc.first_half[pc.kept].value[p], digits) + ", " +
              Fixed(pc.second_half[pc.kept].value[p], digits) + ")";
  }
  int stable = 0, supported = 0;
  for (size_t c = 0; c < pc.stable.size(); ++c) stable += pc.stable[c], supported += pc.stable[c] && pc.supported[c];
  return line + "; of " + std::to_string(pc.stable.size()) + " candidates " + std::to_string(stable) + " stable, " +
         std::to_string(supported) + " of them supported";
}

nlohmann::json TruthErrorJson(const eval::TruthErrorEstimate& g) {
  return {{"pairs", g.pairs},
          {"skipped", g.skipped},
          {"trans_sd_mm", g.trans_sd_mm},
          {"trans_sd_ci95_mm", g.trans_sd_ci_mm},
          {"rot_sd_deg", g.rot_sd_deg},
          {"rot_sd_ci95_deg", g.rot_sd_ci_deg},
          {"trans_spread_ratio", g.trans_spread_ratio},
          {"rot_spread_ratio", g.rot_spread_ratio},
          {"trans_bias_mm", {g.trans_bias_mm.x(), g.trans_bias_mm.y(), g.trans_bias_mm.z()}},
          {"trans_lag1", g.trans_lag1}};
}

// twin.json's calibration block (the same keys as before the twin became a library).
nlohmann::json CalibrationJson(const eval::TwinPart& part, const StereoRig& rig) {
  const eval::TwinCalibration& c = part.calibration;
  nlohmann::json j = {{"mode", c.mode}, {"real_step_ratio", c.real_step_ratio},
                      {"real_step_ratio_viso2", c.real_step_ratio_viso2}, {"border_disparity_px", c.border_px},
                      {"step_scale", c.step_scale}, {"baseline_m", c.baseline_m}};
  if (c.physical_fitted) j["physical"] = PhysicalCalibrationJson(part.physical, rig);
  if (!c.grid.empty()) {
    nlohmann::json grid = nlohmann::json::array();
    for (const eval::TwinGridCell& g : c.grid)
      grid.push_back({{"border_disparity_px", g.border_px}, {"step_scale", g.step_scale}, {"step_ratio", g.step_ratio},
                      {"step_ratio_viso2", g.step_ratio_viso2}, {"loss", g.loss}});
    j["grid"] = grid;
  }
  return j;
}

nlohmann::json NoiseCandidatesJson(const std::vector<eval::TwinNoiseCandidate>& candidates) {
  nlohmann::json j = nlohmann::json::array();
  for (const eval::TwinNoiseCandidate& c : candidates)
    j.push_back({{"name", c.name}, {"sigma_px", c.noise.sigma_px}, {"radial_gain", c.noise.radial_gain},
                 {"q95_ratio", c.q95_ratio}, {"q99_ratio", c.q99_ratio}, {"band_rms_log_ratio", c.band_rms_log_ratio}});
  return j;
}

// The twin's files under `dir`: each part's poses.txt and twin_points.csv written and read back, as `noisevo
// simulate twin.yaml` will read them (the twin simulated is the one its files give), and its twin.yaml.
eval::TwinStore FileStore(const fs::path& dir) {
  eval::TwinStore store;
  store.round_trip = [dir](const std::string& folder, sim::Scenario* s) {
    const fs::path d = folder.empty() ? dir : dir / folder;
    fs::create_directories(d);
    io::WriteFileAtomic(d / "poses.txt", io::FormatPoses(s->trajectory.replay_world_from_cam));
    io::WriteFileAtomic(d / "twin_points.csv", io::FormatScenePoints(s->scene.points));
    s->trajectory.replay_world_from_cam = io::ReadPoses((d / "poses.txt").string());
    s->scene.points = io::ReadScenePoints((d / "twin_points.csv").string());
  };
  store.write = [dir](const std::string& folder, const sim::Scenario& s) {
    const fs::path d = folder.empty() ? dir : dir / folder;
    // twin.yaml names its side files relative to itself.
    sim::Scenario written = s;
    written.trajectory.poses_file = "poses.txt";
    written.scene.points_file = "twin_points.csv";
    // The header is the description ("the simulated twin of SOURCE (noisevo twin)"), capitalised.
    io::WriteFileAtomic(d / "twin.yaml", "# T" + s.description.substr(1) + ": noisevo simulate twin.yaml --out DIR\n" +
                                              io::ScenarioToYaml(written));
  };
  return store;
}

// A progress bar on stderr per loop (tools/progress.h).
eval::ProgressFactory ProgressBars() {
  return [](const std::string& what, long total) {
    auto bar = std::make_shared<Progress>(what, total);
    return [bar, total](long done) {
      bar->Update(done);
      if (done == total) bar->Finish();
    };
  };
}

// Two scenarios are the same when they write the same scenario and points (the gap study's factor variants).
bool SameScenario(const sim::Scenario& a, const sim::Scenario& b) {
  return io::ScenarioToYaml(a) == io::ScenarioToYaml(b) &&
         io::FormatScenePoints(a.scene.points) == io::FormatScenePoints(b.scene.points);
}

// The library's part, its input errors (a sequence the noise cannot be fitted on) as the command's: exit 2.
eval::TwinPart BuildPart(const RealMatches& real, const eval::TwinSettings& settings, const eval::TwinModel* given,
                         const eval::TwinStore& store, const std::string& folder) {
  try {
    return eval::BuildTwinPart(real, settings, given, store, folder);
  } catch (const eval::TwinInputError& e) {
    throw io::InputError(e.what());
  }
}

// validation.csv, twin.json's validation and calibration agreement, and the lines printed, of --validate K.
void FormatValidation(const eval::Validation& v, int K, int n, int trials, std::string* csv, nlohmann::json* json,
                      nlohmann::json* agreement, std::string* text) {
  *csv = "config,fitted_frames,predicted_frames,in_sample,real_trans_err_mm,twin_trans_err_mm,twin_trans_err_mm_ci95,"
         "twin_over_real,real_rot_err_deg,twin_rot_err_deg\n";
  *json = nlohmann::json::array();
  char line[512];
  std::snprintf(line, sizeof line, "  validation: %d parts of about %d pairs, each twin fitted on one and predicting each (%d trials)\n",
                K, n / K, trials);
  *text = line;
  std::snprintf(line, sizeof line, "  %-22s %-9s %-9s %10s %22s %9s\n", "config", "fitted", "predicted", "real (mm)",
                "twin (mm, 95% CI)", "twin/real");
  *text += line;
  for (const eval::ValidationRow& r : v.rows) {
    *csv += r.config + "," + r.fitted + "," + r.predicted + "," + (r.in_sample ? "1" : "0") + "," + Fixed(r.real_trans_mm, 4) +
            "," + Fixed(r.twin_trans_mm, 4) + "," + FixedOrEmpty(r.twin_trans_ci, 4) + "," + Fixed(r.ratio, 4) + "," +
            Fixed(r.real_rot_deg, 6) + "," + Fixed(r.twin_rot_deg, 6) + "\n";
    json->push_back({{"config", r.config}, {"fitted_frames", r.fitted}, {"predicted_frames", r.predicted},
                     {"in_sample", r.in_sample}, {"real_trans_err_mm", r.real_trans_mm}, {"twin_trans_err_mm", r.twin_trans_mm},
                     {"twin_trans_err_mm_ci95", JsonNumber(r.twin_trans_ci)}, {"twin_over_real", r.ratio}});
    std::snprintf(line, sizeof line, "  %-22s %-9s %-9s %10.2f %13.2f +- %6.2f %8.2fx%s\n", r.config.c_str(),
                  r.fitted.c_str(), r.predicted.c_str(), r.real_trans_mm, r.twin_trans_mm, r.twin_trans_ci, r.ratio,
                  r.in_sample ? " (in sample)" : "");
    *text += line;
  }
  for (int i = 0; i < K; ++i)
    *text += "  part " + v.names[i] + ": physical calibration " + PhysicalCalibrationLine(v.fitted[i].physical) + "\n";
  for (const eval::CalibrationAgreement& a : v.agreement) {
    *text += "  calibration " + a.candidate + ": the parts " + (a.parts_agree ? "agree" : "disagree") +
             " (largest difference / its 95% bound " + Fixed(a.worst_ratio, 2) + ")\n";
    agreement->push_back({{"candidate", a.candidate}, {"parts_agree", a.parts_agree}, {"worst_ratio", a.worst_ratio}});
  }
  for (int i = 0; i < K; ++i) {
    const eval::TwinPart& f = v.fitted[i];
    std::snprintf(line, sizeof line,
                  "  part %s: border disparity %.2f px, step scale %.3f, noise sigma %.3f px (gain %.3f), ground truth's "
                  "error %.2f mm [%.2f, %.2f] and %.4f deg a pair per axis\n",
                  v.names[i].c_str(), f.calibration.border_px, f.calibration.step_scale, f.scenario.noise.sigma_px,
                  f.scenario.noise.radial_gain, f.truth_error.trans_sd_mm, f.truth_error.trans_sd_ci_mm[0],
                  f.truth_error.trans_sd_ci_mm[1], f.truth_error.rot_sd_deg);
    *text += line;
  }
}

// The gap study's factors.csv, twin.json block and lines printed.
struct GapText {
  std::string csv, text;
  nlohmann::json json = nlohmann::json::object();
};
GapText FormatGap(const eval::GapStudy& g, const std::string& reference_name, const std::vector<Config>& configs) {
  GapText t;
  t.csv = "variant,config,trans_err_mm,trans_err_mm_ci95,twin_trans_err_mm,share_of_gap\n";
  t.text = "  the gap: what the reference " + reference_name +
           " predicts (mm), and the twin with one factor from it (its share of the twin-to-reference gap):\n";
  for (size_t v = 0; v < g.variants.size(); ++v) {
    nlohmann::json per = nlohmann::json::object();
    char head[64];
    std::snprintf(head, sizeof head, "    %-34s", g.variants[v].c_str());
    std::string line = head;
    for (size_t c = 0; c < configs.size(); ++c) {
      const eval::GapCell& cell = g.cells[v][c];
      t.csv += g.variants[v] + "," + configs[c].name + "," + Fixed(cell.trans_mm, 4) + "," + FixedOrEmpty(cell.ci, 4) + "," +
               Fixed(g.twin_mean[c], 4) + "," + FixedOrEmpty(cell.share_of_gap, 4) + "\n";
      per[configs[c].name] = {{"trans_err_mm", cell.trans_mm}, {"ci95", JsonNumber(cell.ci)},
                              {"share_of_gap", JsonNumber(cell.share_of_gap)}};
      const bool has_gap = std::isfinite(cell.share_of_gap);
      line += "  " + configs[c].name + " " + Fixed(cell.trans_mm, 2) +
              (v ? (has_gap ? " (" + Fixed(100 * cell.share_of_gap, 0) + "%)" : " (n/a)") : "");
    }
    t.json[g.variants[v]] = per;
    t.text += line + "\n";
  }
  return t;
}

int RunTwin(const TwinFlags& flags) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool kitti = !flags.frontend.kitti_root.empty() || !flags.frontend.tsukuba_root.empty();
  if (kitti == !flags.sequence.empty()) throw io::InputError("twin: give --kitti ROOT --seq NN or --sequence DIR (one of them)");
  if (!kitti && (flags.frontend.first != 0 || flags.frontend.last != -1))
    throw io::InputError("--first/--last: apply to --kitti (a matches folder is taken whole)");
  if (flags.trials < 2 || flags.trials > 10000) throw io::InputError("--trials: must be a whole number in [2, 10000] (the twin's CI needs two)");
  if (flags.threads < 0 || flags.threads > 256) throw io::InputError("--threads: must be in [0, 256] (0: every core)");
  CheckCutPx(flags.cut_px);
  if (flags.calibration != "fit" && flags.calibration != "physical" && flags.calibration != "none")
    throw io::InputError("--calibration: '" + flags.calibration + "' is not fit, physical or none");
  if (flags.configs.empty()) throw io::InputError("--configs: give at least one init/refine[+viso2]");
  if (!flags.from.empty() && flags.noiseless) throw io::InputError("--from: not with --noiseless (which has no noise to take)");
  if (!flags.from.empty() && flags.calibration != "physical")
    throw io::InputError("--calibration: not with --from (the calibration is the other twin's)");
  if (!flags.from.empty() && flags.validate_parts > 0)
    throw io::InputError("--validate: not with --from (each part's twin is fitted on it)");
  if (flags.noiseless && flags.validate_parts > 0) throw io::InputError("--validate: not with --noiseless");
  std::vector<Config> configs;
  for (const std::string& c : flags.configs) {
    for (const Config& d : configs)
      if (d.name == c) throw io::InputError("--configs: '" + c + "' given twice");
    configs.push_back(ParseConfig(c, flags.seed));
  }
  const int threads = flags.threads > 0 ? flags.threads : std::max(1u, std::thread::hardware_concurrency());
  // Every input that can be refused cheaply is read before the front end and the fits run.
  std::optional<sim::Scenario> reference_scenario;
  if (!flags.reference.empty()) reference_scenario = io::LoadScenarioFile(flags.reference);
  io::StagedDirectory staged(flags.out, "twin.yaml");  // refuses a --out that is someone else's folder, before any work
  const fs::path dir = staged.path();

  // 1. The real matches, once.
  const RealMatches loaded =
      kitti ? LoadFrontendMatches(flags.frontend, kRowEvery, /*require_truth=*/true) : LoadMatchesFolder(flags.sequence);
  if (loaded.truth.empty()) throw io::InputError(loaded.source + ": the twin needs the ground truth (poses/NN.txt)");
  if (loaded.truth.size() != loaded.pairs.size() + 1)
    throw io::InputError(loaded.source + ": " + std::to_string(loaded.truth.size()) + " poses for " +
                         std::to_string(loaded.pairs.size()) + " pairs (expected pairs + 1)");
  if (flags.validate_parts > 0 && static_cast<int>(loaded.pairs.size()) / flags.validate_parts < kMinValidatePairs)
    throw io::InputError("--validate: " + std::to_string(loaded.pairs.size()) + " pairs make parts of fewer than " +
                         std::to_string(kMinValidatePairs) + " pairs");
  // Its poses rebased to the first (a poses file need not start at the identity; the replay does, PartOf), and
  // named by its absolute path.
  RealMatches real = eval::PartOf(loaded, 0, static_cast<int>(loaded.pairs.size()));
  real.source = fs::absolute(real.source).lexically_normal().string();
  const std::string& source = real.source;
  const auto t_frontend = Clock::now();

  eval::TwinSettings settings;
  settings.seed = flags.seed;
  settings.trials = flags.trials;
  settings.cut_px = flags.cut_px;
  settings.calibration = flags.calibration == "fit"        ? eval::TwinCalibrationMode::kFit
                         : flags.calibration == "physical" ? eval::TwinCalibrationMode::kPhysical
                                                           : eval::TwinCalibrationMode::kNone;
  settings.noiseless = flags.noiseless;
  settings.threads = threads;
  settings.reference = ParseConfig("msac/ba", flags.seed);
  settings.reference_viso2 = ParseConfig("msac/ba+viso2", flags.seed);
  settings.progress = ProgressBars();
  const eval::TwinStore store = FileStore(dir);

  // 2-4. The twin of the whole sequence: its geometry, and its noise and calibration fitted on it, or (--from)
  // another twin's.
  std::optional<eval::TwinModel> from;
  if (!flags.from.empty()) from = LoadTwinModel(flags.from);
  const eval::TwinPart whole = BuildPart(real, settings, from ? &*from : nullptr, store, "");
  const sim::Scenario& s = whole.scenario;
  const eval::TwinGeometry& geometry = whole.geometry;
  const eval::TwinNoise& noise = whole.noise;
  const auto t_fit = Clock::now();

  // 5. Every configuration on the real matches and on the twin's trials.
  const int per_config = 1 + flags.trials;
  std::vector<std::vector<Rigid3>> real_poses;
  std::vector<eval::TwinErrors> exact_errors;
  const std::vector<eval::TwinErrors> errors =
      eval::RunTwinConfigs(real, whole, configs, settings, &real_poses, &exact_errors);
  // 5a. Out of sample (--validate): each part's twin predicts the others, on their geometry.
  std::string validation_csv, validation_text;
  nlohmann::json validation_json, calibration_agreement = nlohmann::json::array();
  if (flags.validate_parts > 0) {
    eval::Validation v;
    try {
      v = eval::ValidateTwin(real, flags.validate_parts, configs, settings, store);
    } catch (const eval::TwinInputError& e) {
      throw io::InputError(e.what());
    }
    FormatValidation(v, flags.validate_parts, static_cast<int>(real.pairs.size()), flags.trials, &validation_csv,
                     &validation_json, &calibration_agreement, &validation_text);
  }
  const auto t_runs = Clock::now();

  // 5b. The gap (with --reference): the reference scenario's own prediction, and the twin with one factor at a
  // time taken from the reference.
  GapText gap;
  if (!flags.reference.empty()) {
    std::vector<std::vector<double>> twin_mm(configs.size());
    for (size_t c = 0; c < configs.size(); ++c)
      for (int t = 1; t < per_config; ++t)  // the factors are simulations against their exact truth: so is the twin
        twin_mm[c].push_back(exact_errors[c * per_config + t].trans_mm);
    gap = FormatGap(eval::RunGapStudy(*reference_scenario, s, configs, twin_mm, settings, SameScenario),
                    reference_scenario->name, configs);
  }
  const auto t_factors = Clock::now();

  // 6. The outputs.
  fs::create_directory(dir / "real_poses");
  std::string csv =
      "config,real_trans_err_mm,real_rot_err_deg,twin_trans_err_mm,twin_trans_err_mm_ci95,twin_rot_err_deg,"
      "twin_over_real,real_step_ratio,twin_step_ratio,real_failed_pairs,twin_failed_pairs_mean,real_poses,"
      "twin_truth_trans_err_mm,twin_truth_rot_err_deg\n";
  nlohmann::json configs_json = nlohmann::json::object();
  std::vector<std::string> names;
  std::vector<double> real_bar, twin_bar, twin_ci;
  std::printf("twin of %s: %zu pairs, %d rows (%d dropped), %d inliers, %d tracks of >= 2 pairs\n", source.c_str(),
              real.pairs.size(), geometry.rows, geometry.dropped, geometry.inliers, geometry.tracks);
  if (flags.noiseless)  // the real rows' outlier kinds are not simulated: the twin has none
    std::printf("  noise none (noiseless); outliers none (the real sequence's %d are left out)\n",
                geometry.uniform + geometry.near_miss + geometry.wrong_disparity);
  else
    std::printf("  noise %s, sigma %.3f px at the centre, radial gain %.3f; outliers %.1f%% (uniform %d, near miss %d, "
                "wrong disparity %d)\n",
                from ? ("from " + from->source).c_str() : noise.family.Name().c_str(), noise.noise.sigma_px,
                noise.noise.radial_gain, 100 * s.outliers.rate, geometry.uniform, geometry.near_miss,
                geometry.wrong_disparity);
  std::printf("  calibration%s: border disparity %.2f px, step scale %.2f (baseline %+.4f m); real step ratio %.4f "
              "(%.4f with the weights)\n",
              from ? " (given)" : "", whole.calibration.border_px, whole.calibration.step_scale, s.bias.baseline_m,
              whole.real_reference.step_ratio, whole.real_reference_viso2.step_ratio);
  if (!flags.noiseless && !from)
    std::printf("  physical calibration (from the rows, each pair's motion free): %s\n",
                PhysicalCalibrationLine(whole.physical).c_str());
  if (!flags.noiseless) {
    const eval::TruthErrorEstimate& g = whole.truth_error;
    const eval::TruthErrorEstimate& c = whole.truth_error_covariance;
    std::printf("  ground truth's own error (MSAC + BA's spread beyond its twin's, %d pairs): %.2f mm [%.2f, %.2f] and "
                "%.4f deg [%.4f, %.4f] a pair per axis (spread real / twin %.2f, %.2f; lag-1 correlation %+.2f); "
                "beyond its covariances (a bound): %.2f mm, %.4f deg\n",
                g.pairs, g.trans_sd_mm, g.trans_sd_ci_mm[0], g.trans_sd_ci_mm[1], g.rot_sd_deg, g.rot_sd_ci_deg[0],
                g.rot_sd_ci_deg[1], g.trans_spread_ratio, g.rot_spread_ratio, g.trans_lag1, c.trans_sd_mm,
                c.rot_sd_deg);
  }
  std::printf("  %-22s %12s %22s %8s %18s\n", "config", "real (mm)", "twin (mm, 95% CI)", "twin/real",
              "twin, exact truth");
  for (size_t c = 0; c < configs.size(); ++c) {
    const eval::TwinErrors& r = errors[c * per_config];
    std::vector<double> t_mm, r_deg, steps, failed, exact_mm, exact_deg;
    for (int t = 1; t < per_config; ++t) {
      const eval::TwinErrors& e = errors[c * per_config + t];
      t_mm.push_back(e.trans_mm), r_deg.push_back(e.rot_deg), steps.push_back(e.step_ratio), failed.push_back(e.failed);
      exact_mm.push_back(exact_errors[c * per_config + t].trans_mm);
      exact_deg.push_back(exact_errors[c * per_config + t].rot_deg);
    }
    const eval::SampleStats te = eval::Describe(exact_mm), tre = eval::Describe(exact_deg);
    const eval::SampleStats tt = eval::Describe(t_mm), tr = eval::Describe(r_deg), ts = eval::Describe(steps), tf = eval::Describe(failed);
    std::string file = configs[c].name;
    std::replace(file.begin(), file.end(), '/', '-');
    std::replace(file.begin(), file.end(), '+', '_');
    const std::string rel = "real_poses/" + file + ".txt";
    io::WriteFileAtomic(dir / rel, io::FormatPoses(real_poses[c]));
    const double ratio = tt.mean / r.trans_mm;
    csv += configs[c].name + "," + Fixed(r.trans_mm, 4) + "," + Fixed(r.rot_deg, 6) + "," + Fixed(tt.mean, 4) + "," +
           FixedOrEmpty(tt.ci, 4) + "," + Fixed(tr.mean, 6) + "," + Fixed(ratio, 4) + "," + Fixed(r.step_ratio, 5) + "," +
           Fixed(ts.mean, 5) + "," + std::to_string(r.failed) + "," + Fixed(tf.mean, 2) + "," + rel + "," +
           Fixed(te.mean, 4) + "," + Fixed(tre.mean, 6) + "\n";
    configs_json[configs[c].name] = {{"real_trans_err_mm", r.trans_mm}, {"real_rot_err_deg", r.rot_deg},
                                     {"real_step_ratio", r.step_ratio}, {"twin_trans_err_mm", t_mm},
                                     {"twin_rot_err_deg", r_deg},       {"twin_step_ratio", steps},
                                     {"twin_over_real", ratio},         {"twin_truth_trans_err_mm", exact_mm},
                                     {"twin_truth_rot_err_deg", exact_deg}};
    names.push_back(configs[c].name), real_bar.push_back(r.trans_mm), twin_bar.push_back(tt.mean), twin_ci.push_back(tt.ci);
    std::printf("  %-22s %12.2f %13.2f +- %6.2f %8.2fx %18.2f\n", configs[c].name.c_str(), r.trans_mm, tt.mean, tt.ci,
                ratio, te.mean);
  }
  io::WriteFileAtomic(dir / "comparison.csv", csv);
  if (!gap.csv.empty()) io::WriteFileAtomic(dir / "factors.csv", gap.csv);
  // The ranking: for every two configurations, the real difference of their per-pair errors (paired over the
  // pairs, its 95% CI) and the twin's (paired over the trials). Where the real CI excludes 0, does the twin's
  // difference have the same sign?
  std::string ranking =
      "config_a,config_b,real_diff_mm,real_diff_ci95,twin_diff_mm,twin_diff_ci95,real_separated,twin_agrees\n";
  int separated = 0, agree = 0, undefined = 0;
  std::string disagreements;
  for (size_t a = 0; a < configs.size(); ++a) {
    for (size_t b = a + 1; b < configs.size(); ++b) {
      const eval::TwinErrors& ra = errors[a * per_config];
      const eval::TwinErrors& rb = errors[b * per_config];
      std::vector<double> real_diff, twin_diff;
      for (size_t k = 0; k < ra.pair_trans_mm.size(); ++k) real_diff.push_back(ra.pair_trans_mm[k] - rb.pair_trans_mm[k]);
      for (int t = 1; t < per_config; ++t)
        twin_diff.push_back(errors[a * per_config + t].trans_mm - errors[b * per_config + t].trans_mm);
      const eval::SampleStats rd = eval::Describe(real_diff), td = eval::Describe(twin_diff);
      // Fewer than two pairs give no CI (NaN): not separated, and the row says so with empty fields.
      const bool defined = std::isfinite(rd.ci);
      const bool sep = defined && std::abs(rd.mean) > rd.ci;
      undefined += !defined;
      const bool same = (rd.mean > 0) == (td.mean > 0);
      separated += sep;
      agree += sep && same;
      if (sep && !same) disagreements += " " + configs[a].name + " vs " + configs[b].name + ";";
      ranking += configs[a].name + "," + configs[b].name + "," + Fixed(rd.mean, 4) + "," + FixedOrEmpty(rd.ci, 4) + "," +
                 Fixed(td.mean, 4) + "," + FixedOrEmpty(td.ci, 4) + "," + (defined ? (sep ? "1" : "0") : "") + "," +
                 (sep ? (same ? "1" : "0") : "") + "\n";
    }
  }
  io::WriteFileAtomic(dir / "ranking.csv", ranking);
  if (!validation_csv.empty()) io::WriteFileAtomic(dir / "validation.csv", validation_csv);
  std::fputs(gap.text.c_str(), stdout);
  std::fputs(validation_text.c_str(), stdout);
  if (undefined > 0)
    std::printf("  ranking: no real CI from %zu pair%s (a CI needs two): no pair of configurations is separated\n",
                real.pairs.size(), real.pairs.size() == 1 ? "" : "s");
  else
    std::printf("  ranking: the real CIs separate %d of %zu pairs of configurations; the twin ranks %d of them the same%s%s\n",
                separated, configs.size() * (configs.size() - 1) / 2, agree, disagreements.empty() ? "" : ", not:",
                disagreements.c_str());
  io::WriteFileAtomic(dir / "twin_real_vs_twin.svg",
                      FigureSvg("real frames against their twin: " + source, names,
                                real_bar, twin_bar, twin_ci));
  const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  nlohmann::json band = nlohmann::json::array();
  for (size_t b = 0; b < noise.band_rho2.size(); ++b)
    band.push_back({{"rho2_mean", noise.band_rho2[b]}, {"sigma_px", noise.band_sigma_px[b]}});
  nlohmann::json j = {
      {"source", source},
      {"pairs", real.pairs.size()},
      {"trials", flags.trials},
      {"seed", flags.seed},
      {"cut_px", flags.cut_px},
      {"noiseless", flags.noiseless},
      {"geometry",
       {{"rows", geometry.rows}, {"dropped", geometry.dropped}, {"inliers", geometry.inliers},
        {"uniform", geometry.uniform}, {"near_miss", geometry.near_miss}, {"wrong_disparity", geometry.wrong_disparity},
        {"tracks", geometry.tracks}, {"tracked_rows", geometry.tracked_rows},
        {"mean_track_frames", geometry.mean_track_frames},
        {"median_residual_estimated_px", geometry.median_residual_estimated_px},
        {"median_residual_truth_px", geometry.median_residual_truth_px}}},
      {"noise",
       {{"family", noise.family.Name()}, {"sigma_px", noise.noise.sigma_px}, {"radial_gain", noise.noise.radial_gain},
        {"component_sigma_px", noise.component_sigma_px}, {"bands", band}, {"samples", noise.samples},
        {"reproduces", noise.family.reproduces}, {"misfit", noise.family.misfit},
        {"closed_form", {{"family", whole.closed_form.family.Name()}, {"sigma_px", whole.closed_form.noise.sigma_px},
                         {"radial_gain", whole.closed_form.noise.radial_gain}}},
        {"candidates", NoiseCandidatesJson(whole.noise_candidates)}}},
      {"row_offset",
       {{"intercept_px", whole.row_offset.intercept_px}, {"slope", whole.row_offset.slope}, {"used", whole.row_offset.used},
        {"right_rotation_deg",
         {s.bias.right_rotation_deg.x(), s.bias.right_rotation_deg.y(), s.bias.right_rotation_deg.z()}}}},
      {"calibration", CalibrationJson(whole, real.rig)},
      {"from", from ? nlohmann::json(from->source) : nlohmann::json(nullptr)},
      {"truth_error", TruthErrorJson(whole.truth_error)},
      {"truth_error_covariance_bound", TruthErrorJson(whole.truth_error_covariance)},
      {"validation", flags.validate_parts > 0 ? validation_json : nlohmann::json(nullptr)},
      {"calibration_agreement_between_parts",
       flags.validate_parts > 0 ? calibration_agreement : nlohmann::json(nullptr)},
      {"factors", gap.json},
      {"configs", configs_json},
      {"seconds",
       {{"front_end", seconds(t0, t_frontend)}, {"fit", seconds(t_frontend, t_fit)}, {"runs", seconds(t_fit, t_runs)},
        {"factors", seconds(t_runs, t_factors)}, {"total", seconds(t0, Clock::now())}}}};
  io::WriteFileAtomic(dir / "twin.json", j.dump(1) + "\n");
  staged.Commit();
  std::printf("  %.0f s (front end %.0f s, fit %.0f s, runs %.0f s, factors %.0f s); wrote %s/{twin.yaml, twin_points.csv, "
              "poses.txt, comparison.csv, ranking.csv,%s%s twin.json, twin_real_vs_twin.svg, real_poses/}\n",
              seconds(t0, Clock::now()), seconds(t0, t_frontend), seconds(t_frontend, t_fit), seconds(t_fit, t_runs),
              seconds(t_runs, t_factors), flags.out.c_str(), gap.csv.empty() ? "" : " factors.csv,",
              validation_csv.empty() ? "" : " validation.csv, parts/,");
  return 0;
}

Command AddTwinCommand(CLI::App* app) {
  struct Flags {
    TwinFlags twin;
    std::string configs = "msac/motion,msac/ba,msac/ba_noise,acransac/ba,msac/motion+viso2,msac/ba+viso2";
    std::string validate;
  };
  auto f = std::make_shared<Flags>();
  TwinFlags& tw = f->twin;
  CLI::App* cmd = app->add_subcommand(
      "twin", "the simulated twin of a real sequence: real against twin per configuration (docs/real-sequences.md)");
  cmd->add_option("--kitti", tw.frontend.kitti_root, "KITTI Odometry root (the front end runs once)");
  cmd->add_option("--seq", tw.frontend.seq, "sequence number, e.g. 06");
  cmd->add_option("--first", tw.frontend.first, "first frame")->capture_default_str();
  cmd->add_option("--last", tw.frontend.last, "last frame (-1: the last)")->capture_default_str();
  cmd->add_option("--sequence", tw.sequence, "or a matches folder with poses.txt (noisevo matches or simulate)");
  cmd->add_option("--out", tw.out, "output folder")->required();
  cmd->add_option("--configs", f->configs,
                  "configuration names as results write them (msac/ba: the paper's isotropic model; "
                  "msac+propagated/ba), comma-separated")
      ->capture_default_str();
  cmd->add_option("--trials", tw.trials, "simulated trials of the twin per configuration")->capture_default_str();
  cmd->add_option("--threads", tw.threads, "threads (0: every core)")->capture_default_str();
  cmd->add_option("--seed", tw.seed, "the twin's and the estimators' seed")->capture_default_str()->check(kUint64Text);
  cmd->add_option("--cut", tw.cut_px, "inlier bound on a row's two-view residual (px)")->capture_default_str();
  cmd->add_option("--calibration", tw.calibration,
                  "physical: the calibration the rows measure, each pair's motion free (a border term, a right "
                  "principal point, ...; the model stable between the halves), and the step scale solved for the "
                  "real step ratios; fit: the border disparity error and the step scale on a grid against the step "
                  "ratios; none")
      ->capture_default_str();
  cmd->add_flag("--noiseless", tw.noiseless,
                "the geometry alone: exact rows, no outliers, the nominal calibration (the twin's self-test)");
  cmd->add_option("--reference", tw.reference,
                  "a scenario (e.g. scenarios/kitti_calibrated.yaml): its prediction, and the twin with one factor "
                  "at a time from it (factors.csv)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--from", tw.from,
                  "another twin's --out folder: its noise and calibration on this sequence's geometry, refitting "
                  "neither (prediction on frames it was not fitted on)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--validate", f->validate,
                  "halves, or K (2-10) consecutive parts: each part's twin fitted on it predicts the others "
                  "(validation.csv, parts/)");
  AddFrontendFlags(cmd, &tw.frontend.options);
  return {cmd, [f] {
            TwinFlags& t = f->twin;
            if (!f->validate.empty()) {
              int k = 0;
              const std::string& v = f->validate;
              if (v == "halves") {
                k = 2;
              } else if (v.size() <= 2 && std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; })) {
                k = std::stoi(v);
              }
              if (k < 2 || k > 10) throw io::InputError("--validate: '" + v + "' is not halves or a whole number in [2, 10]");
              t.validate_parts = k;
            }
            t.configs.clear();
            const std::string& list = f->configs;
            for (size_t a = 0, b; a <= list.size(); a = b + 1) {
              b = std::min(list.find(',', a), list.size());
              if (b > a) t.configs.push_back(list.substr(a, b - a));
            }
            return RunTwin(t);
          }};
}

}  // namespace noisevo::cli
