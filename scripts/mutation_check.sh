#!/usr/bin/env bash
# Mutation check (a labelled tier, not the default CI run): about 20 small deliberate bugs, one at a time, in a copy
# of the source (build/mutation/src); each must make a test fail. Prints the table MUTATION | FILE | CAUGHT BY and
# writes it to build/mutation/report.md; exits 1 if one is not caught (NONE) or an edit no longer applies.
#   bash scripts/mutation_check.sh [NAME ...]
# The list, with the tests meant to catch each, is in scripts/mutation_check.py (docs/development.md#mutation-check).
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 scripts/mutation_check.py "$@"
