#!/usr/bin/env bash
# The test command (README): builds noisevo as the quickstart does (build/release: warnings as errors, the tests and
# the benchmarks, so they keep compiling; after the quickstart nothing is rebuilt) and runs every test of the default
# tier: the unit tests, the command-line, edge-input, sweep, plot and Python tests, the benchmarks' smoke run.
# The long tier (the sanitized build's determinism check and fuzzing smoke run, the reproduction check, the Slurm
# cluster test) is scripts/test_long.sh; CI (.ci/run) runs both.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
ctest --preset release -LE long
