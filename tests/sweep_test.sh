#!/usr/bin/env bash
# Sweeps as a user runs them: same numbers on 1 or 2 threads, resume after a kill, shard + merge = one run, bad files.
# usage: sweep_test.sh NOISEVO SOURCE_DIR PYTHON
noisevo=$1
src=$2
python=$3
source "$src/tests/lib.sh"
cleanup='umount "$work/ro" "$work/full" 2>/dev/null'  # the tmpfs folders of the disk checks
sweep="$src/tests/data/tiny_sweep.yaml"
# Compare two results.csv, every column but the timings.
same() {
  "$python" - "$1" "$2" <<'PY'
import csv, sys
def load(p):
    rows = list(csv.DictReader(open(p)))
    return [{k: v for k, v in r.items() if not k.endswith("_ms")} for r in rows]
a, b = load(sys.argv[1]), load(sys.argv[2])
sys.exit(0 if a == b and len(a) > 0 else 1)
PY
}

"$noisevo" sweep "$sweep" --out "$work/one" --threads 1 >/dev/null 2>&1 || fail "sweep on 1 thread"
"$noisevo" sweep "$sweep" --out "$work/two" --threads 2 >/dev/null 2>&1 || fail "sweep on 2 threads"
same "$work/one/results.csv" "$work/two/results.csv" || fail "1 and 2 threads differ"
rows=$(($(wc -l <"$work/one/results.csv") - 1))
[ "$rows" -eq $((4 * 3 * 6)) ] || fail "expected 72 result rows, got $rows"
[ "$(($(wc -l <"$work/one/summary.csv") - 1))" -eq 12 ] || fail "expected 12 summary rows"
grep -q '"sweep_hash"' "$work/one/manifest.json" || fail "manifest has no sweep hash"

# summary.csv recomputed from results.csv by an independent script (numpy, scipy's Student-t quantile).
/usr/bin/python3 "$src/tests/check_summary.py" "$work/one" >"$work/check" 2>&1 || { fail "summary.csv disagrees with an independent recomputation:"; cat "$work/check"; }
# The same sweep, byte for byte (timings aside), on 1 and 2 threads: the cell files too.
for f in "$work/one/cells"/*.csv; do
  cmp -s <(no_timings "$f") <(no_timings "$work/two/cells/$(basename "$f")") || fail "cell $(basename "$f") differs between 1 and 2 threads"
done

# The console table never cuts a value: 250, 1000 and 4000 rows must print as such.
printf 'name: widths\nseed: 1\ntrials: 2\noverrides: {trajectory.frames: 3}\naxes:\n  - key: scene.points_per_pair\n    values: [250, 1000, 4000]\nconfigurations:\n  grid: {init: [msac], refine: [none], iterations: [20]}\n' >"$work/widths.yaml"
"$noisevo" sweep "$work/widths.yaml" --out "$work/widths" >"$work/out" 2>&1 || fail "widths sweep"
for n in 250 1000 4000; do grep -q "points_per_pair=$n " "$work/out" || fail "the table cut points_per_pair=$n"; done

# Shards: 0/2 and 1/2, merged, equal the single run.
"$noisevo" sweep "$sweep" --out "$work/s0" --shard 0/2 >/dev/null 2>&1 || fail "shard 0/2"
"$noisevo" sweep "$sweep" --out "$work/s1" --shard 1/2 >/dev/null 2>&1 || fail "shard 1/2"
"$noisevo" merge "$work/s0" "$work/s1" --out "$work/merged" >/dev/null 2>&1 || fail "merge"
same "$work/one/results.csv" "$work/merged/results.csv" || fail "merged shards differ from one run"
"$noisevo" merge "$work/s0" --out "$work/half" >/dev/null 2>"$work/err"; rc=$?
[ "$rc" -eq 2 ] && grep -q "missing" "$work/err" || fail "merge of one shard should say cells are missing (exit $rc)"
"$noisevo" merge "$work/s0" "$work/s1" "$work/one" --out "$work/dup" >/dev/null 2>"$work/err"; rc=$?
[ "$rc" -eq 2 ] && grep -q "both" "$work/err" || fail "merge with a doubled cell should fail (exit $rc)"

# Resume after a kill: a slower sweep, killed once a cell is on disk, then rerun.
sed -e 's/trials: 6/trials: 40/' "$sweep" >"$work/slow.yaml"
"$noisevo" sweep "$work/slow.yaml" --out "$work/killed" --threads 1 >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -n "$(ls "$work/killed/cells" 2>/dev/null)" ] && break
  sleep 0.1
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
kept=$(ls "$work/killed/cells" | wc -l)
[ "$kept" -ge 1 ] && [ "$kept" -lt 4 ] || fail "the kill should leave 1 to 3 finished cells, left $kept"
ls -a "$work/killed/cells" | grep -q 'tmp' && fail "a half-written cell file was left behind"
"$noisevo" sweep "$work/slow.yaml" --out "$work/killed" --threads 1 >"$work/out" 2>&1 || fail "resume"
grep -q "already done" "$work/out" || fail "resume did not report skipped cells"
grep -q "($kept already done)\|$kept already done" "$work/out" || fail "resume skipped a different number of cells than were kept"
"$noisevo" sweep "$work/slow.yaml" --out "$work/fresh" --threads 2 >/dev/null 2>&1 || fail "fresh slow sweep"
same "$work/killed/results.csv" "$work/fresh/results.csv" || fail "resumed sweep differs from an uninterrupted one"

# SIGTERM and SIGINT: the trials in flight finish, unfinished cells are dropped, no partial file is left, the exit
# status is 128 + the signal, and the same command resumes to the uninterrupted results.
for sig in TERM INT; do
  "$noisevo" sweep "$work/slow.yaml" --out "$work/sig$sig" --threads 1 >/dev/null 2>"$work/err" &
  pid=$!
  for _ in $(seq 1 600); do [ -n "$(ls "$work/sig$sig/cells" 2>/dev/null)" ] && break; sleep 0.05; done
  kill -s "$sig" "$pid"
  wait "$pid"; rc=$?
  expected=$([ "$sig" = TERM ] && echo 143 || echo 130)
  [ "$rc" -eq "$expected" ] && grep -q "interrupted by signal" "$work/err" || { fail "SIG$sig: exit $rc, expected $expected"; cat "$work/err"; }
  ls -A "$work/sig$sig/cells" | grep -q tmp && fail "SIG$sig left a temporary file"
  for f in "$work/sig$sig/cells"/*.csv; do
    [ "$(wc -l <"$f")" -eq $((1 + 40 * 3)) ] || fail "SIG$sig left a partial cell $(basename "$f")"
  done
  "$noisevo" sweep "$work/slow.yaml" --out "$work/sig$sig" --threads 2 >/dev/null 2>&1 || fail "resume after SIG$sig"
  same "$work/sig$sig/results.csv" "$work/fresh/results.csv" || fail "resume after SIG$sig differs from an uninterrupted run"
done

# kill -9 at 20 moments drawn from a fixed seed (0.1 to 2 s into a run), each followed by a resume of the same
# folder; the last resume runs to the end and must equal the uninterrupted run.
RANDOM=42
for i in $(seq 1 20); do
  "$noisevo" sweep "$work/slow.yaml" --out "$work/kill20" --threads 2 >/dev/null 2>&1 &
  pid=$!
  sleep "$((RANDOM % 20 / 10)).$((RANDOM % 10))$((RANDOM % 10))"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
done
"$noisevo" sweep "$work/slow.yaml" --out "$work/kill20" --threads 2 >/dev/null 2>&1 || fail "resume after 20 kills"
same "$work/kill20/results.csv" "$work/fresh/results.csv" || fail "20 kills and a resume differ from an uninterrupted run"
ls -A "$work/kill20/cells" | grep -q tmp && fail "a temporary file survived the resume"

# A read-only and a full output folder: exit 2 naming it, and every cell already written stays whole. Needs root
# (tmpfs mounts); a non-root run says it skipped them.
if [ "$(id -u)" -eq 0 ]; then
  mkdir -p "$work/ro" "$work/full"
  if mount -t tmpfs -o ro,size=1m tmpfs "$work/ro" && mount -t tmpfs -o size=24k tmpfs "$work/full"; then
    "$noisevo" sweep "$sweep" --out "$work/ro/out" >/dev/null 2>"$work/err"; rc=$?
    [ "$rc" -eq 2 ] && [ "$(wc -l <"$work/err")" -eq 1 ] && grep -q "ro/out" "$work/err" || { fail "read-only folder (exit $rc):"; cat "$work/err"; }
    "$noisevo" sweep "$sweep" --out "$work/full/out" --threads 1 >/dev/null 2>"$work/err"; rc=$?
    [ "$rc" -eq 2 ] && [ "$(wc -l <"$work/err")" -eq 1 ] && grep -q "full/out" "$work/err" || { fail "full folder (exit $rc):"; cat "$work/err"; }
    for f in "$work/full/out/cells"/*.csv; do
      [ -e "$f" ] || continue
      cmp -s <(no_timings "$f") <(no_timings "$work/one/cells/$(basename "$f")") ||
        fail "a cell written before the disk filled is not whole: $(basename "$f")"
    done
    umount "$work/ro" "$work/full"
  else
    fail "could not mount the tmpfs folders for the read-only and full-disk checks"
    umount "$work/ro" "$work/full" 2>/dev/null
  fi
else
  echo "skip: read-only and full-disk checks need root (tmpfs mounts)"
fi

# Bad input: exit 2, one line naming file, line and key; a different sweep into the same folder is refused.
printf 'name: bad\ntrials: 3\naxes:\n  - key: noise.sigma\n    values: [1]\nconfigurations:\n  grid: {init: [msac]}\n' >"$work/bad.yaml"
"$noisevo" sweep "$work/bad.yaml" --out "$work/b1" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && [ "$(wc -l <"$work/err")" -eq 1 ] && grep -q "bad.yaml:4" "$work/err" && grep -q "noise.sigma" "$work/err" ||
  { fail "unknown axis key (exit $rc):"; cat "$work/err"; }
printf 'name: bad\nconfigurations:\n  grid: {init: [lmeds]}\n' >"$work/bad2.yaml"
"$noisevo" sweep "$work/bad2.yaml" --out "$work/b2" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "lmeds" "$work/err" || { fail "bad configuration (exit $rc)"; cat "$work/err"; }
printf 'name: bad\ntrials: many\nconfigurations:\n  grid: {init: [msac]}\n' >"$work/bad3.yaml"
"$noisevo" sweep "$work/bad3.yaml" --out "$work/b3" 2>"$work/err" >/dev/null; [ $? -eq 2 ] || fail "bad trials"
printf 'name: x\ncolour: red\nconfigurations:\n  grid: {init: [msac]}\n' >"$work/bad4.yaml"
"$noisevo" sweep "$work/bad4.yaml" --out "$work/b4" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "bad4.yaml:2: key 'colour'" "$work/err" || { fail "unknown top key (exit $rc)"; cat "$work/err"; }
"$noisevo" sweep "$work/slow.yaml" --out "$work/one" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "different sweep" "$work/err" || fail "a different sweep into a used folder (exit $rc)"
"$noisevo" sweep "$sweep" --out "$work/x" --shard 2/2 2>"$work/err" >/dev/null; [ $? -eq 2 ] || fail "--shard 2/2"
# Found by fuzzing: a grid key given many times multiplied into millions of configurations; repeated keys are refused
# (in scenarios too), and a grid beyond 10000 configurations is an error.
printf 'name: x\nconfigurations:\n  grid:\n    init: [msac]\n    init: [ransac]\n' >"$work/twice.yaml"
"$noisevo" sweep "$work/twice.yaml" --out "$work/t3" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "twice.yaml:5: key 'configurations.grid.init': given twice" "$work/err" || { fail "repeated grid key (exit $rc)"; cat "$work/err"; }
"$python" -c "print('name: x\nconfigurations:\n  grid:\n    threshold: [' + ', '.join(str(1 + i / 1000) for i in range(200)) + ']\n    iterations: [' + ', '.join(str(10 + i) for i in range(60)) + ']')" >"$work/huge.yaml"
"$noisevo" sweep "$work/huge.yaml" --out "$work/t4" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "more than 10000 configurations" "$work/err" || { fail "a 12000-configuration grid (exit $rc)"; cat "$work/err"; }
printf 'name: x\nnoise:\n  sigma_px: 1\n  sigma_px: 2\n' >"$work/twice_scenario.yaml"
"$noisevo" simulate "$work/twice_scenario.yaml" --out "$work/t5" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "twice_scenario.yaml:4: key 'noise.sigma_px': given twice" "$work/err" || { fail "repeated scenario key (exit $rc)"; cat "$work/err"; }
# Found by fuzzing: an empty axis key (a YAML tag with no value) was undefined behaviour; empty key parts too.
printf 'name: x\naxes:\n  - key: !tag\n    values: [1]\nconfigurations:\n  grid: {init: [msac]}\n' >"$work/tag.yaml"
"$noisevo" sweep "$work/tag.yaml" --out "$work/t1" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "tag.yaml:3: an axis key must be a dotted scenario key" "$work/err" || { fail "empty axis key (exit $rc)"; cat "$work/err"; }
printf 'name: x\noverrides: {"noise..sigma_px": 1}\nconfigurations:\n  grid: {init: [msac]}\n' >"$work/dots.yaml"
"$noisevo" sweep "$work/dots.yaml" --out "$work/t2" 2>"$work/err" >/dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "dots.yaml:2: an override key" "$work/err" || { fail "empty override key part (exit $rc)"; cat "$work/err"; }

# Found by scripts/check_sweeps_unchanged.py: axis values written as block maps kept their line breaks in the CSV
# labels, so every row split into extra lines and the summary read past a row's end (std::bad_alloc, exit 1).
printf 'name: block\ntrials: 2\noverrides: {trajectory.frames: 3, scene.points_per_pair: 200}\naxes:\n  - key: noise\n    values:\n      - distribution: gaussian\n        sigma_px: 0.5\n      - distribution: laplace\n        sigma_px: 0.5\nconfigurations:\n  grid: {init: [msac, ransac], refine: [none], iterations: [50]}\n' >"$work/block.yaml"
"$noisevo" sweep "$work/block.yaml" --out "$work/block" >/dev/null 2>"$work/err" || { fail "block-style axis values"; cat "$work/err"; }
"$python" - "$work/block" <<'PY' || fail "block-style labels or option columns"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/results.csv")))
assert len(rows) == 2 * 2 * 2, len(rows)
assert {r["noise"] for r in rows} == {"{distribution: gaussian; sigma_px: 0.5}", "{distribution: laplace; sigma_px: 0.5}"}, rows[0]["noise"]
# The option columns: every configuration's effective options, so tables group by columns, not by names.
assert {(r["config"], r["option.init"], r["option.refine"], r["option.iterations"], r["option.threshold"]) for r in rows} == {
    ("msac+propagated~adaptive/none", "msac", "none", "50", "2"), ("ransac+propagated~adaptive/none", "ransac", "none", "50", "2")}
assert list(rows[0])[-2:] == ["init_ms", "refine_ms"]  # the timings stay the last columns
summary = list(csv.DictReader(open(sys.argv[1] + "/summary.csv")))
assert len(summary) == 4 and all(r["option.init"] in r["config"] for r in summary)
PY

# unit: sequence: each trial is a whole Monte-Carlo sequence through the VO loop (the sliding window runs only here).
# Known answers: trial 0 is the sequence `noisevo simulate` writes, so its row has the per-pair errors `noisevo vo`
# reports on it (to the matches files' 1e-10 px); a window of 2 frames is two-view BA; 1 and 2 threads agree.
cat >"$work/seq.yaml" <<YAML
name: seq
unit: sequence
base: $src/scenarios/kitti_calibrated.yaml
overrides: {trajectory.frames: 12, scene.points_per_pair: 250}
seed: 1
trials: 3
configurations:
  list:
    - {name: ba, init: msac, refine: ba}
    - {name: window2, init: msac, refine: window, window: 2}
    - {name: window, init: msac, refine: window}
YAML
check seq_sweep_1 0 "$noisevo" sweep "$work/seq.yaml" --out "$work/seq1" --threads 1
grep -q "KITTI t_err" "$work/out" || fail "the sequence sweep's table has no KITTI column"
check seq_sweep_2 0 "$noisevo" sweep "$work/seq.yaml" --out "$work/seq2" --threads 2
cmp -s <(awk -F, -v OFS=, '{NF -= 1; print}' "$work/seq1/results.csv") \
       <(awk -F, -v OFS=, '{NF -= 1; print}' "$work/seq2/results.csv") || fail "sequence sweep: 1 and 2 threads differ"
"$python" - "$work/seq.yaml" "$work/scenario.yaml" <<'PY'
import sys, yaml
s = yaml.safe_load(open(sys.argv[1]))
d = yaml.safe_load(open(s["base"]))
d["trajectory"]["frames"] = 12
d["scene"]["points_per_pair"] = 250
yaml.safe_dump(d, open(sys.argv[2], "w"))
PY
check seq_simulate 0 "$noisevo" simulate "$work/scenario.yaml" --out "$work/seq_files"
check seq_vo 0 "$noisevo" vo --sequence "$work/seq_files" --init msac --refine window --out "$work/seq_vo.txt" \
  --report "$work/seq_vo.json"
"$python" - "$work/seq1" "$work/seq_vo.json" <<'PY' || fail "the sequence sweep's rows"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/results.csv")))
assert len(rows) == 3 * 3, len(rows)
by = {(r["config"], r["trial"]): r for r in rows}
vo = json.load(open(sys.argv[2]))["against_truth"]
w = by[("window", "0")]
assert abs(float(w["trans_err_mm_mean"]) - vo["trans_err_mm_mean"]) < 1e-6, (w["trans_err_mm_mean"], vo)
assert abs(float(w["rot_err_deg_mean"]) - vo["rot_err_deg_mean"]) < 1e-8, (w["rot_err_deg_mean"], vo)
for t in "012":
    a, b = by[("ba", t)], by[("window2", t)]
    for k in ("kitti_t_err_percent", "trans_err_mm_mean", "rot_err_deg_mean", "ate_rmse_m"):
        assert abs(float(a[k]) - float(b[k])) <= 1e-6 * abs(float(a[k])), (k, a[k], b[k])  # the window restarts at BA's minimum
    assert int(a["pairs"]) == 11 and int(a["failed_pairs"]) == 0
summary = list(csv.DictReader(open(sys.argv[1] + "/summary.csv")))
assert [r["config"] for r in summary] == ["ba", "window2", "window"], summary
for r in summary:
    m, lo, hi = (float(r["trans_err_mm_mean_" + k]) for k in ("mean", "ci95_lo", "ci95_hi"))
    assert lo < m < hi and r["trials"] == "3", r
print("sequence sweep: trial 0 window %.4f mm = vo %.4f mm" % (float(w["trans_err_mm_mean"]), vo["trans_err_mm_mean"]))
PY
check seq_plot 0 /usr/bin/python3 "$src/tools/plot.py" sweep "$work/seq1" --out "$work/seq_fig"
[ -s "$work/seq_fig/bars_kitti_t_err_percent.png" ] || fail "plot.py drew no KITTI bars for the sequence sweep"
printf 'name: x\nunit: pairs\nconfigurations:\n  grid: {init: [msac]}\n' >"$work/unit.yaml"
check seq_unit_bad 2 "$noisevo" sweep "$work/unit.yaml" --out "$work/t6"
expect_stderr seq_unit_bad "unit.yaml:2: key 'unit': expects pair or sequence, got 'pairs'"
printf 'name: x\nconfigurations:\n  grid: {init: [msac], refine: [window]}\n' >"$work/pair_window.yaml"
check seq_pair_window 2 "$noisevo" sweep "$work/pair_window.yaml" --out "$work/t7"
expect_stderr seq_pair_window "unit: sequence"

finish
