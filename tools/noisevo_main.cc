// The noisevo program: one binary, one subcommand per task (CONVENTIONS.md).
// Exit status: 0 done; 2 bad input or usage (one line on stderr naming the file, line or option); 1 internal failure.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "sim/simulator.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"
#include "tools/io/sequence_folder.h"

namespace noisevo {
namespace {

namespace fs = std::filesystem;

sim::Scenario LoadScenarioOrDefault(const std::string& path, std::optional<std::uint64_t> seed) {
  sim::Scenario s = path.empty() ? io::ParseScenario(io::EmbeddedDefaultScenarioYaml(), "(embedded kitti_like.yaml)",
                                                     fs::current_path())
                                 : io::LoadScenarioFile(path);
  if (seed) s.seed = *seed;
  return s;
}

void PrintSummary(const sim::Scenario& s, const io::SequenceSummary& m, const fs::path& out) {
  std::printf("scenario %s (seed %llu): %d frames, %d pairs, %.1f m travelled, %.2f deg/frame\n", s.name.c_str(),
              static_cast<unsigned long long>(s.seed), m.frames, m.frames - 1, m.path_length_m,
              m.mean_rotation_deg_per_frame);
  std::printf("  %ld correspondences, %.1f%% inliers; inlier noise RMS %.3f px per coordinate\n", m.rows,
              m.rows ? 100.0 * m.inliers / m.rows : 0.0, m.inlier_noise_rms_px);
  std::printf("  reprojection error of inliers under the true motion (nominal rig): median %.3f px, "
              "border/centre ratio %.2f\n",
              m.reprojection_median_px, m.reprojection_border_over_centre);
  std::printf("  wrote %s/{calib.txt, poses.txt, scenario.yaml, matches/000001..%06d.csv}\n", out.string().c_str(),
              m.frames - 1);
}

int RunSimulate(const std::string& scenario_path, const std::string& out, std::optional<std::uint64_t> seed) {
  const sim::Scenario s = LoadScenarioOrDefault(scenario_path, seed);
  const sim::SequenceSimulator simulator(s);
  const io::SequenceSummary summary = io::WriteSequence(simulator, out);
  PrintSummary(s, summary, out);
  return 0;
}

int RunDemo(const std::string& out) {
  const fs::path dir = out;
  std::printf("noisevo demo: the embedded default scenario (scenarios/kitti_like.yaml)\n");
  const int code = RunSimulate("", (dir / "sequence").string(), std::nullopt);
  std::printf("next: run the test suite (bash scripts/test.sh); docs/ explains every file written\n");
  return code;
}

}  // namespace
}  // namespace noisevo

int main(int argc, char** argv) {
  using namespace noisevo;
  CLI::App app{"noisevo: simulation and test bench for the noise models of feature-based stereo visual odometry"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every subcommand");

  std::string scenario_path, out;
  std::optional<std::uint64_t> seed;
  auto* simulate = app.add_subcommand("simulate", "simulate a stereo sequence (CONVENTIONS.md sequence folder)");
  simulate->add_option("scenario", scenario_path, "scenario YAML (default: the embedded kitti_like scenario)")
      ->check(CLI::ExistingFile);
  simulate->add_option("--out", out, "output sequence folder")->required();
  simulate->add_option("--seed", seed, "replaces the scenario's seed");

  std::string demo_out = "results/demo";
  auto* demo = app.add_subcommand("demo", "the main job: the embedded default scenario, simulated and summarised");
  demo->add_option("--out", demo_out, "output folder")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*simulate) return RunSimulate(scenario_path, out, seed);
    if (*demo) return RunDemo(demo_out);
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "noisevo: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "noisevo: invalid scenario: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "noisevo: internal failure: %s\n", e.what());
    return 1;
  }
  return 2;
}
