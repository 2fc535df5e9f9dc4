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
# A measured column (iterations_mean, which differs between configurations) is never an axis: the demo's one axis
# gives one figure per metric, never a file named after a measured value.
"$noisevo" sweep "$src/scenarios/sweeps/demo.yaml" --out "$work/demo" --threads 2 >/dev/null 2>&1 || fail "demo sweep"
/usr/bin/python3 "$src/tools/plot.py" sweep "$work/demo" --out "$work/demo_fig" >/dev/null 2>&1 || fail "plot.py demo"
ls "$work/demo_fig" | grep -q "iterations\|=" && fail "plot.py split figures by a measured column: $(ls "$work/demo_fig" | head -3)"
ls "$work/demo_fig" | grep -q "_vs_sigma_px.png" || fail "plot.py: no figure against the demo's axis noise.sigma_px"
/usr/bin/python3 "$src/tools/plot.py" sweep "$work/nowhere" >/dev/null 2>&1; [ $? -eq 2 ] || fail "plot.py on a missing folder"
# The trajectory and border figures of a simulated sequence and its VO run.
"$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/seq" >/dev/null 2>&1 || fail "simulate"
"$noisevo" vo --sequence "$work/seq" --init msac --refine motion --out "$work/est.txt" >/dev/null 2>&1 || fail "vo"
/usr/bin/python3 "$src/tools/plot.py" trajectories "$work/seq/poses.txt" "$work/est.txt" --out "$work/traj" >/dev/null 2>&1 \
  || fail "plot.py trajectories"
[ -s "$work/traj/trajectories.png" ] || fail "plot.py trajectories wrote no figure"
/usr/bin/python3 "$src/tools/plot.py" border "$work/seq" --out "$work/border" >/dev/null 2>&1 || fail "plot.py border"
[ -s "$work/border/border_seq.png" ] || fail "plot.py border wrote no figure"
finish
