"""The vectorized assembly (dynamics.evaluation) gives the reference per-element numbers.

Every global quantity the analyses use is evaluated on both paths at a random,
non-trivial state (positions, Euler parameters off the unit sphere, η̄, velocities,
multipliers) and compared relative to its own size: they are the same sums in a
different order, so they agree to ~1e-15 relative; 1e-12 leaves room for rounding.
"""

import dataclasses

import numpy as np
import pytest
from flexure_models import flexure_model
from mechanism_model import cross_hinge_model

from dynamics.assembly import Assembly, LoadState
from dynamics.model import CosinePulse

TOL = 1e-12


def _models():
    beam, _ = flexure_model("beam", moment=0.3)
    beam = dataclasses.replace(beam, gravity=np.array([0.0, 0.0, -9.81]))
    mech, _ = cross_hinge_model(0.5, 9.81, CosinePulse(0.1))
    return {"flexure-beam": beam, "flexure-se-cw": flexure_model("se-cw", moment=0.3)[0],
            "cross-hinge": mech}


MODELS = _models()


def _state(asm, seed):
    rng = np.random.default_rng(seed)
    q = asm.q0 + 1e-2 * rng.normal(size=asm.n_q)
    return q, rng.normal(size=asm.n_q), rng.normal(size=asm.n_q), rng.normal(size=asm.n_c)


def _close(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.abs(a - b).max(initial=0.0) <= TOL * max(np.abs(b).max(initial=0.0), 1e-300)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_static_system_matches_reference(name):
    """Residual, tangent (with load terms), constraints and C: vectorized = per element."""
    fast, ref = Assembly(MODELS[name]), Assembly(MODELS[name], vectorized=False)
    q, _, _, mu = _state(ref, 1)
    loads = LoadState.static(ref.model, 0.7)
    a, b = fast.static_system(q, mu, loads), ref.static_system(q, mu, loads)
    for field in ("residual", "tangent", "constraints", "jacobian"):
        _close(getattr(a, field), getattr(b, field))
    for asm in (fast, ref):
        K, C = asm.tangent(q, mu, loads)
        _close(K, ref.static_system(q, mu, loads, load_tangent=False).tangent)
        _close(C, b.jacobian)
    r, c = fast.residual(q, mu, loads)
    _close(r, b.residual)
    _close(c, b.constraints)
    _close(fast.constraints(q, loads), ref.constraints(q, loads))
    _close(fast.angles(q), ref.angles(q))      # the angle strains of their elements only
    assert len(ref.angles(q)) == len(ref.angle_map)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_inertia_matches_reference(name):
    """M, h, M q̈ + h, ∂h/∂q̇ and gravity: vectorized = per element."""
    fast, ref = Assembly(MODELS[name]), Assembly(MODELS[name], vectorized=False)
    q, v, acc, _ = _state(ref, 2)
    _close(fast.mass(q), ref.mass(q))
    _close(fast.velocity_forces(q, v), ref.velocity_forces(q, v))
    _close(fast.inertia_forces(q, v, acc), ref.mass(q) @ acc + ref.velocity_forces(q, v))
    loads = LoadState.at_time(ref.model, 0.03)
    _close(fast.external_force(q, loads), ref.external_force(q, loads))


@pytest.mark.parametrize("name", sorted(MODELS))
def test_fast_tangents_match_reference_differences(name):
    """∂h/∂q̇ (exact on the fast path) and the gravity tangent agree with the reference
    finite differences to their truncation and rounding error (step 1e-7: rounding
    ~1e-16 |f| / 1e-7 ≈ 1e-9 |f|, relative to a tangent ~1e-3 |f| here)."""
    fast, ref = Assembly(MODELS[name]), Assembly(MODELS[name], vectorized=False)
    q, v, _, _ = _state(ref, 3)
    a, b = fast.velocity_tangent(q, v), ref.velocity_tangent(q, v)
    assert np.abs(a - b).max() <= 1e-7 * np.abs(b).max()
    loads = LoadState.at_time(ref.model, 0.03)
    a, b = fast.external_tangent(q, loads), ref.external_tangent(q, loads)
    assert np.abs(a - b).max() <= 1e-5 * max(np.abs(b).max(), 1e-300)


def test_modified_newton_matches_full_newton(monkeypatch):
    """The kept iteration matrix changes the convergence rate, not the solution: the
    Eq. (40) response of the Sect. 5.1 flexure (beams, gravity) with modified Newton
    equals the one with a fresh matrix at every iteration to the Newton tolerance."""
    import dynamics.analyses.transient as tr

    model, _ = flexure_model("beam", n=2, moment=0.5)
    model = dataclasses.replace(
        model, gravity=np.array([0.0, 0.0, -9.81]),
        strain_loads=tuple(dataclasses.replace(s, time_function=CosinePulse(0.1))
                           for s in model.strain_loads))
    settings = tr.TransientSettings(h0=1e-4, rtol=1e-4, atol=1e-7, adaptive=False,
                                    newton_tol=1e-6)   # strict, so that both iterate
    modified = tr.solve_transient(Assembly(model), 0.01, settings=settings)
    monkeypatch.setattr(tr, "RATE_REFRESH", 0.0)     # refresh at every iteration
    monkeypatch.setattr(tr, "FULL_REFRESH", 0)
    full = tr.solve_transient(Assembly(model), 0.01, settings=settings)
    assert modified.success and full.success
    assert modified.counters["n_jacobian"] < full.counters["n_jacobian"] / 2
    z = 7 * 3 + 2
    sag = np.abs(full.q[:, z] - full.q[0, z]).max()
    assert sag > 1e-5
    assert np.abs(modified.q[:, z] - full.q[:, z]).max() < 1e-9 * max(sag, 1.0)
    assert np.abs(modified.q - full.q).max() < 1e-8
