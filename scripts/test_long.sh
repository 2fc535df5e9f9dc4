#!/usr/bin/env bash
# The long tier of the tests (README; CI runs it after scripts/test.sh, whose build/release it reuses):
#   1. one sanitized build (preset fuzz: clang, AddressSanitizer + UBSan + float-cast-overflow) serves both checks:
#      its noisevo must write the same bytes as the release build's (tests/determinism_test.sh: another compiler,
#      other optimisation, the sanitizers on every call), and every libFuzzer harness runs for a short, bounded time
#      (scripts/fuzz.sh; long campaigns: docs/development.md#fuzzing);
#   2. CTest's tests labelled long: the paper's reproduction check (reproduce_quick_test) and the one-node Slurm
#      cluster (slurm_test).
# NOISEVO_FUZZ_SECONDS (default 20) sets the fuzzing time per harness.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/tools/noisevo ] || bash scripts/test.sh
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)" --target noisevo
bash tests/determinism_test.sh build/release/tools/noisevo build/fuzz/tools/noisevo .
bash scripts/fuzz.sh "${NOISEVO_FUZZ_SECONDS:-20}"
ctest --preset release -L long
