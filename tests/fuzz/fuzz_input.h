// Helpers of the libFuzzer harnesses (tests/fuzz, docs/development.md#fuzzing).
//
// The readers under test take a path, as the program does: the input is written to a per-process file first,
// so the harness exercises exactly the code a user's file goes through. Any exception but the documented
// error type escapes to libFuzzer and is reported as a crash, and so is a result that breaks the reader's
// contract (Check).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace noisevo::fuzz {

// A file holding exactly the fuzzer's bytes, rewritten on every call.
inline const std::string& WriteInput(const unsigned char* data, size_t size, const char* suffix) {
  static const std::string path = [suffix] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir ? dir : "/tmp") + "/noisevo_fuzz_" + std::to_string(::getpid()) + suffix;
  }();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// A broken contract: libFuzzer records the input as a crash.
[[noreturn]] inline void Violated(const char* what) {
  std::fprintf(stderr, "contract violated: %s\n", what);
  std::abort();
}
inline void Check(bool ok, const char* what) {
  if (!ok) Violated(what);
}

}  // namespace noisevo::fuzz
