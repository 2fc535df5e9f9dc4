#!/usr/bin/env bash
# The command line as a user meets it. usage: cli_test.sh NOISEVO SOURCE_DIR PYTHON
set -uo pipefail
noisevo=$1
src=$2
python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
check() {  # check NAME EXPECTED_EXIT COMMAND...; stderr goes to $work/err
  local name=$1 expected=$2
  shift 2
  "$@" >"$work/out" 2>"$work/err"
  local rc=$?
  if [ "$rc" -ne "$expected" ]; then
    echo "FAIL $name: exit $rc, expected $expected"; cat "$work/err"; failures=$((failures + 1))
  else
    echo "ok   $name"
  fi
}
expect_stderr() {  # expect_stderr NAME TEXT: stderr is one line and holds TEXT
  if [ "$(wc -l <"$work/err")" -ne 1 ] || ! grep -qF -- "$2" "$work/err"; then
    echo "FAIL $1: stderr should be one line with '$2', was:"; cat "$work/err"; failures=$((failures + 1))
  fi
}

check help 0 "$noisevo" --help
check simulate_help 0 "$noisevo" simulate --help
check no_subcommand 2 "$noisevo"
check unknown_option 2 "$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/x" --colour red
expect_stderr unknown_option "--colour"
check missing_calib 2 "$noisevo" estimate --calib "$work/none.txt" --matches "$work/none.csv"
expect_stderr missing_calib "--calib"
check version 0 "$noisevo" --version
check missing_scenario 2 "$noisevo" simulate "$work/nope.yaml" --out "$work/x"
printf 'name: bad\nnoise:\n  sigma_px: -1\n' >"$work/bad.yaml"
check bad_scenario 2 "$noisevo" simulate "$work/bad.yaml" --out "$work/bad_out"
expect_stderr bad_scenario "bad.yaml:3: key 'noise.sigma_px': must be >= 0"
[ -e "$work/bad_out" ] && { echo "FAIL bad_scenario left output"; failures=$((failures + 1)); }
printf 'name: bad\nnoize:\n  sigma_px: 1\n' >"$work/typo.yaml"
check typo_key 2 "$noisevo" simulate "$work/typo.yaml" --out "$work/bad_out"
expect_stderr typo_key "typo.yaml:2: key 'noize': unknown key"
mkdir -p "$work/precious" && echo keep >"$work/precious/data.txt"
check foreign_out 2 "$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/precious"
expect_stderr foreign_out "not an output folder"

# The default scenario, checked by a script that knows only CONVENTIONS.md.
check simulate_kitti_like 0 "$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/seq"
check conventions 0 "$python" "$src/tests/check_sequence.py" "$work/seq"
# Zero noise, no outliers: every inlier reprojects under the poses file's motion.
sed -e 's/sigma_px: 0.5/sigma_px: 0/' -e 's/rate: 0.3/rate: 0/' -e 's/frames: 50/frames: 8/' \
  "$src/scenarios/kitti_like.yaml" >"$work/exact.yaml"
check simulate_exact 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact"
check conventions_exact 0 "$python" "$src/tests/check_sequence.py" "$work/exact" --exact
# Same seed: same bytes; --seed changes the data; rerunning replaces our own folder.
check simulate_again 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact2"
diff -r "$work/exact" "$work/exact2" >/dev/null || { echo "FAIL same seed gave different files"; failures=$((failures + 1)); }
check simulate_seed 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact2" --seed 7
diff -q "$work/exact/matches/000001.csv" "$work/exact2/matches/000001.csv" >/dev/null &&
  { echo "FAIL --seed did not change the data"; failures=$((failures + 1)); }
# estimate: the JSON of CONVENTIONS.md for every method, and clear errors.
for method in ransac msac mlesac amlesac acransac erode; do
  check "estimate_$method" 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" \
    --init "$method" --threshold 2.79 --iterations 300 --seed 3
  "$python" - "$work/out" "$method" <<'PY' || failures=$((failures + 1))
import json, sys
d = json.load(open(sys.argv[1]))
for key in ("R", "t", "inliers", "threshold_px", "iterations"):
    assert key in d, key
assert len(d["R"]) == 3 and all(len(r) == 3 for r in d["R"]) and len(d["t"]) == 3
assert d["success"] and len(d["inliers"]) > 500, (sys.argv[2], d.get("failure"), len(d["inliers"]))
assert abs(d["t"][2] + 1.0) < 0.1, d["t"]  # 1 m forward: t_z = -1 for curr_from_prev
PY
done
check estimate_bad_method 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --init lmeds
expect_stderr estimate_bad_method "--init: 'lmeds' is not one of"
check estimate_bad_threshold 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --threshold -3
expect_stderr estimate_bad_threshold "threshold"
check estimate_bad_size 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --image-size 12by3
expect_stderr estimate_bad_size "--image-size"
check estimate_missing 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/none.csv"
printf 'ul_prev,ur_prev,v_prev,ul,ur,v\n1,2,3,4,5\n' >"$work/short.csv"
check estimate_short_row 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/short.csv"
expect_stderr estimate_short_row "short.csv:2: row has 5 fields"
printf 'ul_prev,ur_prev,v_prev,ul,ur,v\n' >"$work/empty.csv"
check estimate_empty 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/empty.csv"
expect_stderr estimate_empty "empty.csv: no data rows"
printf 'ul_prev,ur_prev,v_prev,ul,ur,v\n500,480,100,501,481,100\nnan,1,1,1,1,1\n' >"$work/two.csv"
check estimate_too_few 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/two.csv"
grep -q '"success": false' "$work/out" && grep -q '"rows_rejected": 1' "$work/out" ||
  { echo "FAIL estimate_too_few: expected a failed report with 1 rejected row"; cat "$work/out"; failures=$((failures + 1)); }

# vo over the 50-frame sequence: a poses file with as many frames as the ground truth, and a per-pair report.
check vo 0 "$noisevo" vo --sequence "$work/seq" --init msac --refine motion --out "$work/est.txt" --report "$work/vo.json"
[ "$(grep -vc '^#' "$work/est.txt")" -eq "$(grep -vc '^#' "$work/seq/poses.txt")" ] ||
  { echo "FAIL vo: frame count differs from poses.txt"; failures=$((failures + 1)); }
"$python" -c "import json,sys; d=json.load(open(sys.argv[1])); assert len(d['pairs']) == 49 and d['failed_pairs'] == 0" \
  "$work/vo.json" || { echo "FAIL vo report"; failures=$((failures + 1)); }
check vo_viso2 0 "$noisevo" vo --sequence "$work/seq" --init viso2 --weights viso2 --out "$work/est2.txt"
check vo_bad_refine 2 "$noisevo" vo --sequence "$work/seq" --refine everything --out "$work/est3.txt"
expect_stderr vo_bad_refine "--refine: 'everything' is not one of"
[ -e "$work/est3.txt" ] && { echo "FAIL vo_bad_refine left output"; failures=$((failures + 1)); }
check vo_no_sequence 2 "$noisevo" vo --sequence "$work/nowhere" --out "$work/est4.txt"
check estimate_refined 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --refine ba
grep -q '"motion_covariance"' "$work/out" || { echo "FAIL estimate --refine ba: no covariance"; failures=$((failures + 1)); }

# Real images (skipped without ../shared/data): a KITTI-layout fixture of three identical stereo frames of sequence 00,
# so the true motion is zero.
data="$src/../shared/data/kitti"
if [ -f "$data/seq00_stereo_pair/left.png" ]; then
  fx="$work/kitti"
  mkdir -p "$fx/sequences/00/image_0" "$fx/sequences/00/image_1"
  for k in 000000 000001 000002; do
    cp "$data/seq00_stereo_pair/left.png" "$fx/sequences/00/image_0/$k.png"
    cp "$data/seq00_stereo_pair/right.png" "$fx/sequences/00/image_1/$k.png"
  done
  cp "$data/calib/calib_00-02.txt" "$fx/sequences/00/calib.txt"
  check matches 0 "$noisevo" matches --kitti "$fx" --seq 00 --out "$work/real"
  [ -f "$work/real/matches/000002.csv" ] || { echo "FAIL matches wrote no pair 2"; failures=$((failures + 1)); }
  check vo_kitti 0 "$noisevo" vo --kitti "$fx" --seq 00 --init msac --refine motion --out "$work/real_est.txt"
  "$python" - "$work/real_est.txt" <<'PY' || { echo "FAIL vo --kitti: identical frames should give zero motion"; failures=$((failures + 1)); }
import sys
lines = [l.split() for l in open(sys.argv[1]) if l.strip()]
assert len(lines) == 3
for l in lines:
    v = [float(x) for x in l]
    assert abs(v[3]) < 1e-6 and abs(v[7]) < 1e-6 and abs(v[11]) < 1e-6, v
PY
  check vo_sequence_from_matches 0 "$noisevo" vo --sequence "$work/real" --out "$work/real_est2.txt"
  check stereo_stats 0 "$noisevo" stereo-stats --left "$data/seq00_stereo_pair/left.png" --right "$data/seq00_stereo_pair/right.png"
  grep -q "robust sigma" "$work/out" || { echo "FAIL stereo-stats output"; failures=$((failures + 1)); }
  check temporal_stats 0 "$noisevo" temporal-stats "$data/seq00_stereo_pair/left.png" "$data/seq00_stereo_pair/000001.png"
  check matches_bad_seq 2 "$noisevo" matches --kitti "$fx" --seq 09 --out "$work/real9"
  expect_stderr matches_bad_seq "sequences/09: no such KITTI sequence folder"
  check matches_bad_range 2 "$noisevo" matches --kitti "$fx" --seq 00 --first 1 --last 7 --out "$work/real9"
else
  echo "skip real-image checks: ../shared/data is absent"
fi

check demo 0 "$noisevo" demo --out "$work/demo"
grep -q "wrote" "$work/out" || { echo "FAIL demo does not say where files went"; failures=$((failures + 1)); }

echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
