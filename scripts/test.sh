#!/usr/bin/env bash
# README command 2: set up (or reuse) .venv and run the test suite and the linter.
#   scripts/test.sh [pytest arguments]     e.g. scripts/test.sh -m slow
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
py=$("$root/scripts/bootstrap.sh" reduce,test | tail -n1)
bin=$(dirname "$py")
cd "$root"
# The multibody models are small dense matrices: threaded BLAS only adds contention.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
echo "== ruff check"
"$bin/ruff" check .
echo "== pytest"
PATH="$bin:$PATH" "$py" -m pytest "$@"
