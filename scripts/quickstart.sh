#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds noisevo and runs the main job: the default sweep on the embedded default
# scenario (summary table on the terminal, CSV files and PNG figures under results/demo/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/tools/noisevo demo --out results/demo
/usr/bin/python3 tools/plot.py sweep results/demo/sweep --out results/demo/figures >/dev/null
/usr/bin/python3 tools/plot.py costs --out results/demo/figures >/dev/null
echo "figures: results/demo/figures/*.png"
