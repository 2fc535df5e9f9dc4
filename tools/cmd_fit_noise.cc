// `noisevo fit-noise`: the simulator's noise model fitted to measured differences of two detections (vL - vR
// of stereo-stats or euroc-stats, or a frontend-noise column), written as a scenario (docs/real-data.md).
#include <algorithm>
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/eval/noise_fit.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/atomic_file.h"
#include "tools/io/csv_columns.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

nlohmann::json StatsJson(const eval::DifferenceStatistics& s) {
  return {{"n", s.n},           {"core", s.core}, {"median", s.median}, {"robust_sigma", s.robust_sigma},
          {"q95", s.q95},       {"q99", s.q99},   {"gross_rate", s.gross_rate}};
}

nlohmann::json FitJson(const eval::NoiseFit& f) {
  return {{"family", f.Name()},         {"sigma_px", f.sigma_px},
          {"mixture_fraction", f.mixture_fraction}, {"mixture_factor", f.mixture_factor},
          {"core", f.core}, {"mass_beyond_cut", f.mass_beyond_cut},
          {"model", {{"robust_sigma", f.model_robust_sigma}, {"q95", f.model_q95}, {"q99", f.model_q99}}},
          {"misfit", f.misfit},         {"reproduces", f.reproduces}, {"converged", f.converged}};
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

// Checked before any file is read: a positive, finite number of px.
void CheckCutPx(double cut_px) {
  if (!(cut_px > 0 && cut_px <= 1000)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "--cut: must be a number of px in (0, 1000], got %g", cut_px);
    throw io::InputError(buf);
  }
}

int RunFitNoise(const FitNoiseFlags& flags) {
  CheckCutPx(flags.cut_px);
  // Each is one line of the scenario's header or YAML: a line break or another control character would end it.
  for (const auto& [option, text] : {std::pair{"--name", &flags.name}, std::pair{"--note", &flags.note}})
    for (unsigned char c : *text)
      if (c < 0x20 || c == 0x7f)
        throw io::InputError(std::string(option) + ": must be one line of text (it holds a control character)");
  sim::Scenario s = flags.base.empty() ? sim::Scenario{} : io::LoadScenarioFile(flags.base);
  const auto stereo = io::ReadCsvColumns(flags.stereo_csv, {flags.column}, {"ul", "octave"});
  const std::vector<double>& dv = stereo.at(flags.column);
  // Only vL - vR has a row offset that is a rectification roll and pitch; another column (a rendered
  // sequence's e_disparity, say) is fitted for its spread alone.
  const bool row_column = flags.column == "dv";
  if (dv.size() < 20) throw io::InputError(flags.stereo_csv + ": fewer than 20 matches");
  // 1. The row offset along the columns (a rectification roll and pitch), then the spread about it.
  eval::RowOffset offset;
  std::vector<double> residual = dv;
  if (row_column && stereo.count("ul")) {
    offset = eval::FitRowOffset(dv, stereo.at("ul"), s.rig.cx, flags.cut_px);
    for (size_t i = 0; i < dv.size(); ++i) residual[i] -= offset.intercept_px + offset.slope * (stereo.at("ul")[i] - s.rig.cx);
  }
  const eval::DifferenceStatistics measured = eval::MeasureDifferences(dv, flags.cut_px);
  const eval::DifferenceStatistics measured_se = eval::BootstrapStandardErrors(dv, flags.cut_px, 200, 1);
  // The spread about the row offset: what the simulated noise must reproduce (the offset is the bias's).
  const eval::DifferenceStatistics core = eval::MeasureDifferences(residual, flags.cut_px);
  const eval::DifferenceStatistics core_se = eval::BootstrapStandardErrors(residual, flags.cut_px, 200, 2);
  // Too few rows inside the cut, or no spread, is the file's fault: said as such (exit 2), not as an invalid scenario.
  std::vector<eval::NoiseFit> fits;
  try {
    fits = eval::FitDifferenceNoise(residual, flags.cut_px);
  } catch (const std::invalid_argument& e) {
    throw io::InputError(flags.stereo_csv + ": " + e.what());
  }
  const eval::NoiseFit& best = fits.front();
  if (!best.converged)
    throw io::InputError(flags.stereo_csv + ": no noise family's fit converged on column '" + flags.column +
                         "' (too few rows inside --cut, or a spread no family reproduces)");

  // 2. Repeated detections of a feature in consecutive frames (when given): reported, not fitted into the
  // scenario. In nearly the same image they see only the detector's jitter under sensor noise, a fraction of
  // what a change of viewpoint between two cameras does (docs/real-data.md), so they bound the noise from below.
  nlohmann::json temporal_json = nullptr;
  std::string temporal_line;
  if (!flags.temporal_csv.empty()) {
    const auto temporal = io::ReadCsvColumns(flags.temporal_csv, {"du", "dv"}, {});
    const eval::DifferenceStatistics tu = eval::MeasureDifferences(temporal.at("du"), flags.cut_px);
    const eval::DifferenceStatistics tv = eval::MeasureDifferences(temporal.at("dv"), flags.cut_px);
    temporal_json = {{"du", StatsJson(tu)}, {"dv", StatsJson(tv)}};
    temporal_line = "# Repeated detections (" + std::to_string(tu.n) + " temporal matches): robust sd du " +
                    Fixed(tu.robust_sigma, 3) + " px, dv " + Fixed(tv.robust_sigma, 3) +
                    " px (the detector's jitter alone; not in the scenario)\n";
  }

  // 3. The scenario: the base with the fitted noise (one scale for every coordinate: a stereo pair measures
  // the row only), gross share and row offset.
  s.noise.distribution = best.distribution;
  s.noise.sigma_px = best.sigma_px;
  s.noise.covariance_px2.reset();
  if (best.distribution == sim::NoiseDistribution::kGaussianMixture) {
    s.noise.mixture_fraction = best.mixture_fraction;
    s.noise.mixture_factor = best.mixture_factor;
  }
  // The share beyond the cut is what the fitted family puts there (T) and what the outliers do: a uniform
  // outlier's row lands within +-cut of the true row with probability about 2 cut / height, so
  // gross = (1 - r) T + r (1 - 2 cut / height), solved for the rate r.
  const double beyond = std::max(0.5, 1.0 - 2.0 * flags.cut_px / s.rig.height);
  s.outliers = sim::OutlierOptions{};
  s.outliers.rate = std::clamp((measured.gross_rate - best.mass_beyond_cut) / (beyond - best.mass_beyond_cut), 0.0, 1.0);
  s.outliers.weight_uniform = 1.0;
  if (row_column)
    s.bias.right_rotation_deg = Eigen::Vector3d(offset.intercept_px / s.rig.f, 0.0, -offset.slope) * (180.0 / M_PI);
  if (!flags.name.empty()) s.name = flags.name;
  s.description = "noise fitted by noisevo fit-noise to " + fs::path(flags.stereo_csv).filename().string() +
                  (flags.temporal_csv.empty() ? "" : " and " + fs::path(flags.temporal_csv).filename().string());

  std::string header = "# Made by noisevo fit-noise (docs/real-data.md):\n#   " + flags.command_line + "\n";
  if (!flags.note.empty()) header += "# " + flags.note + "\n";
  const std::string what = row_column ? "vL - vR" : flags.column;
  header += "# Measured " + what + " (" + std::to_string(measured.n) + " matches): median " + Fixed(measured.median, 3) +
            " px, robust sd " + Fixed(measured.robust_sigma, 3) + " +- " + Fixed(measured_se.robust_sigma, 3) +
            ", q95 " + Fixed(measured.q95, 3) + ", q99 " + Fixed(measured.q99, 3) + ", beyond " +
            Fixed(flags.cut_px, 1) + " px " + Fixed(100 * measured.gross_rate, 2) + "%\n";
  header += std::string(row_column ? "# About the row offset" : "# About the median") + ": robust sd " + Fixed(core.robust_sigma, 3) + ", q95 " + Fixed(core.q95, 3) +
            ", q99 " + Fixed(core.q99, 3) + " px (what the noise below reproduces)\n";
  header += "# Families (per-image scale s; largest relative misfit of the three):";
  for (const auto& f : fits) header += " " + f.Name() + " s=" + Fixed(f.sigma_px, 3) + " " + Fixed(100 * f.misfit, 1) + "%;";
  header += "\n";
  if (row_column)
    header += "# Row offset: " + Fixed(offset.intercept_px, 3) + " px + " + Fixed(offset.slope * 1000, 4) +
            " px per 1000 columns from cx -> right_rotation_deg [pitch, 0, roll]\n";
  header += temporal_line;
  if (stereo.count("octave")) {
    std::map<int, std::vector<double>> by_octave;
    for (size_t i = 0; i < residual.size(); ++i) by_octave[static_cast<int>(stereo.at("octave")[i])].push_back(residual[i]);
    header += "# Robust sd of " + what + " by A-KAZE octave (the scenario has one scale for all):";
    for (const auto& [o, v] : by_octave) {
      if (v.size() < 20) continue;
      header += " " + std::to_string(o) + ": " + Fixed(eval::MeasureDifferences(v, flags.cut_px).robust_sigma, 3) +
                " (" + std::to_string(v.size()) + ")";
    }
    header += "\n";
  }
  io::WriteFileAtomic(flags.out, header + io::ScenarioToYaml(s));
  if (!flags.report.empty()) {
    nlohmann::json fits_json = nlohmann::json::array();
    for (const auto& f : fits) fits_json.push_back(FitJson(f));
    const nlohmann::json report = {
        {"stereo_csv", flags.stereo_csv},
        {"cut_px", flags.cut_px},
        {"measured", StatsJson(measured)},
        {"measured_standard_error", StatsJson(measured_se)},
        {"about_row_offset", StatsJson(core)},
        {"about_row_offset_standard_error", StatsJson(core_se)},
        {"fits", fits_json},
        {"row_offset", {{"intercept_px", offset.intercept_px}, {"slope", offset.slope}, {"u0", offset.u0}, {"used", offset.used}}},
        {"temporal", temporal_json},
        {"outlier_rate", s.outliers.rate}};
    io::WriteFileAtomic(flags.report, report.dump(2) + "\n");
  }
  std::printf("fit-noise: %s, per-image s = %.3f px, gross %.2f%% (outlier rate %.4f), row offset %.3f px %+.4f "
              "px/1000 columns; wrote %s\n",
              best.Name().c_str(), best.sigma_px, 100 * measured.gross_rate, s.outliers.rate, offset.intercept_px, offset.slope * 1000, flags.out.c_str());
  return 0;
}

Command AddFitNoiseCommand(CLI::App* app, std::string command_line) {
  auto f = std::make_shared<FitNoiseFlags>();
  FitNoiseFlags& fit = *f;
  fit.command_line = std::move(command_line);
  CLI::App* cmd = app->add_subcommand(
      "fit-noise", "fit the simulator's noise model to measured vL - vR (and temporal) differences; writes a scenario");
  cmd->add_option("--stereo", fit.stereo_csv,
                  "CSV with a dv column (vL - vR) and optionally ul, octave "
                  "(stereo-stats --csv, euroc-stats --csv)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--temporal", fit.temporal_csv, "CSV with du, dv columns (euroc-stats --temporal-csv)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--base", fit.base, "scenario whose rig, scene and trajectory the output keeps")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", fit.out, "scenario YAML to write")->required();
  cmd->add_option("--report", fit.report, "JSON with the measured statistics, their bootstrap SEs, every fit");
  cmd->add_option("--name", fit.name, "the scenario's name");
  cmd->add_option("--column", fit.column,
                  "the difference of two detections to fit: dv (vL - vR; its row offset becomes a roll and "
                  "pitch), or another, e.g. e_disparity of frontend-noise --csv")
      ->capture_default_str();
  cmd->add_option("--note", fit.note, "a line for the scenario's header (e.g. how the CSV was made)");
  cmd->add_option("--cut", fit.cut_px, "|dv - median| beyond this is a gross error (px)")->capture_default_str();
  return {cmd, [f] { return RunFitNoise(*f); }};
}

}  // namespace noisevo::cli
