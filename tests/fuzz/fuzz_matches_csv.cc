// Matches CSV: ReadMatches returns one row per data line (with inlier and id columns of the same length when
// present, inlier flags 0/1), or throws io::InputError naming the file and line.
#include <cstddef>

#include "tests/fuzz/fuzz_input.h"
#include "tools/io/input_error.h"
#include "tools/io/matches_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  const std::string& path = fuzz::WriteInput(data, size, ".csv");
  try {
    const io::MatchesTable t = io::ReadMatches(path);
    fuzz::Check(t.inlier.empty() || t.inlier.size() == t.matches.size(), "inlier column of another length");
    fuzz::Check(t.id.empty() || t.id.size() == t.matches.size(), "id column of another length");
    for (int flag : t.inlier) fuzz::Check(flag == 0 || flag == 1, "an inlier flag that is not 0/1");
  } catch (const io::InputError&) {
  }
  return 0;
}
