#include <cstdio>
#include <filesystem>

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

}  // namespace noisevo::cli
