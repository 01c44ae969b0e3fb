#!/usr/bin/env bash
# Set up the project's virtual environment, the way a new user meets it.
#
#   scripts/bootstrap.sh [EXTRAS]      e.g. scripts/bootstrap.sh reduce,test
#
# Finds a Python >= 3.12 (PATH first, then pyenv), creates .venv next to this
# repository's pyproject.toml, and installs the project into it in editable mode
# with the requested extras.  A second run with unchanged pyproject.toml and
# extras reuses .venv and takes a second.  Prints the venv's python path on
# the last line of stdout.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
extras=${1:-reduce,test}
venv="$root/.venv"

say() { echo "[bootstrap] $*" >&2; }

python_ok() {  # $1: interpreter; true when it is CPython >= 3.12 with venv support
    "$1" -c 'import sys, venv, ensurepip; sys.exit(0 if sys.version_info >= (3, 12) else 1)' \
        >/dev/null 2>&1
}

find_python() {
    local c
    for c in python3.13 python3.12 python3 python; do
        if command -v "$c" >/dev/null 2>&1 && python_ok "$(command -v "$c")"; then
            command -v "$c"; return 0
        fi
    done
    local roots=()
    if command -v pyenv >/dev/null 2>&1; then roots+=("$(pyenv root)/versions"); fi
    roots+=("${PYENV_ROOT:-$HOME/.pyenv}/versions")
    local d
    for d in "${roots[@]}"; do
        [ -d "$d" ] || continue
        # newest first
        for c in $(ls -1 "$d" 2>/dev/null | grep -E '^3\.[0-9]+(\.[0-9]+)?$' | sort -t. -k1,1n -k2,2n -k3,3n -r); do
            if [ -x "$d/$c/bin/python3" ] && python_ok "$d/$c/bin/python3"; then
                echo "$d/$c/bin/python3"; return 0
            fi
        done
    done
    return 1
}

stamp_of() {  # what the installed venv was built from
    { cat "$root/pyproject.toml"; echo "extras=$extras"; } | sha256sum | cut -d' ' -f1
}

if [ -x "$venv/bin/python" ] && python_ok "$venv/bin/python" \
        && [ "$(cat "$venv/.bootstrap-stamp" 2>/dev/null)" = "$(stamp_of)" ]; then
    say "reusing $venv ($("$venv/bin/python" --version))"
    echo "$venv/bin/python"; exit 0
fi

if ! py=$(find_python); then
    say "ERROR: no Python >= 3.12 found on PATH or under pyenv."
    say "       DOLFINx (wheel dolfinx-solver-real) needs CPython >= 3.12."
    say "       Install one (e.g. 'pyenv install 3.12') or put python3.12 on PATH, then rerun."
    exit 2
fi
if [ ! -x "$venv/bin/python" ] || ! python_ok "$venv/bin/python"; then
    say "creating $venv with $py ($("$py" --version 2>&1))"
    rm -rf "$venv"
    "$py" -m venv "$venv"
fi
say "installing the project with extras [$extras] (about 30 s on a fresh machine)"
t0=$(date +%s)
"$venv/bin/python" -m pip install --quiet --upgrade pip >&2
"$venv/bin/python" -m pip install --quiet -e "$root[$extras]" >&2
stamp_of > "$venv/.bootstrap-stamp"
say "installed in $(( $(date +%s) - t0 )) s"
echo "$venv/bin/python"
