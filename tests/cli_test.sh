#!/usr/bin/env bash
# The command line as a user meets it. usage: cli_test.sh NOISEVO SOURCE_DIR PYTHON
noisevo=$1
src=$2
python=$3
source "$src/tests/lib.sh"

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
for method in ransac msac mlesac amlesac acransac erode magsacpp; do
  threshold=()  # where it applies (noisevo options); elsewhere a value other than the default is refused
  case $method in ransac | msac | erode) threshold=(--threshold 2.79) ;; esac
  check "estimate_$method" 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" \
    --init "$method" "${threshold[@]}" --iterations 300 --seed 3
  "$python" - "$work/out" "$method" <<'PY' || failures=$((failures + 1))
import json, sys
d = json.load(open(sys.argv[1]))
for key in ("R", "t", "inliers", "threshold_px", "iterations"):
    assert key in d, key
assert len(d["R"]) == 3 and all(len(r) == 3 for r in d["R"]) and len(d["t"]) == 3
assert d["success"] and len(d["inliers"]) > 500, (sys.argv[2], d.get("failure"), len(d["inliers"]))
PY
  # Against poses.txt: a raw initialiser's motion (its best 4-row hypothesis, or ERODE's all-row optimum) is within
  # a few cm at sigma = 0.5 px (measured 11-20 mm); 0.06 m and 0.3 deg.
  /usr/bin/python3 "$src/tests/check_poses.py" estimate "$work/seq/poses.txt" 2 "$work/out" 0.06 0.3 >/dev/null ||
    { echo "FAIL estimate_$method: motion off poses.txt"; failures=$((failures + 1)); }
done
# Refined, the error is within 5 sigma of the reported covariance (per axis) and within 15 mm (measured 2-3 mm).
for refine in motion ba; do
  check "estimate_refine_$refine" 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --refine "$refine"
  /usr/bin/python3 "$src/tests/check_poses.py" estimate "$work/seq/poses.txt" 2 "$work/out" 0.015 0.05 ||
    { echo "FAIL estimate --refine $refine: motion off poses.txt"; failures=$((failures + 1)); }
done
# RANSAC and MSAC stop scoring hopeless hypotheses early, and say how many (most of the 1000 here).
check estimate_early_exits 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv"
"$python" -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["success"] and d["hypotheses"] // 2 < d["early_exits"] < d["hypotheses"], d' \
  "$work/out" || { echo "FAIL estimate early_exits"; failures=$((failures + 1)); }
check estimate_bad_method 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --init lmeds
expect_stderr estimate_bad_method "--init: 'lmeds' is not one of"
# Beyond the paper: LO-MSAC and the exact stopping rule through the command line; their misuse is exit 2.
check estimate_lo_exact 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" \
  --init msac --lo --adaptive --stopping exact
"$python" -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["success"] and d["lo_runs"] >= 1 and d["iterations"] < 1000, d' \
  "$work/out" || { echo "FAIL estimate --lo --stopping exact"; failures=$((failures + 1)); }
check estimate_bad_stopping 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --stopping soon
expect_stderr estimate_bad_stopping "--stopping: 'soon' is not one of standard, exact"
check estimate_refine_cost_squared 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" \
  --init erode --refine ba --refine-cost squared
"$python" -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["success"] and d["refinement"]["cost"] == "squared", d' \
  "$work/out" || { echo "FAIL estimate --refine-cost squared"; failures=$((failures + 1)); }
check estimate_bad_refine_cost 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --refine ba --refine-cost huber
expect_stderr estimate_bad_refine_cost "--refine-cost: 'huber' is not one of fitted, squared"
# BA + inlier noise with the plain EM reaches the SQUAREM fixed point: the same motion to 1e-6 m, more EM steps.
check estimate_noise_squarem 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" \
  --refine ba_noise
cp "$work/out" "$work/squarem.json"
check estimate_noise_plain 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" \
  --refine ba_noise --noise-em plain
cp "$work/out" "$work/plain.json"
"$python" -c '
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["success"] and b["success"], (a, b)
assert a["refinement"]["noise_em"] == "squarem" and b["refinement"]["noise_em"] == "plain"
assert max(abs(x - y) for x, y in zip(a["t"], b["t"])) < 1e-6, (a["t"], b["t"])
assert a["refinement"]["em_iterations"] < b["refinement"]["em_iterations"]
' "$work/squarem.json" "$work/plain.json" || { echo "FAIL estimate --noise-em plain against squarem"; failures=$((failures + 1)); }
check estimate_bad_noise_em 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --refine ba_noise --noise-em fast
expect_stderr estimate_bad_noise_em "--noise-em: 'fast' is not one of squarem, plain"
check estimate_bad_lo 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --init mlesac --lo
expect_stderr estimate_bad_lo "--lo: applies to init ransac msac acransac; not to init mlesac"
check estimate_bad_sigma_max 2 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --init magsacpp --sigma-max 0
expect_stderr estimate_bad_sigma_max "--sigma-max: must be in (0, 30] px"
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
# Every frame-to-frame motion against poses.txt (MSAC + motion-only measured at most 6 mm and 0.02 deg per pair;
# LIBVISO2 weighted, 17 mm and 0.07 deg), and not the identity.
/usr/bin/python3 "$src/tests/check_poses.py" vo "$work/seq/poses.txt" "$work/est.txt" 0.015 0.06 ||
  { echo "FAIL vo: poses off the ground truth"; failures=$((failures + 1)); }
check vo_viso2 0 "$noisevo" vo --sequence "$work/seq" --init viso2 --weights viso2 --out "$work/est2.txt"
/usr/bin/python3 "$src/tests/check_poses.py" vo "$work/seq/poses.txt" "$work/est2.txt" 0.04 0.2 ||
  { echo "FAIL vo viso2: poses off the ground truth"; failures=$((failures + 1)); }
# vo --kitti on rendered images (6 frames, exact poses in ROOT/poses/00.txt): the image path end to end, measured
# 4 mm and 0.01 deg per pair; 15 mm and 0.05 deg.
sed -e 's/frames: 50/frames: 6/' "$src/scenarios/kitti_like.yaml" >"$work/render.yaml"
check render 0 "$noisevo" render "$work/render.yaml" --out "$work/rendered"
check vo_kitti_rendered 0 "$noisevo" vo --kitti "$work/rendered" --seq 00 --init msac --refine ba --out "$work/rendered_est.txt" \
  --report "$work/rendered_report.json"
# --report on the image path too: one entry per pair, each motion the one chained into the poses file.
"$python" - "$work/rendered_report.json" "$work/rendered_est.txt" <<'PY' || fail "vo --kitti --report"
import json, sys
r = json.load(open(sys.argv[1]))
poses = [l for l in open(sys.argv[2]) if l.strip()]
assert r["init"] == "msac" and r["refine"] == "ba" and len(r["pairs"]) == len(poses) - 1, (len(r["pairs"]), len(poses))
assert all(p["success"] and len(p["curr_from_prev"]) == 6 for p in r["pairs"])
PY
/usr/bin/python3 "$src/tests/check_poses.py" vo "$work/rendered/poses/00.txt" "$work/rendered_est.txt" 0.015 0.05 ||
  { echo "FAIL vo --kitti on rendered images: poses off the ground truth"; failures=$((failures + 1)); }
check vo_bad_refine 2 "$noisevo" vo --sequence "$work/seq" --refine everything --out "$work/est3.txt"
expect_stderr vo_bad_refine "--refine: 'everything' is not one of"
[ -e "$work/est3.txt" ] && { echo "FAIL vo_bad_refine left output"; failures=$((failures + 1)); }
check vo_no_sequence 2 "$noisevo" vo --sequence "$work/nowhere" --out "$work/est4.txt"
check estimate_refined 0 "$noisevo" estimate --calib "$work/seq/calib.txt" --matches "$work/seq/matches/000002.csv" --refine ba
grep -q '"motion_covariance"' "$work/out" || { echo "FAIL estimate --refine ba: no covariance"; failures=$((failures + 1)); }

# Exit status, one test per branch (docs/command-line.md). 2: a scenario whose scene cannot give the points it asks
# for (a user error, not an internal one).
printf 'name: impossible\nscene:\n  type: random\n  min_depth_m: 59\n  max_depth_m: 59.5\ntrajectory:\n  frames: 3\n  speed_mps: 100\n' >"$work/impossible.yaml"
check unsatisfiable_scene 2 "$noisevo" simulate "$work/impossible.yaml" --out "$work/impossible"
expect_stderr unsatisfiable_scene "could not supply 1000 points"
[ -e "$work/impossible" ] && { echo "FAIL unsatisfiable_scene left output"; failures=$((failures + 1)); }
# 2: YAML values of the wrong kind anywhere in a sweep or scenario file (a key that is a list, a name that is a map).
printf 'name: x
axes:
  - key: [noise, sigma_px]
    values: [1]
configurations:
  grid: {init: [msac]}
' >"$work/kind.yaml"
check sweep_key_is_a_list 2 "$noisevo" sweep "$work/kind.yaml" --out "$work/kind"
expect_stderr sweep_key_is_a_list "kind.yaml:3"
printf 'name: x
base: {a: 1}
configurations:
  list:
    - {name: [a], init: msac}
' >"$work/kind2.yaml"
check sweep_base_is_a_map 2 "$noisevo" sweep "$work/kind2.yaml" --out "$work/kind2"
expect_stderr sweep_base_is_a_map "kind2.yaml:2"
printf '? [a, b]
: 1
' >"$work/kind3.yaml"
check scenario_key_is_a_list 2 "$noisevo" simulate "$work/kind3.yaml" --out "$work/kind3"
expect_stderr scenario_key_is_a_list "kind3.yaml:1"
# 1: an internal failure, here memory exhausted (a million points under a 300 MB address-space limit): one line,
# and nothing left behind. Not under AddressSanitizer, which cannot run with a limited address space.
if ! ldd "$noisevo" 2>/dev/null | grep -q libasan; then
  printf 'name: big\nscene:\n  points_per_pair: 1000000\ntrajectory:\n  frames: 3\n' >"$work/big.yaml"
  check internal_failure 1 bash -c "ulimit -v 300000; exec \"\$0\" simulate \"\$1\" --out \"\$2\"" "$noisevo" "$work/big.yaml" "$work/big"
  expect_stderr internal_failure "internal failure"
  [ -e "$work/big" ] && { echo "FAIL internal_failure left output"; failures=$((failures + 1)); }
  ls -a "$work" | grep -q '\.big\.partial' && { echo "FAIL internal_failure left a staging folder"; failures=$((failures + 1)); }
fi

check demo 0 "$noisevo" demo --out "$work/demo"
grep -q "wrote" "$work/out" || { echo "FAIL demo does not say where files went"; failures=$((failures + 1)); }

# fit-noise and euroc-stats: bad input is exit 2 with one line naming the file, line or option.
printf 'ul,dv\n' >"$work/empty.csv"
check fit_noise_no_data 2 "$noisevo" fit-noise --stereo "$work/empty.csv" --out "$work/fit.yaml"
expect_stderr fit_noise_no_data "no data lines"
printf 'ul,v\n1,2\n' >"$work/nodv.csv"
check fit_noise_no_dv 2 "$noisevo" fit-noise --stereo "$work/nodv.csv" --out "$work/fit.yaml"
expect_stderr fit_noise_no_dv "nodv.csv:1: no column 'dv'"
printf 'ul,dv\n1,0.1\n2,nan\n' >"$work/nan.csv"
check fit_noise_nan 2 "$noisevo" fit-noise --stereo "$work/nan.csv" --out "$work/fit.yaml"
expect_stderr fit_noise_nan "nan.csv:3: column 'dv'"
printf 'ul,dv\n1,0.1,3\n' >"$work/wide.csv"
check fit_noise_short_line 2 "$noisevo" fit-noise --stereo "$work/wide.csv" --out "$work/fit.yaml"
expect_stderr fit_noise_short_line "wide.csv:2: expected 2 fields"
awk 'BEGIN { print "ul,dv"; for (i = 0; i < 10; i++) print i ",0.1" }' >"$work/few.csv"
check fit_noise_few 2 "$noisevo" fit-noise --stereo "$work/few.csv" --out "$work/fit.yaml"
expect_stderr fit_noise_few "few.csv: fewer than 20"
awk 'BEGIN { print "ul,dv"; for (i = 0; i < 50; i++) print i ",0.25" }' >"$work/flat.csv"
check fit_noise_no_spread 2 "$noisevo" fit-noise --stereo "$work/flat.csv" --out "$work/fit.yaml"
expect_stderr fit_noise_no_spread "flat.csv: fit-noise: the differences have no spread"
[ -e "$work/fit.yaml" ] && { echo "FAIL fit-noise wrote a scenario on bad input"; failures=$((failures + 1)); }
# A known answer: 4000 Laplace differences of per-image scale 0.4 px, 6% gross, a row offset rising 0.87 px per
# 1000 columns (a right-camera roll of -0.05 deg).
awk 'BEGIN { srand(7); b = 0.4 / sqrt(2); print "ul,dv";
  for (i = 0; i < 4000; i++) { u = 1241 * rand();
    if (rand() < 0.06) d = (rand() < 0.5 ? -1 : 1) * (6 + 40 * rand());
    else { e1 = (rand() < 0.5 ? -1 : 1) * -b * log(rand()); e2 = (rand() < 0.5 ? -1 : 1) * -b * log(rand()); d = e1 - e2 }
    printf "%.4f,%.5f\n", u, d - (-0.05 * 3.14159265 / 180) * (u - 607.1928) } }' >"$work/laplace.csv"
check fit_noise_laplace 0 "$noisevo" fit-noise --stereo "$work/laplace.csv" --out "$work/fit.yaml"
grep -q "distribution: laplace" "$work/fit.yaml" || { echo "FAIL fit-noise: expected laplace"; cat "$work/fit.yaml"; failures=$((failures + 1)); }
/usr/bin/python3 - "$work/fit.yaml" <<'PY' || { echo "FAIL fit-noise: the fitted values"; failures=$((failures + 1)); }
import sys, yaml
s = yaml.safe_load(open(sys.argv[1]))
sigma, rate, roll = s["noise"]["sigma_px"], s["outliers"]["rate"], s["calibration_bias"]["right_rotation_deg"][2]
print("fit-noise laplace: s %.3f, rate %.4f, roll %.4f deg" % (sigma, rate, roll))
# s within 5% (3 SE of 3760 Laplace differences' robust scale), rate within 3 binomial SE, roll within 0.005 deg
sys.exit(0 if abs(sigma - 0.4) < 0.02 and abs(rate - 0.06) < 0.012 and abs(roll + 0.05) < 0.005 else 1)
PY
check euroc_no_folder 2 "$noisevo" euroc-stats --euroc "$work"
expect_stderr euroc_no_folder "mav0/cam0: missing (EuRoC ASL layout)"
mkdir -p "$work/eu/mav0/cam0/data" "$work/eu/mav0/cam1/data"
printf '%%YAML:1.0\nintrinsics: [1, 2, 3]\n' >"$work/eu/mav0/cam0/sensor.yaml"
cp "$work/eu/mav0/cam0/sensor.yaml" "$work/eu/mav0/cam1/sensor.yaml"
check euroc_bad_sensor 2 "$noisevo" euroc-stats --euroc "$work/eu"
expect_stderr euroc_bad_sensor "cam0/sensor.yaml: key 'intrinsics': expected 4 numbers"
check euroc_bad_inject 2 "$noisevo" euroc-stats --euroc "$work/eu" --inject twist=1
expect_stderr euroc_bad_inject "--inject: unknown key 'twist'"
check euroc_bad_k1_right 2 "$noisevo" euroc-stats --euroc "$work/eu" --inject k1_right=2
expect_stderr euroc_bad_k1_right "--inject: key 'k1_right' must be in [-1, 1]"
check euroc_k1_left_twice 2 "$noisevo" euroc-stats --euroc "$work/eu" --inject k1_left=0.1,k1_left=0.2
expect_stderr euroc_k1_left_twice "--inject: key 'k1_left' given twice"

finish
