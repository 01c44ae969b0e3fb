"""The memory settings of ``[solver]``: out-of-core factor, BLR variant and compressed
contribution blocks, a working-memory limit — applied (read back from the factor after
set-up, the out-of-core files found where they were asked for), recorded, and without
effect on the superelement (the same factor, kept on disk: equal to round-off).
"""

import json
import subprocess
import sys
from pathlib import Path

import dolfinx_solver  # noqa: F401

import numpy as np
import pytest
from reduce_fixtures import STEEL, gmsh_box, write_spec

from reduce import solvers
from reduce.mesh import read_mesh
from reduce.pipeline import reduce
from reduce.problem import build_problem
from reduce.spec import spec_from_dict
from superelement.errors import CheckError, NumericalError, SpecError

pytestmark = pytest.mark.petsc


@pytest.fixture(scope="module")
def box(tmp_path_factory) -> Path:
    return gmsh_box(tmp_path_factory.mktemp("memory") / "box.msh", size=0.004)


def _spec(msh: Path, **solver) -> dict:
    return {"mesh": {"file": str(msh)}, "material": [{"group": "solid", **STEEL}],
            "interface": {"p": {"group": "p", "warping": True},
                          "q": {"group": "q", "warping": True}},
            "modes": {"normal": 4}, "solver": {"blr": False} | solver}


def _reduce(msh: Path, **solver):
    return reduce(_spec(msh, **solver), mesh=read_mesh(msh), write=False)


def _rel(a, b) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


def _same(r, ref, tol: float) -> None:
    assert _rel(r.S_bar, ref.S_bar) < tol
    assert _rel(r.M_bar, ref.M_bar) < tol
    assert _rel(r.frequencies_hz, ref.frequencies_hz) < tol


@pytest.fixture(scope="module")
def in_core(box):
    return _reduce(box)


def test_out_of_core_gives_the_in_core_superelement(box, in_core, tmp_path):
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    r = _reduce(box, out_of_core=True, out_of_core_dir=str(scratch))
    record = r.data.provenance["solver"]
    factor, ref = record["factor"], in_core.data.provenance["solver"]["factor"]
    assert record["out_of_core"] and record["out_of_core_dir"] == str(scratch)
    assert factor["ICNTL(22)"] == 1 and ref["ICNTL(22)"] == 0
    files = factor["out_of_core_files"]
    assert Path(files["folder"]).parent == scratch  # a subfolder of the one asked for
    assert files["files"] >= 1 and files["mb"] > 0.5  # the factor really went to disk
    used, used_in_core = (f["memory_mb"]["INFOG(22)_used_sum"] for f in (factor, ref))
    assert used < 0.8 * used_in_core  # and out of the memory
    assert list(scratch.iterdir()) == []  # removed after the run
    _same(r, in_core, 1e-12)  # the same factor: round-off only


def test_an_out_of_core_request_that_is_lost_is_caught(box, monkeypatch, tmp_path):
    problem = build_problem(read_mesh(box), spec_from_dict(_spec(box)))
    original = solvers.mumps_controls

    def losing(**kwargs):  # as if ICNTL(22) never reached MUMPS
        icntl, cntl = original(**kwargs)
        icntl.pop(22, None)
        return icntl, cntl

    monkeypatch.setattr(solvers, "mumps_controls", losing)
    try:
        with pytest.raises(CheckError, match="wrote no factor file"):
            solvers.make_cholesky_ksp(problem.clamped_stiffness(), out_of_core_dir=tmp_path)
    finally:
        problem.destroy()


def test_blr_memory_controls_are_read_back(box, in_core, tmp_path):
    r = _reduce(box, blr=True, compress_contribution_blocks=True, blr_variant="UCFS",
                out_of_core=True, out_of_core_dir=str(tmp_path))
    factor = r.data.provenance["solver"]["factor"]
    assert (factor["ICNTL(35)"], factor["ICNTL(36)"], factor["ICNTL(37)"],
            factor["ICNTL(22)"]) == (1, 1, 1, 1)
    assert factor["memory_mb"]["INFOG(36)_estimate_blr_in_core_max"] > 0
    _same(r, in_core, 1e-11)  # the corrected BLR solves: as accurate as exact ones


def test_blr_factors_stored_full_rank_out_of_core(box, in_core, tmp_path):
    """ICNTL(35) = 3: BLR in the factorisation only; out of core every factor is on disk."""
    r = _reduce(box, blr=True, blr_factors="full-rank", compress_contribution_blocks=True,
                out_of_core=True, out_of_core_dir=str(tmp_path))
    solver = r.data.provenance["solver"]
    assert (solver["factor"]["ICNTL(35)"], solver["factor"]["ICNTL(22)"]) == (3, 1)
    assert solver["blr_factors"] == "full-rank"
    files = solver["factor"]["out_of_core_files"]
    # every factor entry, full rank, is in the file (8 bytes each)
    assert files["mb"] * 2**20 >= 8 * solver["factor"]["INFOG(29)_factor_entries"]
    _same(r, in_core, 1e-11)  # still an approximate factor: the solves are corrected


def test_memory_limit_is_applied_and_a_too_small_one_fails(box, in_core):
    memory = in_core.data.provenance["solver"]["factor"]["memory_mb"]
    need = memory["INFOG(16)_estimate_in_core_max"]
    r = _reduce(box, memory_limit_mb=2 * need + 10)
    assert r.data.provenance["solver"]["factor"]["ICNTL(23)"] == 2 * need + 10
    _same(r, in_core, 1e-15)
    with pytest.raises(NumericalError, match="memory_limit_mb is below"):
        _reduce(box, memory_limit_mb=max(need // 10, 1))
    # the failed factorisation does not break the factorisation count of the next run in
    # the same process (a batch): PETSc's log event it left open is closed
    again = _reduce(box)
    assert again.checks["factorizations"] == 1
    _same(again, in_core, 1e-15)


@pytest.mark.parametrize("solver, message", [
    ({"out_of_core": True, "out_of_core_dir": "missing"}, "must be an existing folder"),
    ({"out_of_core": True, "out_of_core_dir": "spec.toml"}, "must be an existing folder"),
    ({"out_of_core_dir": "."}, "needs out_of_core = true"),
    ({"blr": False, "compress_contribution_blocks": True}, "needs blr = true"),
    ({"blr": True, "blr_variant": "FSCU"}, "blr_variant must be one of"),
    ({"blr": True, "blr_factors": "low-rank"}, "blr_factors must be one of"),
    ({"blr": False, "blr_factors": "full-rank"}, "needs blr = true"),
    ({"memory_limit_mb": -1}, "memory_limit_mb must be"),
])
def test_bad_memory_settings_are_refused(tmp_path, solver, message):
    (tmp_path / "spec.toml").write_text("")
    spec = _spec(tmp_path / "box.msh")
    spec["solver"] = solver
    with pytest.raises(SpecError, match=message):
        spec_from_dict(spec, base_dir=tmp_path)


@pytest.mark.mpi
def test_out_of_core_on_two_ranks(box, in_core, tmp_path):
    (tmp_path / "box.msh").write_bytes(box.read_bytes())
    (tmp_path / "scratch").mkdir()
    write_spec(tmp_path / "c.toml", "box.msh", """
[modes]
normal = 4
[solver]
blr = false
out_of_core = true
out_of_core_dir = "scratch"
""")
    text = (tmp_path / "c.toml").read_text()
    for side in ("p", "q"):
        text = text.replace(f'group = "{side}"', f'group = "{side}"\nwarping = true')
    (tmp_path / "c.toml").write_text(text)
    res = subprocess.run([str(Path(sys.executable).parent / "mpiexec"), "-n", "2",
                          sys.executable, "-m", "reduce", "c.toml", "--quiet", "--json"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    found = json.loads(res.stdout)
    factor = found["solver"]["factor"]
    assert factor["ranks"] == 2 and factor["ICNTL(22)"] == 1
    assert factor["out_of_core_files"]["files"] >= 2  # each rank wrote its part
    assert list((tmp_path / "scratch").iterdir()) == []
    quad = found["quadrature"]  # --json also reports the quadrature degrees used
    assert (quad["K"], quad["M"], quad["straight_cells"]) == (2, 4, True)
    freqs = np.array(found["normal_frequencies_hz"])
    assert _rel(freqs, in_core.frequencies_hz) < 1e-10
