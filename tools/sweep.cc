#include "tools/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "estimators/geometry/random.h"
#include "sim/eval/pair_metrics.h"
#include "tools/io/atomic_file.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"
#include "tools/progress.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kVersion = "noisevo " NOISEVO_VERSION;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw io::InputError(p.string() + ": cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Line(const YAML::Node& n) { return n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

[[noreturn]] void Fail(const std::string& source, const YAML::Node& at, const std::string& what) {
  throw io::InputError(io::Where(source, Line(at), what));
}

void CheckKeys(const std::string& source, const YAML::Node& map, const std::string& where,
               std::initializer_list<std::string_view> allowed) {
  if (!map.IsMap()) Fail(source, map, where + ": expects a map");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      Fail(source, kv.first,
           "key '" + (where.empty() ? key : where + "." + key) + "': unknown key (allowed: " + list + ")");
    }
  }
}

// Sets a dotted key in a YAML map, creating the maps on the way.
void SetByPath(YAML::Node root, const std::string& dotted, const YAML::Node& value) {
  std::vector<std::string> parts;
  std::stringstream ss(dotted);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  YAML::Node node = root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!node[parts[i]] || !node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
    node.reset(node[parts[i]]);  // rebind the handle (operator= would assign into the node it refers to)
  }
  node[parts.back()] = YAML::Clone(value);
}

std::string Label(const YAML::Node& v) {
  YAML::Emitter e;
  e << YAML::Flow << v;
  std::string s = e.c_str();
  std::replace(s.begin(), s.end(), ',', ';');  // labels are CSV fields
  return s;
}

// The estimator keys of a configuration, into the CLI flags (and through them the same checks as the command
// line).
void ApplyConfigKey(const std::string& source, const YAML::Node& value, const std::string& key,
                    EstimatorFlags* f) {
  try {
    if (key == "init")
      f->init = value.as<std::string>();
    else if (key == "refine")
      f->refine = value.as<std::string>();
    else if (key == "solver")
      f->solver = value.as<std::string>();
    else if (key == "weights")
      f->weights = value.as<std::string>();
    else if (key == "threshold")
      f->threshold_px = value.as<double>();
    else if (key == "iterations")
      f->iterations = value.as<int>();
    else if (key == "sigma")
      f->sigma_px = value.as<double>();
    else if (key == "min_depth")
      f->min_depth_m = value.as<double>();
    else if (key == "adaptive")
      f->adaptive = value.as<bool>();
    else if (key == "orsa")
      f->orsa = value.as<bool>();
    else if (key == "erode_b")
      f->erode_b_px = value.as<double>();
  } catch (const YAML::Exception&) {
    Fail(source, value, "configuration key '" + key + "': wrong type");
  }
}

std::string DefaultName(const EstimatorFlags& f) {
  std::string name = f.init;
  if (f.threshold_px) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "(T=%g)", *f.threshold_px);
    name += buf;
  }
  if (f.solver != "gao") name += "[" + f.solver + "]";
  name += "/" + f.refine;
  if (f.weights != "none") name += "+" + f.weights;
  return name;
}

void CheckConfig(const std::string& source, const YAML::Node& at, const SweepConfig& c) {
  try {
    ToInitOptions(c.flags);
    ToRefineOptions(c.flags);
  } catch (const io::InputError& e) {
    Fail(source, at, "configuration '" + c.name + "': " + e.what());
  }
}

const std::initializer_list<std::string_view> kConfigKeys = {
    "name",       "init",  "refine",    "solver",   "weights", "threshold",
    "iterations", "sigma", "min_depth", "adaptive", "orsa",    "erode_b"};

}  // namespace

std::uint64_t Sweep::Hash() const {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

Sweep ParseSweep(const std::string& text, const std::string& source, const std::string& base_dir) {
  Sweep s;
  s.source = source;
  s.text = text;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw io::InputError(io::Where(source, e.mark.line + 1, "not valid YAML: " + e.msg));
  }
  if (!root.IsMap()) throw io::InputError(source + ": a sweep file is a map of keys (docs/sweeps.md)");
  CheckKeys(source, root, "",
            {"name", "description", "base", "base_scenario", "overrides", "seed", "trials", "axes",
             "configurations"});
  try {
    if (root["name"]) s.name = root["name"].as<std::string>();
    if (root["description"]) s.description = root["description"].as<std::string>();
    if (root["seed"]) s.seed = root["seed"].as<std::uint64_t>();
    if (root["trials"]) s.trials = root["trials"].as<int>();
  } catch (const YAML::Exception& e) {
    Fail(source, root, std::string("wrong type: ") + e.what());
  }
  if (s.trials < 1 || s.trials > 1000000)
    Fail(source, root["trials"], "key 'trials': must be in [1, 1000000]");
  // The base scenario: a file, inline, or the embedded default.
  YAML::Node base;
  std::string base_source = "(embedded kitti_like.yaml)";
  fs::path scenario_dir = base_dir;
  if (root["base"] && root["base_scenario"])
    Fail(source, root["base"], "give either 'base' or 'base_scenario'");
  if (root["base"]) {
    fs::path p = root["base"].as<std::string>();
    if (p.is_relative()) p = fs::path(base_dir) / p;
    base_source = p.string();
    scenario_dir = p.parent_path();
    try {
      base = YAML::Load(ReadText(p));
    } catch (const YAML::ParserException& e) {
      throw io::InputError(io::Where(p.string(), e.mark.line + 1, "not valid YAML: " + e.msg));
    }
  } else if (root["base_scenario"]) {
    base = YAML::Clone(root["base_scenario"]);
    base_source = source;
  } else {
    base = YAML::Load(io::EmbeddedDefaultScenarioYaml());
  }
  // overrides: a map of dotted scenario keys to values, applied to every cell (checked with the cell's
  // scenario).
  if (root["overrides"] && !root["overrides"].IsMap())
    Fail(source, root["overrides"], "key 'overrides': expects a map");
  // Axes.
  if (root["axes"]) {
    if (!root["axes"].IsSequence()) Fail(source, root["axes"], "key 'axes': expects a list of {key, values}");
    for (const auto& a : root["axes"]) {
      CheckKeys(source, a, "axes[]", {"key", "values"});
      SweepAxis axis;
      if (!a["key"] || !a["values"] || !a["values"].IsSequence() || a["values"].size() == 0)
        Fail(source, a, "an axis needs 'key' and a non-empty list 'values'");
      axis.key = a["key"].as<std::string>();
      for (const auto& v : a["values"]) {
        axis.values.push_back(YAML::Clone(v));
        axis.labels.push_back(Label(v));
      }
      s.axes.push_back(axis);
    }
  }
  // Cells: the cartesian product, the first axis outermost.
  int total = 1;
  for (const auto& a : s.axes) total *= static_cast<int>(a.values.size());
  if (total > 100000) Fail(source, root["axes"], "more than 100000 cells");
  for (int c = 0; c < total; ++c) {
    SweepCell cell;
    cell.index = c;
    YAML::Node scenario = YAML::Clone(base);
    int rest = c;
    std::vector<int> pick(s.axes.size());
    for (int a = static_cast<int>(s.axes.size()) - 1; a >= 0; --a) {
      pick[a] = rest % static_cast<int>(s.axes[a].values.size());
      rest /= static_cast<int>(s.axes[a].values.size());
    }
    if (root["overrides"])
      for (const auto& kv : root["overrides"]) SetByPath(scenario, kv.first.as<std::string>(), kv.second);
    for (size_t a = 0; a < s.axes.size(); ++a) {
      SetByPath(scenario, s.axes[a].key, s.axes[a].values[pick[a]]);
      cell.labels.push_back(s.axes[a].labels[pick[a]]);
    }
    try {
      cell.scenario = io::ParseScenarioNode(scenario, base_source, scenario_dir);
      if (!root["seed"]) s.seed = cell.scenario.seed;
      cell.scenario.seed = s.seed;
      sim::SequenceSimulator check(cell.scenario);  // trajectory and ranges
      if (check.num_frames() < 2) throw io::InputError("fewer than 2 frames");
    } catch (const std::exception& e) {
      std::string where;
      for (size_t a = 0; a < s.axes.size(); ++a)
        where += (a ? ", " : "") + s.axes[a].key + " = " + cell.labels[a];
      Fail(source, root["axes"] ? root["axes"] : root,
           "cell " + std::to_string(c) + (where.empty() ? "" : " (" + where + ")") + ": " + e.what());
    }
    s.cells.push_back(std::move(cell));
  }
  // Configurations: a grid and/or a list.
  const YAML::Node configs = root["configurations"];
  if (!configs) Fail(source, root, "key 'configurations': required (a grid and/or a list)");
  CheckKeys(source, configs, "configurations", {"grid", "list"});
  if (configs["grid"]) {
    const YAML::Node grid = configs["grid"];
    CheckKeys(source, grid, "configurations.grid", kConfigKeys);
    std::vector<std::pair<std::string, std::vector<YAML::Node>>> dims;
    for (const auto& kv : grid) {
      std::vector<YAML::Node> values;
      if (kv.second.IsSequence()) {
        for (const auto& v : kv.second) values.push_back(v);
      } else {
        values.push_back(kv.second);
      }
      if (values.empty()) Fail(source, kv.second, "an empty list in configurations.grid");
      dims.emplace_back(kv.first.as<std::string>(), values);
    }
    int n = 1;
    for (const auto& d : dims) n *= static_cast<int>(d.second.size());
    for (int c = 0; c < n; ++c) {
      SweepConfig config;
      int rest = c;
      for (int d = static_cast<int>(dims.size()) - 1; d >= 0; --d) {
        const int k = rest % static_cast<int>(dims[d].second.size());
        rest /= static_cast<int>(dims[d].second.size());
        ApplyConfigKey(source, dims[d].second[k], dims[d].first, &config.flags);
      }
      config.name = DefaultName(config.flags);
      CheckConfig(source, grid, config);
      s.configs.push_back(config);
    }
  }
  if (configs["list"]) {
    if (!configs["list"].IsSequence()) Fail(source, configs["list"], "configurations.list: expects a list");
    for (const auto& item : configs["list"]) {
      CheckKeys(source, item, "configurations.list[]", kConfigKeys);
      SweepConfig config;
      for (const auto& kv : item)
        if (kv.first.as<std::string>() != "name")
          ApplyConfigKey(source, kv.second, kv.first.as<std::string>(), &config.flags);
      config.name = item["name"] ? item["name"].as<std::string>() : DefaultName(config.flags);
      CheckConfig(source, item, config);
      s.configs.push_back(config);
    }
  }
  if (s.configs.empty()) Fail(source, configs, "no configuration to run");
  std::map<std::string, int> seen;
  for (const auto& c : s.configs)
    if (++seen[c.name] > 1) Fail(source, configs, "two configurations are named '" + c.name + "'");
  return s;
}

Sweep LoadSweep(const std::string& path) {
  return ParseSweep(ReadText(path), path, fs::path(path).parent_path().string());
}

namespace {

// One row of results.csv.
struct TrialRow {
  int config = 0, trial = 0, frame = 0;
  eval::PairMetrics m;
  double crlb_rot = 0, crlb_trans = 0;
};

std::string Header(const Sweep& s) {
  std::string h = "cell";
  for (const auto& a : s.axes) h += "," + a.key;
  h += ",config,trial,frame,success,rot_err_deg,trans_err_m,trans_err_percent,e_wx,e_wy,e_wz,e_tx,e_ty,e_tz,"
       "inliers_found,precision,recall,f1,threshold_px,crlb_rot_trace,crlb_trans_trace,init_ms,refine_ms\n";
  return h;
}

std::string CellCsv(const Sweep& s, const SweepCell& cell, const std::vector<TrialRow>& rows) {
  std::string out = Header(s);
  char buf[1024];
  for (const TrialRow& r : rows) {
    std::string prefix = std::to_string(cell.index);
    for (const auto& l : cell.labels) prefix += "," + l;
    const auto& m = r.m;
    std::snprintf(buf, sizeof buf,
                  ",%s,%d,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%."
                  "9g,%.4f,%.4f\n",
                  s.configs[r.config].name.c_str(), r.trial, r.frame, m.success ? 1 : 0, m.rot_err_deg,
                  m.trans_err_m, m.trans_err_percent, m.signed_error(0), m.signed_error(1), m.signed_error(2),
                  m.signed_error(3), m.signed_error(4), m.signed_error(5), m.inliers_found, m.precision,
                  m.recall, m.f1, std::isfinite(m.threshold_px) ? m.threshold_px : 0.0, r.crlb_rot,
                  r.crlb_trans, m.init_ms, m.refine_ms);
    out += prefix + buf;
  }
  return out;
}

fs::path CellPath(const fs::path& out, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "cell_%04d.csv", index);
  return out / "cells" / name;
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

// Two-sided 95% Student-t quantile (Cornish-Fisher expansion around z = 1.96; 1e-3 accurate from 3 dof).
double T975(int dof) {
  if (dof <= 0) return NAN;
  const double z = 1.959963985, d = dof;
  return z + (z * z * z + z) / (4 * d) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * d * d);
}

struct Stats {
  double mean = 0, median = 0, rmse = 0, sd = 0, ci = 0;
};
Stats Describe(std::vector<double> v) {
  Stats s;
  const int n = static_cast<int>(v.size());
  if (n == 0) return s;
  for (double x : v) s.mean += x / n, s.rmse += x * x / n;
  s.rmse = std::sqrt(s.rmse);
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = n > 1 ? std::sqrt(s.sd / (n - 1)) : 0.0;
  s.ci = n > 1 ? T975(n - 1) * s.sd / std::sqrt(n) : 0.0;
  std::sort(v.begin(), v.end());
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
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
      const std::string config = row[1 + s.axes.size()];
      auto& g = groups[{cell.index, config}];
      for (size_t c = 2 + s.axes.size(); c < row.size(); ++c)
        g[header[c]].push_back(std::atof(row[c].c_str()));
    }
    labels[cell.index] = cell.labels;
  }
  io::WriteFileAtomic(out / "results.csv", results);
  std::string summary = "cell";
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
      "precision_mean,recall_mean,threshold_mean,threshold_std,init_ms_mean,refine_ms_mean\n";
  char buf[64];
  auto num = [&](double x) {
    std::snprintf(buf, sizeof buf, ",%.9g", x);
    return std::string(buf);
  };
  for (const SweepCell& cell : s.cells) {
    for (const SweepConfig& config : s.configs) {
      auto it = groups.find({cell.index, config.name});
      if (it == groups.end()) continue;
      auto& g = it->second;
      const int n = static_cast<int>(g["trial"].size());
      std::string line = std::to_string(cell.index);
      for (const auto& l : cell.labels) line += "," + l;
      line += "," + config.name + "," + std::to_string(n);
      line += num(Describe(g["success"]).mean);
      for (const char* m : {"rot_err_deg", "trans_err_m", "trans_err_percent"}) {
        const Stats st = Describe(g[m]);
        line += num(st.mean) + num(st.median) + num(st.rmse) + num(st.sd) + num(st.mean - st.ci) +
                num(st.mean + st.ci);
      }
      for (const char* c : {"e_wx", "e_wy", "e_wz", "e_tx", "e_ty", "e_tz"}) {
        const Stats st = Describe(g[c]);
        line += num(st.mean) + num(st.ci);
      }
      double cov_rot = 0, cov_trans = 0;
      for (const char* c : {"e_wx", "e_wy", "e_wz"}) cov_rot += std::pow(Describe(g[c]).sd, 2);
      for (const char* c : {"e_tx", "e_ty", "e_tz"}) cov_trans += std::pow(Describe(g[c]).sd, 2);
      const double crlb_rot = Describe(g["crlb_rot_trace"]).mean,
                   crlb_trans = Describe(g["crlb_trans_trace"]).mean;
      line += num(cov_rot) + num(cov_trans) + num(crlb_rot) + num(crlb_trans);
      line += num(cov_rot > 0 ? crlb_rot / cov_rot : NAN) + num(cov_trans > 0 ? crlb_trans / cov_trans : NAN);
      line +=
          num(Describe(g["f1"]).mean) + num(Describe(g["precision"]).mean) + num(Describe(g["recall"]).mean);
      const Stats th = Describe(g["threshold_px"]);
      line +=
          num(th.mean) + num(th.sd) + num(Describe(g["init_ms"]).mean) + num(Describe(g["refine_ms"]).mean);
      summary += line + "\n";
    }
  }
  io::WriteFileAtomic(out / "summary.csv", summary);
  nlohmann::json manifest = nlohmann::json::parse(extra_manifest);
  manifest["version"] = kVersion;
  manifest["name"] = s.name;
  manifest["sweep_hash"] = std::to_string(s.Hash());
  manifest["seed"] = s.seed;
  manifest["trials_per_cell"] = s.trials;
  manifest["cells_total"] = s.cells.size();
  manifest["cells_present"] = present;
  manifest["configurations"] = nlohmann::json::array();
  for (const auto& c : s.configs) manifest["configurations"].push_back(c.name);
  manifest["machine"] = nlohmann::json::parse(MachineJson());
  manifest["scenarios_resolved"] = nlohmann::json::array();
  for (const auto& cell : s.cells)
    manifest["scenarios_resolved"].push_back(io::ScenarioToYaml(cell.scenario));
  io::WriteFileAtomic(out / "manifest.json", manifest.dump(1) + "\n");
  return present;
}

// A sweep folder of ours, for this sweep: resume; of another sweep: refuse; someone else's: refuse.
void PrepareOutput(const Sweep& s, const fs::path& out) {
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

}  // namespace

SweepRunSummary RunSweep(const Sweep& s, const SweepRunOptions& o) {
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
    VoConfig v;
    v.init = ToInitOptions(c.flags);
    v.refine = ToRefineOptions(c.flags);
    v.seed = s.seed;
    configs.push_back(v);
  }
  std::vector<std::unique_ptr<sim::SequenceSimulator>> simulators(s.cells.size());
  for (int c : todo) simulators[c] = std::make_unique<sim::SequenceSimulator>(s.cells[c].scenario);
  const int nconf = static_cast<int>(configs.size());
  std::vector<std::vector<TrialRow>> results(s.cells.size());
  std::vector<std::unique_ptr<std::atomic<int>>> remaining(s.cells.size());
  for (int c : todo) {
    results[c].resize(static_cast<size_t>(s.trials) * nconf);
    remaining[c] = std::make_unique<std::atomic<int>>(s.trials);
  }
  const long tasks = static_cast<long>(todo.size()) * s.trials;
  std::atomic<long> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&]() {
    while (!stop) {
      const long task = next.fetch_add(1);
      if (task >= tasks) return;
      const int c = todo[task / s.trials];
      const int trial = static_cast<int>(task % s.trials);
      try {
        const sim::SequenceSimulator& simulator = *simulators[c];
        const int k = 1 + trial % (simulator.num_frames() - 1);
        const sim::SimulatedPair pair = simulator.SimulatePair(k, static_cast<std::uint64_t>(trial));
        const Matrix6d crlb = eval::PairCramerRaoBound(s.cells[c].scenario, pair);
        for (int j = 0; j < nconf; ++j) {
          const PairEstimate estimate = EstimatePair(pair.matches, s.cells[c].scenario.rig, configs[j], k,
                                                     static_cast<std::uint64_t>(trial));
          TrialRow& row = results[c][static_cast<size_t>(j) * s.trials + trial];
          row.config = j;
          row.trial = trial;
          row.frame = k;
          row.m = eval::EvaluatePair(pair, estimate);
          row.crlb_rot = crlb.topLeftCorner<3, 3>().trace();
          row.crlb_trans = crlb.bottomRightCorner<3, 3>().trace();
        }
        if (remaining[c]->fetch_sub(1) == 1)
          io::WriteFileAtomic(CellPath(out, c), CellCsv(s, s.cells[c], results[c]));
        ++done;
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  int threads =
      o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<long>(threads, std::max<long>(1, tasks)));
  Progress progress("sweep", tasks);
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  while (done < tasks && !stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!o.quiet) progress.Update(done);
  }
  for (auto& t : pool) t.join();
  if (!o.quiet) progress.Finish();
  if (error) std::rethrow_exception(error);  // finished cells stay on disk; rerunning resumes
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

void PrintSummaryTable(const std::string& out, int max_rows) {
  std::vector<std::string> header;
  const auto rows = ReadCsv(fs::path(out) / "summary.csv", &header);
  auto col = [&](const char* name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int config = col("config");
  std::printf("%-*s %-28s %6s %16s %16s %8s %6s %9s\n", 18, "cell", "configuration", "trials",
              "rot err (deg)", "trans err (mm)", "eff(t)", "F1", "ms/pair");
  int printed = 0;
  for (const auto& r : rows) {
    if (printed++ >= max_rows) break;
    std::string cell;
    for (int c = 1; c < config; ++c)
      cell += (c > 1 ? " " : "") + header[c].substr(header[c].rfind('.') + 1) + "=" + r[c];
    if (cell.empty()) cell = r[0];
    const double rm = std::atof(r[col("rot_err_deg_mean")].c_str());
    const double rc = std::atof(r[col("rot_err_deg_ci95_hi")].c_str()) - rm;
    const double tm = 1e3 * std::atof(r[col("trans_err_m_mean")].c_str());
    const double tc = 1e3 * std::atof(r[col("trans_err_m_ci95_hi")].c_str()) - tm;
    const double ms = std::atof(r[col("init_ms_mean")].c_str()) + std::atof(r[col("refine_ms_mean")].c_str());
    std::printf("%-18.18s %-28.28s %6s %8.4f+-%-6.4f %8.2f+-%-6.2f %8.3f %6.3f %9.2f\n", cell.c_str(),
                r[config].c_str(), r[config + 1].c_str(), rm, rc, tm, tc,
                std::atof(r[col("efficiency_trans")].c_str()), std::atof(r[col("f1_mean")].c_str()), ms);
  }
  if (printed < static_cast<int>(rows.size())) std::printf("... %zu rows in all\n", rows.size());
}

}  // namespace noisevo::cli
