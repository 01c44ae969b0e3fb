"""The hidden constraint of the Euler-parameter normalization in the transient.

The index-3 generalized-α scheme keeps c = ½(λ·λ − 1) = 0 on the positions but not its
derivative λ·λ̇ = 0; with ρ∞ = 1 nothing damps that radial rate and, through ∂T/∂λ, it acts
as a spurious torque (dynamics/analyses/genalpha.py, ``normalization_rate_removed``;
docs/dynamics.md §1.7).  Checked here: removing it changes no physical velocity (ω, M q̇,
the kinetic energy).  That a body spinning on an elastic hinge then runs at ρ∞ = 1 with the
step size of ρ∞ < 1 and the exact amplitude and phase is tested in test_turns.py.
"""

import numpy as np
import pytest
from beam_superelement import craig_bampton_bar
from flexure_data_helpers import ALU

from dynamics.analyses.genalpha import normalization_rate_removed
from dynamics.api import Mechanism
from dynamics.assembly import Assembly
from dynamics.elements.cross_section import circle
from dynamics.rotations import lambda_matrix

TURN = 2.0 * np.pi


def _free_bar() -> Assembly:
    sec = circle(0.01)
    mech = Mechanism("free bar")
    mech.node("a", [0, 0, 0])
    mech.node("b", [0.25, 0, 0])
    mech.superelement("a", "b", craig_bampton_bar(0.25, ALU.E, ALU.G, ALU.rho, sec.A, sec.I_y,
                                                  sec.I_z, sec.J, n_elements=4, n_modes=2))
    return Assembly(mech.build())


def test_removing_the_radial_rate_changes_no_physical_velocity():
    asm = _free_bar()
    rng = np.random.default_rng(7)
    q = asm.q0 + 1e-3 * rng.normal(size=asm.n_q)
    q[asm.norm_rot] /= np.linalg.norm(q[asm.norm_rot], axis=1)[:, None]
    v = rng.normal(size=asm.n_q)
    v[asm.norm_rot] += 0.3 * q[asm.norm_rot]           # a radial rate at every node
    out = normalization_rate_removed(asm, q, v)
    lam, rate = q[asm.norm_rot], out[asm.norm_rot]
    assert np.abs(np.einsum("ij,ij->i", lam, rate)).max() < 1e-15
    assert np.abs(np.einsum("ij,ij->i", lam, v[asm.norm_rot])).min() > 0.1   # there was one
    for rot in asm.norm_rot:          # ω = 2 Λ λ̇ (Eqs. 24, 25) unchanged
        np.testing.assert_allclose(lambda_matrix(q[rot]) @ out[rot],
                                   lambda_matrix(q[rot]) @ v[rot], rtol=0, atol=1e-14)
    M = asm.mass(q)
    np.testing.assert_allclose(M @ out, M @ v, rtol=0, atol=1e-12 * np.abs(M @ v).max())
    assert out @ M @ out == pytest.approx(v @ M @ v, rel=1e-12)
    other = np.setdiff1d(np.arange(asm.n_q), asm.norm_rot.ravel())
    np.testing.assert_array_equal(out[other], v[other])
    np.testing.assert_allclose(normalization_rate_removed(asm, q, out), out, rtol=0, atol=1e-15)
