"""Time integration of Eq. (38) with constraints: generalized-α in momentum form.

The system equations (all elements assembled, Lagrange multipliers μ)::

    M(q) q̈ + h(q, q̇) + Σ_e D_eᵀ s_e + C(q)ᵀ μ − f(q, t) = 0,      c(q, t) = 0

are integrated in their momentum form d(M q̇)/dt = ∂T/∂q − Σ D_eᵀ s_e − Cᵀμ + f with
the generalized-α method of Chung & Hulbert (1993) in the index-3 form of Arnold &
Brüls (2007) (recursions and the reason for the momentum form:
:mod:`dynamics.analyses.genalpha`): the constraints are imposed on the positions at
every step, so the Euler-parameter normalization and the rigid strains hold to the
Newton tolerance with no drift, and the linear momentum of a free model is constant
to the Newton tolerance for any step sequence.  ρ∞ < 1 damps the numerically
irrelevant stiff modes of a flexure (axial ~100 kHz), which is why an implicit scheme
is used: an explicit one would need steps below 1 µs.

Step size: the local error of q is estimated as h² (β − 1/6) (q̈_{n+1} − q̈_n)
(Zienkiewicz & Xie 1991, for Newmark-type schemes) and, with ``error_filter``,
passed through (c M + γh ∂h/∂q̇ + βh² K)⁻¹ c M, c = (1 − α_m)/(1 − α_f): the LU of the
iteration matrix is at hand, and the filter leaves a mode of frequency ω with
ωh ≪ 1 alone while it divides the estimate of a mode with ωh ≫ 1 by β(ωh)²/c — the
error estimate of stiff implicit codes (Hairer & Wanner, Solving ODEs II, IV.8, the
(I − hγJ)⁻¹ of RADAU5).  Without it the step size of a free vibrating superelement is
set by modes far above the response (5-11 kHz in the demo component), which ρ∞ < 1
damps anyway.  The estimate is weighted by atol + rtol·|q| (Euler parameters by their
node's |λ|, :class:`~dynamics.analyses.genalpha.ErrorWeights`); a step is accepted if
its RMS is ≤ 1 and the next step is scaled by 0.9 err^(−1/3) (within [0.2, 2]).
Non-convergence of Newton quarters the step.

Newton iterations are *modified*: the parts of the iteration matrix (M, the analytic
tangent K, C, and the small difference-quotient parts −∂f/∂q, ∂h/∂q̇) are evaluated
at the predicted state of every attempted step, together with the first residual (one
strain evaluation for both), and kept for the remaining iterations of the step; the
matrix for the current h is recombined from them and LU-factorized.  A matrix kept
from an earlier step contracted by only θ ≈ 0.1 per iteration on the Sect. 5.3
mechanism (4–6 iterations to the Newton tolerance), a fresh one by θ ≈ 1e-3 (2–3).
The parts are evaluated again when an iteration contracts slowly (increment >
``RATE_REFRESH`` × the previous one); the difference-quotient parts only every
``FULL_REFRESH`` evaluations or when a failed step is retried.  The iteration matrix
only affects the convergence rate: the residual, the constraints and the convergence
test are exact, so the solution is that of full Newton to the Newton tolerance.  The
test uses the distance to the solution estimated from the contraction rate θ,
θ/(1 − θ)·‖Δq‖ (Hairer & Wanner), which saves the last iteration of a
fast-contracting sequence.

Every result carries the energy and momenta along the history and their drifts,
with whether the model conserves them (:mod:`dynamics.analyses.invariants`).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from dynamics.analyses.genalpha import (
    ErrorNorm,
    GeneralizedAlpha,
    StepControl,
    StepState,
    natural_sizes,
    newton_error,
    normalization_rate_removed,
)
from dynamics.analyses.initial_state import (  # noqa: F401  (re-exported)
    consistent_acceleration,
    initial_state,
)
from dynamics.analyses.invariants import (  # noqa: F401  (re-exported)
    history_invariants,
    mechanical_energy,
    momenta,
    rigid_motion_generators,
)
from dynamics.analyses.kkt import KKTFactor
from dynamics.analyses.projection import InvariantProjection
from dynamics.angles import turned_too_far
from dynamics.assembly import Assembly, LoadState
from dynamics.elements.base import NODE_SIZE
from dynamics.model import Model
from dynamics.results import StepReport, TransientResult
from superelement.errors import ModelError

logger = logging.getLogger(__name__)

#: A Newton increment larger than this fraction of the previous one means slow
#: contraction: the iteration matrix is evaluated again at the current iterate.
RATE_REFRESH = 0.2
#: Cheap refreshes (M, K, C) between full ones (also −∂f/∂q and ∂h/∂q̇).  On the 0.4 s
#: mechanism response (one cheap refresh per step): 10 / 25 / 50 / 100 gave 2236 / 2369 /
#: 2484 / 2627 residuals with 76 / 32 / 17 / 9 full ones (≈ 17 residuals' cost each).
FULL_REFRESH = 50
#: Largest factor by which an accepted step may grow the next one.
MAX_GROWTH = 2.0


@dataclass(frozen=True)
class TransientSettings:
    """Time-integration settings.

    Attributes:
        h0: initial step [s].
        h_max, h_min: step bounds [s].
        rtol: relative local error tolerance.
        atol: absolute local error tolerance in coordinate units (m, rad, those of η̄),
            the same for every coordinate; None (default): ``natural_atol`` × the natural
            size of each coordinate (:func:`~dynamics.analyses.genalpha.natural_sizes`).
        natural_atol: the absolute tolerance in natural units (used when atol is None).
        adaptive: False = fixed step h0.
        newton_tol: Newton stops when its estimated distance to the solution, in the
            weighted RMS norm of the error test (a step is accepted at ≤ 1), is below
            this: 1e-3, i.e. 1000× below the local error tolerance (Hairer & Wanner,
            Solving ODEs II, Sect. IV.8, advise 1e-1…1e-2 of it).
        ctol: Newton also requires max |c| ≤ ctol.
        max_iterations: Newton iterations per step.
        max_steps: attempted steps before giving up.
        scheme: the generalized-α parameters.
        error_filter: filter the local error estimate through the iteration matrix, so
            that modes far above 1/h (damped by ρ∞ < 1) do not set the step size.
        projection: "auto" (default): after every step, project the velocities back onto
            the momenta the model conserves and, with ρ∞ = 1, its energy
            (:mod:`dynamics.analyses.projection`); "momenta": the momenta only; "none".
        controller: the step-size controller, "i" (default) or "pi"
            (:class:`~dynamics.analyses.genalpha.StepControl`).
        resolve_hz: the highest frequency of interest [Hz]: the local error estimate is
            low-pass filtered at it, so that faster motion (integrated stably, not
            resolved) does not set the step; None (default): every mode is resolved.
    """

    h0: float = 1e-4
    h_max: float = np.inf
    h_min: float = 1e-10
    rtol: float = 1e-5
    atol: float | None = None
    natural_atol: float = 1e-6
    adaptive: bool = True
    newton_tol: float = 1e-3
    ctol: float = 1e-10
    max_iterations: int = 12
    max_steps: int = 200_000
    scheme: GeneralizedAlpha = GeneralizedAlpha()  # noqa: RUF009 (frozen, immutable)
    error_filter: bool = True
    projection: str = "auto"
    controller: str = "i"
    resolve_hz: float | None = None


def solve_transient(model: Model | Assembly, t_end: float,
                    q0: np.ndarray | None = None, v0: np.ndarray | None = None,
                    mu0: np.ndarray | None = None, t0: float = 0.0,
                    settings: TransientSettings | None = None,
                    progress: Callable[[StepReport], None] | None = None,
                    angles0: np.ndarray | None = None) -> TransientResult:
    """Integrate from t0 to t_end; returns every accepted step.

    Args:
        model: the model or its Assembly.
        t_end: end time [s].
        q0: initial coordinates (default: the model's initial state, or an equilibrium).
        v0: initial velocities (default rest), projected onto C v = ṗ(t0).
        mu0: accepted for symmetry with a static result; the multipliers are
            recomputed with the consistent initial acceleration.
        t0: start time [s].
        settings: integrator settings.
        progress: called with a StepReport after every attempted step.
        angles0: the angle strains of q0 [rad] (e.g. ``StaticResult.angles[-1]``) when they
            are not those nearest to the initial configuration.  Angles are continued over
            any number of turns from step to step (:mod:`dynamics.angles`); a step that
            turns one by more than ``MAX_TURN`` counts as a failed step.
    """
    if not (np.isfinite(t_end) and t_end > t0):
        raise ModelError(f"transient: t_end = {t_end!r} s must be a number > t0 = {t0:g} s")
    asm = model if isinstance(model, Assembly) else Assembly(model)
    if angles0 is not None:
        asm = asm.on_branch(angles0)
    state = initial_state(asm, t0, q0, v0)
    del mu0  # recomputed with the consistent acceleration
    integ = _Integrator(asm, settings or TransientSettings())
    return integ.run(state, t_end, progress)


def _free_rigid_motions(asm: Assembly, q) -> slice | None:
    """The rows of :func:`rigid_motion_generators` corrected after a step, or None.

    The translations (rows 0:3), when no position is supported (fixed and referenced)
    and they carry mass.  (Rotations are not corrected: their ξ M ξᵀ changes with q, and
    the angular momentum of a free body drifts by the integration error, far above the
    Newton error — measured 2.5e-7 either way on the free Craig–Bampton bar.)
    """
    fixed = np.zeros(asm.n_q, bool)
    fixed[list(asm.model.fixed)] = True
    fixed &= ~asm.unreferenced
    nodes = NODE_SIZE * np.arange(asm.model.n_nodes)[:, None]
    if fixed[(nodes + np.arange(3)).ravel()].any():
        return None
    rows = slice(0, 3)
    xi = rigid_motion_generators(asm, q)[rows, asm.free]
    mass = xi @ asm.mass(q)[np.ix_(asm.free, asm.free)] @ xi.T
    return rows if np.linalg.matrix_rank(mass) == mass.shape[0] else None


class _Integrator:
    """Shared step machinery: predictor, Newton corrector, error control, counters."""

    def __init__(self, asm: Assembly, settings: TransientSettings):
        self.asm, self.s = asm, settings
        self.norm = None  # ErrorNorm, set up by run() from the initial state
        self._rigid = None  # rows of the admissible rigid motions (free models)
        self._projection = None  # InvariantProjection, set up by run()
        self._lowpass = None     # (parts, KKTFactor) of the resolve_hz filter
        self.counters = {"n_residual": 0, "n_factor": 0, "n_rejected": 0, "n_newton_fail": 0,
                         "n_fd_tangent": 0, "n_jacobian": 0}
        self._parts = None   # (M, G, K, −∂f/∂q, C) on the free coordinates, at some state
        self._lu = None      # (h, KKTFactor) of the iteration matrix built from them
        self._since_full = 0  # cheap refreshes since the last full one

    def run(self, state: StepState, t_end: float, progress) -> TransientResult:
        s = self.s
        h = min(s.h0, t_end - state.t, s.h_max)
        self.asm = self.asm.following(state.q)
        atol = s.natural_atol * natural_sizes(self.asm, state.q) if s.atol is None else s.atol
        self.norm = ErrorNorm(self.asm, state.q, s.rtol, atol)
        self._rigid = _free_rigid_motions(self.asm, state.q)
        self._projection = InvariantProjection(self.asm, state.q, state.v, state.t,
                                               s.projection, s.scheme.rho_inf < 1.0)
        if self._projection.active:
            self.counters["n_projection_skipped"] = 0
        if set(self._projection.rows) & {0, 1, 2}:
            self._rigid = None    # the projection restores the linear momentum as well
        hist = [self._record(state)]
        steps = []
        control = StepControl(s.controller, MAX_GROWTH)
        while state.t < t_end * (1 - 1e-14) and len(steps) < s.max_steps:
            new, report, err = self._step(state, h, len(hist))
            if report.converged and turned_too_far(self.asm, new.q):
                report = dataclasses.replace(report, converged=False)
            steps.append(report)
            if progress is not None:
                progress(report)
            if not report.converged:
                self.counters["n_newton_fail"] += 1
                h *= 0.25
            elif s.adaptive and err > 1.0:
                self.counters["n_rejected"] += 1
                h = control.rejected(h, err)
            else:
                state = new
                self.norm.accept(state.q)
                self.asm = self.asm.following(state.q)
                hist.append(self._record(state))
                if s.adaptive:
                    h = control.accepted(h, err)
            h = min(h, s.h_max, t_end - state.t)
            if h < s.h_min and state.t < t_end * (1 - 1e-14):
                return self._result(False, f"step size fell below h_min = {s.h_min:g} s "
                                    f"at t = {state.t:.6g} s", hist, steps)
        ok = state.t >= t_end * (1 - 1e-14)
        msg = (f"reached t = {state.t:.6g} s in {len(hist) - 1} steps" if ok
               else f"stopped at t = {state.t:.6g} s after {s.max_steps} steps")
        return self._result(ok, msg, hist, steps)

    def _record(self, st: StepState):
        c = self.asm.constraints(st.q, LoadState.at_time(self.asm.model, st.t))
        return st.t, st.q.copy(), st.v.copy(), st.mu.copy(), float(np.abs(c).max(initial=0.0)), \
            self.asm.angle_ref.copy()

    def _result(self, ok, msg, hist, steps) -> TransientResult:
        logger.info(msg)
        asm = self.asm
        t, q, v = (np.array([x[k] for x in hist]) for k in range(3))
        angles = np.array([x[5] for x in hist]).reshape(len(hist), len(asm.angle_map))
        invariants = self._invariants(t, q, v, angles)
        return TransientResult(
            ok, msg, t, q, v, np.array([x[3] for x in hist]).reshape(len(hist), asm.n_c),
            np.array([x[4] for x in hist]), tuple(steps), dict(self.counters),
            tuple(asm.model.coordinate_name(i) for i in range(asm.n_q)),
            asm.constraint_names, angles, asm.angle_map.names, invariants)

    def _invariants(self, t, q, v, angles):
        inv = history_invariants(self.asm, t, q, v, angles)
        proj = self._projection
        if proj is None or not proj.active:
            return inv
        self.counters["n_projection_skipped"] = proj.skipped
        c = proj.corrections
        return dataclasses.replace(inv, projected=proj.projected, energy_correction=c["energy"],
                                   linear_correction=c["linear"],
                                   angular_correction=c["angular"])

    # ----------------------------------------------------------- iteration matrix
    def _jacobian(self, q, v, mu, loads, full: bool = True, tangent=None) -> None:
        """Evaluate the parts of the iteration matrix at a state.

        M, K = ∂(∇P + Cᵀμ)/∂q and C on the free coordinates are evaluated every time
        (cheap, analytic; ``tangent`` = (K, C) full size if already at hand); the small
        load and momentum parts −∂f/∂q and G = ∂(M q̇)/∂q (differences) only with
        ``full``, otherwise those of the last full evaluation are kept.  The matrix for
        any step h is recombined from the parts in :meth:`_factor` without evaluating
        the model again.
        """
        f, asm = self.asm.free, self.asm
        full = full or self._parts is None or self._since_full >= FULL_REFRESH
        K, C = asm.tangent(q, mu, loads) if tangent is None else tangent
        ff = np.ix_(f, f)
        if full:
            G = asm.momentum_jacobian(q, v)[ff]
            Kf = -asm.external_tangent(q, loads)[ff]
            self.counters["n_fd_tangent"] += 1
            self._since_full = 0
        else:
            G, Kf = self._parts[1], self._parts[3]
            self._since_full += 1
        self._parts = (asm.mass(q)[ff], G, K[ff], Kf, C[:, f])
        self._lu = None
        self.counters["n_jacobian"] += 1

    def _factor(self, h: float) -> KKTFactor:
        """LU of the KKT iteration matrix for step h (reused while h is unchanged).

        β h² ∂R/∂q of the momentum residual R (:meth:`_attempt`), q̇ = q̇_base + γ/(βh) Δq:
        c M + (cβh/γ) G − γh Gᵀ + βh² (K − ∂f/∂q), c = (1−α_m)/(1−α_f), G = ∂(M q̇)/∂q
        (∂(∂T/∂q)/∂q̇ = Gᵀ; the centrifugal βh² ∂²T/∂q² is left out), with the constraint
        rows balanced against it (:class:`~dynamics.analyses.kkt.KKTFactor`, as in
        statics).
        """
        if self._lu is not None and self._lu[0] == h:
            return self._lu[1]
        p = self.s.scheme
        M, G, K, Kf, C = self._parts
        St = p.mass_factor * M + (p.mass_factor * p.beta / p.gamma * h) * G - p.gamma * h * G.T \
            + p.beta * h * h * (K + Kf)
        self.counters["n_factor"] += 1
        self._lu = (h, KKTFactor(St, C))
        return self._lu[1]

    def _solve(self, h: float, r: np.ndarray, c: np.ndarray):
        """Newton increment (Δq, Δμ) for residual r (free) and constraints c."""
        scale = self.s.scheme.beta * h * h
        dq, dmu = self._factor(h).solve(scale * r, c)
        if dq is None:
            return None, None
        return dq, dmu / scale

    # ------------------------------------------------------------------- one step
    def _step(self, st: StepState, h: float, index: int):
        """One generalized-α step of size h; returns (new state, report, error norm).

        The iteration matrix is evaluated at the predicted state with the first
        residual (one strain evaluation for both, :meth:`Assembly.static_system`) and
        kept for the remaining iterations; it is evaluated again at the current
        iterate when an iteration contracts slowly (rate > ``RATE_REFRESH``), and a
        step that fails is retried once with the difference-quotient parts refreshed
        too before the step size is cut.
        """
        out = self._attempt(st, h, index, full=False)
        if not out[1].converged:
            out = self._attempt(st, h, index, full=True)
        return out

    def _attempt(self, st: StepState, h: float, index: int, full: bool):
        """Predictor (q̈_{n+1} = q̈_n) and Newton corrector of the momentum residual.

        R = [(1 − α_m) π_{n+1} + α_m π_n − α_f ṗ_n]/(1 − α_f) − F(q, q̇, μ),
        π_{n+1} = (M(q) q̇ − p_n − h(1 − γ) π_n)/(hγ), q̇ and q from the position
        recursions (:mod:`dynamics.analyses.genalpha`); c(q, t) = 0.
        """
        p, asm, f = self.s.scheme, self.asm, self.asm.free
        am, af, beta, gamma = p.alpha_m, p.alpha_f, p.beta, p.gamma
        t = st.t + h
        loads = LoadState.at_time(asm.model, t)
        q_base = st.q + h * st.v + h * h * (0.5 - beta) * st.a      # q = q_base + βh² a
        v_base = st.v + h * (1.0 - gamma) * st.a                    # q̇ = v_base + γh a
        p_base = st.p + h * (1.0 - gamma) * st.pi                   # p = p_base + γh π
        known = (am * st.pi - af * st.pdot) / (1.0 - af)
        q = q_base + h * h * beta * (st.acc - am * st.a) / (1.0 - am)   # for q̈ = q̈_n
        mu = st.mu.copy()
        res_norm, converged, last, it, F = np.inf, False, None, 0, None
        while it < self.s.max_iterations:
            it += 1
            v = v_base + (gamma / (h * beta)) * (q - q_base)
            self.counters["n_residual"] += 1
            if it == 1:     # residual and iteration matrix at the predicted state
                sys = asm.static_system(q, mu, loads, load_tangent=False)
                r, c = sys.residual, sys.constraints
                self._jacobian(q, v, mu, loads, full, (sys.tangent, sys.jacobian))
            else:
                r, c = asm.residual(q, mu, loads)
            mom, dT = asm.momentum_terms(q, v)
            F = (dT - r)[f]
            R = p.mass_factor * (mom[f] - p_base) / (h * gamma) + known - F
            res_norm = float(np.linalg.norm(R))
            dq, dmu = self._solve(h, R, c)
            if dq is not None and last is not None and np.linalg.norm(dq) > RATE_REFRESH * last:
                self._jacobian(q, v, mu, loads, full=False)   # slow contraction: refresh
                dq, dmu = self._solve(h, R, c)
            if dq is None:
                break
            rate = float(np.linalg.norm(dq)) / last if last else None
            last = float(np.linalg.norm(dq))
            q[f] += dq
            mu += dmu
            if newton_error(self.norm.rms(dq, q, rotations=False), rate) <= self.s.newton_tol and \
                    np.abs(asm.constraints(q, loads)).max(initial=0.0) <= self.s.ctol:
                converged = True
                break
        report = StepReport(index, t, h, it, res_norm, converged)
        if not converged:
            return st, report, np.inf
        new = self._accepted(st, h, q, mu, F, q_base, v_base, p_base)
        return new, report, self._error(st, new, h)

    def _accepted(self, st, h, q, mu, F, q_base, v_base, p_base) -> StepState:
        """The new state: q̇ by the recursion, p = M(q) q̇, ṗ = F of the last iterate, π.

        The Euler-parameter rates are made tangent, λ·λ̇ = 0
        (:func:`~dynamics.analyses.genalpha.normalization_rate_removed`: the hidden
        constraint of the normalization, which ρ∞ = 1 would let drift).

        p is taken from the model at the new state rather than from its own recursion,
        p_rec = p_base + hγ π, so that p and M q̇ never part (a part would come back as a
        force ~1/h in the next step).  They differ by the Newton error only; its part
        along the rigid translations ξ (when no position is supported) — the Newton error
        of the linear momentum ξᵀp — is removed by a uniform velocity δq̇ = ξᵀc,
        (ξ M ξᵀ) c = ξ (p_rec − M q̇) (ξ M ξᵀ is the constant total mass; strains and
        constraints are invariant, so δq̇ is admissible).  The linear momentum then
        follows the discrete balance of the recursion to rounding.
        """
        p = self.s.scheme
        am, af, beta, gamma = p.alpha_m, p.alpha_f, p.beta, p.gamma
        f = self.asm.free
        a = (q - q_base) / (h * h * beta)
        v = v_base + h * gamma * a
        pi = ((1.0 - af) * F + af * st.pdot - am * st.pi) / (1.0 - am)
        acc = ((1.0 - am) * a + am * st.a - af * st.acc) / (1.0 - af)
        if self._rigid is not None:
            mom = self.asm.momentum(q, v)[f]
            xi = rigid_motion_generators(self.asm, q)[self._rigid, f]
            mass = xi @ self._parts[0] @ xi.T
            c = np.linalg.solve(mass, xi @ (p_base + h * gamma * pi - mom))
            v[f] += xi.T @ c
        v = normalization_rate_removed(self.asm, q, v)
        if self._projection.active:
            v = self._projection(self.asm, q, v, st.t + h)
        mom = self.asm.momentum(q, v)[f]
        return StepState(st.t + h, q, v, acc, a, mu, mom, pi, F)

    def _error(self, st: StepState, new: StepState, h: float) -> float:
        """RMS of the (filtered) local error estimate h²(β − 1/6)(q̈_{n+1} − q̈_n)."""
        f, p = self.asm.free, self.s.scheme
        if not len(f):
            return 0.0
        e = h * h * (p.beta - 1.0 / 6.0) * (new.acc - st.acc)[f]
        if self.s.error_filter:   # C e kept: constrained motion is not filtered
            M, C = self._parts[0], self._parts[4]
            filtered = self._factor(h).solve(-p.mass_factor * (M @ e), -(C @ e))[0]
            e = e if filtered is None else filtered
        if self.s.resolve_hz is not None:
            e = self._low_pass(e)
        return self.norm.rms(e, new.q, st.q)

    def _low_pass(self, e: np.ndarray) -> np.ndarray:
        """The estimate e filtered through (M + K/ω_c²)⁻¹ M, ω_c = 2π ``resolve_hz``.

        A mode of frequency ω keeps its estimate for ω ≪ ω_c and has it divided by
        (ω/ω_c)² above: motion above the frequencies of interest does not set the step.
        The factorization is that of the current matrix parts (refreshed with them).
        """
        M, _, K, Kf, C = self._parts
        if self._lowpass is None or self._lowpass[0] is not self._parts:
            w2 = (2.0 * np.pi * self.s.resolve_hz) ** 2
            self._lowpass = (self._parts, KKTFactor(M + (K + Kf) / w2, C))
        out = self._lowpass[1].solve(-(M @ e), -(C @ e))[0]
        return e if out is None else out
