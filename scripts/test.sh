#!/usr/bin/env bash
# Builds noisevo with warnings as errors (and the benchmarks, so they keep compiling) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset ci >/dev/null
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci
