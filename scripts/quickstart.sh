#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds noisevo and runs the main job on its embedded default scenario.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/tools/noisevo demo --out results/demo
