#!/usr/bin/env bash
# README command 1: set up (or reuse) .venv and run the main job on the embedded
# default case: reduce a component to a superelement, build a mechanism from it,
# print its eigenfrequencies and write a plot.
#   scripts/demo.sh [options of 'python -m cases demo']
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
py=$("$root/scripts/bootstrap.sh" reduce,test | tail -n1)
cd "$root"
# The multibody models are small dense matrices: threaded BLAS only adds contention.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
PATH="$(dirname "$py"):$PATH" "$py" -m cases demo "$@"
