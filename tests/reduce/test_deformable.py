"""Deformable-interface modes from a prescribed field (Sect. 4.2, Eq. 39)."""

import numpy as np
import pytest
from reduce_fixtures import box_mesh, spec_dict

from reduce import solvers
from reduce.modes.deformable import prescribed_interface_mode, remove_rigid_motion
from reduce.operators import rigid_body_modes
from reduce.problem import build_problem
from reduce.reductor import reduce_component
from reduce.spec import spec_from_dict
from superelement.errors import InterfaceError

pytestmark = pytest.mark.petsc


def sheet():
    return box_mesh(0.02, 0.002, 0.04, [6, 2, 12])


def test_eq39_removes_exactly_the_rigid_part():
    rng = np.random.default_rng(1)
    points = rng.uniform(-1, 1, (30, 3))
    rigid = rigid_body_modes(points).reshape(-1, 6) @ rng.standard_normal(6)
    deform = rng.standard_normal((30, 3))
    cleaned = remove_rigid_motion(points, deform + rigid.reshape(-1, 3))
    assert np.allclose(cleaned, remove_rigid_motion(points, deform), atol=1e-12)
    assert np.allclose(remove_rigid_motion(points, cleaned), cleaned, atol=1e-12)
    assert np.abs(rigid_body_modes(points).reshape(-1, 6).T @ cleaned.ravel()).max() < 1e-10


def test_prescribing_a_warping_trace_gives_back_the_warping_mode():
    spec = spec_dict(warping=(False, True))
    r = reduce_component(spec, mesh=sheet(), keep_basis=True)
    trace = r.data.traces["warping_q"]
    problem = build_problem(sheet(), spec_from_dict(spec))
    ksp = solvers.make_cholesky_ksp(problem.clamped_stiffness())
    try:
        mode = prescribed_interface_mode(problem, ksp, "q", trace.points, trace.displacements)
        W = r.basis[:, 12]
        assert np.abs(mode - W).max() < 1e-8 * np.abs(W).max()
        with pytest.raises(InterfaceError, match="does not cover every interface node"):
            prescribed_interface_mode(problem, ksp, "q", trace.points[::2],
                                      trace.displacements[::2])
    finally:
        ksp.destroy()
        problem.destroy()
