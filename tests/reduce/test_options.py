"""Spec and solver options: the physics does not change, and every setting takes effect.

Every MUMPS control the code asks for must be the one the factor holds after set-up
(issue 15: the options used to be deleted before ``KSPSetUp`` and BLR never happened).
"""

import json

import dolfinx_solver  # noqa: F401
from petsc4py import PETSc

import dolfinx
import numpy as np
import pytest
from reduce_fixtures import box_mesh, gmsh_box, spec_dict, write_spec

from reduce import cli, solvers
from reduce.problem import build_problem
from reduce.reductor import reduce_component
from reduce.spec import spec_from_dict
from solidfe.solvers import direct_solver
from superelement.errors import CheckError

pytestmark = pytest.mark.petsc


def relative(a, b):
    return np.abs(a - b).max() / np.abs(a).max()


def test_length_unit_scales_as_dimensional_analysis_says(tmp_path):
    """One mesh file read as mm and as m (a body 1000 x larger).

    Energy ~ E L³ strain², translations ~ L strain, rotations ~ strain, so an entry of
    S̄ scales as L^(3 − t_i − t_j) and of M̄ as L^(5 − t_i − t_j), t = 1 for a
    translation coordinate.
    """
    mm = gmsh_box(tmp_path / "mm.msh", L=100.0, h=20.0, b=10.0, size=10.0)
    results = {}
    for unit in ("mm", "m"):
        d = spec_dict()
        d["mesh"] = {"file": str(mm), "length_unit": unit}
        d["interface"]["q"]["node"] = [100.0, 12.0, 5.0]  # off the centroid, in the unit
        results[unit] = reduce_component(d)
    small, big = results["mm"], results["m"]
    assert small.data.l0 == pytest.approx(np.hypot(0.1, 0.002), rel=1e-12)
    assert np.allclose(small.data.r_q, [0.1, 0.012, 0.005], atol=1e-15)
    t_e = np.array([1, 0, 0, 0, 0, 0])  # μ̄_e = (u_X^q, φ_X^q, φ_Y^p, φ_Y^q, φ_Z^p, φ_Z^q)
    t = np.array([1, 1, 1, 0, 0, 0] * 2)
    s = 1000.0
    assert relative(big.S_bar, small.S_bar * s ** (3 - t_e[:, None] - t_e[None, :])) < 1e-9
    assert relative(big.M_bar, small.M_bar * s ** (5 - t[:, None] - t[None, :])) < 1e-9


@pytest.fixture(scope="module")
def stiffness():
    """K_clamped of a block whose separators are large enough for BLR to compress (16k DOFs)."""
    mesh = box_mesh(0.1, 0.08, 0.07, [10, 8, 7], cell=dolfinx.mesh.CellType.tetrahedron)
    problem = build_problem(mesh, spec_from_dict(spec_dict()))
    yield problem.clamped_stiffness()
    problem.destroy()


def _factor(ksp):
    return ksp.getPC().getFactorMatrix()


def test_requested_mumps_controls_are_read_back_from_the_factor(stiffness):
    full = solvers.make_cholesky_ksp(stiffness, prefix="t_full_")
    blr = solvers.make_cholesky_ksp(stiffness, prefix="t_blr_", blr=True, blr_tolerance=1e-3)
    try:
        F, B = _factor(full), _factor(blr)
        assert (F.getMumpsIcntl(7), F.getMumpsInfog(7), F.getMumpsIcntl(35)) == (5, 5, 0)
        assert (B.getMumpsIcntl(7), B.getMumpsInfog(7), B.getMumpsIcntl(35)) == (5, 5, 1)
        assert B.getMumpsCntl(7) == 1e-3
        # BLR really compressed the factor, and its solves differ from the full-rank ones
        assert B.getMumpsInfog(35) < 0.95 * F.getMumpsInfog(35)
        x, b = stiffness.createVecs()
        x.setRandom()
        stiffness.mult(x, b)
        x_full, x_blr = b.duplicate(), b.duplicate()
        full.solve(b, x_full)
        blr.solve(b, x_blr)
        assert (x_full - x).norm() < 1e-10 * x.norm()
        assert (x_blr - x).norm() > 1e-5 * x.norm()
        settings = solvers.factor_settings(blr)
        assert settings["ordering_used"] == "METIS"
        assert settings["blr_compression"] < 0.95
    finally:
        full.destroy()
        blr.destroy()


def test_check_fails_when_the_options_are_deleted_before_set_up(stiffness):
    """The pattern of issue 15: prefixed options, setFromOptions, delete, setUp."""
    opts = PETSc.Options()
    ksp = PETSc.KSP().create(stiffness.getComm())
    ksp.setOperators(stiffness)
    ksp.setOptionsPrefix("t_old_")
    options = {"ksp_type": "preonly", "pc_type": "cholesky",
               "pc_factor_mat_solver_type": "mumps", "mat_mumps_icntl_35": 1,
               "mat_mumps_cntl_7": 1e-8}
    for key, value in options.items():
        opts["t_old_" + key] = value
    ksp.setFromOptions()
    for key in options:
        del opts["t_old_" + key]
    ksp.setUp()
    try:
        with pytest.raises(CheckError, match=r"ICNTL\(35\) is 0 after set-up, 1 was requested"):
            solvers.check_controls(ksp, {35: 1}, {7: 1e-8}, "t_old_")
    finally:
        ksp.destroy()


def test_a_command_line_option_that_contradicts_a_request_is_reported(stiffness):
    opts = PETSc.Options()
    opts["t_cmd_mat_mumps_icntl_7"] = 4  # PORD instead of the requested METIS
    try:
        with pytest.raises(CheckError, match=r"ICNTL\(7\) is 4 after set-up, 5 was requested"):
            solvers.make_cholesky_ksp(stiffness, prefix="t_cmd_")
    finally:
        del opts["t_cmd_mat_mumps_icntl_7"]


def test_an_added_command_line_option_takes_effect_and_is_recorded(stiffness):
    opts = PETSc.Options()
    opts["t_add_mat_mumps_icntl_14"] = 40
    try:
        ksp = solvers.make_cholesky_ksp(stiffness, prefix="t_add_")
    finally:
        del opts["t_add_mat_mumps_icntl_14"]
    assert solvers.factor_settings(ksp)["ICNTL(14)"] == 40
    ksp.destroy()


def test_nonlinear_reference_solver_types_are_in_effect_and_no_option_is_left():
    before = set(PETSc.Options().getAll())
    ksp = direct_solver(PETSc.COMM_WORLD)
    pc = ksp.getPC()
    assert (ksp.getType(), pc.getType(), pc.getFactorSolverType()) == (
        "preonly", "cholesky", "mumps")
    assert set(PETSc.Options().getAll()) == before
    ksp.destroy()


def test_provenance_and_json_report_carry_the_read_back_settings(tmp_path, capsys):
    msh = gmsh_box(tmp_path / "box.msh", L=0.1, size=0.01)
    spec = write_spec(tmp_path / "c.toml", str(msh), "[modes]\nnormal = 2\n")
    assert cli.main([str(spec), "--json", "--quiet"]) == 0
    solver = json.loads(capsys.readouterr().out)["solver"]
    assert solver["blr"] == "auto" and solver["blr_applied"] is False  # small: exact
    factor = solver["factor"]
    assert (factor["ICNTL(7)"], factor["ordering_used"], factor["ICNTL(35)"]) == (5, "METIS", 0)
    assert solver["passes"]["constraint_modes"]["passes"] == 1  # one block solve
    assert solver["passes"]["all"]["cg_steps"] == 0


def test_p1_elements_reproduce_rigid_motions_and_are_stiffer_than_p2():
    p1 = reduce_component({**spec_dict(), "mesh": {"element": "P1"}},
                          mesh=box_mesh(0.1, 0.02, 0.01, [10, 2, 2]))
    p2 = reduce_component(spec_dict(), mesh=box_mesh(0.1, 0.02, 0.01, [10, 2, 2]))
    assert p1.checks["rigid_field_error"] < 1e-9
    assert p1.data.provenance["element"] == "P1 hexahedron"
    # a coarser displacement space on the same mesh can only be stiffer (energy bound)
    assert np.all(np.diag(p1.S_bar) > np.diag(p2.S_bar))
