#!/usr/bin/env bash
# The ground truth's own error, estimated by noisevo twin (sim/eval/truth_error.h), against a known answer (issue
# 36): KITTI 06's ground truth perturbed with a seeded per-pair error of 10 mm and 0.02 deg per axis
# (tests/reference/perturb_poses.py). The estimate on the perturbed truth must hold the added error in quadrature
# with 06's own, within 20%; and the twin's prediction of the real error against the perturbed truth, within
# [0.8, 1.25]x. usage: truth_error_cli_test.sh NOISEVO SOURCE_DIR PYTHON (CTest label long: 2 twins of 50 pairs)
noisevo=$1
src=$2
python=$3
source "$src/tests/lib.sh"
kitti="$src/../shared/data/kitti/odometry_51"
if skip_absent "$kitti" "../shared/data/kitti/odometry_51"; then
  finish
  exit $?
fi
check matches_06 0 "$noisevo" matches --kitti "$kitti" --seq 06 --out "$work/m06"
mkdir -p "$work/m06p" && cp "$work/m06/calib.txt" "$work/m06/scenario.yaml" "$work/m06p/" && ln -s "$work/m06/matches" "$work/m06p/matches"
"$python" "$src/tests/reference/perturb_poses.py" "$work/m06/poses.txt" "$work/m06p/poses.txt" 0.010 0.02 1 ||
  fail "perturb_poses.py"
for d in m06 m06p; do
  check "twin_$d" 0 "$noisevo" twin --sequence "$work/$d" --out "$work/t_$d" --trials 10 --configs msac/ba,msac/motion --threads 2
done
"$python" - "$work/t_m06/twin.json" "$work/t_m06p/twin.json" <<'PY' || fail "the ground truth's error does not come back"
import json, math, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ga, gb = a["truth_error"], b["truth_error"]
added_t = math.sqrt(gb["trans_sd_mm"] ** 2 - ga["trans_sd_mm"] ** 2)
added_w = math.sqrt(gb["rot_sd_deg"] ** 2 - ga["rot_sd_deg"] ** 2)
print("added back: %.2f mm (10), %.4f deg (0.02); 06's own %.2f mm, %.4f deg" % (added_t, added_w, ga["trans_sd_mm"], ga["rot_sd_deg"]))
assert abs(added_t / 10 - 1) < 0.2 and abs(added_w / 0.02 - 1) < 0.2, (added_t, added_w)
for c, v in b["configs"].items():
    ratio = sum(v["twin_trans_err_mm"]) / len(v["twin_trans_err_mm"]) / v["real_trans_err_mm"]
    print("%s: twin / real against the perturbed truth %.2f" % (c, ratio))
    assert 0.8 <= ratio <= 1.25, (c, ratio)
PY
finish
