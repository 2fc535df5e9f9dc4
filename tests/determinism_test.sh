#!/usr/bin/env bash
# The same seed gives the same bytes across builds and thread counts. usage: determinism_test.sh NOISEVO_A NOISEVO_B SRC
# NOISEVO_A and NOISEVO_B are two builds of the program (scripts/test.sh: the release build and the debug build,
# -O0 with AddressSanitizer and UBSan). Checked: the sequence folder of `simulate` (every file, byte for byte) and a
# sweep's cell files and results.csv, every column but the two timings, on 1 thread with A and 2 threads with B.
a=$1
b=$2
src=$3
source "$src/tests/lib.sh"
for scenario in "$src/scenarios/kitti_like.yaml" "$src/scenarios/kitti_border_bias.yaml" "$src/scenarios/tsukuba_like.yaml"; do
  name=$(basename "$scenario" .yaml)
  sed -e 's/frames: [0-9]*/frames: 6/' "$scenario" >"$work/$name.yaml"
  "$a" simulate "$work/$name.yaml" --out "$work/a_$name" >/dev/null 2>&1 || fail "simulate $name with $a"
  "$b" simulate "$work/$name.yaml" --out "$work/b_$name" >/dev/null 2>&1 || fail "simulate $name with $b"
  diff -r "$work/a_$name" "$work/b_$name" >/dev/null || fail "simulate $name: the two builds wrote different files"
done
"$a" sweep "$src/tests/data/tiny_sweep.yaml" --out "$work/sa" --threads 1 >/dev/null 2>&1 || fail "sweep with $a"
"$b" sweep "$src/tests/data/tiny_sweep.yaml" --out "$work/sb" --threads 2 >/dev/null 2>&1 || fail "sweep with $b"
for f in "$work/sa/cells"/*.csv "$work/sa/results.csv"; do
  rel=${f#"$work/sa/"}
  cmp -s <(no_timings "$f") <(no_timings "$work/sb/$rel") || fail "sweep: $rel differs between the builds"
done
finish
