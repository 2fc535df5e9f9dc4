#!/usr/bin/env bash
# tools/real_study.py and the two-view residual of tools/plot.py it uses. usage: real_study_test.sh NOISEVO SOURCE_DIR
# (1) Known answer: on a noise-free simulated sequence the residual under the true motion is 0 for every row.
# (2) The study's quick run on the real KITTI 06 frames 0..10: it exits 1 when noisevo's per-pair errors differ from
# its own recomputation from the pose files; its subsets hold only the rows they say; every claim gets a row.
# Exits 77 (CTest: skipped) when ../shared/data is absent; fails when it is absent in CI (CI=true) or incomplete.
noisevo=$1
src=$2
python=/usr/bin/python3
source "$src/tests/lib.sh"
if ! "$python" -c "import matplotlib, numpy" 2>/dev/null; then
  if [ "${CI:-}" = true ]; then echo "FAIL /usr/bin/python3 has no matplotlib in CI (scripts/setup.sh installs it)"; exit 1; fi
  echo "skip: /usr/bin/python3 has no matplotlib"; exit 77
fi

cat >"$work/exact.yaml" <<'YAML'
name: exact
seed: 3
rig: {preset: kitti}
trajectory: {type: car, frames: 5, frame_rate_hz: 10, speed_mps: 10, yaw_rate_amplitude_deg_s: 15, yaw_period_s: 8}
scene: {type: street, points_per_pair: 200, min_depth_m: 2, max_depth_m: 60}
noise: {distribution: gaussian, sigma_px: 0}
outliers: {rate: 0}
YAML
check simulate_exact 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact"
"$python" - "$src/tools" "$work/exact" <<'PY' || fail "two-view residual of exact data under the true motion is not 0"
import sys
import numpy as np
sys.path.insert(0, sys.argv[1])
import plot
r = plot.two_view_residuals(sys.argv[2])
assert len(r["pair"]) == 4 * 200, len(r["pair"])
worst = np.abs(r["residual"]).max()
assert worst < 1e-6, worst
print("exact data: %d rows, largest residual %.2e px" % (len(r["pair"]), worst))
PY

shared="$src/../shared/data/kitti/odometry_51"
if [ ! -d "$src/../shared/data" ]; then
  if [ "${CI:-}" = true ]; then echo "FAIL ../shared/data is absent in CI"; exit 1; fi
  echo "skip: ../shared/data is absent"; finish; exit 77
fi
[ -d "$shared/sequences/06" ] || { fail "../shared/data is present but kitti/odometry_51/sequences/06 is missing"; finish; exit 1; }
check real_study_quick 0 "$python" "$src/tools/real_study.py" --noisevo "$noisevo" --kitti "$shared" --seqs 06 \
  --out "$work/rs" --quick --jobs 2
"$python" - "$work/rs" <<'PY' || fail "real_study --quick: its results"
import csv, json, os, sys
d = sys.argv[1]
R = json.load(open(os.path.join(d, "real_study.json")))
S = R["06"]
assert S["pairs"] == 10, S["pairs"]
assert sorted(S["configs"]) == sorted("%s/%s/%s" % (i, r, w) for i in ("msac", "acransac") for r in ("motion", "ba")
                                      for w in ("none", "viso2")), sorted(S["configs"])
for c in S["configs"].values():
    assert c["trans_mm"][1] <= c["trans_mm"][0] <= c["trans_mm"][2], c["trans_mm"]
    assert c["failed"] == 0
# The central subset keeps exactly the rows inside 20-80% of the columns, in both frames.
f = [l for l in open(os.path.join(d, "matches_06", "calib.txt")) if l.startswith("P0")][0].split()
width = 2 * float(f[3])
for name in sorted(os.listdir(os.path.join(d, "matches_06", "matches"))):
    full = list(csv.DictReader(open(os.path.join(d, "matches_06", "matches", name))))
    sub = list(csv.DictReader(open(os.path.join(d, "matches_06_central_60pct", "matches", name))))
    inside = [r for r in full if all(0.2 * width < float(r[k]) < 0.8 * width for k in ("ul", "ul_prev"))]
    assert sub == inside, name
for name in ("median", "mean_below_5px", "rate_above_2px"):
    lo, hi = S["border_truth"][name][1:]
    assert lo <= S["border_truth"][name][0] <= hi
assert os.path.getsize(os.path.join(d, "figures", "real_border.png")) > 10000
PY
for claim in "BA beats motion-only" "the LIBVISO2 weights improve" "MSAC and AC-RANSAC" "image borders"; do
  grep -q "$claim" "$work/out" || fail "real_study --quick: no row for '$claim'"
done
finish
