// The sweep file (docs/sweeps.md): parsed and checked whole, every cell's scenario built, before anything
// runs.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>

#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"
#include "tools/sweep.h"
#include "tools/sweep_internal.h"

namespace noisevo::cli {
namespace fs = std::filesystem;
using detail::ReadText;

namespace detail {

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw io::InputError(p.string() + ": cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace detail

namespace {

int Line(const YAML::Node& n) { return n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

[[noreturn]] void Fail(const std::string& source, const YAML::Node& at, const std::string& what) {
  throw io::InputError(io::Where(source, Line(at), what));
}

void CheckKeys(const std::string& source, const YAML::Node& map, const std::string& where,
               const std::vector<std::string>& allowed) {
  if (!map.IsMap()) Fail(source, map, where + ": expects a map");
  std::vector<std::string> seen;
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    // yaml-cpp keeps repeated keys; a grid with a key given twice would silently multiply its configurations.
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      Fail(source, kv.first, "key '" + (where.empty() ? key : where + "." + key) + "': given twice");
    seen.push_back(key);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      Fail(source, kv.first,
           "key '" + (where.empty() ? key : where + "." + key) + "': unknown key (allowed: " + list + ")");
    }
  }
}

// Sets a dotted key in a YAML map, creating the maps on the way.
// A dotted scenario key: non-empty parts separated by single dots ("noise.sigma_px"). Found by fuzzing: an
// empty key (e.g. `key: !tag`, a YAML tag with no value) reached SetByPath and took back() of no parts.
bool IsKeyPath(const std::string& dotted) {
  if (dotted.empty() || dotted.front() == '.' || dotted.back() == '.') return false;
  return dotted.find("..") == std::string::npos;
}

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

// Flow style all the way down: a node read in block style keeps it through YAML::Flow (found by a sweep whose
// axis values were written as block maps: its labels held newlines, which broke the CSV rows).
void SetFlowStyle(YAML::Node node) {
  if (node.IsMap() || node.IsSequence()) node.SetStyle(YAML::EmitterStyle::Flow);
  if (node.IsMap())
    for (auto kv : node) SetFlowStyle(kv.second);
  else if (node.IsSequence())
    for (auto item : node) SetFlowStyle(item);
}

std::string Label(const YAML::Node& v) {
  YAML::Node flow = YAML::Clone(v);
  SetFlowStyle(flow);
  YAML::Emitter e;
  e << YAML::Flow << flow;
  std::string s = e.c_str();
  std::replace(s.begin(), s.end(), ',', ';');  // labels are CSV fields: no comma, no line break
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

// A configuration key: an option of the library's table (estimators/options/estimator_options.h), set from
// the YAML scalar's text through the table (the same parsing and messages as the command line and Python).
void ApplyConfigKey(const std::string& source, const YAML::Node& value, const std::string& key,
                    EstimatorFlags* f) {
  // null is how noisevo writes an infinite number (JSON has no inf: `noisevo options --json`, the options echo),
  // so a number option reads it back as inf, and its range decides (acransac_max_threshold: no limit).
  const OptionDescriptor* row = FindOption(key);
  const bool null_number = value.IsNull() && row && row->type == OptionType::kNumber;
  if (!value.IsScalar() && !null_number)
    Fail(source, value,
         "configuration key '" + key + "': expects a single value, got '" + Label(value) + "'");
  std::string text = null_number ? "inf" : value.Scalar();
  // YAML's own spellings of a bool (yes, on, True, ...) and of a number (.inf, ...) are those values here
  // too; a scalar YAML does not read as one is left to the table, which names what it expected.
  if (row && row->type == OptionType::kBool) {
    bool b = false;
    if (YAML::convert<bool>::decode(value, b)) text = FormatOptionValue(b);
  } else if (row && row->type == OptionType::kNumber && !null_number) {
    double x = 0;
    if (YAML::convert<double>::decode(value, x)) text = FormatOptionValue(x);
  }
  try {
    f->Set(key, text);
  } catch (const io::InputError& e) {
    // "key: what" said as the configuration's key.
    const std::string why = e.what();
    const std::string what = why.rfind(key + ": ", 0) == 0 ? why.substr(key.size() + 2) : why;
    Fail(source, value, "configuration key '" + key + "': " + what);
  }
}

void CheckConfig(const std::string& source, const YAML::Node& at, const SweepConfig& c, SweepUnit unit) {
  try {
    if (unit == SweepUnit::kSequence)
      ToVoConfig(c.flags);
    else
      ToPairConfig(c.flags);
  } catch (const io::InputError& e) {
    Fail(source, at, "configuration '" + c.name + "': " + e.what());
  }
}

constexpr size_t kMaxConfigurations = 10000;

// A configuration's keys: its name, and every option of the table.
const std::vector<std::string>& ConfigKeys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k = {"name", "protocol"};
    for (const OptionDescriptor& d : EstimatorOptionTable()) k.push_back(d.name);
    return k;
  }();
  return keys;
}

}  // namespace

std::uint64_t Sweep::Hash() const {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

namespace {

Sweep ParseSweepNodes(const std::string& text, const std::string& source, const std::string& base_dir) {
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
            {"name", "description", "unit", "base", "base_scenario", "overrides", "seed", "trials", "axes",
             "configurations"});
  // Each key converted on its own, so that a wrong type names the key and its own line.
  const auto scalar = [&](const char* key, const char* expected, auto* value) {
    const YAML::Node node = root[key];
    if (!node) return;
    try {
      if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
      *value = node.as<std::remove_pointer_t<decltype(value)>>();
    } catch (const YAML::Exception&) {
      Fail(source, node,
           std::string("key '") + key + "': expects " + expected + ", got '" + Label(node) + "'");
    }
  };
  scalar("name", "a string", &s.name);
  scalar("description", "a string", &s.description);
  std::string unit = "pair";
  scalar("unit", "pair or sequence", &unit);
  if (unit == "sequence")
    s.unit = SweepUnit::kSequence;
  else if (unit != "pair")
    Fail(source, root["unit"], "key 'unit': expects pair or sequence, got '" + unit + "'");
  // yaml-cpp reads "-1" as an unsigned 2^64 - 1: a sign is refused before the conversion.
  if (root["seed"] && root["seed"].IsScalar() && root["seed"].Scalar().find('-') != std::string::npos)
    Fail(source, root["seed"],
         "key 'seed': expects a whole number in [0, 2^64), got '" + Label(root["seed"]) + "'");
  scalar("seed", "a whole number in [0, 2^64)", &s.seed);
  scalar("trials", "a whole number in [1, 1000000]", &s.trials);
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
  // Every scenario key the sweep sets (overrides, then axes), refused when given twice or when one is inside
  // another (noise and noise.sigma_px): the later would silently replace the earlier.
  std::vector<std::pair<std::string, YAML::Node>> set_keys;
  const auto claim = [&](const std::string& key, const YAML::Node& at, const char* what) {
    for (const auto& [other, other_at] : set_keys)
      if (key == other || key.rfind(other + ".", 0) == 0 || other.rfind(key + ".", 0) == 0)
        Fail(source, at,
             std::string(what) + " '" + key + "': overlaps '" + other + "' (line " +
                 std::to_string(Line(other_at)) + "); each scenario key is set once");
    set_keys.emplace_back(key, at);
  };
  if (root["overrides"])
    for (const auto& kv : root["overrides"]) {
      if (!IsKeyPath(kv.first.as<std::string>()))
        Fail(source, kv.first, "an override key must be a dotted scenario key such as noise.sigma_px");
      claim(kv.first.as<std::string>(), kv.first, "override key");
    }
  // Axes.
  if (root["axes"]) {
    if (!root["axes"].IsSequence()) Fail(source, root["axes"], "key 'axes': expects a list of {key, values}");
    for (const auto& a : root["axes"]) {
      CheckKeys(source, a, "axes[]", {"key", "values"});
      SweepAxis axis;
      if (!a["key"] || !a["values"] || !a["values"].IsSequence() || a["values"].size() == 0)
        Fail(source, a, "an axis needs 'key' and a non-empty list 'values'");
      axis.key = a["key"].as<std::string>();
      if (!IsKeyPath(axis.key))
        Fail(source, a["key"], "an axis key must be a dotted scenario key such as noise.sigma_px");
      claim(axis.key, a["key"], "axis key");
      for (const auto& v : a["values"]) {
        axis.values.push_back(YAML::Clone(v));
        axis.labels.push_back(Label(v));
      }
      s.axes.push_back(axis);
    }
  }
  // Cells: the cartesian product, the first axis outermost.
  // Counted in 64 bits and checked as it grows, so the product cannot overflow.
  long long total = 1;
  for (const auto& a : s.axes)
    if ((total *= static_cast<long long>(a.values.size())) > 100000)
      Fail(source, root["axes"], "more than 100000 cells");
  for (int c = 0; c < static_cast<int>(total); ++c) {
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
    CheckKeys(source, grid, "configurations.grid", ConfigKeys());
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
    // Found by fuzzing: a grid of many long lists multiplied into millions of configurations (and could
    // overflow).
    long long n = 1;
    for (const auto& d : dims)
      if ((n *= static_cast<long long>(d.second.size())) > static_cast<long long>(kMaxConfigurations))
        Fail(source, grid,
             "configurations.grid: more than " + std::to_string(kMaxConfigurations) + " configurations");
    for (int c = 0; c < static_cast<int>(n); ++c) {
      SweepConfig config;
      int rest = c;
      for (int d = static_cast<int>(dims.size()) - 1; d >= 0; --d) {
        const int k = rest % static_cast<int>(dims[d].second.size());
        rest /= static_cast<int>(dims[d].second.size());
        ApplyConfigKey(source, dims[d].second[k], dims[d].first, &config.flags);
      }
      config.name = ConfigurationName(config.flags.options, config.flags.given);
      CheckConfig(source, grid, config, s.unit);
      s.configs.push_back(config);
    }
  }
  if (configs["list"]) {
    if (!configs["list"].IsSequence()) Fail(source, configs["list"], "configurations.list: expects a list");
    // One limit however the configurations are written: the grid's and the list's together.
    if (configs["list"].size() + s.configs.size() > kMaxConfigurations)
      Fail(source, configs["list"],
           "configurations: more than " + std::to_string(kMaxConfigurations) + " configurations");
    for (const auto& item : configs["list"]) {
      CheckKeys(source, item, "configurations.list[]", ConfigKeys());
      SweepConfig config;
      for (const auto& kv : item)
        if (kv.first.as<std::string>() != "name")
          ApplyConfigKey(source, kv.second, kv.first.as<std::string>(), &config.flags);
      config.name = item["name"] ? item["name"].as<std::string>()
                                 : ConfigurationName(config.flags.options, config.flags.given);
      CheckConfig(source, item, config, s.unit);
      s.configs.push_back(config);
    }
  }
  if (s.configs.empty()) Fail(source, configs, "no configuration to run");
  // PROSAC ranks rows by their descriptor distance: every cell must simulate one.
  for (const auto& c : s.configs)
    if (c.flags.options.init.sampling == Sampling::kProsac)
      for (const auto& cell : s.cells)
        if (!cell.scenario.match_distance.enabled)
          Fail(source, configs,
               "configuration '" + c.name +
                   "': sampling prosac needs the scenario's match_distance block (cell " +
                   std::to_string(cell.index) + " has none; docs/scenarios.md)");
  std::map<std::string, int> seen;
  for (const auto& c : s.configs)
    if (++seen[c.name] > 1) Fail(source, configs, "two configurations are named '" + c.name + "'");
  return s;
}

}  // namespace

Sweep ParseSweep(const std::string& text, const std::string& source, const std::string& base_dir) {
  try {
    return ParseSweepNodes(text, source, base_dir);
  } catch (const YAML::Exception& e) {
    // Any conversion not caught where it is made (a key that is a list, a path that is a map, ...) is still
    // the file's fault: exit 2 with its line.
    throw io::InputError(io::Where(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "wrong type: " + e.msg));
  }
}

Sweep LoadSweep(const std::string& path) {
  return ParseSweep(ReadText(path), path, fs::path(path).parent_path().string());
}

}  // namespace noisevo::cli
