// Scenario YAML: ParseScenario either returns a scenario that passes the simulator's own checks and reads
// back to the same text, or throws io::InputError (exit 2). Nothing else may escape.
#include <cstddef>
#include <string>

#include "sim/scenario.h"
#include "tests/fuzz/fuzz_input.h"
#include "tools/io/input_error.h"
#include "tools/io/scenario_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::Scenario s;
  try {
    s = io::ParseScenario(text, "fuzz.yaml", "/nonexistent");
  } catch (const io::InputError&) {
    return 0;
  }
  fuzz::Check(sim::CheckScenario(s).empty(), "an accepted scenario fails CheckScenario");
  const std::string resolved = io::ScenarioToYaml(s);
  try {
    fuzz::Check(io::ScenarioToYaml(io::ParseScenario(resolved, "resolved", "/")) == resolved,
                "the resolved scenario does not read back to itself");
  } catch (const io::InputError&) {
    fuzz::Violated("the resolved scenario of an accepted one is refused");
  }
  return 0;
}
