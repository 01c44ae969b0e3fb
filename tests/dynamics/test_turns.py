"""Hinge angles continued over any number of turns: transients, statics, sweeps (issue 16)."""

import numpy as np
import pytest
from flexure_data_helpers import ALU

from dynamics.analyses.eigen import eigen_sweep
from dynamics.analyses.static import solve_static
from dynamics.analyses.transient import (
    GeneralizedAlpha,
    TransientSettings,
    consistent_acceleration,
    mechanical_energy,
    solve_transient,
)
from dynamics.angles import MAX_TURN, continue_angles, wrap
from dynamics.api import Mechanism
from dynamics.assembly import Assembly, LoadState
from dynamics.elements.cross_section import rectangle
from dynamics.model import Ramp
from dynamics.rotations import lambda_matrix
from superelement.errors import ModelError

TURN = 2.0 * np.pi


def test_continuation_picks_the_nearest_whole_turn():
    ref = np.array([0.0, 5.5 * TURN, -3.2 * TURN, 7.0])
    raw = np.array([3.0, -np.pi + 0.1, 0.5, wrap(7.0 + 3.0)])
    out = continue_angles(raw, ref)
    assert np.all(np.abs(out - ref) <= np.pi)
    np.testing.assert_allclose(wrap(out - raw), 0.0, atol=1e-12)   # whole turns added
    np.testing.assert_allclose(out[3], 10.0, atol=1e-12)


def _driven_arm(mass, length, gravity, speed, t_end):
    mech = Mechanism("driven arm")
    mech.node("ground", [0, 0, 0])
    mech.fix("ground")
    mech.node("hub", [0, 0, 0])
    mech.fix("hub", orientation=False)
    mech.node("tip", [length, 0, 0])
    drive = mech.hinge("ground", "hub", [0, 0, 1], name="drive")
    mech.rigid_beam("hub", "tip")
    mech.point_mass("tip", mass)
    mech.gravity([0, -gravity, 0])
    mech.prescribe(drive, 0, speed * t_end, Ramp(t_end))
    return Assembly(mech.build())


def test_driven_arm_turns_five_and_a_quarter_times_at_constant_speed():
    """θ = Ωt by a driven hinge through 5.25 turns under gravity: the angle is Ωt and the
    drive torque is the gravity moment m g L cos θ (constant speed: no inertia torque)."""
    m, L, g, speed = 2.0, 0.5, 9.81, TURN
    t_end = 5.25 * TURN / speed
    asm = _driven_arm(m, L, g, speed, t_end)
    r = solve_transient(asm, t_end, settings=TransientSettings(h0=1e-3, rtol=1e-4, atol=1e-4))
    assert r.success, r.message
    assert r.angle_names == ("drive angle",)
    np.testing.assert_allclose(r.angles[:, 0], speed * r.t, atol=1e-9)
    assert r.angles[-1, 0] == pytest.approx(5.25 * TURN, rel=1e-12)
    assert r.constraint_violation.max() < 1e-9
    # the reaction of the drive: μ of the prescribed strain is the hinge's stress resultant,
    # the torque on the arm is −μ; evaluated from each state (q, q̇) by the index-1 system
    row = asm.prescribed_rows()[0]
    torque = np.array([-consistent_acceleration(asm.on_branch(a), q, v,
                                                LoadState.at_time(asm.model, t))[1][row]
                       for t, q, v, a in zip(r.t, r.q, r.v, r.angles, strict=True)])
    exact = m * g * L * np.cos(speed * r.t)
    assert np.abs(torque - exact).max() < 1.5e-2 * m * g * L        # measured 6.0e-3


def _wound_spring(k=2.0, J=0.5, turns=5.25):
    """A body on an elastic hinge (k, J about z) started at ω0 = amplitude·ωn, so that
    θ = amplitude · sin ωn t; returns (assembly, ωn, amplitude, v0)."""
    wn, amplitude = np.sqrt(k / J), turns * TURN
    mech = Mechanism("torsion spring")
    mech.node("ground", [0, 0, 0])
    mech.fix("ground")
    mech.node("body", [0, 0, 0])
    mech.fix("body", orientation=False)
    mech.hinge("ground", "body", [0, 0, 1], stiffness=[k, 0.0, 0.0], name="spring")
    mech.point_mass("body", 1.0, [0.1, 0.2, J])
    asm = Assembly(mech.build())
    v0 = np.zeros(asm.n_q)
    v0[10:14] = 0.5 * lambda_matrix(asm.q0[10:14]).T @ np.array([0, 0, amplitude * wn])
    return asm, wn, amplitude, v0


def _energies(asm, r):
    return np.array([mechanical_energy(asm.on_branch(a), q, v)
                     for q, v, a in zip(r.q, r.v, r.angles, strict=True)])


def test_wound_torsion_spring_swings_through_five_turns():
    """A body on an elastic hinge (k, J about the axis) started at ω0: θ = (ω0/ωn) sin ωn t
    with amplitude 5.25 turns — the spring torque k θ needs the continued angle."""
    k = 2.0
    asm, wn, amplitude, v0 = _wound_spring(k)
    r = solve_transient(asm, np.pi / wn, v0=v0,
                        settings=TransientSettings(h0=1e-3, rtol=1e-5, atol=1e-7))
    assert r.success, r.message
    theta = r.angles[:, 0]
    assert theta.max() == pytest.approx(amplitude, rel=5e-3)       # measured 8.6e-4
    # measured 3.3e-3 (rtol 1e-4: 1.5e-2, 1e-6: 6.8e-4: the phase error of ρ∞ = 0.8)
    assert np.abs(theta - amplitude * np.sin(wn * r.t)).max() < 1e-2 * amplitude
    energy = _energies(asm, r)
    assert energy[0] == pytest.approx(0.5 * k * amplitude**2, rel=1e-12)
    assert np.ptp(energy) < 1e-2 * energy[0]                        # measured 6e-3


@pytest.mark.parametrize("rtol", [1e-4, 1e-5])
def test_rho_one_spins_a_body_through_five_turns_with_the_exact_phase(rtol):
    """The same spring with ρ∞ = 1: the step size of ρ∞ < 1 and the exact amplitude and
    phase, since the Euler-parameter rates are made tangent after every step
    (genalpha.normalization_rate_removed; without it the step size collapses: 199 973
    steps instead of 345 for the same half period, measured)."""
    k = 2.0
    asm, wn, amplitude, v0 = _wound_spring(k)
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
    energy = _energies(asm, r)
    assert energy[0] == pytest.approx(0.5 * k * amplitude ** 2, rel=1e-12)
    # projected after every step (ρ∞ = 1) but where the body stands still (no motion to
    # carry the correction, counted as skipped): measured 3.7e-8 at rtol 1e-4
    assert r.invariants.projected == "energy"
    assert np.ptp(energy) < 1e-6 * energy[0]


def _cantilever_with_spring(n, beam_rotation, spring_rotation, length=0.04):
    sec = rectangle(0.32e-3, 0.04)
    moment = beam_rotation * ALU.E * sec.I_z / length
    mech = Mechanism("cantilever + spring hinge")
    mech.node("root", [0, 0, 0])
    mech.fix("root")
    mech.node("a", [length, 0, 0])
    mech.node("b", [length, 0, 0])
    mech.beam("root", "a", ALU, sec, n=n)
    mech.hinge("a", "b", [0, 0, 1], stiffness=[moment / spring_rotation, 0, 0], name="spring")
    joint = mech.spherical_joint("b")
    mech.strain_load(joint[2], 0, moment)
    return mech.build()


def test_cantilever_loaded_through_a_spring_hinge_beyond_full_turns():
    """A moment M on the tip frame of n beams, through a spring hinge k: the spring turns by
    M/k = 810° exactly, the beams by M L/EI = 400° (second order in 1/n), the tip frame by
    both (the ground z-hinge): every angle continued over the turns."""
    beam, spring = np.deg2rad(400.0), np.deg2rad(810.0)
    errors = []
    for n in (8, 16, 32):
        res = solve_static(_cantilever_with_spring(n, beam, spring), 30)
        assert res.success, res.message
        a = dict(zip(res.angle_names, res.angles[-1], strict=True))
        assert a["spring angle"] == pytest.approx(spring, abs=1e-9)
        assert a["b.hinge_x angle"] == pytest.approx(0.0, abs=1e-9)
        errors.append(abs(a["b.hinge_z angle"] - a["spring angle"] - beam))
        jumps = np.abs(np.diff(res.angles, axis=0)).max()
        assert jumps <= MAX_TURN
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.7), rates                               # measured 2.6, 2.1
    assert errors[-1] < 0.01 * beam                                 # 3.2° at n = 32


def _wound_body(turns):
    k, J = 2.0, np.diag([0.3, 0.4, 0.5])
    axis = np.array([0.3, 0.2, 1.0])
    mech = Mechanism("wound body")
    mech.node("ground", [0, 0, 0])
    mech.fix("ground")
    mech.node("body", [0.1, 0.2, 0])
    mech.fix("body", orientation=False)
    spring = mech.hinge("ground", "body", axis, stiffness=[k, 0, 0], name="spring")
    mech.point_mass("body", 1.0, np.diag(J))
    mech.strain_load(spring, 0, k * turns * TURN)
    a = axis / np.linalg.norm(axis)
    return mech.build(), np.sqrt(k / (a @ J @ a))


def test_sweep_winds_a_spring_three_turns_at_constant_frequency():
    """Equilibria θ = M/k up to 3.2 turns and the frequency √(k/aᵀJa) at every one."""
    model, omega = _wound_body(3.2)
    sweep = eigen_sweep(model, 16, 1)
    np.testing.assert_allclose(sweep.static.angles[:, 0],
                               np.linspace(0, 3.2 * TURN, 17)[1:], atol=1e-9)
    np.testing.assert_allclose(2 * np.pi * sweep.frequencies(1)[:, 0], omega, rtol=1e-8)


def test_one_increment_of_many_turns_is_cut_to_keep_the_branch():
    """Asked for 3.2 turns in one increment, the static solver halves it (MAX_TURN)."""
    res = solve_static(_wound_body(3.2)[0], 1)
    assert res.success, res.message
    assert len(res.load_factors) >= 3.2 * TURN / MAX_TURN
    assert np.abs(np.diff(res.angles[:, 0])).max() <= MAX_TURN
    assert res.angles[-1, 0] == pytest.approx(3.2 * TURN, abs=1e-9)


def test_branch_of_a_later_start_is_given_explicitly():
    """A start at an earlier equilibrium (3.2 turns) continues from its angles."""
    model, _ = _wound_body(3.2)
    asm = Assembly(model)
    first = solve_static(asm, 16)
    again = solve_static(asm, [1.0], q_start=first.final_q, angles_start=first.angles[-1])
    assert again.angles[-1, 0] == pytest.approx(3.2 * TURN, abs=1e-9)
    assert again.iterations <= 2
    with pytest.raises(ModelError, match="1 finite values"):
        asm.on_branch([0.0, 1.0])


WOUND_FILE = """
[model]
name = "wound spring"

[[nodes]]
name = "ground"
position_m = [0, 0, 0]
fix = "all"

[[nodes]]
name = "body"
position_m = [0, 0, 0]
fix = "position"

[[elements]]
type = "hinge"
name = "spring"
nodes = ["ground", "body"]
axis = [0, 0, 1]
stiffness_N_m_per_rad = 2.0

[[elements]]
type = "point_mass"
node = "body"
mass_kg = 1.0
inertia_kg_m2 = [0.3, 0.4, 0.5]

[[loads]]
type = "hinge_moment"
element = "spring"
moment_N_m = 40.2123859659494      # 2 N m/rad × 3.2 turns

[analysis]
type = "sweep"
load_steps = 16
n_modes = 1
sweep_strain = ["spring", 0]
output = "out/wound"
"""


def test_sweep_file_reports_the_continued_angle(tmp_path):
    """The CSV abscissa of a sweep is the hinge angle over 3.2 turns (1152°), and f = √(k/J)."""
    from dynamics.cli import main

    path = tmp_path / "wound.toml"
    path.write_text(WOUND_FILE)
    assert main([str(path), "--no-plots"]) == 0
    data = np.genfromtxt(tmp_path / "out" / "wound.csv", delimiter=",", names=True)
    angle = data[data.dtype.names[0]]
    np.testing.assert_allclose(angle, np.linspace(72.0, 1152.0, 16), atol=1e-7)
    np.testing.assert_allclose(data["f1_Hz"], np.sqrt(2.0 / 0.5) / (2 * np.pi), rtol=1e-8)
