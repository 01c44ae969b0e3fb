"""The hidden constraint of the Euler-parameter normalization in the transient.

The index-3 generalized-α scheme keeps c = ½(λ·λ − 1) = 0 on the positions but not its
derivative λ·λ̇ = 0; with ρ∞ = 1 nothing damps that radial rate and, through ∂T/∂λ, it acts
as a spurious torque (dynamics/analyses/genalpha.py, ``normalization_rate_removed``;
docs/dynamics.md §1.7).  Checked here: removing it changes no physical velocity (ω, M q̇,
the kinetic energy), and a body spinning on an elastic hinge runs at ρ∞ = 1 with the step
size of ρ∞ < 1 and the exact solution's amplitude and phase (without the removal the step
size collapses: 199 973 steps instead of 345 for the same half period, measured).
"""

import numpy as np
import pytest
from beam_superelement import craig_bampton_bar
from flexure_data_helpers import ALU

from dynamics.analyses.genalpha import normalization_rate_removed
from dynamics.analyses.invariants import mechanical_energy
from dynamics.analyses.transient import GeneralizedAlpha, TransientSettings, solve_transient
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


def _wound_spring():
    """A body on an elastic hinge (k, J about z) started at ω0: θ = (ω0/ωn) sin ωn t, 5.25
    turns of amplitude (the test of test_turns.py, here with ρ∞ = 1)."""
    k, J = 2.0, 0.5
    mech = Mechanism("torsion spring")
    mech.node("ground", [0, 0, 0])
    mech.fix("ground")
    mech.node("body", [0, 0, 0])
    mech.fix("body", orientation=False)
    mech.hinge("ground", "body", [0, 0, 1], stiffness=[k, 0.0, 0.0], name="spring")
    mech.point_mass("body", 1.0, [0.1, 0.2, J])
    return Assembly(mech.build()), np.sqrt(k / J), 0.5 * k


@pytest.mark.parametrize("rtol", [1e-4, 1e-5])
def test_rho_one_spins_a_body_through_five_turns_with_the_exact_phase(rtol):
    asm, wn, half_k = _wound_spring()
    amplitude = 5.25 * TURN
    v0 = np.zeros(asm.n_q)
    v0[10:14] = 0.5 * lambda_matrix(asm.q0[10:14]).T @ np.array([0, 0, amplitude * wn])
    s = TransientSettings(h0=1e-3, rtol=rtol, atol=rtol / 100, scheme=GeneralizedAlpha(1.0),
                          max_steps=5000)
    r = solve_transient(asm, np.pi / wn, v0=v0, settings=s)
    assert r.success, r.message
    assert len(r.t) < {1e-4: 600, 1e-5: 1100}[rtol]             # measured 345 / 647 steps
    theta = r.angles[:, 0]
    phase = np.abs(theta - amplitude * np.sin(wn * r.t)).max() / amplitude
    assert phase < {1e-4: 5e-3, 1e-5: 1.5e-3}[rtol]              # measured 2.4e-3 / 6.8e-4
    assert theta.max() == pytest.approx(amplitude, rel=1e-4)     # measured 9e-7 / 1.9e-5
    lam, rate = r.q[:, 10:14], r.v[:, 10:14]
    assert np.abs(np.einsum("ij,ij->i", lam, rate)).max() < 1e-12
    energy = np.array([mechanical_energy(asm.on_branch(a), q, v)
                       for q, v, a in zip(r.q, r.v, r.angles, strict=True)])
    assert energy[0] == pytest.approx(half_k * amplitude ** 2, rel=1e-12)
    # projected after every step (ρ∞ = 1) but where the body stands still (no motion to
    # carry the correction, counted as skipped): measured 3.7e-8 at rtol 1e-4
    assert r.invariants.projected == "energy"
    assert np.ptp(energy) < 1e-6 * energy[0]
