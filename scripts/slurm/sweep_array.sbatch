#!/bin/bash
# One shard of a noisevo sweep per array task: task I of an array of N runs the cells with index % N == I.
# Submit with scripts/slurm/submit_sweep.sh (it also queues the merge), or by hand:
#   sbatch --array=0-7 --export=ALL,SWEEP=scenarios/sweeps/noise_level.yaml,OUT=results/noise_level \
#       scripts/slurm/sweep_array.sbatch
# Environment: SWEEP (the sweep file), OUT (shard I writes OUT/shard_I), NOISEVO (the binary; default: noisevo on
# PATH, else build/release/tools/noisevo below the submit folder), NOISEVO_MAX_REQUEUE (default 3).
# A task that fails or is killed (a crash, the OOM killer, SIGTERM at the time limit) requeues itself, up to
# NOISEVO_MAX_REQUEUE times; the next attempt skips the cells already written and runs the rest. Bad input (exit 2)
# is not requeued: it would fail the same way again.
#SBATCH --job-name=noisevo-sweep
#SBATCH --cpus-per-task=2
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=noisevo-sweep_%A_%a.out
set -uo pipefail
: "${SWEEP:?set SWEEP to the sweep file}" "${OUT:?set OUT to the output folder}"
if [ -z "${NOISEVO:-}" ]; then
  NOISEVO=$(command -v noisevo || echo "${SLURM_SUBMIT_DIR:-.}/build/release/tools/noisevo")
fi
task=${SLURM_ARRAY_TASK_ID:?not an array task: submit with --array=0-N}
shards=${SLURM_ARRAY_TASK_COUNT:?}
attempt=$((${SLURM_RESTART_COUNT:-0} + 1))
# SIGTERM reaches every process of the job: noisevo finishes its running cells and exits 143; this shell waits
# for it instead of dying first, so that it can requeue the task.
trap 'echo "shard $task/$shards: SIGTERM received"' TERM
echo "shard $task/$shards: attempt $attempt on $(hostname), $SLURM_CPUS_PER_TASK CPUs"
"$NOISEVO" sweep "$SWEEP" --out "$OUT/shard_$task" --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$task/$shards" &
wait $! ; rc=$?
# wait returns early when the trap runs; wait again for noisevo's own exit status.
while kill -0 $! 2>/dev/null; do wait $!; rc=$?; done
case $rc in
0) exit 0 ;;
2) echo "shard $task/$shards: bad input (exit 2), not requeued"; exit 2 ;;
esac
if [ "$attempt" -le "${NOISEVO_MAX_REQUEUE:-3}" ]; then
  echo "shard $task/$shards: noisevo exited $rc; requeued, the next attempt resumes the cells not written"
  # Requeue this task only: for the array's last task SLURM_JOB_ID is the array's own id, which would requeue all.
  # Slurm makes a requeued job eligible again once its credential has expired (cred_expire, 120 s by default).
  if scontrol requeue "${SLURM_ARRAY_JOB_ID}_${task}"; then
    # The requeue ends this job; until it does, do not exit (a failed exit would fail the merge's dependency).
    exec sleep 600
  fi
  echo "shard $task/$shards: scontrol requeue failed"
fi
echo "shard $task/$shards: noisevo exited $rc after $attempt attempts; giving up"
exit "$rc"
