"""Spec options that must not change the physics: length unit, BLR, element degree."""

import numpy as np
import pytest
from reduce_fixtures import box_mesh, gmsh_box, spec_dict

from reduce.reductor import reduce_component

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
        results[unit] = reduce_component(d, write=False)
    small, big = results["mm"], results["m"]
    assert small.data.l0 == pytest.approx(np.hypot(0.1, 0.002), rel=1e-12)
    assert np.allclose(small.data.r_q, [0.1, 0.012, 0.005], atol=1e-15)
    t_e = np.array([1, 0, 0, 0, 0, 0])  # μ̄_e = (u_X^q, φ_X^q, φ_Y^p, φ_Y^q, φ_Z^p, φ_Z^q)
    t = np.array([1, 1, 1, 0, 0, 0] * 2)
    s = 1000.0
    assert relative(big.S_bar, small.S_bar * s ** (3 - t_e[:, None] - t_e[None, :])) < 1e-9
    assert relative(big.M_bar, small.M_bar * s ** (5 - t[:, None] - t[None, :])) < 1e-9


def test_blr_factorisation_changes_nothing_that_matters():
    exact = reduce_component(spec_dict(normal=3, warping=(False, True)),
                             mesh=box_mesh(0.1, 0.02, 0.01, [10, 2, 2]), write=False)
    blr = reduce_component(spec_dict(normal=3, warping=(False, True),
                                     solver={"blr": True, "blr_tolerance": 1e-8}),
                           mesh=box_mesh(0.1, 0.02, 0.01, [10, 2, 2]), write=False)
    assert relative(exact.S_bar, blr.S_bar) < 1e-6
    assert np.allclose(exact.frequencies_hz, blr.frequencies_hz, rtol=1e-6)
    assert blr.data.provenance["solver"]["blr"] is True


def test_p1_elements_reproduce_rigid_motions_and_are_stiffer_than_p2():
    p1 = reduce_component({**spec_dict(), "mesh": {"element": "P1"}},
                          mesh=box_mesh(0.1, 0.02, 0.01, [10, 2, 2]), write=False)
    p2 = reduce_component(spec_dict(), mesh=box_mesh(0.1, 0.02, 0.01, [10, 2, 2]), write=False)
    assert p1.checks["rigid_field_error"] < 1e-9
    assert p1.data.provenance["element"] == "P1 hexahedron"
    # a coarser displacement space on the same mesh can only be stiffer (energy bound)
    assert np.all(np.diag(p1.S_bar) > np.diag(p2.S_bar))
