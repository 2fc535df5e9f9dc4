#!/usr/bin/env bash
# The command line as a user meets it. usage: cli_test.sh NOISEVO SOURCE_DIR PYTHON
set -uo pipefail
noisevo=$1
src=$2
python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
check() {  # check NAME EXPECTED_EXIT COMMAND...; stderr goes to $work/err
  local name=$1 expected=$2
  shift 2
  "$@" >"$work/out" 2>"$work/err"
  local rc=$?
  if [ "$rc" -ne "$expected" ]; then
    echo "FAIL $name: exit $rc, expected $expected"; cat "$work/err"; failures=$((failures + 1))
  else
    echo "ok   $name"
  fi
}
expect_stderr() {  # expect_stderr NAME TEXT: stderr is one line and holds TEXT
  if [ "$(wc -l <"$work/err")" -ne 1 ] || ! grep -qF -- "$2" "$work/err"; then
    echo "FAIL $1: stderr should be one line with '$2', was:"; cat "$work/err"; failures=$((failures + 1))
  fi
}

check help 0 "$noisevo" --help
check simulate_help 0 "$noisevo" simulate --help
check no_subcommand 2 "$noisevo"
check unknown_option 2 "$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/x" --colour red
check missing_scenario 2 "$noisevo" simulate "$work/nope.yaml" --out "$work/x"
printf 'name: bad\nnoise:\n  sigma_px: -1\n' >"$work/bad.yaml"
check bad_scenario 2 "$noisevo" simulate "$work/bad.yaml" --out "$work/bad_out"
expect_stderr bad_scenario "bad.yaml:3: key 'noise.sigma_px': must be >= 0"
[ -e "$work/bad_out" ] && { echo "FAIL bad_scenario left output"; failures=$((failures + 1)); }
printf 'name: bad\nnoize:\n  sigma_px: 1\n' >"$work/typo.yaml"
check typo_key 2 "$noisevo" simulate "$work/typo.yaml" --out "$work/bad_out"
expect_stderr typo_key "typo.yaml:2: key 'noize': unknown key"
mkdir -p "$work/precious" && echo keep >"$work/precious/data.txt"
check foreign_out 2 "$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/precious"
expect_stderr foreign_out "not an output folder"

# The default scenario, checked by a script that knows only CONVENTIONS.md.
check simulate_kitti_like 0 "$noisevo" simulate "$src/scenarios/kitti_like.yaml" --out "$work/seq"
check conventions 0 "$python" "$src/tests/check_sequence.py" "$work/seq"
# Zero noise, no outliers: every inlier reprojects under the poses file's motion.
sed -e 's/sigma_px: 0.5/sigma_px: 0/' -e 's/rate: 0.3/rate: 0/' -e 's/frames: 50/frames: 8/' \
  "$src/scenarios/kitti_like.yaml" >"$work/exact.yaml"
check simulate_exact 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact"
check conventions_exact 0 "$python" "$src/tests/check_sequence.py" "$work/exact" --exact
# Same seed: same bytes; --seed changes the data; rerunning replaces our own folder.
check simulate_again 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact2"
diff -r "$work/exact" "$work/exact2" >/dev/null || { echo "FAIL same seed gave different files"; failures=$((failures + 1)); }
check simulate_seed 0 "$noisevo" simulate "$work/exact.yaml" --out "$work/exact2" --seed 7
diff -q "$work/exact/matches/000001.csv" "$work/exact2/matches/000001.csv" >/dev/null &&
  { echo "FAIL --seed did not change the data"; failures=$((failures + 1)); }
check demo 0 "$noisevo" demo --out "$work/demo"
grep -q "wrote" "$work/out" || { echo "FAIL demo does not say where files went"; failures=$((failures + 1)); }

echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
