// Shared by the three parts of the sweep (sweep_file.cc, sweep_run.cc, sweep_tables.cc); not an interface.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sim/eval/pair_metrics.h"
#include "tools/sweep.h"

namespace noisevo::cli::detail {

inline constexpr const char* kVersion = "noisevo " NOISEVO_VERSION;

// The whole file; InputError when it cannot be opened.
std::string ReadText(const std::filesystem::path& p);

// One row of results.csv.
struct TrialRow {
  int config = 0, trial = 0, frame = 0;
  eval::PairMetrics m;
  double crlb_rot = 0, crlb_trans = 0;
};

// One row of a `unit: sequence` sweep: one configuration's VO run over one Monte-Carlo sequence, against its
// truth as `noisevo vo` reports it (AgainstTruth) plus the ATE.
struct SequenceRow {
  int config = 0, trial = 0;
  int pairs = 0, failed_pairs = 0, kitti_segments = 0;
  double kitti_t_err_percent = 0, kitti_r_err_deg_per_m = 0;
  double trans_err_mm_mean = 0, rot_err_deg_mean = 0, ate_rmse_m = 0;
  double ms_per_pair = 0;
};

// A cell's CSV (header and rows), and where it lives in a sweep folder.
std::string CellCsv(const Sweep& s, const SweepCell& cell, const std::vector<TrialRow>& rows);
std::string SequenceCellCsv(const Sweep& s, const SweepCell& cell, const std::vector<SequenceRow>& rows);
std::filesystem::path CellPath(const std::filesystem::path& out, int index);

// results.csv, summary.csv and manifest.json from the cell files present in `out`; returns how many there
// are.
int WriteAggregates(const Sweep& s, const std::filesystem::path& out, const std::string& extra_manifest);

}  // namespace noisevo::cli::detail
