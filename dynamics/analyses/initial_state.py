"""The initial state of a transient: admissible velocities, consistent acceleration.

The velocities are projected onto the velocity constraints C q̇ = ṗ(t0) (least squares,
the smallest change), the acceleration and the multipliers solve the index-1 system
[M Cᵀ; C 0] [q̈; μ] = [−h − ∇P + f; −q̇ᵀ∇²c q̇ + p̈] (Eq. 38 with the second time
derivative of the constraints).
"""

from __future__ import annotations

import numpy as np

from dynamics.analyses.genalpha import StepState
from dynamics.analyses.kkt import KKTFactor
from dynamics.assembly import Assembly, LoadState


def initial_state(asm: Assembly, t0: float, q0=None, v0=None) -> StepState:
    """The integrator's state at t0.

    q0 (default: the model's), v0 (default rest) projected onto C v = ṗ(t0), the
    consistent acceleration and multipliers, p = M q̇ and ṗ.
    """
    q = asm.q0.copy() if q0 is None else np.asarray(q0, float).copy()
    v = np.zeros(asm.n_q) if v0 is None else np.asarray(v0, float).copy()
    v[asm.fixed_mask] = 0.0
    loads = LoadState.at_time(asm.model, t0)
    sys = asm.static_system(q, np.zeros(asm.n_c), loads)
    f = asm.free
    C = sys.jacobian[:, f]
    rate = np.zeros(asm.n_c)
    rate[asm.prescribed_rows()] = loads.prescribed_rate
    if asm.n_c:
        v[f] -= np.linalg.lstsq(C, C @ v[f] - rate, rcond=None)[0]
    acc, mu = consistent_acceleration(asm, q, v, loads)
    r, _ = asm.residual(q, mu, loads)
    mom, dT = asm.momentum_terms(q, v)
    pdot = (dT - r)[f]      # = M q̈ + Ṁ q̇ at the start
    return StepState(t0, q, v, acc, acc.copy(), mu, mom[f], pdot.copy(), pdot)


def consistent_acceleration(asm: Assembly, q, v, loads: LoadState):
    """q̈ and μ from [M Cᵀ; C 0] [q̈; μ] = [−h − ∇P + f; −vᵀ∇²c v + p̈].

    Solved with the balanced KKT factorization of statics and the time steps
    (:class:`~dynamics.analyses.kkt.KKTFactor`); a singular system (coordinates with
    neither mass nor a constraint that fixes their acceleration) by least squares, which
    gives them the smallest acceleration consistent with the rest.
    """
    f = asm.free
    sys = asm.static_system(q, np.zeros(asm.n_c), loads)
    M = asm.mass(q)[np.ix_(f, f)]
    C = sys.jacobian[:, f]
    rhs_dyn = -(asm.velocity_forces(q, v)[f] + sys.residual[f])
    rhs_c = -asm.constraint_curvature(q, v)
    rhs_c[asm.prescribed_rows()] += loads.prescribed_acc
    x, mu = KKTFactor(M, C).solve(-rhs_dyn, -rhs_c)
    if x is None or not _solves(M, C, x, mu, rhs_dyn, rhs_c):
        n, m = len(f), asm.n_c
        A = np.zeros((n + m, n + m))
        A[:n, :n], A[:n, n:], A[n:, :n] = M, C.T, C
        sol = np.linalg.lstsq(A, np.concatenate([rhs_dyn, rhs_c]), rcond=1e-13)[0]
        x, mu = sol[:n], sol[n:]
    acc = np.zeros(asm.n_q)
    acc[f] = x
    return acc, mu


def _solves(M, C, x, mu, rhs_dyn, rhs_c, tol: float = 1e-8) -> bool:
    """Whether (x, μ) solves the KKT system to ``tol`` of its terms.

    (An LU of a nearly singular matrix may return a finite but meaningless solution.)
    """
    r = np.concatenate([M @ x + C.T @ mu - rhs_dyn, C @ x - rhs_c])
    scale = np.abs(M) @ np.abs(x) + np.abs(C.T) @ np.abs(mu) + np.abs(rhs_dyn)
    scale = np.concatenate([scale, np.abs(C) @ np.abs(x) + np.abs(rhs_c)])
    return bool(np.all(np.abs(r) <= tol * np.maximum(scale.max(initial=0.0), 1e-300)))
