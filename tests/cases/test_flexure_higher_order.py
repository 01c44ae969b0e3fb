"""The higher-order energy of the flexure's sections (cases.flexure.higher_order), coarse mesh.

References: the file's S (the measured Hessian at e = 0 is the static condensation of the
same mesh), finite differences (the held section's reactions and Hessian), the nonlinear
solid at path points not used in the fit, and the exactly condensed chain (the FE flexure
with its cuts held to the same coordinates), whose ϕ(M) the chain with the terms must
follow much closer than the chain without them.
"""

import dataclasses

import numpy as np
import pytest

from cases.flexure import compatible as cm
from cases.flexure import higher_order as ho
from cases.flexure import higher_order_study as hs
from cases.flexure.parameters import Flexure, LoadPath, Resolution

pytestmark = pytest.mark.petsc

FLEX = Flexure()
CELLS = (8, 2, 8)
STEP = 0.2  # exact path: fitted at ±0.4 N m, checked at ±0.2 N m


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    work = tmp_path_factory.mktemp("higher_order")
    resolution = Resolution(quarter_size=FLEX.length / CELLS[0], quarter_thickness=CELLS[1],
                            fe_cells=CELLS)
    sections = cm.reduce_quarters(FLEX, resolution, work, cm.Setup(), reuse=False)
    paths = hs.exact_paths(FLEX, CELLS, sections, work, LoadPath(0.4, 0.2), False, step=STEP)
    ids = hs.identify_sections(FLEX, CELLS, sections, paths, work, False)
    return sections, paths, ids, work


def test_held_section_derivatives_by_finite_differences(coarse):
    sections = coarse[0]
    sec = ho.section(FLEX, (2, 2, 8), sections.datas[1])
    rng = np.random.default_rng(3)
    b = rng.normal(size=sec.held.n_b) * np.r_[[1e-5] * 3, [2e-2] * 3, [1e-4] * (sec.held.n_b - 6)]
    c = sec.held.condense(b, substeps=2)
    db = 1e-5 * b
    plus, minus = (sec.held.condense(b + s * db, start=c.interior) for s in (1, -1))
    assert (plus.energy - minus.energy) / 2 == pytest.approx(c.gradient @ db, rel=1e-6)
    column = (plus.gradient - minus.gradient) / 2
    assert np.linalg.norm(column - c.hessian @ db) < 1e-6 * np.linalg.norm(c.hessian @ db)


def test_quadratic_part_is_the_files_stiffness(coarse):
    ids = coarse[2]
    assert max(i.quadratic_check for i in ids) < 1e-6


def test_polynomial_follows_the_solid_off_the_fit_points(coarse):
    ids = coarse[2]
    for i in ids:
        # rows: M = -0.2, +0.2 (not fitted); columns: H poly, H linear, σ poly, σ linear
        e = i.path_errors
        assert np.all(e[:, 0] < 0.5 * e[:, 1])
        assert np.all(e[:, 2] < 0.5 * e[:, 3])


def test_terms_set_to_zero_give_the_linear_chain_exactly(coarse):
    sections, _, ids, _ = coarse
    zero = [dataclasses.replace(i, cubic=0 * i.cubic, quartic=0 * i.quartic) for i in ids]
    full = next(v for v in cm.variants(cm.Setup()) if v.label == "SE-CD")
    loads = LoadPath(0.2, 0.2)
    lin = hs.chain_curves(sections, full, loads)
    off = hs.chain_curves(hs.with_terms(sections, zero), full, loads)
    np.testing.assert_array_equal(off.phi, lin.phi)
    np.testing.assert_array_equal(off.frequencies, lin.frequencies)


def test_chain_follows_the_exactly_condensed_phi(coarse):
    sections, paths, ids, _ = coarse
    full = next(v for v in cm.variants(cm.Setup()) if v.label == "SE-CD")
    loads = LoadPath(0.2, 0.2)
    lin = hs.chain_curves(sections, full, loads)
    high = hs.chain_curves(hs.with_terms(sections, ids), full, loads)
    for sign in (-1.0, 1.0):
        exact = paths[sign][1][0]  # ϕ at |M| = 0.2 N m, a point not fitted
        i = int(np.argmin(np.abs(lin.moment - sign * 0.2)))
        gap_lin, gap_high = abs(lin.phi[i] / exact - 1), abs(high.phi[i] / exact - 1)
        assert gap_lin > 0.01
        assert gap_high < 0.3 * gap_lin


def _section_residual(data, x):
    """The `dynamics` residual of one section, p node fixed, at element coordinates x."""
    from dynamics.api import Mechanism
    from dynamics.assembly import Assembly, LoadState
    from dynamics.elements.superelement import Superelement

    mech = Mechanism("one section")
    mech.node("p", data.r_p)
    mech.node("q", data.r_q)
    mech.fix("p")
    element = Superelement((0, 1), data, data.r_p, data.r_q, name="se")
    mech.element(element, name="se", eta=tuple(data.eta_names))
    asm = Assembly(mech.build())
    q = asm.q0.copy()
    q[asm.dofs[0]] = x
    r = asm.static_system(q, np.zeros(asm.n_c), LoadState.static(asm.model, 0.0)).residual
    return r[asm.dofs[0]], element


def test_dynamics_reproduces_the_solid_reaction_at_a_check_point(coarse):
    """One section in `dynamics` at the pose of a check point (M = 0.2 N m, not fitted)."""
    from dynamics.rotations import from_rotation_matrix
    from solidfe.rotations import rotation_matrix

    sections, paths, ids, work = coarse
    k = 1
    data = hs.with_terms(sections, ids).datas[k]
    _, samples = hs.section_samples(FLEX, CELLS, sections, paths, work, k)  # stored
    e, sigma = samples.check_e[-1], samples.check_gradient[-1]
    sec = ho.section(FLEX, (2, 2, 8), sections.datas[k])
    y = sec.coordinates.pose(e[:6])
    x = np.zeros(14 + data.n_eta)
    x[:3], x[3] = data.r_p, 1.0
    x[7:10] = np.asarray(data.r_q) + sec.coordinates.l0 * y[:3]
    x[10:14] = from_rotation_matrix(rotation_matrix(y[3:6]))
    x[14 + ids[k].indices[6:] - 6] = e[6:]
    r_high, element = _section_residual(data, x)
    r_lin, _ = _section_residual(sections.datas[k], x)
    np.testing.assert_allclose(element.strains(x)[ids[k].indices], e, rtol=0, atol=1e-12)
    J = element.strain_jacobian(x)[ids[k].indices]
    r_solid = J.T @ sigma
    free = slice(7, None)  # the p node is fixed
    err_high = np.linalg.norm(r_high[free] - r_solid[free])
    err_lin = np.linalg.norm(r_lin[free] - r_solid[free])
    assert err_high < 0.2 * err_lin


def test_stretch_energy_holds_the_axial_reaction_on_the_path(coarse):
    """SE-CDH's σ₁ on the path (check points, not fitted) against the solid's ≈ 0.

    The scale is the axial force S₁₁ |ε1| that the quadratic energy gives there; the
    energy in the second-order elongation must hold σ₁ to 1e-3 of it and much better than
    the unstructured fit of the same samples.
    """
    sections, paths, ids, work = coarse
    old = hs.identify_sections(FLEX, CELLS, sections, paths, work, True, structured=False)
    for k, (i, i0) in enumerate(zip(ids, old, strict=True)):
        _, samples = hs.section_samples(FLEX, CELLS, sections, paths, work, k)  # stored
        scale = sections.datas[k].S[0, 0] * np.abs(samples.check_e[:, 0])
        miss = np.abs(i.path_errors[:, 7] - i.path_errors[:, 6])
        miss0 = np.abs(i0.path_errors[:, 7] - i0.path_errors[:, 6])
        assert np.all(miss < 1e-3 * scale)
        assert miss.max() < 0.1 * miss0.max()
