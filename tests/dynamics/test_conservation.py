"""Invariants of free models: the momentum balance of the residual, and of the integrator.

* Noether at any state: for a free model (no support, no external load) the generalized
  forces of the momentum form, F = ∂T/∂q − (∇P + Cᵀμ), satisfy ξ_tᵀF = 0 for every
  rigid translation ξ_t and ξ_rᵀF + ξ̇_rᵀ M q̇ = 0 for every rigid rotation — exactly,
  for any q, q̇, μ (the kinetic energy and the strains are invariant).  This is what
  makes the momenta constants of the exact motion.
* The integrator advances p = M q̇ by values of F (momentum form of generalized-α,
  dynamics/analyses/genalpha.py), so the linear momentum of a free superelement stays
  at its initial value to the Newton tolerance whatever the step sequence, and energy
  (ρ∞ = 1) and angular momentum to the integration tolerance (the scheme alone, without
  the projection of the default settings, test_projection.py).
"""

import numpy as np
import pytest
from beam_superelement import bar_mechanism, craig_bampton_bar
from flexure_data_helpers import ALU

from dynamics.analyses.invariants import conserved_quantities, rigid_motion_generators
from dynamics.analyses.static import solve_static
from dynamics.analyses.transient import GeneralizedAlpha, TransientSettings, solve_transient
from dynamics.assembly import Assembly, LoadState
from dynamics.elements.cross_section import circle
from dynamics.elements.point_mass import PointMass

L = 0.25
SEC = circle(0.01)


def _bar(clamped=False):
    """A free Craig–Bampton bar (two coupled fixed-interface modes), or clamped + tip load."""
    data = craig_bampton_bar(L, ALU.E, ALU.G, ALU.rho, SEC.A, SEC.I_y, SEC.I_z, SEC.J,
                             n_elements=4, n_modes=2)
    return bar_mechanism(data, L, clamped, name="free bar")


def _mixed():
    """Beams, a superelement, a rigid beam, a hinge and a point mass with inertia, free."""
    mech = _bar()
    mech.node("c", [L, 0.1, 0])
    mech.node("d", [L, 0.1, 0])
    mech.rigid_beam("b", "c")
    mech.hinge("c", "d", [0, 0, 1], stiffness=[3.0, 0.0, 0.0])
    mech.node("e", [L, 0.3, 0.05])
    mech.beam("d", "e", ALU, SEC, n=2)
    mech.element(PointMass(mech.index("e"), 0.05, [1e-4, 2e-4, 3e-4]))
    return mech.build()


@pytest.mark.parametrize("vectorized", [True, False])
def test_generalized_forces_have_no_net_force_or_torque(vectorized):
    """ξ_tᵀF = 0 and ξ_rᵀF + ξ̇_rᵀ p = 0 at a random state, with random multipliers."""
    asm = Assembly(_mixed(), vectorized=vectorized)
    rng = np.random.default_rng(4)
    q = asm.q0 + 1e-2 * rng.normal(size=asm.n_q)
    q[asm.norm_rot] /= np.linalg.norm(q[asm.norm_rot], axis=1)[:, None]
    v, mu = rng.normal(size=asm.n_q), rng.normal(size=asm.n_c)
    v[asm.unreferenced] = 0.0
    loads = LoadState.at_time(asm.model, 0.0)
    r, _ = asm.residual(q, mu, loads)
    p, dT = asm.momentum_terms(q, v)
    F = dT - r
    xi = rigid_motion_generators(asm, q)
    eps = 1e-6
    xi_dot = (rigid_motion_generators(asm, q + eps * v)
              - rigid_motion_generators(asm, q - eps * v)) / (2 * eps)   # linear in q: exact
    scale = np.abs(xi) @ np.abs(F) + np.abs(xi_dot) @ np.abs(p)
    assert np.all(np.abs(xi[:3] @ F) <= 1e-12 * scale[:3])
    assert np.all(np.abs(xi[3:] @ F + xi_dot[3:] @ p) <= 1e-12 * scale[3:])
    # and the inertia forces of the acceleration form: h = Ṁ q̇ − ∂T/∂q
    Mdot_v = (asm.momentum(q + eps * v, v) - asm.momentum(q - eps * v, v)) / (2 * eps)
    h = asm.velocity_forces(q, v)
    assert np.abs(h - (Mdot_v - dT)).max() <= 1e-7 * np.abs(h).max()


def _released(rho, rtol, atol, t_end, projection="none"):
    """The bar bent by the static tip load, released free with a spin and a drift.

    ``projection="none"``: the scheme alone (the tests of this file); the default
    settings project the invariants after every step (test_projection.py).
    """
    asm = Assembly(_bar().build())
    q0 = solve_static(Assembly(_bar(clamped=True).build()), 2).final_q
    xi = rigid_motion_generators(asm, q0)
    v0 = 20.0 * (xi[3] + 0.5 * xi[4] + xi[5]) + 0.3 * xi[0]
    settings = TransientSettings(rtol=rtol, atol=atol, scheme=GeneralizedAlpha(rho),
                                 projection=projection)
    r = solve_transient(asm, t_end, q0=q0, v0=v0, settings=settings)
    assert r.success, r.message
    return asm, r


def test_free_superelement_keeps_its_linear_momentum_for_any_steps():
    """ρ∞ = 0.8, adaptive steps (every step a different size): linear momentum constant to
    rounding (the acceleration form drifted by 1e-3 in 10 ms, docs/dynamics.md §1.7)."""
    _, r = _released(0.8, 1e-4, 1e-5, 0.003)
    assert len(np.unique(np.round(np.diff(r.t), 12))) > 50
    inv = r.invariants
    assert inv.linear_broken_by == inv.angular_broken_by == inv.energy_broken_by == ""
    assert inv.linear_drift < 1e-12                   # measured 3e-15
    assert inv.angular_drift < 1e-6                   # measured 2.7e-7: the tolerance
    assert np.linalg.norm(inv.linear[0]) > 0.1 * 0.3 * 0.5   # m v: the test is not trivial


def test_free_superelement_energy_with_rho_one_is_set_by_the_tolerance():
    """ρ∞ = 1 (no numerical dissipation): energy and both momenta to the tolerance, and
    ten times tighter for a ten times tighter tolerance (roughly, the scheme is 2nd order)."""
    drifts = []
    for rtol in (1e-4, 1e-5):
        _, r = _released(1.0, rtol, rtol / 10, 0.002)
        drifts.append(r.invariants.energy_drift)
        assert r.invariants.linear_drift < 1e-12
    assert drifts[1] < 0.3 * drifts[0]                  # measured 7.0e-7 -> 1.4e-7
    assert drifts[1] < 1e-6


def test_supports_and_loads_are_named_as_what_breaks_an_invariant():
    why = conserved_quantities(Assembly(_bar(clamped=True).build()))
    assert "nodal forces" in why["linear"] and "supported position of node 'a'" in why["linear"]
    assert "supported" in why["angular"]
    assert why["energy"] == ""                          # a constant force has a potential
    mech = _bar()
    mech.moment("b", [0, 0, 1.0])
    why = conserved_quantities(Assembly(mech.build()))
    assert why["linear"] == "" and "nodal moments" in why["angular"]
    assert "not conservative" in why["energy"]


def test_evaluators_agree_on_momentum_terms_and_energies():
    """Batched = per-element reference for p, ∂T/∂q, ∂p/∂q, strain energy, gravity potential."""
    model = _mixed()
    fast, ref = Assembly(model), Assembly(model, vectorized=False)
    rng = np.random.default_rng(7)
    q = fast.q0 + 1e-2 * rng.normal(size=fast.n_q)
    v = rng.normal(size=fast.n_q)
    g = np.array([0.0, -9.81, 1.0])
    for a, b in zip(fast.momentum_terms(q, v), ref.momentum_terms(q, v), strict=True):
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
    Ga, Gb = fast.momentum_jacobian(q, v), ref.momentum_jacobian(q, v)
    assert np.abs(Ga - Gb).max() <= 1e-6 * np.abs(Gb).max()    # both central differences
    assert fast.elastic_energy(q) == pytest.approx(ref.elastic_energy(q), rel=1e-12)
    assert fast.evaluator.gravity_potential(q, g) == pytest.approx(
        ref.evaluator.gravity_potential(q, g), rel=1e-12)
    # the gravity force is the gradient of that potential
    f = fast.evaluator.gravity_force(q, g)
    eps = 1e-7
    for j in rng.choice(np.flatnonzero(np.abs(f) > 0), 5, replace=False):
        d = np.zeros(fast.n_q)
        d[j] = eps
        dV = (fast.evaluator.gravity_potential(q + d, g)
              - fast.evaluator.gravity_potential(q - d, g)) / (2 * eps)
        assert -dV == pytest.approx(f[j], rel=1e-5, abs=1e-9 * np.abs(f).max())


def test_cli_summary_states_the_drifts(tmp_path, capsys):
    """A model-file transient prints the three drifts and why the model breaks them; the
    HDF5 result holds the histories."""
    import h5py
    from test_dynamics_cli import CANTILEVER, _write

    from dynamics.cli import main

    text = CANTILEVER.replace("count = 8", "count = 2") + """
[analysis]
type = "transient"
t_end_s = 0.002
rtol = 1e-4
atol = 1e-7
output = "free"
"""
    assert main([str(_write(tmp_path, text)), "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert "energy drift" in out and "(conserved by the model)" in out
    assert "linear momentum drift" in out and "not conserved: supported position" in out
    with h5py.File(tmp_path / "free.h5") as f:
        inv = f["TransientResult/invariants"]
        assert inv["energy"].shape == inv["linear"].shape[:1]
        assert inv.attrs["energy_broken_by"] == ""
