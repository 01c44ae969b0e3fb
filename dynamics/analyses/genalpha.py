"""Generalized-α in momentum form: parameters, step state, error weights.

Lagrange's equations of the model with multipliers μ (Eqs. 35, 38) are integrated in
their momentum form

    ṗ = F(q, q̇, μ, t),   p = M(q) q̇,   F = ∂T/∂q − (∇P + Cᵀμ − f),   c(q, t) = 0

(so that M q̈ + h = f − ∇P − Cᵀμ with h = Ṁ q̇ − ∂T/∂q, Eq. 35b).  The positions follow
the generalized-α recursions of Chung & Hulbert (1993) in the index-3 form of Arnold &
Brüls (2007) with an algorithmic acceleration a,

    q_{n+1} = q_n + h q̇_n + h² (½ − β) a_n + h² β a_{n+1},
    q̇_{n+1} = q̇_n + h (1 − γ) a_n + h γ a_{n+1},

and the momenta the same recursions with an algorithmic momentum rate π,

    p_{n+1} = p_n + h (1 − γ) π_n + h γ π_{n+1},
    (1 − α_m) π_{n+1} + α_m π_n = (1 − α_f) ṗ_{n+1} + α_f ṗ_n,

with ṗ_{n+1} = F at the new state and p_{n+1} = M(q_{n+1}) q̇_{n+1} (to the Newton
tolerance).  For a constant M this is exactly the classical scheme (M a = π by
induction).  Its point: p is advanced by a linear combination of values of F, so every
*linear* invariant of the exact flow is one of the discrete flow, whatever the step
sizes.  The total linear momentum is one: ξᵀF = 0 for a rigid translation ξ at every
state (T does not depend on the positions, strains and constraints are invariant), so
for a free model Σ p_r is constant to rounding and the Newton tolerance.  In the
acceleration form (M q̈ + h = …) it is not: there the momentum M(q) q̇ changes by the
local error of every step, which in a free, spinning superelement drifts by 1e-3 in
10 ms (docs/dynamics.md §1.7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynamics.elements.base import NODE_SIZE
from dynamics.rotations import crosses


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Generalized-α parameters from ρ∞ (Chung & Hulbert 1993, Arnold & Brüls 2007).

    Attributes:
        rho_inf: spectral radius at infinite frequency, 0 ≤ ρ∞ ≤ 1 (1: no dissipation).
    """

    rho_inf: float = 0.8

    def __post_init__(self):
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf must lie in [0, 1], got {self.rho_inf}")

    @property
    def alpha_m(self) -> float:
        """α_m = (2ρ∞ − 1)/(ρ∞ + 1)."""
        return (2.0 * self.rho_inf - 1.0) / (self.rho_inf + 1.0)

    @property
    def alpha_f(self) -> float:
        """α_f = ρ∞/(ρ∞ + 1)."""
        return self.rho_inf / (self.rho_inf + 1.0)

    @property
    def gamma(self) -> float:
        """γ = ½ + α_f − α_m (second order)."""
        return 0.5 + self.alpha_f - self.alpha_m

    @property
    def beta(self) -> float:
        """β = ¼ (γ + ½)² (unconditional stability, optimal dissipation)."""
        return 0.25 * (self.gamma + 0.5) ** 2

    @property
    def mass_factor(self) -> float:
        """(1 − α_m)/(1 − α_f): the weight of M in the iteration matrix (× 1/(β h²))."""
        return (1.0 - self.alpha_m) / (1.0 - self.alpha_f)


@dataclass
class StepState:
    """The integrator's state at one instant.

    Attributes:
        t: time [s].
        q, v: coordinates and velocities (full size).
        acc: acceleration q̈ consistent with the α recursion (full size).
        a: algorithmic acceleration of the position recursion (full size).
        mu: multipliers.
        p, pi, pdot: momentum M q̇, algorithmic and true momentum rate on the free
            coordinates.
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    acc: np.ndarray
    a: np.ndarray
    mu: np.ndarray
    p: np.ndarray
    pi: np.ndarray
    pdot: np.ndarray


def _quat_vec(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Vector part of the products a ⊗ b, rows of (n, 4) arrays."""
    x, y = a[:, 1:], b[:, 1:]
    return a[:, :1] * y + b[:, :1] * x + crosses(x, y)


def normalization_rate_removed(asm, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The velocities with the Euler-parameter rates of every node made tangent, λ·λ̇ = 0.

    λ·λ̇ = 0 is the hidden (velocity-level) constraint of the normalization
    c = ½(λ·λ − 1) imposed on the positions.  The index-3 scheme keeps c = 0 at every
    step but not its derivative: the radial rate λ·λ̇ is the error of the velocity
    recursion along λ, and with ρ∞ = 1 the scheme does not damp it.  It is invisible to
    the mass matrix (the kinetic energy depends on λ̇ through ω = 2Λ(λ)λ̇ only, Eq. 24,
    and Λ(λ)λ = 0, so M λ = 0 in a node's rotation block) but not to ∂T/∂q: through
    ∂ω/∂λ = −2Λ(λ̇) a radial rate s λ adds the spurious force −2 s Λ(λ)ᵀ J ω, a torque
    proportional to the spin.  On the free demo superelement released with a spin it
    grew from 6e-5 to 2e-2 in 0.05 s (ρ∞ = 1) and the step size collapsed chasing it
    (docs/dynamics.md §1.7).  Removing it, λ̇ ← λ̇ − λ (λ·λ̇)/(λ·λ), changes neither
    ω, nor M q̇, nor the energy: only the redundant rate the recursion made up.

    Args:
        asm: the assembly (its normalized nodes, ``norm_rot``).
        q: coordinates (full size).
        v: velocities (full size), not modified.
    """
    rot = asm.norm_rot
    if not len(rot):
        return v
    lam, rate = q[rot], v[rot]
    out = v.copy()
    out[rot] = rate - lam * (np.einsum("ij,ij->i", lam, rate)
                             / np.einsum("ij,ij->i", lam, lam))[:, None]
    return out


def natural_sizes(asm, q0: np.ndarray) -> np.ndarray:
    """The natural size of every coordinate, the unit of the default absolute tolerance.

    * Positions: the model length L, the diagonal of the box around the referenced node
      positions of q0 (1 m for a model whose nodes all coincide).
    * Euler parameters: 1 (their error is measured as a rotation, :class:`ErrorNorm`:
      radians).
    * η̄: the amplitude at which the mode moves the mass of its elements by L (RMS),
      L √(m / M̄_ii), m the mass of the elements that use the coordinate and M̄_ii the
      diagonal of their mass matrix (Eq. 11; ∫ρ|φ_i|² dV, = 1 for the mass-normalised
      normal modes, whose η̄ has units kg^½·m).  An error of a in that unit moves the
      mode's mass by a·L, as an error of a·L of a position does.  A coordinate without
      mass gets L.

    Args:
        asm: the assembly.
        q0: the configuration the sizes are taken at.
    """
    n = asm.model.n_nodes
    nodal = NODE_SIZE * n
    used = ~asm.unreferenced[:nodal].reshape(n, NODE_SIZE)[:, 0]
    pos = q0[:nodal].reshape(n, NODE_SIZE)[used, :3]
    length = float(np.linalg.norm(np.ptp(pos, axis=0))) if len(pos) else 0.0
    length = length if length > 0.0 else 1.0
    sizes = np.ones(asm.n_q)
    sizes[:nodal].reshape(n, NODE_SIZE)[:, :3] = length
    mass, diag = np.zeros(asm.n_q), np.zeros(asm.n_q)
    for entry, dofs in zip(asm.model.elements, asm.dofs, strict=True):
        el = entry.element
        k = NODE_SIZE * len(el.nodes)
        if len(dofs) == k:
            continue
        M = el.mass_matrix(q0[dofs])
        rows = (NODE_SIZE * np.arange(len(el.nodes))[:, None] + np.arange(3)).T  # (3, nodes)
        m_el = sum(float(M[np.ix_(r, r)].sum()) for r in rows) / 3.0   # ξ_t M ξ_tᵀ
        mass[dofs[k:]] += m_el
        diag[dofs[k:]] += np.diag(M)[k:]
    eta = np.arange(nodal, asm.n_q)
    has = (diag[eta] > 0.0) & (mass[eta] > 0.0)
    sizes[eta] = length
    sizes[eta[has]] = length * np.sqrt(mass[eta[has]] / diag[eta[has]])
    return sizes


class ErrorNorm:
    """The weighted RMS norm of local errors and Newton increments.

    Every component is divided by atol_i + rtol·scale_i.  A position or η̄ is its own
    component with its magnitude as scale (as in any ODE code).  The Euler parameters
    of a node enter as the small rotation they mean, δφ = 2 Λ(λ) δλ (Eq. 24: the
    spatial rotation vector; the part of δλ along λ, fixed by the normalization, drops
    out), with the scale of each spatial axis the largest rotation of the node about it
    since the start, |φ_j| with φ = 2 vec(λ ⊗ λ_0*).  Weighting λ1…λ3 by their own size,
    as any other coordinate, asks for rotations accurate to atol every time a component
    passes through zero — in a free spinning body twice a turn at every node, which set
    the step size of the spinning superelement; weighting them by |λ| = 1 lets every
    rotation err by rtol rad, far more than a mechanism's flexures, which turn out of
    plane by milliradians, may (its response was 15 % off).  The rotation since the
    start about each axis is the analogue of |q_i|: small rotations about an axis are
    resolved to atol, large ones to rtol of their size.

    Args:
        asm: the assembly (nodes, free coordinates).
        q0: the initial coordinates.
        rtol: the relative tolerance.
        atol: the absolute tolerance, one number for every coordinate (its units: m,
            rad, those of η̄) or one per coordinate (full size; a node's rotation takes
            the value of its first Euler parameter), e.g. a number × :func:`natural_sizes`.
    """

    def __init__(self, asm, q0: np.ndarray, rtol: float, atol):
        self.rtol = rtol
        atol = np.broadcast_to(np.asarray(atol, float), (asm.n_q,))
        free = np.zeros(asm.n_q, bool)
        free[asm.free] = True
        nodes = [i for i in range(asm.model.n_nodes) if free[NODE_SIZE * i + 3]]
        self.lam = NODE_SIZE * np.array(nodes, int)[:, None] + np.arange(3, 7)[None, :]
        self.lam = self.lam.reshape(len(nodes), 4)
        other = free.copy()
        other[self.lam.ravel()] = False
        self.other = np.flatnonzero(other)
        self.atol, self.atol_rot = atol[self.other], atol[self.lam[:, :1]]
        self.n = len(self.other) + 3 * len(nodes)
        self._free = asm.free
        self._conj0 = q0[self.lam] * np.array([1.0, -1.0, -1.0, -1.0])
        self.turned = np.zeros((len(nodes), 3))

    def _turned(self, states) -> np.ndarray:
        out = self.turned
        for q in states:
            out = np.maximum(out, np.abs(2.0 * _quat_vec(q[self.lam], self._conj0)))
        return out

    def accept(self, q: np.ndarray) -> None:
        """Record the rotations of an accepted state (the scales never shrink)."""
        self.turned = self._turned([q])

    def rms(self, e: np.ndarray, *states: np.ndarray, rotations: bool = True) -> float:
        """Weighted RMS of e (free coordinates) at the largest scale of the states.

        With ``rotations=False`` the rotation scales of the accepted states only (the
        Newton test need not evaluate them at every iterate).
        """
        if self.n == 0:
            return 0.0
        full = np.zeros(len(states[0]))
        full[self._free] = e
        scale = np.abs(states[0][self.other])
        for q in states[1:]:
            scale = np.maximum(scale, np.abs(q[self.other]))
        total = float(np.sum((full[self.other] / (self.atol + self.rtol * scale)) ** 2))
        if len(self.lam):
            lam, d = states[0][self.lam], full[self.lam]
            dphi = 2.0 * (lam[:, :1] * d[:, 1:] - d[:, :1] * lam[:, 1:])
            dphi += 2.0 * crosses(lam[:, 1:], d[:, 1:])
            turned = self._turned(states) if rotations else self.turned
            total += float(np.sum((dphi / (self.atol_rot + self.rtol * turned)) ** 2))
        return float(np.sqrt(total / self.n))


def newton_error(increment: float, rate: float | None) -> float:
    """Estimated distance to the Newton solution after a (weighted) increment.

    θ/(1 − θ) × increment for a contraction rate θ < ½ (a linearly converging
    iteration, Hairer & Wanner, Solving ODEs II, Sect. IV.8); the increment itself
    without a rate estimate or when θ ≥ ½.
    """
    if rate is None or rate >= 0.5:
        return increment
    return rate / (1.0 - rate) * increment


class StepControl:
    """The next step size from the error norm of the last attempt.

    ``"pi"``: the PI controller of Gustafsson (Hairer & Wanner, Solving ODEs I, IV.2,
    Eq. 2.43c; II, IV.8), h ← 0.9 h err_n^(−0.7/k) err_{n−1}^(0.4/k) after an accepted
    step, k = 3 (the local error of q is O(h³)), which follows a slowly varying error
    without the overshoot-and-reject cycle of the plain controller; ``"i"``: the plain
    h ← 0.9 h err^(−1/k).  Both: growth at most ``max_growth`` and none in the step after
    a rejection, shrinkage at most 5× per attempt.
    """

    def __init__(self, kind: str = "i", max_growth: float = 2.0, order: int = 3):
        if kind not in ("pi", "i"):
            raise ValueError(f"step controller must be 'pi' or 'i', got {kind!r}")
        self.kind, self.max_growth, self.k = kind, max_growth, float(order)
        self._prev = None      # error norm of the last accepted step
        self._rejected = False

    def rejected(self, h: float, err: float) -> float:
        """Step size for the retry of a step whose error norm was err > 1."""
        self._rejected = True
        return h * max(0.2, 0.9 * err ** (-1.0 / self.k))

    def accepted(self, h: float, err: float) -> float:
        """Step size after an accepted step with error norm err ≤ 1."""
        err = max(err, 1e-10)
        if self.kind == "pi" and self._prev is not None:
            fac = 0.9 * err ** (-0.7 / self.k) * self._prev ** (0.4 / self.k)
        else:
            fac = 0.9 * err ** (-1.0 / self.k)
        fac = min(1.0 if self._rejected else self.max_growth, max(0.2, fac))
        self._prev, self._rejected = err, False
        return h * fac
