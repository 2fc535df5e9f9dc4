#!/usr/bin/env bash
# Queues a sharded sweep on Slurm: a job array of SHARDS tasks (scripts/slurm/sweep_array.sbatch), then the merge
# (scripts/slurm/merge.sbatch) with --dependency=afterok on the whole array. Results: OUT/shard_I/ per task,
# OUT/all/ merged; logs in OUT/logs/.
#   submit_sweep.sh SWEEP OUT SHARDS [--wait] [extra sbatch options for the array, e.g. --cpus-per-task=8 --time=4:00:00]
# (--wait may stand anywhere after SHARDS). The sweep file is checked first (noisevo sweep --check): a bad one is exit 2
# and nothing is queued.
# --wait blocks until the merge has finished and exits with its status (sbatch --wait).
# To resume after a task gave up: rerun the same command; finished cells are skipped.
set -euo pipefail
usage() { echo "usage: submit_sweep.sh SWEEP OUT SHARDS [--wait] [sbatch options]" >&2; exit 2; }
[ $# -ge 3 ] || usage
sweep=$(realpath "$1") || { echo "submit_sweep: $1: no such sweep file" >&2; exit 2; }
out=$(realpath -m "$2")
shards=$3
shift 3
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "submit_sweep: SHARDS must be a positive integer, got '$shards'" >&2; exit 2; }
# --wait may stand anywhere among the options: it is this script's, never passed to the array's sbatch (where it
# would block on the array, not on the merge).
wait_flag=()
array_options=()
for arg in "$@"; do
  if [ "$arg" = "--wait" ]; then wait_flag=(--wait); else array_options+=("$arg"); fi
done
here=$(cd "$(dirname "$0")" && pwd)
# The sweep file is checked here, before anything is queued: a bad one is exit 2 with its line, as noisevo says.
noisevo_bin=${NOISEVO:-$(command -v noisevo || echo "$PWD/build/release/tools/noisevo")}
if [ -x "$noisevo_bin" ]; then
  "$noisevo_bin" sweep "$sweep" --check >/dev/null || { echo "submit_sweep: $1 is not a valid sweep (above); nothing queued" >&2; exit 2; }
fi
mkdir -p "$out/logs"
env_list="ALL,SWEEP=$sweep,OUT=$out"
[ -n "${NOISEVO:-}" ] && env_list+=",NOISEVO=$(realpath "$NOISEVO")"
array=$(sbatch --parsable --array="0-$((shards - 1))" --export="$env_list" \
  --output="$out/logs/sweep_%A_%a.out" ${array_options[@]+"${array_options[@]}"} "$here/sweep_array.sbatch")
array=${array%%;*}
echo "submit_sweep: array job $array ($shards tasks)"
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --export="$env_list" \
  --output="$out/logs/merge_%j.out" "${wait_flag[@]}" "$here/merge.sbatch") || {
  echo "submit_sweep: the merge job failed; its log and the shards' are in $out/logs/" >&2; exit 1; }
merge=${merge%%;*}
echo "submit_sweep: merge job $merge (after array $array succeeds) -> $out/all"
[ ${#wait_flag[@]} -eq 0 ] && exit 0
# sbatch --wait also returns 0 for a merge cancelled because a shard gave up (its dependency can never be met).
state=$(scontrol show job "$merge" -o 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2)
if [ "${state:-COMPLETED}" != COMPLETED ] || [ ! -f "$out/all/results.csv" ]; then
  if grep -qs 'bad input (exit 2)' "$out"/logs/sweep_*.out; then
    echo "submit_sweep: the merge did not run (state ${state:-unknown}): a shard was refused for bad input:" >&2
    grep -hs '^noisevo: ' "$out"/logs/sweep_*.out | sort -u | head -3 >&2
    exit 2
  fi
  echo "submit_sweep: the merge did not run (state ${state:-unknown}): a shard gave up; see $out/logs/." \
    "Rerun the same command to resume the cells not written." >&2
  exit 1
fi
