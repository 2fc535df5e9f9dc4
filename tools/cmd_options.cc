// `noisevo options`: the estimator's option table (estimators/options/estimator_options.h), for a person
// (text), a program (json) and the docs (markdown: docs/command-line.md holds it, and a test keeps them equal).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "tools/command_flags.h"
#include "tools/command_registry.h"
#include "tools/commands.h"

namespace noisevo::cli {
namespace {

// " (viso2: 200, ...)" beside a default that depends on another option.
std::string Note(const OptionDescriptor& d) { return d.default_note.empty() ? "" : " (" + d.default_note + ")"; }

// A Markdown table cell: a '|' of the text (as in |e|) would end the cell.
std::string Cell(std::string text) {
  for (size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2)) text.replace(at, 1, "\\|");
  return text;
}

}  // namespace

std::string OptionsMarkdown() {
  std::string s =
      "| option | flag | type | default | values | range | applies to | help |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    const std::string units = d.units.empty() ? "" : " (" + d.units + ")";
    s += "| `" + d.name + "` | `" + d.Flag() + "` | " + ToString(d.type) + units + " | `" + d.DefaultText() + "`" + Note(d) + " | " + d.ValuesText(", ") + " | " +
         d.RangeText() + " | " + d.applies.Text() + " | " + Cell(d.help) + " |\n";
  }
  return s;
}

namespace {
// The typed sets: {"init": [names], "refine": [names], "needs": {option: value}, "or_when": {option: value}}
// (an empty list: every one).
nlohmann::json AppliesJson(const Applicability& a) {
  nlohmann::json j = {{"init", nlohmann::json::array()}, {"refine", nlohmann::json::array()},
                      {"needs", nlohmann::json::object()}, {"or_when", nlohmann::json::object()}};
  for (InitMethod m : a.methods) j["init"].push_back(ToString(m));
  for (RefineStrategy r : a.strategies) j["refine"].push_back(ToString(r));
  for (const auto& [option, value] : a.needs) j["needs"][option] = value;
  for (const auto& [option, value] : a.or_when) j["or_when"][option] = value;
  return j;
}
}  // namespace

nlohmann::json OptionsTableJson() {
  nlohmann::json j = nlohmann::json::array();
  for (const OptionDescriptor& d : EstimatorOptionTable()) {
    // The default as set (auto unresolved), so that it is accepted back under every configuration.
    nlohmann::json o = {{"name", d.name},
                        {"flag", d.Flag()},
                        {"type", ToString(d.type)},
                        {"default", OptionValueJson(d.stored(EstimatorOptions{}))},
                        {"values", d.values},
                        {"applies_to", d.applies.Text()},
                        {"applies", AppliesJson(d.applies)},
                        {"units", d.units},
                        {"help", d.help}};
    if (!d.default_note.empty()) o["default_note"] = d.default_note;
    if (d.range) {  // an infinite end is null, as every infinite number noisevo writes
      const auto end = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
      o["range"] = {{"lo", end(d.range->lo)}, {"hi", end(d.range->hi)}, {"lo_open", d.range->lo_open},
                    {"hi_open", d.range->hi_open}, {"text", d.RangeText()}};
    }
    j.push_back(o);
  }
  return j;
}

int RunOptions(const std::string& format) {
  if (format == "json") {
    std::cout << OptionsTableJson().dump(1) << "\n";
  } else if (format == "markdown") {
    std::cout << OptionsMarkdown();
  } else {
    for (const OptionDescriptor& d : EstimatorOptionTable()) {
      std::printf("%-24s %-7s default %s", d.name.c_str(), ToString(d.type), (d.DefaultText() + Note(d)).c_str());
      if (!d.values.empty()) std::printf("; one of %s", d.ValuesText(", ").c_str());
      if (d.range) std::printf("; in %s", d.RangeText().c_str());
      std::printf("; applies to %s\n    %s%s\n", d.applies.Text().c_str(), d.help.c_str(),
                  d.units.empty() || d.range ? "" : (" (" + d.units + ")").c_str());
    }
  }
  return 0;
}

Command AddOptionsCommand(CLI::App* app) {
  auto format = std::make_shared<std::string>("text");
  CLI::App* cmd = app->add_subcommand(
      "options",
      "the estimator options (of estimate, vo, sweep configurations and Python): name, type, default, "
      "values, applies_to, help");
  cmd->add_flag("--json{json},--markdown{markdown}", *format,
                "print as JSON, or as the Markdown table of "
                "docs/command-line.md");
  return {cmd, [format] { return RunOptions(*format); }};
}

}  // namespace noisevo::cli
