#!/usr/bin/env bash
# Builds noisevo with warnings as errors (and the benchmarks, so they keep compiling) and runs the whole test suite:
#   1. the debug build (-O0, AddressSanitizer + UBSan) of the program must write the same bytes as the release build
#      (tests/determinism_test.sh);
#   2. every libFuzzer harness runs for a short, bounded time (scripts/fuzz.sh; long campaigns: docs/development.md);
#   3. CTest: the unit tests, the command-line and sweep tests, the benchmarks' smoke run, the reproduction check.
# NOISEVO_FUZZ_SECONDS (default 20) sets the fuzzing time per harness.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset ci >/dev/null
cmake --build --preset ci -j "$(nproc)"
cmake --preset debug >/dev/null
cmake --build --preset debug -j "$(nproc)" --target noisevo
bash tests/determinism_test.sh build/ci/tools/noisevo build/debug/tools/noisevo .
bash scripts/fuzz.sh "${NOISEVO_FUZZ_SECONDS:-20}"
ctest --preset ci
