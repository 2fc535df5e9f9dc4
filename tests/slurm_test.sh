#!/usr/bin/env bash
# The Slurm scripts on a real one-node cluster (scripts/slurm/local_cluster.sh: munged, slurmctld, slurmd on this
# machine, their files in a scratch folder): a sharded sweep submitted as a job array plus a dependent merge equals
# the same sweep run on one machine; a task killed with SIGKILL and one stopped by SIGTERM are requeued and resume
# their cells; a merge with a shard missing fails with exit 2 naming the cells. If the daemons cannot start the test
# fails with their logs: it never skips.
# usage: slurm_test.sh NOISEVO SOURCE_DIR PYTHON
noisevo=$(realpath "$1")
src=$(realpath "$2")
python=$3
source "$src/tests/lib.sh"
cluster="$work/cluster"
cleanup='bash "$src/scripts/slurm/local_cluster.sh" stop "$cluster"'
same() {  # a results.csv or summary.csv of two runs, every column but the timings (*_ms, *_ms_mean)
  "$python" - "$1" "$2" <<'PY'
import csv, sys
def load(p):
    return [{k: v for k, v in r.items() if not (k.endswith("_ms") or k.endswith("_ms_mean"))} for r in csv.DictReader(open(p))]
a, b = load(sys.argv[1]), load(sys.argv[2])
sys.exit(0 if a == b and len(a) > 0 else 1)
PY
}

if ! bash "$src/scripts/slurm/local_cluster.sh" start "$cluster"; then
  fail "the one-node Slurm cluster did not start (its logs are above)"
  finish; exit 1
fi
export SLURM_CONF="$cluster/slurm.conf"

# A sweep of 6 cells whose cells take long enough (about a second each) to interrupt a shard between two cells.
cat >"$work/sweep.yaml" <<'YAML'
name: slurm_test
seed: 11
trials: 24
overrides:
  scene.points_per_pair: 600
  trajectory.frames: 6
axes:
  - key: noise.sigma_px
    values: [0.3, 0.6, 1.0]
  - key: outliers.rate
    values: [0.1, 0.3]
configurations:
  grid:
    init: [msac]
    refine: [motion, ba]
YAML
"$noisevo" sweep "$work/sweep.yaml" --out "$work/one" --threads 2 >/dev/null 2>&1 || fail "single-machine sweep"

# The binary the array runs: noisevo itself, except that the first attempt of task 1 is killed with SIGKILL (as by
# the OOM killer) and the first attempt of task 2 gets SIGTERM (as at a time limit), each once a cell of theirs is on
# disk. The requeued attempts run the real binary untouched.
cat >"$work/noisevo_flaky.sh" <<SH
#!/usr/bin/env bash
task=\${SLURM_ARRAY_TASK_ID:-none}
marker="$work/interrupted_\$task"
case "\$task" in 1|2) ;; *) exec "$noisevo" "\$@" ;; esac   # task 0 and the merge: untouched
[ -e "\$marker" ] && exec "$noisevo" "\$@"
touch "\$marker"
"$noisevo" "\$@" &
pid=\$!
args=("\$@")
for i in "\${!args[@]}"; do [ "\${args[\$i]}" = --out ] && out=\${args[\$((i + 1))]}; done
until compgen -G "\$out/cells/cell_*.csv" >/dev/null || ! kill -0 \$pid 2>/dev/null; do sleep 0.01; done
if [ "\$task" = 1 ]; then kill -KILL \$pid; else kill -TERM \$pid; fi
wait \$pid
SH
chmod +x "$work/noisevo_flaky.sh"

cd "$work"
# --wait last among the sbatch options, as a user may write it: it is still the script's, and blocks until the merge.
NOISEVO="$work/noisevo_flaky.sh" bash "$src/scripts/slurm/submit_sweep.sh" "$work/sweep.yaml" "$work/slurm" 3 \
  --cpus-per-task=1 --wait >"$work/submit.out" 2>&1
rc=$?
cat "$work/submit.out"
if [ "$rc" -ne 0 ]; then
  fail "submit_sweep --wait exited $rc"
  tail -n 20 "$work"/slurm/logs/* "$cluster"/log/slurmctld.log 2>/dev/null
fi
logs="$work/slurm/logs"
for task in 1 2; do
  log=$(ls "$logs"/sweep_*_"$task".out 2>/dev/null | head -1)
  [ -n "$log" ] || { fail "no log for task $task"; continue; }
  grep -q "attempt 2" "$log" || fail "task $task was not requeued: $(cat "$log")"
  grep -q "requeued" "$log" || fail "task $task's log does not say it was requeued"
  grep -Eq "\(1 run now, 1 already done\)" "$log" || fail "task $task's second attempt did not resume its cell: $(cat "$log")"
done
log0=$(ls "$logs"/sweep_*_0.out 2>/dev/null | head -1)
[ -n "$log0" ] && ! grep -q "attempt 2" "$log0" || fail "task 0 should have run once"
[ -f "$work/slurm/all/results.csv" ] || fail "the merge job wrote no results.csv"
[ -f "$work/slurm/all/results.csv" ] && { same "$work/one/results.csv" "$work/slurm/all/results.csv" ||
  fail "the merged Slurm run differs from the single-machine run"; }
[ -f "$work/slurm/all/results.csv" ] && { same "$work/one/summary.csv" "$work/slurm/all/summary.csv" ||
  fail "summary.csv of the Slurm run differs from the single-machine run"; }

# A bad sweep file is refused before anything is queued: exit 2 with noisevo's line, no job, no folder.
printf 'trials: 1.5\nconfigurations: {list: [{init: msac}]}\n' >"$work/bad_sweep.yaml"
jobs_before=$(squeue -h | wc -l)
NOISEVO="$noisevo" bash "$src/scripts/slurm/submit_sweep.sh" "$work/bad_sweep.yaml" "$work/bad_out" 2 --wait \
  >"$work/bad_submit.out" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "submit_sweep on a bad sweep should exit 2, got $rc: $(cat "$work/bad_submit.out")"
grep -q "key 'trials': expects a whole number" "$work/bad_submit.out" || fail "submit_sweep should show noisevo's line"
grep -q "Rerun" "$work/bad_submit.out" && fail "submit_sweep on a bad sweep must not advise a rerun"
[ "$(squeue -h | wc -l)" -eq "$jobs_before" ] || fail "submit_sweep queued jobs for a bad sweep"
[ -e "$work/bad_out" ] && fail "submit_sweep made a folder for a bad sweep"

# A merge with shard 1 missing: the merge job fails with exit 2 and its log names the cells (1 and 4 of 6).
mkdir -p "$work/partial"
cp -r "$work/slurm/shard_0" "$work/slurm/shard_2" "$work/partial/"
sbatch --wait --export="ALL,OUT=$work/partial,NOISEVO=$noisevo" --output="$work/partial_merge.out" \
  "$src/scripts/slurm/merge.sbatch" >/dev/null 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "a merge with a missing shard should exit 2, got $rc"
grep -q "cells missing from every folder: 1, 4" "$work/partial_merge.out" ||
  fail "the merge's log should name cells 1 and 4: $(cat "$work/partial_merge.out")"
[ -d "$work/partial/all" ] && fail "a failed merge left a partial output folder"
finish
