"""The catalogue of bad inputs (tests/bad_inputs/<command>/<case>/): one clear line, no lost file.

Every case folder holds its input files and a ``case.toml``::

    description = "what is wrong"
    argv = ["spec.toml"]            # after `python -m <command>`, run in a copy of the folder
    exit = 2                        # the expected exit status (2 bad input, 3 numerical)
    message = "mesh.file"           # a fragment of the one error line
    needs = ["box.msh"]             # shared valid inputs, made once per session (FIXTURES)
    allowed_new = ["*.msh"]         # files the run may leave (globs; default: none)
    skip_if_root = false            # root can write read-only folders
    [[edit]]                        # changes to a copied shared file (damaged inputs)
    file = "se.h5"
    item = "matrices/S_bar"
    op = "scale"                    # scale (value = factor) | replace (value) | attr (name, value)
    value = -1.0

Each case runs in a subprocess (the worktree's packages first on the path) and must give the
exit status, the fragment in the one line containing ": error:", no traceback, its inputs
unchanged and no new file except the allowed ones (never a temporary ``*.partial-*``).  The
cases run concurrently (a thread pool of subprocesses), the assertions one test per case.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import importlib.util
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py
import numpy as np
import pytest

from superelement.atomic import PARTIAL_MARK

ROOT = Path(__file__).resolve().parents[1]
CATALOGUE = ROOT / "tests" / "bad_inputs"
COMMANDS = ("reduce", "reduce.sections", "solidfe", "dynamics", "meshes", "cases",
            "cases.flexure.side_by_side")
HAVE_DOLFINX = importlib.util.find_spec("dolfinx") is not None
HAVE_GMSH = importlib.util.find_spec("gmsh") is not None
#: Commands that need the reduce extra (DOLFINx, gmsh) to run at all.
HEAVY = {"reduce", "reduce.sections", "solidfe", "cases", "cases.flexure.side_by_side"}


def _cases() -> list[tuple[str, Path]]:
    return [(command, folder) for command in COMMANDS
            for folder in sorted((CATALOGUE / command).glob("*/"))
            if (folder / "case.toml").exists()]


CASES = _cases()


def counts() -> dict[str, int]:
    """Number of cases per command (the table in docs/errors.md)."""
    return {c: sum(1 for command, _ in CASES if command == c) for c in COMMANDS}


# ---------------------------------------------------------------------------- fixtures
def _beam_superelement(path: Path) -> None:
    """A valid superelement file: a Craig–Bampton steel bar with two normal modes."""
    spec = importlib.util.spec_from_file_location(
        "beam_superelement", ROOT / "tests" / "dynamics" / "beam_superelement.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    from superelement.file import write

    d = 0.01
    data = module.craig_bampton_bar(0.2, 2.1e11, 8.1e10, 7850.0, np.pi * d**2 / 4,
                                    np.pi * d**4 / 64, np.pi * d**4 / 64, np.pi * d**4 / 32)
    write(path, data)


def _beam_superelement_higher_order(path: Path) -> None:
    """The bar of :func:`_beam_superelement` with a cubic and quartic term in ε1 (schema 1.1)."""
    from superelement.file import with_higher_order
    from superelement.higher_order import HigherOrderTerms

    _beam_superelement(path)
    with_higher_order(path, HigherOrderTerms(np.array([0]), np.full((1, 1, 1), -1e12),
                                             np.full((1, 1, 1, 1), 1e15), "test", [1e-4]))


def _box_mesh(path: Path) -> None:
    """A valid tetrahedral bar (groups solid, p, q) from meshes.block."""
    from meshes.block import build

    build(path, l=0.1, h=0.02, t=0.02, element_size=0.02)


FIXTURES = {"se.h5": _beam_superelement, "se_higher_order.h5": _beam_superelement_higher_order,
            "box.msh": _box_mesh}


@pytest.fixture(scope="session")
def shared(tmp_path_factory) -> dict[str, Path]:
    """The shared valid inputs the cases ask for, each made once."""
    folder = tmp_path_factory.mktemp("shared_inputs")
    needed = {n for _, case in CASES for n in _spec(case).get("needs", [])}
    made = {}
    for name in sorted(needed):
        if name == "box.msh" and not HAVE_GMSH:
            continue
        FIXTURES[name](folder / name)
        made[name] = folder / name
    return made


def _spec(case: Path) -> dict:
    return tomllib.loads((case / "case.toml").read_text())


def _edit(folder: Path, edit: dict) -> None:
    path = folder / edit["file"]
    with h5py.File(path, "r+") as f:
        if edit["op"] == "attr":
            f[edit.get("item", "/")].attrs[edit["name"]] = edit["value"]
            return
        key = edit["item"]
        value = f[key][()] * edit["value"] if edit["op"] == "scale" else edit["value"]
        del f[key]
        f[key] = value
        if key == "matrices/S_bar" and edit["op"] == "scale":  # keep S = Eq. (20) of S̄
            f["matrices/S"][...] = f["matrices/S"][()] * edit["value"]


def _snapshot(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in folder.rglob("*") if p.is_file()}


def _prepare(command: str, case: Path, work: Path, shared: dict[str, Path]) -> Path:
    folder = work / command / case.name
    shutil.copytree(case, folder)
    (folder / "case.toml").unlink()
    for name in _spec(case).get("needs", []):
        shutil.copy(shared[name], folder / name)
    for edit in _spec(case).get("edit", []):
        _edit(folder, edit)
    return folder


def _run(command: str, folder: Path, spec: dict) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1"}
    env.pop("SUPERELEMENT_DEBUG", None)
    return subprocess.run([sys.executable, "-m", command, *spec["argv"]], cwd=folder, env=env,
                          capture_output=True, text=True, timeout=spec.get("timeout", 300))


def _skip_reason(command: str, spec: dict) -> str | None:
    if command in HEAVY and not HAVE_DOLFINX:
        return "needs DOLFINx (the reduce extra)"
    if (command == "meshes" or "box.msh" in spec.get("needs", [])) and not HAVE_GMSH:
        return "needs gmsh"
    if spec.get("skip_if_root") and os.geteuid() == 0:
        return "root can write read-only folders"
    return None


@pytest.fixture(scope="session")
def outcomes(request, tmp_path_factory, shared):
    """The selected runnable cases, run concurrently once: (command, name) -> outcome."""
    selected = {tuple(item.callspec.params.values()) for item in request.session.items
                if item.originalname == "test_bad_input"}
    work = tmp_path_factory.mktemp("bad_inputs")
    jobs = {}
    for command, case in CASES:
        spec = _spec(case)
        if (command, case) not in selected or _skip_reason(command, spec):
            continue
        folder = _prepare(command, case, work, shared)
        jobs[command, case.name] = (folder, _snapshot(folder), spec)
    workers = max(1, min(4, os.cpu_count() or 1))
    with concurrent.futures.ThreadPoolExecutor(workers) as pool:
        futures = {key: pool.submit(_run, key[0], folder, spec)
                   for key, (folder, _, spec) in jobs.items()}
        return {key: (jobs[key][0], jobs[key][1], f.result()) for key, f in futures.items()}


def _id(item) -> str:
    return f"{item[0]}/{item[1].name}"


@pytest.mark.parametrize(("command", "case"), CASES, ids=[_id(c) for c in CASES])
def test_bad_input(command, case, outcomes):
    spec = _spec(case)
    reason = _skip_reason(command, spec)
    if reason:
        pytest.skip(reason)
    folder, before, result = outcomes[command, case.name]
    err = result.stderr
    assert "Traceback" not in err, err[-3000:]
    assert result.returncode == spec["exit"], err[-3000:]
    errors = [line for line in err.splitlines() if ": error:" in line]
    assert len(errors) == 1, err[-3000:]
    assert spec["message"] in errors[0], errors[0]
    after = _snapshot(folder)
    assert {k: v for k, v in after.items() if k in before} == before, "an input was changed"
    new = sorted(set(after) - set(before))
    allowed = spec.get("allowed_new", [])
    stray = [n for n in new if PARTIAL_MARK in n or not any(Path(n).match(g) for g in allowed)]
    assert stray == [], f"files left behind: {stray}"


def test_the_catalogue_covers_every_command_with_at_least_60_cases():
    found = counts()
    assert all(found[c] >= 3 for c in COMMANDS), found
    assert sum(found.values()) >= 60, found


def test_docs_give_the_catalogue_counts():
    text = (ROOT / "docs" / "errors.md").read_text()
    for command, n in counts().items():
        assert f"| `{command}` | {n} |" in text, (command, n)
