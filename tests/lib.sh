# Shared by the shell tests (source it after reading the arguments): a scratch folder $work removed on exit (a test
# may set $cleanup to a command run first), a failure count, and the closing line CTest and CI read.
set -uo pipefail
work=$(mktemp -d)
cleanup=":"
trap 'eval "$cleanup"; rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
check() {  # check NAME EXPECTED_EXIT COMMAND...: stdout to $work/out, stderr to $work/err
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
# A CSV without its last two columns (init_ms, refine_ms): the only ones that differ between identical runs.
no_timings() { awk -F, -v OFS=, '{NF -= 2; print}' "$1"; }
# skip_absent DIR WHAT: true (after "skip: WHAT is absent") when DIR is missing outside CI; in CI a missing DIR is a
# failure (exit 1): CI has ../shared/data.
skip_absent() {
  [ -d "$1" ] && return 1
  if [ "${CI:-}" = true ]; then echo "FAIL $2 is absent in CI"; exit 1; fi
  echo "skip: $2 is absent"
}
finish() {
  echo "$((failures == 0 ? 1 : 0)) passed, $failures failed"
  [ "$failures" -eq 0 ]
}
