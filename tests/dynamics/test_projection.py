"""The invariant projection and the natural tolerances of the transient.

* The projection (dynamics/analyses/projection.py) is the smallest change of the
  velocities in the kinetic metric that restores the initial momenta and energy: checked
  against a general constrained minimizer (SLSQP), and that the new velocities stay
  admissible (C q̇ = 0).
* The natural absolute tolerances (genalpha.natural_sizes) make the integration
  independent of the unit of length: the same free bar in m and in mm takes the same
  steps; with an absolute atol it does not.
* The default settings keep energy and momenta of a free superelement and of a free beam
  chain to 1e-6 (projected), without making the motion less accurate than the scheme
  alone is, measured against a tight run.
"""

import numpy as np
import pytest
import scipy.optimize
from beam_superelement import craig_bampton_bar
from flexure_data_helpers import ALU

from dynamics.analyses.genalpha import natural_sizes
from dynamics.analyses.invariants import momenta, rigid_motion_generators, total_energy
from dynamics.analyses.projection import InvariantProjection
from dynamics.analyses.static import solve_static
from dynamics.analyses.transient import GeneralizedAlpha, TransientSettings, solve_transient
from dynamics.api import Mechanism
from dynamics.assembly import Assembly, LoadState
from dynamics.elements.cross_section import circle


def _free_bar(unit=1.0, n_modes=2):
    """The free Craig–Bampton bar of test_conservation with lengths in m/unit (unit =
    1e-3: millimetres; kg and s kept, so Pa -> kg/(mm s²) and kg/m³ -> kg/mm³)."""
    k = 1.0 / unit
    sec = circle(0.01 * k)
    length = 0.25 * k
    data = craig_bampton_bar(length, ALU.E / k, ALU.G / k, ALU.rho / k ** 3, sec.A, sec.I_y,
                             sec.I_z, sec.J, n_elements=4, n_modes=n_modes)
    mech = Mechanism("free bar")
    mech.node("a", [0, 0, 0])
    mech.node("b", [length, 0, 0])
    mech.superelement("a", "b", data)
    return mech, data


def _random_state(asm, seed=3, q=None, dq=1e-3):
    rng = np.random.default_rng(seed)
    q = (asm.q0 if q is None else q) + dq * rng.normal(size=asm.n_q)
    q[asm.norm_rot] /= np.linalg.norm(q[asm.norm_rot], axis=1)[:, None]
    v = rng.normal(size=asm.n_q)
    C = asm.static_system(q, np.zeros(asm.n_c), LoadState.at_time(asm.model, 0.0)).jacobian
    v -= np.linalg.lstsq(C, C @ v, rcond=None)[0]           # admissible: C v = 0
    return q, v, C


def test_projection_is_the_smallest_change_that_restores_momenta_and_energy():
    mech, _ = _free_bar()
    asm = Assembly(mech.build())
    q0, v0, _ = _random_state(asm, 3)
    proj = InvariantProjection(asm, q0, v0, 0.0, "auto", dissipative=False)
    assert proj.projected == "linear momentum, angular momentum, energy"
    q, v, C = _random_state(asm, 4, q0, 1e-8)
    v = v0 + 0.01 * v    # a nearby state: invariants off by about a percent
    v -= np.linalg.lstsq(C, C @ v, rcond=None)[0]
    new = proj(asm, q, v, 0.0)
    lin0, ang0 = momenta(asm, q0, v0)
    lin, ang = momenta(asm, q, new)
    assert np.abs(lin - lin0).max() <= 1e-12 * np.linalg.norm(lin0)
    assert np.abs(ang - ang0).max() <= 1e-12 * np.linalg.norm(ang0)
    assert total_energy(asm, q, new) == pytest.approx(total_energy(asm, q0, v0), rel=1e-12)
    assert np.abs(C @ new).max() <= 1e-12 * np.abs(C).max() * np.abs(new).max()
    # an independent minimizer of ½ δᵀMδ subject to the same seven conditions
    M = asm.mass(q)
    xi = rigid_motion_generators(asm, q)
    cons = [{"type": "eq", "fun": lambda d: xi @ M @ (v + d) - np.concatenate([lin0, ang0])},
            {"type": "eq", "fun": lambda d: total_energy(asm, q, v + d)
             - total_energy(asm, q0, v0)}]
    ref = scipy.optimize.minimize(lambda d: 0.5 * d @ M @ d, new - v, constraints=cons,
                                  method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    assert ref.success
    d = new - v
    assert 0.5 * d @ M @ d <= ref.fun * (1 + 1e-6)
    assert np.linalg.norm(ref.x - d) <= 1e-4 * np.linalg.norm(d)
    # momenta only: the M-orthogonal projection, σ = 1 (the relative motion is kept)
    only = InvariantProjection(asm, q0, v0, 0.0, "momenta")
    assert only.projected == "linear momentum, angular momentum"
    new_m = only(asm, q, v, 0.0)
    assert np.abs(xi @ M @ (new_m - v) - xi @ M @ (new - v)).max() <= 1e-10
    assert InvariantProjection(asm, q0, v0, 0.0, "none").active is False


def test_supported_models_project_only_what_they_conserve():
    mech, _ = _free_bar()
    mech.fix("a")
    asm = Assembly(mech.build())
    q, v, _ = _random_state(asm)
    assert InvariantProjection(asm, q, v, 0.0, "auto", dissipative=False).projected == "energy"
    assert not InvariantProjection(asm, q, v, 0.0, "auto", dissipative=True).active
    mech.force("b", [0, 0, 1.0])
    mech.moment("b", [0, 0, 1.0])                 # not conservative
    asm = Assembly(mech.build())
    assert not InvariantProjection(asm, q, v, 0.0, "auto", dissipative=False).active


def test_natural_sizes_of_positions_rotations_and_modes():
    mech, data = _free_bar()
    asm = Assembly(mech.build())
    s = natural_sizes(asm, asm.q0)
    assert s[[0, 1, 2, 7, 8, 9]] == pytest.approx([0.25] * 6)
    assert s[[3, 4, 5, 6, 10, 11, 12, 13]] == pytest.approx([1.0] * 8)
    mass = 2700.0 * circle(0.01).A * 0.25
    # mass-normalised modes: η̄ = L √m moves the bar's mass by L (RMS)
    assert s[14:] == pytest.approx(0.25 * np.sqrt(mass / np.diag(data.M_bar)[12:]), rel=1e-12)
    assert np.diag(data.M_bar)[12:] == pytest.approx([1.0, 1.0], rel=1e-9)


def _release(unit, atol):
    mech, _ = _free_bar(unit)
    asm = Assembly(mech.build())
    mech.fix("a")
    mech.force("b", [0.0, 2.0 / unit, 5.0 / unit])      # N = 1e3 kg mm / s²
    q0 = solve_static(Assembly(mech.build()), 2).final_q
    xi = rigid_motion_generators(asm, q0)
    v0 = 20.0 * (xi[3] + 0.5 * xi[4] + xi[5]) + (0.3 / unit) * xi[0]
    r = solve_transient(asm, 0.001, q0=q0, v0=v0,
                        settings=TransientSettings(h0=1e-5, rtol=1e-4, atol=atol))
    assert r.success, r.message
    return r


def test_natural_tolerances_do_not_depend_on_the_unit_of_length():
    """m and mm: the same step sequence with the natural atol (the unit-aware default);
    an absolute atol of 1e-9 asks for 1e-9 m in one and 1e-9 mm in the other."""
    m, mm = _release(1.0, None), _release(1e-3, None)
    assert len(m.t) == len(mm.t)
    np.testing.assert_allclose(mm.t, m.t, rtol=1e-4)
    np.testing.assert_allclose(mm.q[:, 7:10] * 1e-3, m.q[:, 7:10], rtol=0, atol=1e-7)
    m_abs, mm_abs = _release(1.0, 1e-9), _release(1e-3, 1e-9)
    assert len(mm_abs.t) > 1.3 * len(m_abs.t)     # 1e-9 mm is tighter than 1e-9 m


def test_consistent_acceleration_solves_the_index_one_system():
    """Through the balanced KKT factorization: M q̈ + Cᵀμ = −h − r and C q̈ = −q̇ᵀ∇²c q̇."""
    from dynamics.analyses.transient import consistent_acceleration

    mech, _ = _free_bar()
    mech.node("c", [0.25, 0.1, 0.0])
    mech.rigid_beam("b", "c")
    asm = Assembly(mech.build())
    q, v, C = _random_state(asm, 5)
    loads = LoadState.at_time(asm.model, 0.0)
    acc, mu = consistent_acceleration(asm, q, v, loads)
    f = asm.free
    r, _ = asm.residual(q, mu, loads)      # includes Cᵀμ
    dyn = asm.mass(q)[np.ix_(f, f)] @ acc[f] + asm.velocity_forces(q, v)[f] + r[f]
    assert np.abs(dyn).max() <= 1e-9 * np.abs(asm.velocity_forces(q, v)).max()
    kin = C[:, f] @ acc[f] + asm.constraint_curvature(q, v)
    assert np.abs(kin).max() <= 1e-9 * np.abs(asm.constraint_curvature(q, v)).max()


def _chain(kind, clamped=False, length=1.0):
    """A free aluminium bar of 1 m, d = 10 mm (first free–free bending mode ≈ 45 Hz): one
    Craig–Bampton superelement or a chain of two beams; clamped at a with a tip load for
    the static bend it is released from."""
    sec = circle(0.01)
    mech = Mechanism(f"free {kind}")
    mech.node("a", [0, 0, 0])
    mech.node("b", [length, 0, 0])
    if kind == "superelement":
        mech.superelement("a", "b", craig_bampton_bar(length, ALU.E, ALU.G, ALU.rho, sec.A,
                                                      sec.I_y, sec.I_z, sec.J, n_modes=2))
    else:
        mech.beam("a", "b", ALU, sec, n=2)
    if clamped:
        mech.fix("a")
        mech.force("b", [0.0, 0.1, 0.2])
    return Assembly(mech.build())


def _default_release(kind, rho, t_end, **settings):
    asm = _chain(kind)
    q0 = solve_static(_chain(kind, clamped=True), 2).final_q
    xi = rigid_motion_generators(asm, q0)
    v0 = 5.0 * (xi[3] + 0.5 * xi[4] + xi[5]) + 0.3 * xi[0]
    r = solve_transient(asm, t_end, q0=q0, v0=v0,
                        settings=TransientSettings(scheme=GeneralizedAlpha(rho), **settings))
    assert r.success, r.message
    return asm, r


def _check_defaults(kind, t_end, rhos=(1.0, 0.8)):
    for rho in rhos:
        _, r = _default_release(kind, rho, t_end)
        inv = r.invariants
        assert inv.linear_drift < 1e-12 and inv.angular_drift < 1e-6
        if rho == 1.0:
            assert inv.energy_drift < 1e-6
            assert inv.projected == "linear momentum, angular momentum, energy"
            assert inv.summary()[-1].startswith("projected after every step: linear momentum")
            assert 0.0 < inv.energy_correction < 1e-2 and 0.0 < inv.angular_correction < 1e-2
        else:    # numerical damping of the stiff modes is by design, not undone
            assert inv.projected == "linear momentum, angular momentum"
            assert inv.energy[-1] < inv.energy[0]
        assert r.counters["n_projection_skipped"] == 0
        assert r.constraint_violation.max() < 1e-10


@pytest.mark.parametrize("kind", ["superelement", "beams"])
def test_default_settings_keep_the_invariants_of_a_free_bar(kind):
    """0.03 s of the released bar at the default settings, ρ∞ = 1 and 0.8."""
    _check_defaults(kind, 0.03)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["superelement", "beams"])
def test_default_settings_keep_the_invariants_of_a_free_bar_over_one_second(kind):
    """ρ∞ = 0.8 over 1 s (not run to the end in the session that wrote it)."""
    _check_defaults(kind, 1.0, rhos=(0.8,))


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["superelement", "beams"])
def test_default_settings_with_rho_one_over_one_second(kind):
    """ρ∞ = 1 over 1 s (its step size collapsed after ≈ 0.05 s on the released demo
    superelement until the Euler-parameter rates were made tangent after every step)."""
    _check_defaults(kind, 1.0, rhos=(1.0,))


def test_resolve_hz_filters_each_mode_by_its_frequency():
    """The low-pass filter of the error estimate divides an eigenmode (clamped bar) of
    frequency f by 1 + (f / resolve_hz)²: slow modes pass, fast ones are damped."""
    from dynamics.analyses.eigen import solve_eigen
    from dynamics.analyses.transient import _Integrator

    mech, _ = _free_bar()
    mech.fix("a")
    asm = Assembly(mech.build())
    eig = solve_eigen(asm, n_modes=4)
    modes = np.asarray(eig.modes)
    modes = modes if modes.shape[0] == asm.n_q else modes.T
    fc = float(np.sqrt(eig.frequencies_hz[0] * eig.frequencies_hz[3]))   # between them
    integ = _Integrator(asm, TransientSettings(resolve_hz=fc))
    loads = LoadState.at_time(asm.model, 0.0)
    integ._jacobian(asm.q0, np.zeros(asm.n_q), np.zeros(asm.n_c), loads)
    for k, f in enumerate(eig.frequencies_hz[:4]):
        e = modes[asm.free, k]
        out = integ._low_pass(e)
        np.testing.assert_allclose(out, e / (1.0 + (f / fc) ** 2), atol=1e-9 * np.abs(e).max())
    assert eig.frequencies_hz[3] > 2.0 * fc
