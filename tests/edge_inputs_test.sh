#!/usr/bin/env bash
# Edge inputs that once gave a silent wrong answer, a wrong exit code or an unclear message (issue 28): each must
# now be a failed estimate, or exit 2 with one line naming the option, file or key.
# usage: edge_inputs_test.sh NOISEVO SOURCE_DIR PYTHON
noisevo=$1
src=$2
python=$3
source "$src/tests/lib.sh"

{ sed -e 's/frames: 50/frames: 4/' "$src/scenarios/kitti_like.yaml"; printf 'match_distance:\n  enabled: true\n'; } \
  >"$work/short.yaml"
"$noisevo" simulate "$work/short.yaml" --out "$work/seq" >/dev/null || { echo "FAIL simulate"; exit 1; }
calib="$work/seq/calib.txt"
m="$work/seq/matches/000001.csv"
header=$(head -1 "$m")

# 1. ERODE (and every initialiser) on one row repeated, or on two distinct rows: a failed estimate, never a motion.
{ echo "$header"; for _ in $(seq 200); do sed -n 2p "$m"; done; } >"$work/one_point.csv"
{ echo "$header"; for _ in $(seq 100); do sed -n 2p "$m"; sed -n 3p "$m"; done; } >"$work/two_points.csv"
for f in one_point two_points; do
  for method in erode viso2 ransac msac mlesac amlesac acransac magsacpp; do
    check "degenerate_${f}_$method" 0 "$noisevo" estimate --calib "$calib" --matches "$work/$f.csv" --init "$method"
    "$python" -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(1 if d["success"] else 0)' "$work/out" ||
      fail "degenerate_${f}_$method: reported success on a motion the rows do not determine"
  done
done
check degenerate_message 0 "$noisevo" estimate --calib "$calib" --matches "$work/one_point.csv" --init erode
expect_stderr degenerate_message "degenerate consensus"

# 2. MAGSAC++'s sigma_max and the threshold have documented upper ends.
check sigma_max_huge 2 "$noisevo" estimate --calib "$calib" --matches "$m" --init magsacpp --sigma-max 1000
expect_stderr sigma_max_huge "--sigma-max: must be in (0, 30] px"
check sigma_max_top 0 "$noisevo" estimate --calib "$calib" --matches "$m" --init magsacpp --sigma-max 30
"$python" - "$work/out" <<'PY' || fail "sigma_max 30: the motion must still be forward (t_z < 0)"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["success"] and d["t"][2] < -0.5, d["t"]
PY
check threshold_huge 2 "$noisevo" estimate --calib "$calib" --matches "$m" --threshold 1e6
expect_stderr threshold_huge "--threshold: must be in (0, 100] px"

# 3. --image-size: whole numbers in range, no wrap-around.
for size in 4294967297x376 1241x4294967672 2147483648x376 0x376 -5x376 1241x 1241x376x2 12.5x376; do
  check "image_size_$size" 2 "$noisevo" estimate --calib "$calib" --matches "$m" --image-size "$size"
  expect_stderr "image_size_$size" "--image-size"
done
check image_size_ok 0 "$noisevo" estimate --calib "$calib" --matches "$m" --image-size 1241x376

# 4. Repeated inputs are refused, never "the last one wins".
{ echo "$header,ul"; tail -n +2 "$m" | sed 's/$/,1/'; } >"$work/repeated_column.csv"
check repeated_column 2 "$noisevo" estimate --calib "$calib" --matches "$work/repeated_column.csv"
expect_stderr repeated_column "repeated_column.csv:1: header names column 'ul' twice"
{ cat "$calib"; grep '^P1' "$calib"; } >"$work/calib_twice.txt"
check repeated_p1 2 "$noisevo" estimate --calib "$work/calib_twice.txt" --matches "$m"
expect_stderr repeated_p1 "calib_twice.txt:3: P1 is given twice (first on line 2)"
sweep() { printf '%s\n' "$@" >"$work/s.yaml"; }
sweep "trials: 1" "overrides:" "  noise.sigma_px: 1" "  noise.sigma_px: 2" "configurations: {list: [{init: msac}]}"
check repeated_override 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr repeated_override "s.yaml:4: override key 'noise.sigma_px': overlaps 'noise.sigma_px' (line 3)"
sweep "trials: 1" "axes:" "  - {key: noise.sigma_px, values: [1, 2]}" "  - {key: noise.sigma_px, values: [3]}" \
  "configurations: {list: [{init: msac}]}"
check repeated_axis 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr repeated_axis "s.yaml:4: axis key 'noise.sigma_px': overlaps 'noise.sigma_px'"
sweep "trials: 1" "overrides: {noise: {sigma_px: 1}}" "axes:" "  - {key: noise.sigma_px, values: [1, 2]}" \
  "configurations: {list: [{init: msac}]}"
check axis_inside_override 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr axis_inside_override "axis key 'noise.sigma_px': overlaps 'noise'"
[ -e "$work/s_out" ] && fail "a refused sweep left output"
# null is how noisevo writes inf (options --json): a number key reads it back as inf, and its range decides.
sweep "trials: 1" "configurations: {list: [{init: acransac, refine: none, acransac_max_threshold: null}]}"
check null_is_inf 0 "$noisevo" sweep "$work/s.yaml" --out "$work/null_out"
grep -q ",acransac+propagated~adaptive/none," "$work/null_out/summary.csv" || fail "null_is_inf: not the default configuration"
sweep "trials: 1" "configurations: {list: [{init: msac, threshold: null}]}"
check null_threshold 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr null_threshold "--threshold: must be in (0, 100] px"
# A protocol: one of the named ones, once; a sweep key too.
check protocol_unknown 2 "$noisevo" estimate --calib "$calib" --matches "$m" --protocol bogus
expect_stderr protocol_unknown "--protocol: 'bogus' is not one of paper, paper_noise"
sweep "trials: 1" "configurations: {list: [{init: msac, protocol: bogus}]}"
check protocol_unknown_sweep 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr protocol_unknown_sweep "configuration key 'protocol': 'bogus' is not one of paper, paper_noise"
sweep "trials: 1" "configurations: {list: [{init: msac, refine: ba, protocol: paper}]}"
check protocol_sweep 0 "$noisevo" sweep "$work/s.yaml" --out "$work/protocol_out"
grep -q ",msac/ba:paper," "$work/protocol_out/summary.csv" || fail "protocol_sweep: not named msac/ba:paper"
"$python" -c "import json,sys; p=json.load(open(sys.argv[1]))['configuration_protocols']['msac/ba:paper']; assert p == {'protocol': 'paper', 'set': {'adaptive': 'false', 'residual_noise': 'isotropic', 'classification': 'paper'}}, p" "$work/protocol_out/manifest.json" || fail "protocol_sweep: manifest.json's configuration_protocols"

# 5. euroc-stats --cut, and fit-noise --cut: a positive, finite number of px, checked before any file is read.
for cut in 0 -1 nan inf 1e9; do
  check "euroc_cut_$cut" 2 "$noisevo" euroc-stats --euroc "$work" --cut "$cut"
  expect_stderr "euroc_cut_$cut" "--cut: must be a number of px in (0, 1000]"
done
check euroc_inject_twice 2 "$noisevo" euroc-stats --euroc "$work" --inject k1=0.01,k1=0.02
expect_stderr euroc_inject_twice "--inject: key 'k1' given twice"
check euroc_inject_huge 2 "$noisevo" euroc-stats --euroc "$work" --inject roll_deg=90
expect_stderr euroc_inject_huge "must be in [-10, 10] deg"
# EuRoC sensor.yaml (found by fuzzing): a T_BS that is a scalar, a repeated key, a resolution beyond int.
mkdir -p "$work/eu/mav0/cam0/data" "$work/eu/mav0/cam1/data"
sensor() { printf '%%YAML:1.0\nintrinsics: [458.6, 457.3, 367.2, 248.4]\ndistortion_coefficients: [0, 0, 0, 0]\n%s\n' "$1" \
  >"$work/eu/mav0/cam0/sensor.yaml"; cp "$work/eu/mav0/cam0/sensor.yaml" "$work/eu/mav0/cam1/sensor.yaml"; }
sensor $'resolution: [752, 480]\nT_BS: 4'
check euroc_t_bs_scalar 2 "$noisevo" euroc-stats --euroc "$work/eu"
expect_stderr euroc_t_bs_scalar "cam0/sensor.yaml: key 'T_BS': expected a map with 'data'"
sensor $'resolution: [752, 480]\nresolution: [10, 10]'
check euroc_repeated_key 2 "$noisevo" euroc-stats --euroc "$work/eu"
expect_stderr euroc_repeated_key "cam0/sensor.yaml:5: key 'resolution' given twice"
sensor $'resolution: [1e300, 480]'
check euroc_resolution_huge 2 "$noisevo" euroc-stats --euroc "$work/eu"
expect_stderr euroc_resolution_huge "key 'resolution': two whole numbers of px in [1, 100000]"
check euroc_vo_first 2 "$noisevo" euroc-stats --euroc "$work" --vo bogus/ba
expect_stderr euroc_vo_first "--vo: 'bogus/ba': not a configuration name"
# A name as results write it: one that results never write (a part out of order) is refused too.
check euroc_vo_order 2 "$noisevo" euroc-stats --euroc "$work" --vo msac/ba@ceres:paper
expect_stderr euroc_vo_order "--vo: 'msac/ba@ceres:paper': not a configuration name"

# 7. and 11. and 14. and 15. fit-noise.
"$python" - "$work/dv.csv" <<'PY'
import random, sys
random.seed(3)
with open(sys.argv[1], "w") as f:
    f.write("dv,ul\n")
    for i in range(3000):
        f.write("%.5f,%.1f\n" % (random.gauss(0, 0.4), random.uniform(0, 1240)))
PY
check fit_noise_ok 0 "$noisevo" fit-noise --stereo "$work/dv.csv" --out "$work/fit.yaml"
for cut in inf nan 0 -2; do
  check "fit_noise_cut_$cut" 2 "$noisevo" fit-noise --stereo "$work/dv.csv" --out "$work/fit_bad.yaml" --cut "$cut"
  expect_stderr "fit_noise_cut_$cut" "--cut: must be a number of px in (0, 1000]"
done
[ -e "$work/fit_bad.yaml" ] && fail "a refused fit-noise wrote its scenario"
check fit_noise_name_newline 2 "$noisevo" fit-noise --stereo "$work/dv.csv" --out "$work/fit_bad.yaml" --name $'two\nlines'
expect_stderr fit_noise_name_newline "--name: must be one line of text"
check fit_noise_note_newline 2 "$noisevo" fit-noise --stereo "$work/dv.csv" --out "$work/fit_bad.yaml" --note $'a\rb'
expect_stderr fit_noise_note_newline "--note: must be one line of text"
check fit_noise_name_ok 0 "$noisevo" fit-noise --stereo "$work/dv.csv" --out "$work/fit_named.yaml" --name "street 06"
check fit_noise_named_simulates 0 "$noisevo" simulate "$work/fit_named.yaml" --out "$work/fit_named_seq"
mkdir -p "$work/a_folder"
check fit_noise_out_folder 2 "$noisevo" fit-noise --stereo "$work/dv.csv" --out "$work/a_folder"
expect_stderr fit_noise_out_folder "a_folder: is a folder; give the path of a file to write"
{ printf '\xef\xbb\xbf'; cat "$work/dv.csv"; } >"$work/bom.csv"
check fit_noise_bom 0 "$noisevo" fit-noise --stereo "$work/bom.csv" --out "$work/fit_bom.yaml"
diff <(grep -v -e '^#' -e '^description' "$work/fit.yaml") <(grep -v -e '^#' -e '^description' "$work/fit_bom.yaml") \
  >/dev/null || fail "fit_noise_bom: a byte-order mark changed the fit"
{ echo "dv,dv"; tail -n +2 "$work/dv.csv"; } >"$work/dv_twice.csv"
check fit_noise_repeated_column 2 "$noisevo" fit-noise --stereo "$work/dv_twice.csv" --out "$work/fit_bad.yaml"
expect_stderr fit_noise_repeated_column "dv_twice.csv:1: header names column 'dv' twice"
# No Ceres log on the terminal, whatever the fit does.
grep -q "InitGoogleLogging\|WARNING" "$work/err" && fail "Ceres' log reached stderr"

# 8. evaluate: no segment is no score.
"$noisevo" vo --sequence "$work/seq" --out "$work/est.txt" >/dev/null 2>&1
check evaluate_no_segment 2 "$noisevo" evaluate --gt "$work/seq/poses.txt" --est "$work/est.txt"
expect_stderr evaluate_no_segment "--lengths 'kitti': the 3.00 m path holds no segment of these lengths"
check evaluate_short 0 "$noisevo" evaluate --gt "$work/seq/poses.txt" --est "$work/est.txt" --lengths 1,1000
"$python" - "$work/out" <<'PY' || fail "evaluate: a length without a segment must report null"
import json, sys
d = json.load(open(sys.argv[1]))
long = [p for p in d["per_length"] if p["length_m"] == 1000][0]
assert long["segments"] == 0 and long["t_err_percent"] is None and long["r_err_deg_per_m"] is None, long
assert d["segments"] > 0 and d["t_err_percent"] > 0
PY

# 12. PROSAC without a ranking can never succeed: exit 2.
cut -d, -f1-18 "$m" >"$work/no_distance.csv"
check prosac_no_distance 2 "$noisevo" estimate --calib "$calib" --matches "$work/no_distance.csv" --sampling prosac
expect_stderr prosac_no_distance "--sampling prosac: 1000 of 1000 rows have no descriptor distance"
check prosac_with_distance 0 "$noisevo" estimate --calib "$calib" --matches "$m" --sampling prosac

# 13. One configuration limit however the configurations are written.
"$python" -c '
print("trials: 1\nconfigurations:\n  list:")
for i in range(10001): print("    - {init: msac, name: c%d}" % i)' >"$work/many.yaml"
check many_configurations_list 2 "$noisevo" sweep "$work/many.yaml" --check
expect_stderr many_configurations_list "more than 10000 configurations"

# 14. Messages that name the key, the option and the value.
sweep "trials: 1.5" "configurations: {list: [{init: msac}]}"
check sweep_trials_type 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr sweep_trials_type "s.yaml:1: key 'trials': expects a whole number in [1, 1000000], got '1.5'"
sweep "trials: 1" "seed: -1" "configurations: {list: [{init: msac}]}"
check sweep_seed_negative 2 "$noisevo" sweep "$work/s.yaml" --out "$work/s_out"
expect_stderr sweep_seed_negative "s.yaml:2: key 'seed': expects a whole number in [0, 2^64), got '-1'"
check sweep_check_ok 0 "$noisevo" sweep "$src/scenarios/sweeps/demo.yaml" --check
grep -q "2 cells x 10 configurations x 50 trials; valid" "$work/out" || fail "sweep --check: its summary line"
check iterations_exponent 2 "$noisevo" estimate --calib "$calib" --matches "$m" --iterations 1e3
expect_stderr iterations_exponent "--iterations: '1e3' is not a whole number"
check seed_negative 2 "$noisevo" estimate --calib "$calib" --matches "$m" --seed -1
expect_stderr seed_negative "--seed"
check simulate_seed_negative 2 "$noisevo" simulate "$work/short.yaml" --out "$work/neg" --seed -3
# Found by fuzzing: a calibration error of .inf was accepted (and the scenario written back was refused).
printf 'calibration_bias: {k1: +.INF}\n' >"$work/k1_inf.yaml"
check calibration_bias_inf 2 "$noisevo" simulate "$work/k1_inf.yaml" --out "$work/k1_inf"
expect_stderr calibration_bias_inf "calibration_bias.k1"
check sprt_tiny_threshold 0 "$noisevo" estimate --calib "$calib" --matches "$m" --sprt --threshold 1e-9
expect_stderr sprt_tiny_threshold "SPRT rejected all"
# The residual's noise model (issue 25): a value out of its names, and propagated where it has no meaning.
check residual_noise_bogus 2 "$noisevo" estimate --calib "$calib" --matches "$m" --residual-noise bogus
expect_stderr residual_noise_bogus "--residual-noise: 'bogus' is not one of isotropic, propagated"
check residual_noise_erode 2 "$noisevo" estimate --calib "$calib" --matches "$m" --residual-noise propagated --init erode
expect_stderr residual_noise_erode "--residual-noise: propagated applies to the hypothesise-and-test scorers, not erode"
check residual_noise_echo 0 "$noisevo" estimate --calib "$calib" --matches "$m" --residual-noise propagated --refine motion
grep -q '"residual_noise": "propagated"' "$work/out" || fail "estimate --residual-noise propagated: not echoed in the JSON"
# 15. Issue 37: answers that looked like successes, flags accepted and ignored, messages.
# A gap in a sequence folder's matches is named, with or without poses.txt; never the end of the sequence.
cp -r "$work/seq" "$work/gap" && rm "$work/gap/matches/000002.csv"
check vo_gap 2 "$noisevo" vo --sequence "$work/gap" --out "$work/gap_est.txt"
expect_stderr vo_gap "matches/000002.csv: missing"
rm "$work/gap/poses.txt"
check vo_gap_no_truth 2 "$noisevo" vo --sequence "$work/gap" --out "$work/gap_est.txt"
expect_stderr vo_gap_no_truth "matches/000002.csv: missing"
[ -e "$work/gap_est.txt" ] && fail "vo_gap: a poses file was written"
# Seeds past 2^64 - 1 are refused on every command, never clamped (two seeds would collide).
for cmd in estimate vo simulate twin; do
  case $cmd in
    estimate) args=(estimate --calib "$calib" --matches "$m") ;;
    vo) args=(vo --sequence "$work/seq" --out "$work/est_seed.txt") ;;
    simulate) args=(simulate "$work/short.yaml" --out "$work/seed_sim") ;;
    twin) args=(twin --sequence "$work/seq" --out "$work/seed_twin") ;;
  esac
  for seed in 18446744073709551616 99999999999999999999999; do
    check "seed_overflow_$cmd" 2 "$noisevo" "${args[@]}" --seed "$seed"
    expect_stderr "seed_overflow_$cmd" "--seed: '$seed' is out of range"
  done
done
check seed_top 0 "$noisevo" estimate --calib "$calib" --matches "$m" --seed 18446744073709551615
check trials_huge 2 "$noisevo" twin --sequence "$work/seq" --out "$work/bad_twin" --trials 99999999999
expect_stderr trials_huge "--trials: '99999999999' is not in range"
# vo: one source, and no flag that only another source reads.
check vo_two_sources 2 "$noisevo" vo --sequence "$work/seq" --kitti "$work" --seq 06 --out "$work/est2.txt"
expect_stderr vo_two_sources "give one of --sequence"
check vo_first_with_sequence 2 "$noisevo" vo --sequence "$work/seq" --first 1 --last 2 --out "$work/est2.txt"
expect_stderr vo_first_with_sequence "--first: applies to --kitti and --tsukuba"
check vo_frontend_flag_with_sequence 2 "$noisevo" vo --sequence "$work/seq" --akaze-threshold 0.01 --out "$work/est2.txt"
expect_stderr vo_frontend_flag_with_sequence "--akaze-threshold: applies to --kitti and --tsukuba"
# The stereo patch test's bound: a correlation, so [0, 1] (0: off), named.
for v in 1.5 -0.1 nan; do
  check "stereo_ncc_range_$v" 2 "$noisevo" matches --kitti "$work" --seq 06 --out "$work/ncc_out" --min-stereo-ncc "$v"
  expect_stderr "stereo_ncc_range_$v" "--min-stereo-ncc: must be in [0, 1] (0: off)"
done
# An option given a value where the method makes it meaningless is refused, never ignored (the table's
# applicability); its default given back is accepted anywhere.
check threshold_default_mlesac 0 "$noisevo" estimate --calib "$calib" --matches "$m" --init mlesac --threshold 2
check threshold_mlesac 2 "$noisevo" estimate --calib "$calib" --matches "$m" --init mlesac --threshold 3
expect_stderr threshold_mlesac "--threshold: applies to init ransac msac erode viso2, or with sprt=true; not to init mlesac"
check threshold_mlesac_sprt 0 "$noisevo" estimate --calib "$calib" --matches "$m" --init mlesac --threshold 3 --sprt
check window_with_ba 2 "$noisevo" estimate --calib "$calib" --matches "$m" --refine ba --window 3
expect_stderr window_with_ba "--window: applies to refine window window_noise; not to refine ba"
for method in erode viso2; do
  # adaptive=false (the default, true, given back is accepted: below)
  for opt in --adaptive=false "--solver lambdatwist"; do
    name=${opt%% *}; name=${name%%=*}
    check "inapplicable_${method}_$name" 2 "$noisevo" estimate --calib "$calib" --matches "$m" --init $method $opt
    expect_stderr "inapplicable_${method}_$name" "$name: applies to init hypothesise-and-test; not to init $method"
  done
  check "default_adaptive_${method}" 0 "$noisevo" estimate --calib "$calib" --matches "$m" --init $method --adaptive
done
check confidence_without_adaptive 2 "$noisevo" estimate --calib "$calib" --matches "$m" --adaptive=false --confidence 0.99
expect_stderr confidence_without_adaptive "--confidence: applies to init hypothesise-and-test, with adaptive=true; not with adaptive=false"
check stopping_without_adaptive 2 "$noisevo" estimate --calib "$calib" --matches "$m" --adaptive=false --stopping exact
expect_stderr stopping_without_adaptive "--stopping: applies to init hypothesise-and-test, with adaptive=true; not with adaptive=false"
check confidence_with_adaptive 0 "$noisevo" estimate --calib "$calib" --matches "$m" --adaptive --confidence 0.99
check confidence_by_default 0 "$noisevo" estimate --calib "$calib" --matches "$m" --confidence 0.99  # adaptive is the default
# ERODE's --iterations is its optimiser's cap (CONVENTIONS.md's flag, the report's iterations): it takes effect.
check erode_iterations 0 "$noisevo" estimate --calib "$calib" --matches "$m" --init erode --iterations 3
"$python" -c 'import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d["iterations"] <= 3 else 1)' "$work/out" ||
  fail "erode_iterations: --iterations 3 did not cap ERODE's optimiser"
check erode_iterations_conflict 2 "$noisevo" estimate --calib "$calib" --matches "$m" --init erode --iterations 3 \
  --erode-max-iterations 5
expect_stderr erode_iterations_conflict "iterations: with erode it is the optimiser's cap"
# An empty value after '=' is refused (it once meant true for a bool); the help names each bool's own flag.
check bool_empty 2 "$noisevo" estimate --calib "$calib" --matches "$m" --lo=
expect_stderr bool_empty "--lo: an empty value"
"$noisevo" estimate --help | grep -q -- "--motion_covariance" && fail "estimate --help names --motion_covariance"
"$noisevo" estimate --help | grep -q -- "--motion-covariance=true|false" || fail "estimate --help: --motion-covariance=true|false"
check motion_covariance_false 0 "$noisevo" estimate --calib "$calib" --matches "$m" --motion-covariance=false
# Messages.
check unknown_subcommand 2 "$noisevo" frobnicate
expect_stderr unknown_subcommand "'frobnicate' is not a subcommand"
printf '%s\n' "1 0 0 0 0 1 0 0 0 0 1 0" "1 0 0 0 0 1 0 0 0 0 1 0" "1 0 0 0 0 1 0 0 0 0 1 0" >"$work/still.txt"
check evaluate_stationary 2 "$noisevo" evaluate --gt "$work/still.txt" --est "$work/still.txt" --lengths 1
expect_stderr evaluate_stationary "does not move"
grep -q "lengths 0" "$work/err" && fail "evaluate_stationary: suggests zero lengths"
# A KITTI metric over lengths shorter than a step is null, with the reason (a 1-pair sequence).
mkdir -p "$work/one/matches" && cp "$calib" "$work/seq/scenario.yaml" "$work/one/" &&
  cp "$work/seq/matches/000001.csv" "$work/one/matches/" && head -2 "$work/seq/poses.txt" >"$work/one/poses.txt"
check vo_one_pair 0 "$noisevo" vo --sequence "$work/one" --out "$work/one_est.txt" --report "$work/one.json"
"$python" - "$work/one.json" <<'PY' || fail "vo_one_pair: a KITTI metric over lengths shorter than its one step"
import json, sys
a = json.load(open(sys.argv[1]))["against_truth"]
assert a["kitti_t_err_percent"] is None and a["kitti_segments"] == 0 and "step" in a["kitti_null_reason"], a
assert a["trans_err_mm_ci95"] is None, a  # one pair: no CI
PY
grep -q "KITTI metric: none" "$work/out" || fail "vo_one_pair: the terminal should say the KITTI metric is none"
# A sweep of one trial has no CI: nan in summary.csv, never a zero-width interval around the mean.
sweep "name: one" "base: $src/scenarios/kitti_like.yaml" "trials: 1" "overrides: {trajectory.frames: 3, scene.points_per_pair: 200}" \
  "configurations: {list: [{init: msac, refine: motion}]}"
check sweep_one_trial 0 "$noisevo" sweep "$work/s.yaml" --out "$work/one_trial"
"$python" - "$work/one_trial/summary.csv" <<'PY' || fail "sweep_one_trial: a CI from one trial"
import csv, math, sys
row = next(csv.DictReader(open(sys.argv[1])))
assert math.isnan(float(row["trans_err_m_ci95_lo"])) and math.isnan(float(row["bias_e_tx_ci95"])), row
assert math.isfinite(float(row["trans_err_m_mean"])), row
PY
# Staged folders of a killed run are removed by the next run of the same output.
# A live run's (this shell's process id: alive) is never touched, however old.
mkdir -p "$work/.killed_out.partial-999999999-0" "$work/.killed_out.partial-$$-0"
check simulate_cleans_partial 0 "$noisevo" simulate "$work/short.yaml" --out "$work/killed_out"
[ -e "$work/.killed_out.partial-999999999-0" ] && fail "simulate left a dead run's staging folder"
[ -e "$work/.killed_out.partial-$$-0" ] || fail "simulate removed a live run's staging folder"

finish
