// Monte-Carlo sweeps (docs/sweeps.md): a base scenario, axes of scenario keys to vary, the estimator
// configurations to compare, trials per cell, a seed.
//
// Cell = one combination of the axes' values; trial t of a cell = pair k = 1 + t mod (frames - 1) of
// Monte-Carlo draw t (with `unit: sequence`: every pair of draw t, run through the VO loop), so every
// configuration in a cell sees the same data and, through the pair's sample seed, the same minimal samples.
// Output folder: cells/cell_NNNN.csv (one per finished cell, written whole and atomically), results.csv
// (every row), summary.csv (one row per cell and configuration), sweep.yaml (the sweep as run),
// manifest.json. An interrupted sweep is resumed by running the same command: finished cells are kept and
// skipped.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/scenario.h"
#include "tools/commands.h"

namespace noisevo::cli {

struct SweepAxis {
  std::string key;                  // dotted scenario key, e.g. noise.sigma_px
  std::vector<YAML::Node> values;   // one per cell along this axis
  std::vector<std::string> labels;  // the values as text, for the CSV
};

struct SweepConfig {
  std::string name;
  EstimatorFlags flags;
};

struct SweepCell {
  int index = 0;
  std::vector<std::string> labels;  // one per axis
  sim::Scenario scenario;
};

// What a trial is: one pair (the default; the pair metrics against the CRLB) or one whole sequence through
// the VO loop (`unit: sequence`: the KITTI metric, per-pair errors and ATE; the only unit where the
// sliding-window strategies run).
enum class SweepUnit { kPair, kSequence };

struct Sweep {
  std::string name, description, source;
  SweepUnit unit = SweepUnit::kPair;
  std::string text;  // the sweep file as read
  std::uint64_t seed = 1;
  int trials = 10;
  std::vector<SweepAxis> axes;
  std::vector<SweepConfig> configs;
  std::vector<SweepCell> cells;
  std::uint64_t Hash() const;  // of the text: resuming and merging check it
};

// Parses and checks a sweep file; every cell's scenario is built and checked here, so a bad key or value is
// exit 2 before anything runs. Throws io::InputError naming file, line and key.
Sweep LoadSweep(const std::string& path);
Sweep ParseSweep(const std::string& text, const std::string& source, const std::string& base_dir);

struct SweepRunOptions {
  std::string out;
  int threads = 0;      // 0: all cores
  int shard_index = 0;  // this process runs the cells with index % shard_count == shard_index
  int shard_count = 1;
  bool quiet = false;
};

struct SweepRunSummary {
  int cells_total = 0, cells_run = 0, cells_skipped = 0, cells_present = 0;
  long trials_run = 0;
  double wall_seconds = 0;
};

// SIGINT or SIGTERM during RunSweep: the trials in flight finish (a cell they complete is written whole), the
// cells not complete are dropped, and RunSweep throws this; rerunning the same command resumes.
struct SweepInterrupted : std::runtime_error {
  SweepInterrupted(int signal_number, int cells_written)
      : std::runtime_error("interrupted by signal " + std::to_string(signal_number) + " after " +
                           std::to_string(cells_written) +
                           " cells were written; the same command resumes the sweep"),
        signal(signal_number) {}
  int signal;
};

SweepRunSummary RunSweep(const Sweep& sweep, const SweepRunOptions& options);

// Joins the cells of shard folders into `out` (checks one sweep, no cell missing or doubled); throws
// InputError.
void MergeSweeps(const std::vector<std::string>& dirs, const std::string& out);

// The summary table (configurations x error statistics) of a sweep folder, for a person.
void PrintSummaryTable(const std::string& out, int max_rows);

}  // namespace noisevo::cli
