// The sweep's output tables: the cell files, results.csv, summary.csv (statistics with Student-t CIs),
// manifest.json, and the console summary.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "sim/eval/statistics.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"
#include "tools/sweep.h"
#include "tools/sweep_internal.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace detail {
namespace {

// The option columns: every option of the table with the configuration's value as set (`stored`: auto is auto,
// as `options --json` prints the default, so that tools/option_rows.py selects by the defaults; the
// configuration name says what auto ran), so that a table is grouped by columns (pandas:
// df[df["option.init"] == "msac"]), not by parsing configuration names.
std::string OptionHeader() {
  std::string h;
  for (const OptionDescriptor& d : EstimatorOptionTable()) h += ",option." + d.name;
  return h;
}

std::string OptionFields(const EstimatorOptions& o) {
  std::string f;
  for (const OptionDescriptor& d : EstimatorOptionTable()) f += "," + FormatOptionValue(d.stored(o));
  return f;
}

// The columns of a `unit: sequence` row, after cell, axes, config and trial (the timing last, as for pairs).
constexpr const char* kSequenceMetrics[] = {"kitti_t_err_percent", "kitti_r_err_deg_per_m",
                                            "trans_err_mm_mean", "rot_err_deg_mean", "ate_rmse_m"};

std::string SequenceHeader(const Sweep& s) {
  std::string h = "cell";
  for (const auto& a : s.axes) h += "," + a.key;
  h += ",config,trial,pairs,failed_pairs,kitti_segments";
  for (const char* m : kSequenceMetrics) h += std::string(",") + m;
  return h + OptionHeader() + ",ms_per_pair\n";
}

std::string Header(const Sweep& s) {
  if (s.unit == SweepUnit::kSequence) return SequenceHeader(s);
  std::string h = "cell";
  for (const auto& a : s.axes) h += "," + a.key;
  h += ",config,trial,frame,success,rot_err_deg,trans_err_m,trans_err_percent,e_wx,e_wy,e_wz,e_tx,e_ty,e_tz,"
       "inliers_found,precision,recall,f1,threshold_px,crlb_rot_trace,crlb_trans_trace,iterations" +
       OptionHeader() +
       ",init_ms,refine_ms\n";  // the timings last: the only columns that differ between runs
  return h;
}

std::string MachineJson() {
  char host[256] = "";
  ::gethostname(host, sizeof host - 1);
  std::string cpu;
  std::ifstream info("/proc/cpuinfo");
  std::string line;
  while (std::getline(info, line))
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  nlohmann::json j = {{"hostname", host}, {"cpus", std::thread::hardware_concurrency()}, {"cpu", cpu}};
  return j.dump();
}

// CSV rows of a results/cell file, split into fields (no field holds a comma: labels use ';').
std::vector<std::vector<std::string>> ReadCsv(const fs::path& p, std::vector<std::string>* header) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (first) {
      if (header) *header = f;
      first = false;
    } else if (!f.empty()) {
      rows.push_back(f);
    }
  }
  return rows;
}

}  // namespace

std::string CellCsv(const Sweep& s, const SweepCell& cell, const std::vector<TrialRow>& rows) {
  std::string out = Header(s);
  std::vector<std::string> option_fields;
  for (const SweepConfig& c : s.configs) option_fields.push_back(OptionFields(c.flags.options));
  char buf[1024];
  for (const TrialRow& r : rows) {
    std::string prefix = std::to_string(cell.index);
    for (const auto& l : cell.labels) prefix += "," + l;
    const auto& m = r.m;
    std::snprintf(buf, sizeof buf,
                  ",%s,%d,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%."
                  "9g,%d",
                  s.configs[r.config].name.c_str(), r.trial, r.frame, m.success ? 1 : 0, m.rot_err_deg,
                  m.trans_err_m, m.trans_err_percent, m.signed_error(0), m.signed_error(1), m.signed_error(2),
                  m.signed_error(3), m.signed_error(4), m.signed_error(5), m.inliers_found, m.precision,
                  m.recall, m.f1, std::isfinite(m.threshold_px) ? m.threshold_px : 0.0, r.crlb_rot,
                  r.crlb_trans, m.iterations);
    char timings[64];
    std::snprintf(timings, sizeof timings, ",%.4f,%.4f\n", m.init_ms, m.refine_ms);
    out += prefix + buf + option_fields[r.config] + timings;
  }
  return out;
}

std::string SequenceCellCsv(const Sweep& s, const SweepCell& cell, const std::vector<SequenceRow>& rows) {
  std::string out = SequenceHeader(s);
  char buf[512];
  for (const SequenceRow& r : rows) {
    std::string line = std::to_string(cell.index);
    for (const auto& l : cell.labels) line += "," + l;
    std::snprintf(buf, sizeof buf, ",%s,%d,%d,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g",
                  s.configs[r.config].name.c_str(), r.trial, r.pairs, r.failed_pairs, r.kitti_segments,
                  r.kitti_t_err_percent, r.kitti_r_err_deg_per_m, r.trans_err_mm_mean, r.rot_err_deg_mean,
                  r.ate_rmse_m);
    char timing[32];
    std::snprintf(timing, sizeof timing, ",%.4f\n", r.ms_per_pair);
    out += line + buf + OptionFields(s.configs[r.config].flags.options) + timing;
  }
  return out;
}

fs::path CellPath(const fs::path& out, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "cell_%04d.csv", index);
  return out / "cells" / name;
}

// results.csv, summary.csv and manifest.json from the cell files present in `out`.
int WriteAggregates(const Sweep& s, const fs::path& out, const std::string& extra_manifest) {
  std::string results = Header(s);
  std::vector<std::string> header;
  // key: (cell, config) -> columns -> values
  std::map<std::pair<int, std::string>, std::map<std::string, std::vector<double>>> groups;
  std::map<int, std::vector<std::string>> labels;
  int present = 0;
  for (const SweepCell& cell : s.cells) {
    const fs::path p = CellPath(out, cell.index);
    if (!fs::exists(p)) continue;
    ++present;
    const std::string text = ReadText(p);
    results += text.substr(text.find('\n') + 1);
    for (const auto& row : ReadCsv(p, &header)) {
      if (row.size() != header.size())
        throw io::InputError(p.string() + ": a row of " + std::to_string(row.size()) +
                             " fields under a header of " + std::to_string(header.size()) +
                             " (a damaged cell file: delete it and rerun to redo the cell)");
      const std::string config = row[1 + s.axes.size()];
      auto& g = groups[{cell.index, config}];
      for (size_t c = 2 + s.axes.size(); c < row.size(); ++c)
        g[header[c]].push_back(std::atof(row[c].c_str()));
    }
    labels[cell.index] = cell.labels;
  }
  io::WriteFileAtomic(out / "results.csv", results);
  char buf[64];
  auto num = [&](double x) {
    std::snprintf(buf, sizeof buf, ",%.9g", x);
    return std::string(buf);
  };
  std::string summary = "cell";
  if (s.unit == SweepUnit::kSequence) {
    // One row per (cell, configuration) over its sequences: each metric's mean, median, sd and Student-t CI.
    for (const auto& a : s.axes) summary += "," + a.key;
    summary += ",config,trials,failed_pairs_mean";
    for (const char* m : kSequenceMetrics)
      for (const char* st : {"mean", "median", "std", "ci95_lo", "ci95_hi"})
        summary += std::string(",") + m + "_" + st;
    summary += ",ms_per_pair_mean" + OptionHeader() + "\n";
    for (const SweepCell& cell : s.cells)
      for (const SweepConfig& config : s.configs) {
        auto it = groups.find({cell.index, config.name});
        if (it == groups.end()) continue;
        auto& g = it->second;
        std::string line = std::to_string(cell.index);
        for (const auto& l : cell.labels) line += "," + l;
        line += "," + config.name + "," + std::to_string(g["trial"].size()) +
                num(eval::Describe(g["failed_pairs"]).mean);
        for (const char* m : kSequenceMetrics) {
          const eval::SampleStats st = eval::Describe(g[m]);
          line += num(st.mean) + num(st.median) + num(st.sd) + num(st.mean - st.ci) + num(st.mean + st.ci);
        }
        summary += line + num(eval::Describe(g["ms_per_pair"]).mean) + OptionFields(config.flags.options) + "\n";
      }
    io::WriteFileAtomic(out / "summary.csv", summary);
  } else {
    for (const auto& a : s.axes) summary += "," + a.key;
    summary += ",config,trials,success_rate";
    for (const char* m : {"rot_err_deg", "trans_err_m", "trans_err_percent"})
      for (const char* st : {"mean", "median", "rmse", "std", "ci95_lo", "ci95_hi"})
        summary += std::string(",") + m + "_" + st;
    for (const char* c : {"e_wx", "e_wy", "e_wz", "e_tx", "e_ty", "e_tz"})
      summary += std::string(",bias_") + c + ",bias_" + c + "_ci95";
    summary +=
        ",cov_rot_trace,cov_trans_trace,crlb_rot_trace,crlb_trans_trace,efficiency_rot,efficiency_trans,f1_"
        "mean,"
        "precision_mean,recall_mean,threshold_mean,threshold_std,iterations_mean,init_ms_mean,refine_ms_mean,"
        "crlb_bound" +
        OptionHeader() + "\n";
    for (const SweepCell& cell : s.cells) {
      for (const SweepConfig& config : s.configs) {
        auto it = groups.find({cell.index, config.name});
        if (it == groups.end()) continue;
        auto& g = it->second;
        const int n = static_cast<int>(g["trial"].size());
        std::string line = std::to_string(cell.index);
        for (const auto& l : cell.labels) line += "," + l;
        line += "," + config.name + "," + std::to_string(n);
        line += num(eval::Describe(g["success"]).mean);
        for (const char* m : {"rot_err_deg", "trans_err_m", "trans_err_percent"}) {
          const eval::SampleStats st = eval::Describe(g[m]);
          line += num(st.mean) + num(st.median) + num(st.rmse) + num(st.sd) + num(st.mean - st.ci) +
                  num(st.mean + st.ci);
        }
        for (const char* c : {"e_wx", "e_wy", "e_wz", "e_tx", "e_ty", "e_tz"}) {
          const eval::SampleStats st = eval::Describe(g[c]);
          line += num(st.mean) + num(st.ci);
        }
        double cov_rot = 0, cov_trans = 0;
        for (const char* c : {"e_wx", "e_wy", "e_wz"}) cov_rot += std::pow(eval::Describe(g[c]).sd, 2);
        for (const char* c : {"e_tx", "e_ty", "e_tz"}) cov_trans += std::pow(eval::Describe(g[c]).sd, 2);
        const double crlb_rot = eval::Describe(g["crlb_rot_trace"]).mean,
                     crlb_trans = eval::Describe(g["crlb_trans_trace"]).mean;
        line += num(cov_rot) + num(cov_trans) + num(crlb_rot) + num(crlb_trans);
        line +=
            num(cov_rot > 0 ? crlb_rot / cov_rot : NAN) + num(cov_trans > 0 ? crlb_trans / cov_trans : NAN);
        line += num(eval::Describe(g["f1"]).mean) + num(eval::Describe(g["precision"]).mean) +
                num(eval::Describe(g["recall"]).mean);
        const eval::SampleStats th = eval::Describe(g["threshold_px"]);
        line += num(th.mean) + num(th.sd) + num(eval::Describe(g["iterations"]).mean) +
                num(eval::Describe(g["init_ms"]).mean) + num(eval::Describe(g["refine_ms"]).mean);
        line +=
            "," + eval::CramerRaoBoundName(cell.scenario);  // the Fisher information the bound was built from
        summary += line + OptionFields(config.flags.options) + "\n";
      }
    }
    io::WriteFileAtomic(out / "summary.csv", summary);
  }
  nlohmann::json manifest = nlohmann::json::parse(extra_manifest);
  manifest["version"] = kVersion;
  manifest["name"] = s.name;
  manifest["sweep_hash"] = std::to_string(s.Hash());
  manifest["seed"] = s.seed;
  manifest["trials_per_cell"] = s.trials;
  manifest["unit"] = s.unit == SweepUnit::kSequence ? "sequence" : "pair";
  manifest["cells_total"] = s.cells.size();
  manifest["cells_present"] = present;
  manifest["configurations"] = nlohmann::json::array();
  manifest["configuration_options"] = nlohmann::json::object();
  for (const auto& c : s.configs) {
    manifest["configurations"].push_back(c.name);
    manifest["configuration_options"][c.name] = OptionsJson(c.flags.options);
    // A named protocol, and what it set: its settings less the options the configuration gave itself.
    if (!c.flags.protocol.empty()) {
      nlohmann::json set = nlohmann::json::object();
      for (const auto& [option, text] : ProtocolSettings(*FindProtocol(c.flags.protocol), c.flags.given))
        set[option] = text;
      manifest["configuration_protocols"][c.name] = {{"protocol", c.flags.protocol}, {"set", set}};
    }
  }
  manifest["machine"] = nlohmann::json::parse(MachineJson());
  manifest["scenarios_resolved"] = nlohmann::json::array();
  for (const auto& cell : s.cells)
    manifest["scenarios_resolved"].push_back(io::ScenarioToYaml(cell.scenario));
  io::WriteFileAtomic(out / "manifest.json", manifest.dump(1) + "\n");
  return present;
}

}  // namespace detail

void PrintSummaryTable(const std::string& out, int max_rows) {
  std::vector<std::string> header;
  const auto rows = detail::ReadCsv(fs::path(out) / "summary.csv", &header);
  auto col = [&](const char* name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int config = col("config");
  const bool sequences = col("kitti_t_err_percent_mean") < static_cast<int>(header.size());
  // The cell and configuration columns are as wide as their longest entry: a value is never cut (a cut
  // "points_per_pair=1000" would read as another value).
  auto cell_name = [&](const std::vector<std::string>& r) {
    std::string cell;
    for (int c = 1; c < config; ++c)
      cell += (c > 1 ? " " : "") + header[c].substr(header[c].rfind('.') + 1) + "=" + r[c];
    return cell.empty() ? r[0] : cell;
  };
  int cell_width = 4, config_width = 13;
  for (int i = 0; i < static_cast<int>(rows.size()) && i < max_rows; ++i) {
    cell_width = std::max(cell_width, static_cast<int>(cell_name(rows[i]).size()));
    config_width = std::max(config_width, static_cast<int>(rows[i][config].size()));
  }
  if (sequences) {  // unit: sequence
    std::printf("%-*s %-*s %6s %18s %20s %16s %10s %9s\n", cell_width, "cell", config_width, "configuration",
                "trials", "KITTI t_err (%)", "r_err (deg/m)", "pair err (mm)", "ATE (m)", "ms/pair");
    int printed = 0;
    for (const auto& r : rows) {
      if (printed++ >= max_rows) break;
      const auto mean_ci = [&](const std::string& m, double scale, int digits) {
        const double v = scale * std::atof(r[col((m + "_mean").c_str())].c_str());
        const double c = scale * std::atof(r[col((m + "_ci95_hi").c_str())].c_str()) - v;
        char b[64];
        std::snprintf(b, sizeof b, "%.*f+-%.*f", digits, v, digits, c);
        return std::string(b);
      };
      std::printf(
          "%-*s %-*s %6s %18s %20s %16s %10.4f %9.2f\n", cell_width, cell_name(r).c_str(), config_width,
          r[config].c_str(), r[config + 1].c_str(), mean_ci("kitti_t_err_percent", 1, 4).c_str(),
          mean_ci("kitti_r_err_deg_per_m", 1, 6).c_str(), mean_ci("trans_err_mm_mean", 1, 3).c_str(),
          std::atof(r[col("ate_rmse_m_mean")].c_str()), std::atof(r[col("ms_per_pair_mean")].c_str()));
    }
    if (printed < static_cast<int>(rows.size())) std::printf("... %zu rows in all\n", rows.size());
    return;
  }
  std::printf("%-*s %-*s %6s %16s %16s %8s %6s %9s\n", cell_width, "cell", config_width, "configuration",
              "trials", "rot err (deg)", "trans err (mm)", "eff(t)", "F1", "ms/pair");
  int printed = 0;
  for (const auto& r : rows) {
    if (printed++ >= max_rows) break;
    const std::string cell = cell_name(r);
    const double rm = std::atof(r[col("rot_err_deg_mean")].c_str());
    const double rc = std::atof(r[col("rot_err_deg_ci95_hi")].c_str()) - rm;
    const double tm = 1e3 * std::atof(r[col("trans_err_m_mean")].c_str());
    const double tc = 1e3 * std::atof(r[col("trans_err_m_ci95_hi")].c_str()) - tm;
    const double ms = std::atof(r[col("init_ms_mean")].c_str()) + std::atof(r[col("refine_ms_mean")].c_str());
    std::printf("%-*s %-*s %6s %8.4f+-%-6.4f %8.2f+-%-6.2f %8.3f %6.3f %9.2f\n", cell_width, cell.c_str(),
                config_width, r[config].c_str(), r[config + 1].c_str(), rm, rc, tm, tc,
                std::atof(r[col("efficiency_trans")].c_str()), std::atof(r[col("f1_mean")].c_str()), ms);
  }
  if (printed < static_cast<int>(rows.size())) std::printf("... %zu rows in all\n", rows.size());
}

}  // namespace noisevo::cli
