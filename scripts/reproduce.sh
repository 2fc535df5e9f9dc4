#!/usr/bin/env bash
# Reproduces the paper's study synthetically and writes docs/reproduction.md with its figures (docs/figures/reproduction).
#   bash scripts/reproduce.sh            # the full run (long sequences, the paper's segment lengths)
#   bash scripts/reproduce.sh --quick    # minutes on 2 cores
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/tools/noisevo ] || { cmake --preset release >/dev/null && cmake --build --preset release -j "$(nproc)"; }
out=results/reproduction
[ "${1:-}" = "--quick" ] && out=results/reproduction_quick
# (--report-only after the mode rewrites the report from the last run's results.json)
/usr/bin/python3 tools/reproduce.py --noisevo build/release/tools/noisevo --out "$out" "$@" --report docs/reproduction.md
rm -rf docs/figures/reproduction && cp -r "$out/figures" docs/figures/reproduction
sed -i "s#\.\./$out/figures#figures/reproduction#g" docs/reproduction.md
