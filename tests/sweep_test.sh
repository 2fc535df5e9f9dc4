#!/usr/bin/env bash
# Sweeps as a user runs them: same numbers on 1 or 2 threads, resume after a kill, shard + merge = one run, bad files.
# usage: sweep_test.sh NOISEVO SOURCE_DIR PYTHON
set -uo pipefail
noisevo=$1
src=$2
python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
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

# The figures of a sweep (when Debian's matplotlib is there, as scripts/setup.sh installs it).
if /usr/bin/python3 -c "import matplotlib, numpy" 2>/dev/null; then
  /usr/bin/python3 "$src/tools/plot.py" sweep "$work/one" --out "$work/fig" >/dev/null 2>&1 || fail "plot.py sweep"
  /usr/bin/python3 "$src/tools/plot.py" costs --out "$work/fig" >/dev/null 2>&1 || fail "plot.py costs"
  n=$(ls "$work/fig"/*.png 2>/dev/null | wc -l)
  [ "$n" -ge 9 ] || fail "expected at least 9 figures, got $n"
  /usr/bin/python3 "$src/tools/plot.py" sweep "$work/nowhere" >/dev/null 2>&1; [ $? -eq 2 ] || fail "plot.py on a missing folder"
else
  echo "skip: /usr/bin/python3 has no matplotlib (scripts/setup.sh installs python3-matplotlib)"
fi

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

echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
