#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"
#include "tools/io/input_error.h"
#include "tools/sweep.h"

namespace noisevo::cli {

namespace {

void ParseShard(const std::string& text, int* index, int* count) {
  if (text.empty()) return;
  int i = -1, n = -1;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &i, &slash, &n, &extra) != 3 || slash != '/' || n < 1 || i < 0 ||
      i >= n)
    throw io::InputError(
        "--shard: expected I/N with 0 <= I < N (e.g. 0/4 ... 3/4; a Slurm array --array=0-3), got '" + text +
        "'");
  *index = i;
  *count = n;
}

void Report(const SweepRunSummary& r, SweepUnit unit, const std::string& out) {
  std::printf("sweep: %d cells (%d run now, %d already done), %ld %s-trials in %.1f s\n", r.cells_total,
              r.cells_run, r.cells_skipped, r.trials_run, unit == SweepUnit::kSequence ? "sequence" : "pair",
              r.wall_seconds);
  std::printf("  wrote %s/{results.csv, summary.csv, manifest.json, cells/}\n", out.c_str());
}

}  // namespace

int RunSweepCommand(const std::string& path, const std::string& out, int threads, const std::string& shard) {
  SweepRunOptions o;
  o.out = out;
  o.threads = threads;
  ParseShard(shard, &o.shard_index, &o.shard_count);
  if (threads < 0 || threads > 1024) throw io::InputError("--threads: must be in [0, 1024] (0: all cores)");
  const Sweep sweep = LoadSweep(path);
  const SweepRunSummary r = RunSweep(sweep, o);
  PrintSummaryTable(out, 60);
  Report(r, sweep.unit, out);
  return 0;
}

int RunSweepCheck(const std::string& path) {
  const Sweep sweep = LoadSweep(path);
  std::printf("sweep: %s: %zu cells x %zu configurations x %d trials; valid\n", path.c_str(),
              sweep.cells.size(), sweep.configs.size(), sweep.trials);
  return 0;
}

int RunMergeCommand(const std::vector<std::string>& dirs, const std::string& out) {
  MergeSweeps(dirs, out);
  PrintSummaryTable(out, 60);
  std::printf("merge: %zu folders into %s\n", dirs.size(), out.c_str());
  return 0;
}

int RunDemo(const std::string& out) {
  namespace fs = std::filesystem;
  std::printf(
      "noisevo demo: the noise models of the paper on the embedded default scenario "
      "(scenarios/kitti_like.yaml)\n");
  RunSimulate("", (fs::path(out) / "sequence").string(), std::nullopt);
  const Sweep sweep = ParseSweep(EmbeddedDemoSweepYaml(), "(embedded scenarios/sweeps/demo.yaml)", ".");
  SweepRunOptions o;
  o.out = (fs::path(out) / "sweep").string();
  const SweepRunSummary r = RunSweep(sweep, o);
  std::printf(
      "\nmean error per pair against the exact truth, 95%% CI; eff(t) = tr(CRLB) / tr(covariance), "
      "translation\n");
  PrintSummaryTable(o.out, 40);
  Report(r, sweep.unit, o.out);
  std::printf(
      "figures: python3 tools/plot.py %s (scripts/quickstart.sh runs it); docs/sweeps.md explains every "
      "column\n",
      o.out.c_str());
  return 0;
}

Command AddDemoCommand(CLI::App* app) {
  auto out = std::make_shared<std::string>("results/demo");
  CLI::App* cmd = app->add_subcommand("demo", "the main job: the embedded default scenario, simulated and summarised");
  cmd->add_option("--out", *out, "output folder")->capture_default_str();
  return {cmd, [out] { return RunDemo(*out); }};
}

Command AddSweepCommand(CLI::App* app) {
  struct Flags {
    std::string path, out, shard;
    int threads = 0;
    bool check = false;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd =
      app->add_subcommand("sweep", "run a Monte-Carlo sweep (docs/sweeps.md); resumes an interrupted one");
  cmd->add_option("sweep", f->path, "sweep YAML")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", f->out, "output folder (required unless --check)");
  cmd->add_flag("--check", f->check,
                "only parse and check the sweep file (every cell's scenario, every configuration); nothing runs");
  cmd->add_option("--threads", f->threads, "worker threads (0: all cores)")->capture_default_str();
  cmd->add_option("--shard", f->shard, "I/N: run the cells with index % N == I (0 <= I < N), e.g. on a Slurm array");
  return {cmd, [f] {
            if (f->check) return RunSweepCheck(f->path);
            if (f->out.empty()) throw io::InputError("--out is required (or --check)");
            return RunSweepCommand(f->path, f->out, f->threads, f->shard);
          }};
}

Command AddMergeCommand(CLI::App* app) {
  struct Flags {
    std::vector<std::string> dirs;
    std::string out;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd =
      app->add_subcommand("merge", "join the folders of a sharded sweep; checks that no cell is missing or doubled");
  cmd->add_option("dirs", f->dirs, "shard output folders")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--out", f->out, "merged folder (default: the first folder's name + _merged)");
  return {cmd, [f] {
            std::string first = f->dirs.front();
            while (first.size() > 1 && first.back() == '/') first.pop_back();
            return RunMergeCommand(f->dirs, f->out.empty() ? first + "_merged" : f->out);
          }};
}

}  // namespace noisevo::cli
