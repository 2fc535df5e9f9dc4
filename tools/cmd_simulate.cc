#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "sim/simulator.h"
#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/scenario_yaml.h"
#include "tools/io/sequence_folder.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

sim::Scenario LoadScenarioOrDefault(const std::string& path, std::optional<std::uint64_t> seed) {
  sim::Scenario s = path.empty() ? io::ParseScenario(io::EmbeddedDefaultScenarioYaml(),
                                                     "(embedded kitti_like.yaml)", fs::current_path())
                                 : io::LoadScenarioFile(path);
  if (seed) s.seed = *seed;
  return s;
}

void PrintSummary(const sim::Scenario& s, const io::SequenceSummary& m, const fs::path& out) {
  std::printf("scenario %s (seed %llu): %d frames, %d pairs, %.1f m travelled, %.2f deg/frame\n",
              s.name.c_str(), static_cast<unsigned long long>(s.seed), m.frames, m.frames - 1,
              m.path_length_m, m.mean_rotation_deg_per_frame);
  std::printf("  %ld correspondences, %.1f%% inliers; inlier noise RMS %.3f px per coordinate\n", m.rows,
              m.rows ? 100.0 * m.inliers / m.rows : 0.0, m.inlier_noise_rms_px);
  std::printf(
      "  reprojection error of inliers under the true motion (nominal rig): median %.3f px, "
      "border/centre ratio %.2f\n",
      m.reprojection_median_px, m.reprojection_border_over_centre);
  std::printf("  wrote %s/{calib.txt, poses.txt, scenario.yaml, matches/000001..%06d.csv}\n",
              out.string().c_str(), m.frames - 1);
}

}  // namespace

int RunSimulate(const std::string& scenario_path, const std::string& out, std::optional<std::uint64_t> seed) {
  const sim::Scenario s = LoadScenarioOrDefault(scenario_path, seed);
  const sim::SequenceSimulator simulator(s);
  const io::SequenceSummary summary = io::WriteSequence(simulator, out);
  PrintSummary(s, summary, out);
  return 0;
}

Command AddSimulateCommand(CLI::App* app) {
  struct Flags {
    std::string scenario_path, out;
    std::optional<std::uint64_t> seed;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app->add_subcommand("simulate", "simulate a stereo sequence (CONVENTIONS.md sequence folder)");
  cmd->add_option("scenario", f->scenario_path, "scenario YAML (default: the embedded kitti_like scenario)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", f->out, "output sequence folder")->required();
  cmd->add_option("--seed", f->seed, "replaces the scenario's seed")->check(kUint64Text);
  return {cmd, [f] { return RunSimulate(f->scenario_path, f->out, f->seed); }};
}

}  // namespace noisevo::cli
