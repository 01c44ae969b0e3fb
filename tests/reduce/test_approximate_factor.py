"""The approximate-factor path: a block low-rank factor, corrected by CG, changes no result.

The mesh is small but its separators are large enough for MUMPS' BLR to compress (about
16k DOFs), and the dropping parameter is loose, so one pass over the BLR factor is far
from the exact solve: the tests show that the factor really is approximate and that
every stage still returns what the full-rank factor gives.
"""

import re

import dolfinx_solver  # noqa: F401

import dolfinx
import numpy as np
import pytest
from reduce_fixtures import box_mesh, spec_dict

from reduce import factor as factor_module
from reduce import solvers
from reduce.factor import Factor
from reduce.modes.constraint import constraint_modes
from reduce.modes.normal import normal_modes
from reduce.modes.warping import warping_modes
from reduce.problem import build_problem
from reduce.reductor import reduce_component
from reduce.spec import spec_from_dict
from superelement.errors import ConvergenceError

pytestmark = pytest.mark.petsc

LOOSE = 1e-3  # CNTL(7): one BLR pass has a forward error of about 1e-2 here


def block():
    return box_mesh(0.1, 0.08, 0.07, [10, 8, 7], cell=dolfinx.mesh.CellType.tetrahedron)


@pytest.fixture(scope="module")
def problem():
    p = build_problem(block(), spec_from_dict(spec_dict()))
    yield p
    p.destroy()


@pytest.fixture(scope="module")
def factors(problem):
    exact = Factor(solvers.make_cholesky_ksp(problem.clamped_stiffness(), prefix="t_exact_"))
    blr = Factor(solvers.make_cholesky_ksp(problem.clamped_stiffness(), prefix="t_blr_", blr=True,
                                           blr_tolerance=LOOSE), approximate=True)
    yield exact, blr
    exact.destroy()
    blr.destroy()


def relative(a, b):
    return np.abs(a - b).max() / np.abs(a).max()


def test_corrected_solves_give_the_exact_factors_constraint_modes(problem, factors):
    exact, blr = factors
    V = constraint_modes(problem, exact)
    raw = Factor(blr.ksp)  # the same BLR factor, used as if it were exact
    assert relative(V, constraint_modes(problem, raw)) > 1e-4  # one pass is far off
    steps = blr.cg_steps
    assert relative(V, constraint_modes(problem, blr)) < 1e-10
    assert blr.cg_steps - steps >= 3  # the CG did the work
    assert blr.worst_backward_error <= factor_module.BACKWARD_ERROR


def test_a_factor_too_inexact_for_the_allowed_steps_raises(problem, factors, monkeypatch):
    monkeypatch.setattr(factor_module, "MAX_STEPS", 1)
    with pytest.raises(ConvergenceError, match=r"backward error .* solver\.blr_tolerance"):
        constraint_modes(problem, factors[1])


@pytest.mark.parametrize("method", ["block-lanczos",
                                    pytest.param("krylov-schur", marks=pytest.mark.slow)])
def test_normal_modes_with_the_blr_factor_are_the_exact_ones(problem, factors, method):
    """Block Davidson (block-lanczos with a BLR factor): fewer columns than Lanczos.

    Davidson expands by the residuals of the 4 wanted pairs only and drops converged
    ones from the block (measured here: 19 passes, 57 columns), Lanczos works with
    blocks of 6 (16 passes, 90 columns).
    """
    exact, blr = factors
    passes, columns = (exact.passes, blr.passes), (exact.columns, blr.columns)
    a = normal_modes(problem, exact, 4, method=method)
    b = normal_modes(problem, blr, 4, method=method)
    assert np.allclose(a.frequencies_hz, b.frequencies_hz, rtol=1e-9, atol=0)
    assert relative(a.modes, b.modes) < 1e-7
    if method == "block-lanczos":
        assert blr.columns - columns[1] <= 0.7 * (exact.columns - columns[0])
        assert blr.passes - passes[1] <= exact.passes - passes[0] + 4


def test_reduction_with_blr_forced_on_equals_the_exact_path():
    """S̄, M̄, S within 1e-8 relative, frequencies within 1e-9 (issue 15), and tighter."""
    spec = spec_dict(normal=4, warping=(True, True))
    exact = reduce_component(spec | {"solver": {"blr": False}}, mesh=block())
    blr = reduce_component(spec | {"solver": {"blr": True, "blr_tolerance": 1e-5}},
                           mesh=block())
    solver = blr.data.provenance["solver"]
    assert solver["blr_applied"] and solver["factor"]["blr_compression"] < 0.95
    for stage in ("constraint_modes", "warping_modes"):  # Davidson needs no corrected solve
        assert solver["passes"][stage]["cg_steps"] >= 1, stage  # corrections were needed
    # the warping CG takes the block solves of the exact path (6 here), each corrected
    # (3 passes measured at this CNTL(7)): the inexact factor does not slow the outer CG
    warping = [r.data.provenance["warping"]["warping_q"]["block_solves_all_sides"]
               for r in (exact, blr)]
    assert warping[0] == warping[1] <= 6
    exact_passes = exact.data.provenance["solver"]["passes"]["warping_modes"]["passes"]
    assert exact_passes == warping[0]
    assert solver["passes"]["warping_modes"]["passes"] <= 4 * exact_passes
    # the deflation solve has 12 columns per side: its 3 rigid fields come from V
    exact_columns = exact.data.provenance["solver"]["passes"]["warping_modes"]["columns"]
    assert 24 + (exact_passes - 1) <= exact_columns <= 24 + 2 * (exact_passes - 1)
    assert not exact.data.provenance["solver"]["blr_applied"]
    # issue 15 asks for 1e-8 (S̄, M̄, S) and 1e-9 (frequencies); measured 9e-15 (S̄, S),
    # 2.4e-11 (M̄) and 7e-15, so the test is tighter, to notice a loss of accuracy early
    for name, limit in (("S_bar", 1e-12), ("M_bar", 1e-9), ("S", 1e-12)):
        assert relative(getattr(exact, name), getattr(blr, name)) < limit, name
    assert np.allclose(exact.frequencies_hz, blr.frequencies_hz, rtol=1e-12, atol=0)


def test_warping_cg_stops_when_it_stagnates():
    """An unreachable tolerance fails after the stagnation window, not after max_it steps."""
    small = build_problem(box_mesh(0.1, 0.02, 0.01, [10, 2, 2]),
                          spec_from_dict(spec_dict(warping=(False, True))))
    ksp = solvers.make_cholesky_ksp(small.clamped_stiffness(), prefix="t_stall_")
    try:
        V = constraint_modes(small, ksp)
        with pytest.raises(ConvergenceError, match="stagnated") as err:
            warping_modes(small, ksp, V, ["q"], rtol=1e-30, max_it=5000)
        steps = int(re.search(r"after (\d+) iterations", str(err.value)).group(1))
        assert steps < 200
    finally:
        ksp.destroy()
        small.destroy()
