#!/bin/bash
# Joins the shard folders OUT/shard_* of a sweep into OUT/all, once every array task has succeeded
# (scripts/slurm/submit_sweep.sh queues it with --dependency=afterok:ARRAY_JOB). noisevo merge checks that the
# folders hold the same sweep and that no cell is missing or doubled; a missing cell fails the job with exit 2 and
# its log names the cells.
# Environment: OUT, NOISEVO (as in sweep_array.sbatch).
#SBATCH --job-name=noisevo-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=noisevo-merge_%j.out
set -uo pipefail
: "${OUT:?set OUT to the output folder of the sweep}"
if [ -z "${NOISEVO:-}" ]; then
  NOISEVO=$(command -v noisevo || echo "${SLURM_SUBMIT_DIR:-.}/build/release/tools/noisevo")
fi
shopt -s nullglob
shards=("$OUT"/shard_*)
[ "${#shards[@]}" -gt 0 ] || { echo "merge: no shard folders in $OUT" >&2; exit 2; }
exec "$NOISEVO" merge "${shards[@]}" --out "$OUT/all"
