#!/usr/bin/env bash
# noisevo twin (docs/real-sequences.md#the-twin). usage: twin_test.sh NOISEVO SOURCE_DIR PYTHON
# 1. A simulated sequence's twin (no data needed): twin.yaml is a scenario `noisevo simulate` accepts and simulates
#    exactly the twin's trial 0; the command's bad inputs exit 2 naming the flag.
# 2. The real KITTI 06 frames 0-6 of ../shared/data (skipped without it, failed in CI): a noiseless twin gives the
#    ground-truth motion exactly for every configuration; a noisy one writes every output.
noisevo=$1
src=$2
python=$3
source "$src/tests/lib.sh"

# --- 1. the twin of a simulated sequence
cat >"$work/base.yaml" <<'YAML'
name: twin_base
seed: 3
trajectory: {frames: 12}
scene: {points_per_pair: 300}
noise: {distribution: laplace, sigma_px: 0.4}
outliers: {rate: 0.15}
tracks: {mean_length: 4}
YAML
check simulate_base 0 "$noisevo" simulate "$work/base.yaml" --out "$work/base"
check twin_of_simulated 0 "$noisevo" twin --sequence "$work/base" --out "$work/tw" --trials 3 --configs msac/ba,msac/motion \
  --calibration none --threads 2
for f in twin.yaml twin_points.csv poses.txt comparison.csv ranking.csv twin.json twin_real_vs_twin.svg \
  real_poses/msac-ba.txt real_poses/msac-motion.txt; do
  [ -s "$work/tw/$f" ] || fail "twin wrote no $f"
done
# The rig's image size is the sequence's (scenario.yaml), as vo --sequence reads it, not calib.txt's 2 cx x 2 cy.
grep -q "width: 1241" "$work/tw/twin.yaml" && grep -q "height: 376" "$work/tw/twin.yaml" ||
  fail "twin.yaml's rig is not the sequence's 1241 x 376"
head -1 "$work/tw/comparison.csv" | grep -q '^config,real_trans_err_mm,real_rot_err_deg,twin_trans_err_mm,twin_trans_err_mm_ci95,twin_rot_err_deg,.*,real_poses,twin_truth_trans_err_mm,twin_truth_rot_err_deg$' ||
  fail "comparison.csv header: $(head -1 "$work/tw/comparison.csv")"
# The same on one thread: the same bytes (every draw is seeded from (seed, frame, trial), whatever thread runs it).
check twin_one_thread 0 "$noisevo" twin --sequence "$work/base" --out "$work/tw1" --trials 3 --configs msac/ba,msac/motion \
  --calibration none --threads 1
for f in comparison.csv ranking.csv twin.yaml twin_points.csv; do
  cmp -s "$work/tw/$f" "$work/tw1/$f" || fail "twin: $f differs between 2 threads and 1"
done
# twin.yaml is the twin: simulated by `noisevo simulate`, MSAC + BA gives trial 0's error (up to the matches
# files' rounding).
check simulate_twin 0 "$noisevo" simulate "$work/tw/twin.yaml" --out "$work/twsim"
check vo_on_twin 0 "$noisevo" vo --sequence "$work/twsim" --init msac --refine ba --out "$work/twsim.txt" --report "$work/twsim.json"
"$python" - "$work/tw/twin.json" "$work/twsim.json" <<'PY' || fail "noisevo simulate twin.yaml is not the twin's trial 0"
import json, sys
twin = json.load(open(sys.argv[1]))
vo = json.load(open(sys.argv[2]))
a = twin["configs"]["msac/ba"]["twin_truth_trans_err_mm"][0]  # against the twin's exact truth
b = vo["against_truth"]["trans_err_mm_mean"]
assert abs(a - b) < 1e-5 * a, (a, b)  # matches files keep 1e-6 px; another trial would differ by percents
# The twin of a Laplace sequence finds a Laplace-like noise of about its sigma (sim/eval/twin_fit.h; the unit test
# checks the family itself on more rows).
n = twin["noise"]
assert 0.3 < n["sigma_px"] < 0.5, n
PY
# The gap study against a reference scenario: the reference's row and one row per factor, for every configuration.
check twin_factors 0 "$noisevo" twin --sequence "$work/base" --out "$work/twf" --trials 2 --configs msac/ba \
  --calibration none --reference "$src/scenarios/kitti_like.yaml"
"$python" - "$work/twf/factors.csv" <<'PY' || fail "factors.csv"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
names = [r["variant"] for r in rows]
assert names == ["reference"] + ["twin_with_reference_" + f for f in
                                 ("noise", "calibration", "outliers", "rows", "depth")] + ["twin_without_tracks"], names
ref = rows[0]
for r in rows:
    assert r["config"] == "msac/ba" and float(r["trans_err_mm"]) > 0, r
    # A share of a gap is defined where the gap's 95% CI excludes 0, and is empty (n/a) where it does not.
    gap = float(r["twin_trans_err_mm"]) - float(ref["trans_err_mm"])
    assert r["share_of_gap"] == "" or math.isfinite(float(r["share_of_gap"])), r
    if r["share_of_gap"] == "" and r is not ref:
        assert abs(gap) <= 2 * float(ref["trans_err_mm_ci95"]) + 1e-9 or not math.isfinite(gap), r
PY
# The twin's own scenario as the reference: every factor is the twin itself (the same numbers), and the gap,
# zero, has no shares ("n/a" on the terminal, empty in factors.csv), nothing like -nan% or inf.
check twin_self_reference 0 "$noisevo" twin --sequence "$work/base" --out "$work/twself" --trials 2 --configs msac/ba \
  --calibration none --reference "$work/twf/twin.yaml"
grep -q "nan\|inf" "$work/twself/factors.csv" && fail "twin_self_reference: factors.csv has nan or inf"
grep -q "(n/a)" "$work/out" || fail "twin_self_reference: the terminal should say n/a for a zero gap"
"$python" - "$work/twself/factors.csv" "$work/twself/comparison.csv" <<'PY' || fail "twin_self_reference factors"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
twin = float(next(csv.DictReader(open(sys.argv[2])))["twin_truth_trans_err_mm"])  # the factors' truth is exact
names = [r["variant"] for r in rows]
assert "twin_with_reference_depth" in names, names  # its own points scene: the depth factor is defined
for r in rows:
    if r["variant"] != "twin_without_tracks":
        assert abs(float(r["trans_err_mm"]) - twin) < 1e-3, (r, twin)  # the twin itself, unchanged
    assert r["share_of_gap"] == "", r
PY
# --from: another twin's noise and calibration on this sequence's geometry, refitting neither. Known answer: a
# twin taken --from a twin of the same frames is that twin, byte for byte (its noise, its calibration, its runs).
check twin_from_itself 0 "$noisevo" twin --sequence "$work/base" --out "$work/twfrom" --trials 3 --configs msac/ba,msac/motion \
  --threads 2 --from "$work/tw"
for f in comparison.csv ranking.csv twin.yaml twin_points.csv; do
  cmp -s "$work/tw/$f" "$work/twfrom/$f" || fail "twin --from its own twin: $f differs"
done
grep -q "noise from $work/tw" "$work/out" || fail "twin --from: the terminal should say where the noise is from"
# --validate: each part's twin, fitted on it, predicts every part (validation.csv: configs x parts x parts rows).
check twin_validate 0 "$noisevo" twin --sequence "$work/base" --out "$work/twv" --trials 3 --configs msac/ba,msac/motion \
  --calibration none --threads 2 --validate halves
"$python" - "$work/twv/validation.csv" "$work/twv" <<'PY' || fail "twin --validate halves"
import csv, math, os, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2 * 2 * 2, len(rows)
assert {(r["fitted_frames"], r["predicted_frames"]) for r in rows} == {("0-5", "0-5"), ("0-5", "5-11"), ("5-11", "0-5"), ("5-11", "5-11")}
for r in rows:
    assert r["in_sample"] == ("1" if r["fitted_frames"] == r["predicted_frames"] else "0"), r
    # A simulated sequence is what its twin models (Laplace 0.4 px, 15% outliers): a prediction within 2x of it
    # on either part, in or out of sample (11 pairs, 3 trials: loose, but a part rebased wrongly gives 3-10x).
    assert 0.5 < float(r["twin_over_real"]) < 2, r
    assert math.isclose(float(r["twin_trans_err_mm"]) / float(r["real_trans_err_mm"]), float(r["twin_over_real"]), rel_tol=1e-3), r
for part in ("0-5", "5-11", "5-11_from_0-5", "0-5_from_5-11"):
    assert os.path.isfile(os.path.join(sys.argv[2], "parts", part, "twin.yaml")), part
PY
# A part's twin puts its rows where the real rows are: the twin of frames 5-11, simulated, has pair 1's rows at
# real pair 6's image positions (within the 0.4 px noise; the part's poses are rebased to its first frame, as its
# world points are: without it they land metres away, tens of px).
check simulate_part 0 "$noisevo" simulate "$work/twv/parts/5-11/twin.yaml" --out "$work/twvsim"
"$python" - "$work/twvsim/matches/000001.csv" "$work/base/matches/000006.csv" <<'PY' || fail "a part's twin is not where its frames are"
import csv, statistics, sys
sim = [r for r in csv.DictReader(open(sys.argv[1])) if r["kind"] == "none"]
real = [(float(r["ul_prev"]), float(r["v_prev"])) for r in csv.DictReader(open(sys.argv[2]))]
near = [min((float(r["ul_prev"]) - u) ** 2 + (float(r["v_prev"]) - v) ** 2 for u, v in real) ** 0.5 for r in sim]
assert len(sim) > 100 and statistics.median(near) < 2.0, (len(sim), statistics.median(near))
PY
# The physical calibration (sim/eval/calibration_fit.h), a known answer: a sequence simulated with a border term of
# 2 px and a right principal point 0.5 px off. The rows, each pair's motion free, give both back within their CIs;
# --calibration physical puts the kept model's values into twin.yaml (the step scale still fitted).
cat >"$work/biased.yaml" <<'YAML'
name: twin_biased
seed: 5
trajectory: {frames: 13}
scene: {points_per_pair: 400}
noise: {sigma_px: 0.4}
outliers: {rate: 0.1}
calibration_bias: {border_disparity_px: 2.0, right: {cx_px: 0.5}}
YAML
check simulate_biased 0 "$noisevo" simulate "$work/biased.yaml" --out "$work/biased"
check twin_physical 0 "$noisevo" twin --sequence "$work/biased" --out "$work/twp" --trials 2 --configs msac/ba \
  --calibration physical --threads 2
grep -q "physical calibration (from the rows" "$work/out" || fail "twin: the terminal should give the physical calibration"
"$python" - "$work/twp/twin.json" "$work/twp/twin.yaml" <<'PY' || fail "twin: the physical calibration of a known bias"
import json, sys, yaml
j = json.load(open(sys.argv[1]))["calibration"]
assert j["mode"] == "physical", j["mode"]
p = j["physical"]
c = {x["name"]: x for x in p["candidates"]}
both = c["offset+border"]["whole"]
for key, truth in (("right_cx_px", 0.5), ("border_disparity_px", 2.0)):
    lo, hi = both[key]["ci95"]
    half = hi - lo
    assert lo - half / 2 < truth < hi + half / 2, (key, both[key])
assert c["offset+border"]["stable"], c["offset+border"]
# The border alone cannot explain an offset too: the model kept has both.
assert p["kept"].startswith("offset+border"), p["kept"]
bias = yaml.safe_load(open(sys.argv[2]))["calibration_bias"]
kept = c[p["kept"]]["whole"]
assert abs(bias["border_disparity_px"] - kept["border_disparity_px"]["value"]) < 1e-9, bias
assert abs(bias["right"]["cx_px"] - kept["right_cx_px"]["value"]) < 1e-9, bias
PY
# Bad inputs: exit 2, one line naming the flag; nothing written.
check trials_1 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --trials 1
expect_stderr trials_1 "--trials"
check config_not_init_refine 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --configs msac
expect_stderr config_not_init_refine "--configs: 'msac'"
check config_unknown_init 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --configs nosac/ba
expect_stderr config_unknown_init "--configs: 'nosac/ba'"
check config_twice 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --configs msac/ba,msac/ba
expect_stderr config_twice "given twice"
check calibration_unknown 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --calibration guess
expect_stderr calibration_unknown "--calibration"
check cut_zero 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --cut 0
expect_stderr cut_zero "--cut"
check both_inputs 2 "$noisevo" twin --sequence "$work/base" --kitti "$work" --seq 00 --out "$work/bad"
expect_stderr both_inputs "one of them"
check first_with_sequence 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --last 5
expect_stderr first_with_sequence "--first/--last"
check validate_one 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --validate 1
expect_stderr validate_one "--validate: '1'"
check validate_word 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --validate thirds
expect_stderr validate_word "--validate: 'thirds'"
check validate_short_parts 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --validate 3 --calibration none
expect_stderr validate_short_parts "--validate: 11 pairs make parts of fewer than 5 pairs"
check from_not_a_twin 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --from "$work/base"
expect_stderr from_not_a_twin "--from: $work/base/twin.yaml: not found"
check from_noiseless 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --from "$work/tw" --noiseless
expect_stderr from_noiseless "--from: not with --noiseless"
check from_and_validate 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --from "$work/tw" --validate halves
expect_stderr from_and_validate "--validate: not with --from"
# A twin folder whose ground-truth error model is not two finite numbers >= 0 is refused, naming its file.
cp -r "$work/tw" "$work/tw_badjson"
"$python" - "$work/tw_badjson/twin.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["truth_error"]["trans_sd_mm"] = -1
json.dump(j, open(sys.argv[1], "w"))
PY
check from_bad_truth_error 2 "$noisevo" twin --sequence "$work/base" --out "$work/bad" --from "$work/tw_badjson"
expect_stderr from_bad_truth_error "twin.json: truth_error is not two finite numbers >= 0"
mkdir -p "$work/nogt/matches" && cp "$work/base/calib.txt" "$work/nogt/" && cp "$work/base/matches/000001.csv" "$work/nogt/matches/"
check no_ground_truth 2 "$noisevo" twin --sequence "$work/nogt" --out "$work/bad"
expect_stderr no_ground_truth "poses.txt"
mkdir -p "$work/someone" && echo keep >"$work/someone/data.txt"
check foreign_out 2 "$noisevo" twin --sequence "$work/base" --out "$work/someone"
[ -f "$work/someone/data.txt" ] || fail "twin touched a folder it did not write"
[ -e "$work/bad" ] && fail "a refused twin left $work/bad"

# --- 2. real KITTI 06
shared="$src/../shared/data"
kitti="$shared/kitti/odometry_51"
if skip_absent "$shared" "../shared/data (the real-data half)"; then
  finish
  exit $?
fi
[ -f "$kitti/poses/06.txt" ] || fail "../shared/data is present but $kitti/poses/06.txt is missing"
check twin_noiseless 0 "$noisevo" twin --kitti "$kitti" --seq 06 --last 6 --out "$work/tw06n" --trials 2 --noiseless \
  --configs msac/ba,msac/motion,acransac/ba,msac/ba+viso2
"$python" - "$work/tw06n/comparison.csv" <<'PY' || fail "a noiseless twin does not give the ground-truth motion"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 4
for r in rows:
    assert float(r["twin_trans_err_mm"]) < 1e-6, r  # the ground truth, to a nanometre a pair
    assert float(r["real_trans_err_mm"]) > 1, r       # the real frames are not
PY
check twin_real 0 "$noisevo" twin --kitti "$kitti" --seq 06 --last 6 --out "$work/tw06" --trials 3 --configs msac/ba,msac/ba+viso2
"$python" - "$work/tw06/twin.json" "$work/tw06/comparison.csv" <<'PY' || fail "the twin of 06 frames 0-6"
import csv, json, sys
j = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
assert j["pairs"] == 6 and j["geometry"]["rows"] > 500, j["geometry"]
# 6 pairs: halves of 3, not judged (calibration.physical.halves_judged false), so the best supported candidate is
# kept; the step scale is solved for in two evaluations.
c = j["calibration"]
assert c["mode"] == "physical" and not c["physical"]["halves_judged"] and c["physical"]["kept"], c["physical"]["kept"]
assert len(c["grid"]) == 2 and 0.9 < c["step_scale"] < 1.1, c
for r in rows:
    assert 0.2 < float(r["twin_over_real"]) < 5, r
    assert r["real_poses"].startswith("real_poses/")
PY
finish
