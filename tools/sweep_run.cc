// Running a sweep: the output folder (resume, refusal of a foreign one, orphaned temporaries), the thread
// pool over (cell, trial) tasks, SIGINT/SIGTERM, and merging shard folders.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "sim/eval/monte_carlo.h"
#include "sim/eval/pair_metrics.h"
#include "sim/eval/trajectory_metrics.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/progress.h"
#include "tools/sweep.h"
#include "tools/sweep_internal.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
using detail::CellCsv;
using detail::CellPath;
using detail::kVersion;
using detail::ReadText;
using detail::SequenceCellCsv;
using detail::SequenceRow;
using detail::TrialRow;
using detail::WriteAggregates;

namespace {

void PrepareOutputFolder(const Sweep& s, const fs::path& out);

// A sequence trial's row: the errors `noisevo vo` reports against the truth (AgainstTruth: per-pair means and
// the KITTI metric on its lengths) and the ATE (evo's SE(3)-aligned RMSE).
SequenceRow SequenceRowOf(int config, int trial, const std::vector<Rigid3>& truth, const VoResult& vo,
                          double ms) {
  SequenceRow r;
  r.config = config;
  r.trial = trial;
  const nlohmann::json a = AgainstTruth(truth, vo);
  r.pairs = a["pairs"].get<int>();
  r.failed_pairs = vo.failed_pairs;
  r.trans_err_mm_mean = a["trans_err_mm_mean"].get<double>();
  r.rot_err_deg_mean = a["rot_err_deg_mean"].get<double>();
  r.kitti_segments = a.value("kitti_segments", 0);
  r.kitti_t_err_percent = r.kitti_segments > 0 ? a["kitti_t_err_percent"].get<double>() : NAN;
  r.kitti_r_err_deg_per_m = r.kitti_segments > 0 ? a["kitti_r_err_deg_per_m"].get<double>() : NAN;
  r.ate_rmse_m = eval::CompareTrajectories(truth, vo.world_from_cam).ate_rmse_m;
  r.ms_per_pair = ms / std::max(1, r.pairs);
  return r;
}

// A sweep folder of ours, for this sweep: resume; of another sweep: refuse; someone else's: refuse.
void PrepareOutput(const Sweep& s, const fs::path& out) {
  try {
    PrepareOutputFolder(s, out);
  } catch (const fs::filesystem_error& e) {
    // A read-only, full or unreachable folder is the user's to fix: exit 2, naming it.
    throw io::InputError(out.string() + ": cannot be used as the output folder: " + e.code().message());
  }
  io::RemoveOrphanedTemporaries(out);
  io::RemoveOrphanedTemporaries(out / "cells");
}

void PrepareOutputFolder(const Sweep& s, const fs::path& out) {
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) throw io::InputError(out.string() + ": exists and is not a folder");
    const fs::path manifest = out / "manifest.json";
    if (fs::exists(manifest)) {
      const auto j = nlohmann::json::parse(ReadText(manifest), nullptr, false);
      if (j.is_discarded() || !j.contains("sweep_hash") || j["sweep_hash"] != std::to_string(s.Hash()))
        throw io::InputError(out.string() + ": holds the results of a different sweep; choose another --out");
    } else if (!fs::is_empty(out)) {
      throw io::InputError(out.string() + ": exists and is not a sweep folder of noisevo (no manifest.json)");
    }
  }
  fs::create_directories(out / "cells");
  io::WriteFileAtomic(out / "sweep.yaml", s.text);
  if (!fs::exists(out / "manifest.json")) {
    nlohmann::json j = {
        {"sweep_hash", std::to_string(s.Hash())}, {"version", kVersion}, {"status", "running"}};
    io::WriteFileAtomic(out / "manifest.json", j.dump(1) + "\n");
  }
}

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

volatile std::sig_atomic_t g_signal = 0;
extern "C" void OnStopSignal(int signal_number) { g_signal = signal_number; }

// SIGINT and SIGTERM set g_signal while a sweep runs; the previous handlers come back afterwards.
class StopSignals {
 public:
  StopSignals() {
    g_signal = 0;
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

}  // namespace

SweepRunSummary RunSweep(const Sweep& s, const SweepRunOptions& o) {
  const StopSignals signals;
  const auto start = std::chrono::steady_clock::now();
  const std::string started = NowUtc();
  const fs::path out = o.out;
  PrepareOutput(s, out);
  SweepRunSummary summary;
  summary.cells_total = static_cast<int>(s.cells.size());
  std::vector<int> todo;
  for (const SweepCell& cell : s.cells) {
    if (cell.index % o.shard_count != o.shard_index) continue;
    if (fs::exists(CellPath(out, cell.index))) {
      ++summary.cells_skipped;
      continue;
    }
    todo.push_back(cell.index);
  }
  std::vector<VoConfig> configs;
  for (const SweepConfig& c : s.configs) {
    VoConfig v = s.unit == SweepUnit::kSequence ? ToVoConfig(c.flags) : ToPairConfig(c.flags);
    v.seed = s.seed;  // the sweep's: each pair's samples are seeded from (seed, frame, trial)
    configs.push_back(v);
  }
  std::vector<std::unique_ptr<sim::SequenceSimulator>> simulators(s.cells.size());
  for (int c : todo) simulators[c] = std::make_unique<sim::SequenceSimulator>(s.cells[c].scenario);
  const int nconf = static_cast<int>(configs.size());
  const bool sequences = s.unit == SweepUnit::kSequence;
  std::vector<std::vector<TrialRow>> results(s.cells.size());
  std::vector<std::vector<SequenceRow>> sequence_results(s.cells.size());
  std::vector<std::unique_ptr<std::atomic<int>>> remaining(s.cells.size());
  for (int c : todo) {
    if (sequences)
      sequence_results[c].resize(static_cast<size_t>(s.trials) * nconf);
    else
      results[c].resize(static_cast<size_t>(s.trials) * nconf);
    remaining[c] = std::make_unique<std::atomic<int>>(s.trials);
  }
  const long tasks = static_cast<long>(todo.size()) * s.trials;
  std::atomic<int> cells_written{0};
  // One task per (cell, trial), on the pool shared with the twin (sim/eval/monte_carlo.h): a task writes only its
  // own rows, and the last of a cell writes the cell's file. After a failure or a stop signal no task starts;
  // finished cells stay on disk, and rerunning resumes.
  const auto task = [&](long t) {
    const int c = todo[t / s.trials];
    const int trial = static_cast<int>(t % s.trials);
    const sim::SequenceSimulator& simulator = *simulators[c];
    if (sequences) {
      // The whole of Monte-Carlo draw `trial`, each configuration's VO over it (pair k seeded from
      // (seed, k, trial), as for pairs).
      const std::vector<std::vector<StereoMatch>> pairs =
          eval::SimulateTrialPairs(simulator, static_cast<std::uint64_t>(trial));
      for (int j = 0; j < nconf; ++j) {
        const auto t0 = std::chrono::steady_clock::now();
        const VoResult vo = eval::RunVoOnTrial(simulator, configs[j], static_cast<std::uint64_t>(trial), &pairs);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        sequence_results[c][static_cast<size_t>(j) * s.trials + trial] =
            SequenceRowOf(j, trial, simulator.world_from_cam(), vo, ms);
      }
      if (remaining[c]->fetch_sub(1) == 1) {
        io::WriteFileAtomic(CellPath(out, c), SequenceCellCsv(s, s.cells[c], sequence_results[c]));
        ++cells_written;
      }
      return;
    }
    const int k = 1 + trial % (simulator.num_frames() - 1);
    const sim::SimulatedPair pair = simulator.SimulatePair(k, static_cast<std::uint64_t>(trial));
    const Matrix6d crlb = eval::PairCramerRaoBound(s.cells[c].scenario, pair);
    for (int j = 0; j < nconf; ++j) {
      const PairEstimate estimate =
          EstimatePair(pair.matches, s.cells[c].scenario.rig, configs[j], k, static_cast<std::uint64_t>(trial));
      TrialRow& row = results[c][static_cast<size_t>(j) * s.trials + trial];
      row.config = j;
      row.trial = trial;
      row.frame = k;
      row.m = eval::EvaluatePair(pair, estimate);
      row.crlb_rot = crlb.topLeftCorner<3, 3>().trace();
      row.crlb_trans = crlb.bottomRightCorner<3, 3>().trace();
    }
    if (remaining[c]->fetch_sub(1) == 1) {
      io::WriteFileAtomic(CellPath(out, c), CellCsv(s, s.cells[c], results[c]));
      ++cells_written;
    }
  };
  int threads =
      o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<long>(threads, std::max<long>(1, tasks)));
  Progress progress("sweep", tasks);
  eval::ParallelOptions parallel;
  parallel.threads = threads;
  if (!o.quiet) parallel.progress = [&progress](long done) { progress.Update(done); };
  parallel.stop = [] { return g_signal != 0; };
  try {
    eval::ParallelFor(tasks, parallel, task);
  } catch (...) {
    if (!o.quiet) progress.Finish();
    throw;  // finished cells stay on disk; rerunning resumes
  }
  if (!o.quiet) progress.Finish();
  if (g_signal) throw SweepInterrupted(g_signal, cells_written);
  summary.cells_run = static_cast<int>(todo.size());
  summary.trials_run = tasks;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const nlohmann::json extra = {
      {"status", "complete"},
      {"started_utc", started},
      {"wall_seconds_last_run", summary.wall_seconds},
      {"threads", threads},
      {"shard", std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count)},
      {"source", s.source}};
  summary.cells_present = WriteAggregates(s, out, extra.dump());
  return summary;
}

void MergeSweeps(const std::vector<std::string>& dirs, const std::string& out_text) {
  if (dirs.empty()) throw io::InputError("merge: give the shard folders");
  const fs::path out = out_text;
  std::string text;
  for (const std::string& d : dirs) {
    const fs::path sweep = fs::path(d) / "sweep.yaml";
    if (!fs::exists(sweep)) throw io::InputError(d + ": not a sweep folder (no sweep.yaml)");
    const std::string t = ReadText(sweep);
    if (text.empty())
      text = t;
    else if (t != text)
      throw io::InputError(d + ": holds a different sweep than " + dirs.front());
  }
  // The sweep's relative base path is relative to its original folder: resolve it through the manifest's
  // source.
  const auto manifest =
      nlohmann::json::parse(ReadText(fs::path(dirs.front()) / "manifest.json"), nullptr, false);
  const std::string source = !manifest.is_discarded() && manifest.contains("source")
                                 ? manifest["source"].get<std::string>()
                                 : (fs::path(dirs.front()) / "sweep.yaml").string();
  const Sweep s = ParseSweep(text, source, fs::path(source).parent_path().string());
  std::map<int, fs::path> found;
  for (const std::string& d : dirs) {
    for (const SweepCell& cell : s.cells) {
      const fs::path p = CellPath(d, cell.index);
      if (!fs::exists(p)) continue;
      if (found.count(cell.index))
        throw io::InputError("merge: cell " + std::to_string(cell.index) + " is in both " +
                             found[cell.index].string() + " and " + p.string());
      found[cell.index] = p;
    }
  }
  std::string missing;
  for (const SweepCell& cell : s.cells)
    if (!found.count(cell.index)) missing += (missing.empty() ? "" : ", ") + std::to_string(cell.index);
  if (!missing.empty()) throw io::InputError("merge: cells missing from every folder: " + missing);
  PrepareOutput(s, out);
  for (const auto& [index, p] : found) io::WriteFileAtomic(CellPath(out, index), ReadText(p));
  const nlohmann::json extra = {{"status", "merged"}, {"merged_from", dirs}, {"source", source}};
  WriteAggregates(s, out, extra.dump());
}

}  // namespace noisevo::cli
