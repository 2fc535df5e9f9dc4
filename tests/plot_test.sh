#!/usr/bin/env bash
# The figures of a sweep (tools/plot.py) with Debian's python3 and matplotlib. usage: plot_test.sh NOISEVO SOURCE_DIR
# Exits 77 (CTest: skipped) when /usr/bin/python3 has no matplotlib; in CI (CI=true), where scripts/setup.sh
# installs it, that is a failure instead.
noisevo=$1
src=$2
source "$src/tests/lib.sh"
if ! /usr/bin/python3 -c "import matplotlib, numpy" 2>/dev/null; then
  if [ "${CI:-}" = true ]; then echo "FAIL /usr/bin/python3 has no matplotlib in CI (scripts/setup.sh installs it)"; exit 1; fi
  echo "skip: /usr/bin/python3 has no matplotlib (scripts/setup.sh installs python3-matplotlib)"; exit 77
fi
"$noisevo" sweep "$src/tests/data/tiny_sweep.yaml" --out "$work/one" >/dev/null 2>&1 || fail "sweep"
/usr/bin/python3 "$src/tools/plot.py" sweep "$work/one" --out "$work/fig" >/dev/null 2>&1 || fail "plot.py sweep"
/usr/bin/python3 "$src/tools/plot.py" costs --out "$work/fig" >/dev/null 2>&1 || fail "plot.py costs"
n=$(ls "$work/fig"/*.png 2>/dev/null | wc -l)
[ "$n" -ge 9 ] || fail "expected at least 9 figures, got $n"
/usr/bin/python3 "$src/tools/plot.py" sweep "$work/nowhere" >/dev/null 2>&1; [ $? -eq 2 ] || fail "plot.py on a missing folder"
finish
