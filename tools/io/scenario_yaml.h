// Scenario files (YAML, docs/scenarios.md) <-> sim::Scenario. The one place where scenario keys are parsed.
//
// Every key is checked on load: an unknown key, a value of the wrong type or out of its range is an
// InputError "FILE:LINE: key 'a.b': what was expected". Relative paths inside a scenario
// (trajectory.poses_file) are relative to the scenario file's folder.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

#include "sim/scenario.h"

namespace noisevo::io {

// Parses a scenario file (the command line's --seed, where given, is applied by the caller).
sim::Scenario LoadScenarioFile(const std::string& path);
// Parses YAML text; `source` names it in errors; `base_dir` resolves relative paths.
sim::Scenario ParseScenario(const std::string& yaml_text, const std::string& source,
                            const std::filesystem::path& base_dir);
sim::Scenario ParseScenarioNode(const YAML::Node& root, const std::string& source,
                                const std::filesystem::path& base_dir);

// The resolved scenario, every key with its value (paths absolute), so a run can be repeated exactly.
std::string ScenarioToYaml(const sim::Scenario& s);

// The scenario built into the program (scenarios/kitti_like.yaml at build time): the main job's default.
const std::string& EmbeddedDefaultScenarioYaml();

}  // namespace noisevo::io
