"""Time integration: exact pendulum period, conservation laws, constraint drift, spin-up."""

import numpy as np
import pytest
from flexure_data_helpers import ALU
from scipy.special import ellipk
from toy_elements import RigidBody, Truss, lambda_bar

from dynamics.analyses.transient import (
    TransientSettings,
    mechanical_energy,
    momenta,
    rigid_motion_generators,
    solve_transient,
)
from dynamics.api import Mechanism
from dynamics.assembly import Assembly
from dynamics.elements.cross_section import circle
from dynamics.model import SmoothStep


def test_pendulum_period_and_drift():
    """A 90° pendulum (rigid rod = constraint): quarter period 4K(sin²45°)√(L/g)/4."""
    L, g = 1.0, 9.81
    mech = Mechanism()
    mech.node("O", [0, 0, 0])
    mech.node("P", [L, 0, 0])
    mech.fix("O")
    mech.fix("P", position="z", orientation=False)
    mech.element(Truss(0, 1, None))
    mech.element(RigidBody(1, 2.0, np.zeros((3, 3))))
    mech.gravity([0, -g, 0])
    asm = Assembly(mech.build())
    quarter = ellipk(0.5) * np.sqrt(L / g)
    errors = []
    for rtol in (1e-5, 1e-6):
        r = solve_transient(asm, 0.7, settings=TransientSettings(h0=1e-3, rtol=rtol, atol=1e-8))
        assert r.success, r.message
        x = r.q[:, 7]
        i = np.flatnonzero((x[:-1] > 0) & (x[1:] <= 0))[0]
        t_cross = r.t[i] - x[i] * (r.t[i + 1] - r.t[i]) / (x[i + 1] - x[i])
        errors.append(abs(t_cross - quarter))
        assert r.constraint_violation.max() < 1e-10
    assert errors[1] < errors[0] and errors[1] < 1e-4 * quarter


def test_free_rigid_body_conserves_energy_and_angular_momentum():
    """Torque-free asymmetric body, Euler parameters with the normalization constraint."""
    mech = Mechanism()
    mech.node("B", [0, 0, 0])
    body = RigidBody(0, 1.0, np.diag([1.0, 2.0, 3.0]))
    mech.element(body)
    mech.fix("B", orientation=False)
    asm = Assembly(mech.build())
    v0 = np.zeros(7)
    v0[3:7] = 0.5 * lambda_bar(np.array([1.0, 0, 0, 0])).T @ np.array([0.1, 5.0, 0.2])
    r = solve_transient(asm, 2.0, v0=v0, settings=TransientSettings(h0=1e-3, rtol=1e-7,
                                                                    atol=1e-10))
    assert r.success
    energy = np.array([mechanical_energy(asm, q, v) for q, v in zip(r.q, r.v, strict=True)])
    ang = np.array([body.angular_momentum(q, v) for q, v in zip(r.q, r.v, strict=True)])
    ang_noether = np.array([momenta(asm, q, v)[1] for q, v in zip(r.q, r.v, strict=True)])
    np.testing.assert_allclose(ang_noether, ang, atol=1e-10)
    assert np.ptp(energy) / energy[0] < 1e-4
    assert np.abs(ang - ang[0]).max() / np.linalg.norm(ang[0]) < 1e-4
    assert r.constraint_violation.max() < 1e-10
    # the intermediate-axis spin is unstable: the body really tumbles (the test is not trivial)
    w_body = np.array([2 * lambda_bar(q[3:7]) @ v[3:7] for q, v in zip(r.q, r.v, strict=True)])
    assert np.abs(w_body[:, 0]).max() > 1.0


@pytest.mark.parametrize("kind", ["beam", "superelement"])
def test_spinning_flexible_bar_conserves_energy_and_momentum(kind):
    """A free bar of two beams or two beam-theory superelements, spinning at 10 rad/s and
    vibrating: energy, linear and angular momentum conserved."""
    from beam_superelement import beam_superelement

    mech = Mechanism()
    mech.node("a", [0, 0, 0])
    mech.node("b", [0.5, 0, 0])
    sec = circle(0.01)
    if kind == "beam":
        mech.beam("a", "b", ALU, sec, n=2)
    else:
        mech.superelement("a", "b", beam_superelement(0.25, ALU.E, ALU.G, ALU.rho, sec.A,
                                                      sec.I_y, sec.I_z, sec.J), n=2)
    asm = Assembly(mech.build())
    v0 = 10.0 * rigid_motion_generators(asm, asm.q0)[5]
    v0[7:10] += [0.0, 0.5, 0.3]     # kick the middle node: bending vibration ~180 Hz
    r = solve_transient(asm, 0.004, v0=v0, settings=TransientSettings(h0=1e-5, rtol=1e-5,
                                                                      atol=1e-7))
    assert r.success, r.message
    energy = np.array([mechanical_energy(asm, q, v) for q, v in zip(r.q, r.v, strict=True)])
    lin, ang = zip(*(momenta(asm, q, v) for q, v in zip(r.q, r.v, strict=True)), strict=True)
    ang = np.array(ang)
    assert np.ptp(energy) / energy[0] < 1e-5
    assert np.abs(ang - ang[0]).max() / np.linalg.norm(ang[0]) < 1e-5
    assert np.abs(np.array(lin) - lin[0]).max() < 1e-6 * np.linalg.norm(lin[0])
    assert r.constraint_violation.max() < 1e-10


def test_spin_up_of_flexible_beam_is_stable():
    """A hinge angle prescribed 0 → 90° (smooth, 0.05 s) drives a flexible beam."""
    mech = Mechanism()
    mech.node("hub", [0, 0, 0])
    mech.node("tip", [0.3, 0, 0])
    mech.fix("hub", orientation=False)
    mech.node("ground", [0, 0, 0])
    mech.fix("ground")
    hinge = mech.hinge("ground", "hub", [0, 0, 1])
    mech.beam("hub", "tip", ALU, circle(0.01), n=2)
    mech.prescribe(hinge, 0, np.pi / 2, SmoothStep(0.05))
    asm = Assembly(mech.build())
    r = solve_transient(asm, 0.08, settings=TransientSettings(h0=1e-4, rtol=1e-4, atol=1e-6))
    assert r.success, r.message
    angle = np.array([asm.strains(q)[hinge][0] for q in r.q])
    expected = np.array([np.pi / 2 * SmoothStep(0.05).value(t) for t in r.t])
    np.testing.assert_allclose(angle, expected, atol=1e-9)
    # elastic deflection relative to the rigidly rotated tip is of the order of the quasi-static
    # deflection under the peak inertial load q0 = ρA α L x/L, δ = 11 q0 L⁴ / (120 EI): the
    # angular acceleration jumps to α_max at t = 0 (dynamic factor 2) and reverses at T
    # (bounded by 3δ), while an unstable integration would grow without bound
    sec, length = circle(0.01), 0.3
    alpha_max = np.pi / 2 * 0.5 * (np.pi / 0.05) ** 2
    delta = 11 * ALU.rho * sec.A * alpha_max * length**5 / (120 * ALU.E * sec.I_z)
    rigid = length * np.column_stack([np.cos(angle), np.sin(angle), 0 * angle])
    deflection = np.linalg.norm(r.q[:, 7:10] - rigid, axis=1)
    assert 0.3 * delta < deflection.max() < 3.0 * delta
    assert r.constraint_violation.max() < 1e-10


def test_start_from_gravity_equilibrium_stays_at_rest():
    """The Sect. 5.1 flexure with its L-link and mass, sagging under gravity: starting from the
    static equilibrium (multipliers included) the motion stays at rest, while from the
    undeformed state it falls towards the equilibrium (cf. Fig. 16)."""
    import dataclasses

    from flexure_models import flexure_model

    from dynamics.analyses.static import solve_static
    from dynamics.assembly import LoadState

    model, _ = flexure_model("beam", n=2)
    model = dataclasses.replace(model, gravity=np.array([0.0, 0.0, -9.81]))
    asm = Assembly(model)
    static = solve_static(asm, 2, load_path=LoadState.at_time(model, 0.0).scaled)
    assert static.success
    z_eq = static.final_q[7 * 3 + 2]           # node "7" (the mass) is node index 3
    settings = TransientSettings(h0=1e-4, rtol=1e-4, atol=1e-7)
    rest = solve_transient(asm, 0.01, q0=static.final_q, mu0=static.final_mu,
                           settings=settings)
    assert rest.success
    assert np.abs(rest.q[:, 7 * 3 + 2] - z_eq).max() < 1e-6 * abs(z_eq)
    released = solve_transient(asm, 0.005, settings=settings)
    z = released.q[:, 7 * 3 + 2]
    assert np.all(np.diff(z) < 0) and z[-1] < 0.05 * z_eq   # falling under gravity from rest
