#!/usr/bin/env bash
# Builds the libFuzzer harnesses (preset fuzz: clang, ASan + UBSan + float-cast-overflow) and runs each for
# SECONDS (default 60) on its seed corpus in tests/fuzz/corpus/NAME, one harness per core at a time (FUZZ_JOBS),
# with libFuzzer's seed FUZZ_SEED (default 1).
#   bash scripts/fuzz.sh [SECONDS] [NAME...]
# New inputs that add coverage go to build/fuzz/corpus/NAME (the shipped seeds are never modified); a crash is
# written to build/fuzz/crashes/NAME/ and makes the script exit 1 after every harness has run. Each harness's
# executions and result are printed and appended to build/fuzz/campaign.log (docs/development.md#fuzzing).
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(scenario_yaml sweep_yaml matches_csv kitti_files tsukuba_track estimators noise_csv euroc_sensor points_csv)
case "$seconds" in '' | *[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;; esac
cmake --preset fuzz >/dev/null || exit 1
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build --preset fuzz -j "$(nproc)" --target "${targets[@]}" >/dev/null || { echo "fuzz.sh: build failed" >&2; exit 1; }
out=build/fuzz
# A fixed seed (FUZZ_SEED, default 1) makes a short run, as CI's, follow the same mutations every time.
seed=${FUZZ_SEED:-1}
jobs=${FUZZ_JOBS:-$(nproc)}  # harnesses run at once (FUZZ_JOBS=1 leaves the other core free)
run_one() {
  local h=$1
  # This run's crashes only: an earlier run's (fixed since, and kept as a seed in tests/fuzz/corpus) is not one.
  rm -rf "$out/crashes/$h"
  mkdir -p "$out/corpus/$h" "$out/crashes/$h"
  local log="$out/fuzz_$h.log"
  # -timeout: an input taking over 10 s is a hang; -rss_limit_mb: 4 GB is a leak or a runaway allocation.
  "$out/tests/fuzz/fuzz_$h" "$out/corpus/$h" "tests/fuzz/corpus/$h" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=4096 -max_len=8192 -seed="$seed" -print_final_stats=1 -artifact_prefix="$out/crashes/$h/" >"$log" 2>&1
  local rc=$?
  local execs
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  local crashes
  crashes=$(ls "$out/crashes/$h" | wc -l)
  local line
  line=$(printf '%s %-14s %5ss %10s executions  %s crashes  exit %s' "$(date -u +%Y-%m-%dT%H:%M:%SZ)" "$h" "$seconds" "${execs:-0}" "$crashes" "$rc")
  echo "$line" | tee -a "$out/campaign.log"
  [ "$rc" -eq 0 ] && [ "$crashes" -eq 0 ]
}
failed=0
running=0
pids=()
for h in "${harnesses[@]}"; do
  run_one "$h" &
  pids+=($!)
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
    running=$((running - 1))
  fi
done
for p in "${pids[@]}"; do wait "$p" || failed=1; done
if [ "$failed" -ne 0 ]; then
  echo "fuzz.sh: a harness crashed; inputs are in $out/crashes/, logs in $out/fuzz_*.log" >&2
  exit 1
fi
echo "fuzz.sh: ${#harnesses[@]} harnesses, ${seconds} s each, no crash"
