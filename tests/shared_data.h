// The reference data of ../shared/data in the tests: a test that needs a file there is skipped when the
// folder is absent (a checkout on its own), and fails when the folder is there but the file is not, or when
// CI=true: a check that silently did not run is not a pass.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace noisevo::testing {

inline const std::filesystem::path kSharedData = NOISEVO_SHARED_DATA;

// Empty when `file` (inside ../shared/data) exists; else why the test cannot run, and whether that is a
// failure.
inline bool SharedDataMissing(const std::filesystem::path& file, std::string* why, bool* fail) {
  if (std::filesystem::exists(file)) return false;
  const char* ci = std::getenv("CI");
  *fail = std::filesystem::exists(kSharedData) || (ci != nullptr && std::strcmp(ci, "true") == 0);
  *why = file.string() + (std::filesystem::exists(kSharedData) ? " is missing from ../shared/data"
                                                               : ": ../shared/data is absent");
  return true;
}

}  // namespace noisevo::testing

// Skips (no ../shared/data) or fails (data folder present, or in CI) the current test when `file` is absent.
#define NOISEVO_REQUIRE_SHARED_FILE(file)                                             \
  do {                                                                                \
    std::string noisevo_why;                                                          \
    bool noisevo_fail = false;                                                        \
    if (::noisevo::testing::SharedDataMissing((file), &noisevo_why, &noisevo_fail)) { \
      if (noisevo_fail) FAIL() << noisevo_why;                                        \
      GTEST_SKIP() << noisevo_why;                                                    \
    }                                                                                 \
  } while (0)
