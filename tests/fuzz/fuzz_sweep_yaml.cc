// Sweep YAML: ParseSweep builds and checks every cell and configuration, or throws io::InputError (exit 2).
// The base scenario is the embedded default (a `base:` path is resolved against a folder that does not
// exist).
#include <cstddef>
#include <string>

#include "tests/fuzz/fuzz_input.h"
#include "tools/io/input_error.h"
#include "tools/sweep.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  if (size > 4096) return 0;  // the cartesian product of long inputs only repeats what short ones reach
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const cli::Sweep s = cli::ParseSweep(text, "fuzz_sweep.yaml", "/nonexistent");
    fuzz::Check(!s.cells.empty() && !s.configs.empty(), "an accepted sweep has no cell or no configuration");
    fuzz::Check(s.trials >= 1, "an accepted sweep has no trial");
  } catch (const io::InputError&) {
  }
  return 0;
}
