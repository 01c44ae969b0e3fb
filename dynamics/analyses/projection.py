"""Projection of the velocities onto the invariants the model conserves, after every step.

The momentum form of generalized-α keeps the linear momentum of a free model by
construction (:mod:`dynamics.analyses.genalpha`), but neither the angular momentum nor,
with ρ∞ = 1, the energy: both drift by the integration error.  The standard projection
method (Hairer, Lubich & Wanner, Geometric Numerical Integration, Sect. IV.4) restores
them after every accepted step by the smallest change of the state that does.  Here only
the velocities change, the positions (and with them the constraints, strains and the
potential) are those of the step, and "smallest" is measured in the kinetic metric M(q):

    minimize ½ δq̇ᵀ M δq̇   subject to   ξ M (q̇ + δq̇) = P₀,   E(q, q̇ + δq̇) = E₀,

with ξ the rigid-motion generators of the momenta the model conserves
(:func:`~dynamics.analyses.invariants.rigid_motion_generators`, translations and/or
rotations) and P₀, E₀ their values at the start.  Stationarity gives δq̇ = ξᵀa + b q̇',
so the solution is

    q̇' = σ w + ξᵀ J⁻¹ P₀,   J = ξ M ξᵀ,   w = q̇ − ξᵀ J⁻¹ ξ M q̇,
    ½ σ² wᵀ M w = E₀ − U(q) − ½ P₀ᵀ J⁻¹ P₀

(w is the velocity relative to the rigid motions, M-orthogonal to them; U the potential):
the rigid part of the velocity is replaced by the one with the initial momenta and the
motion relative to it is scaled to the initial energy.  Without the energy, σ = 1 (the
M-orthogonal projection onto the momenta); without momenta, q̇' = σ q̇.  The new
velocities are admissible: a rigid motion keeps every strain and the Euler-parameter
normalization, and scaling q̇ keeps C q̇ = 0 (the energy is projected only when nothing
moves with time, :func:`~dynamics.analyses.invariants.conserved_quantities`).  The energy
part is skipped for a step where it would need |σ − 1| > ``MAX_SCALE`` (almost no
relative motion to carry the correction, e.g. a rigid body).

The projection is an error *redistribution*, not a gain in accuracy: it moves the
integration error out of the invariants into the other components of the motion (here:
the amplitude of the relative motion and the phase), whose error it must not increase
(measured in docs/dynamics.md §1.7).  What it corrected is reported with the result
(:class:`~dynamics.results.Invariants`: ``projected``, the sum of the relative
corrections — at most the drift the integrator would have had).
"""

from __future__ import annotations

import numpy as np

from dynamics.analyses.invariants import (
    conserved_quantities,
    potential_energy,
    rigid_motion_generators,
    total_energy,
)
from dynamics.assembly import Assembly

#: Largest relative change of the relative velocity the energy projection may make in
#: one step; larger corrections are skipped (counted in ``skipped``).
MAX_SCALE = 1e-2
#: The projection modes of :class:`~dynamics.analyses.transient.TransientSettings`.
MODES = ("auto", "momenta", "none")


class InvariantProjection:
    """Restores the conserved momenta (and energy) of the initial state after each step.

    Args:
        asm: the assembly (its branch at the initial state).
        q0, v0, t0: the initial state.
        mode: "auto" (the momenta the model conserves, and the energy if it conserves it
            and the scheme does not dissipate), "momenta" (momenta only), "none".
        dissipative: the scheme damps (ρ∞ < 1): its energy decrease is by design and is
            not undone.

    Attributes:
        rows: the rows of the rigid-motion generators projected (0:3 linear, 3:6
            angular).
        energy: whether the energy is projected.
        corrections: per quantity ("linear", "angular", "energy") the sum over the steps
            of the relative corrections made.
        skipped: steps whose energy correction was skipped (|σ − 1| > ``MAX_SCALE``).
    """

    def __init__(self, asm: Assembly, q0: np.ndarray, v0: np.ndarray, t0: float,
                 mode: str = "auto", dissipative: bool = True):
        if mode not in MODES:
            raise ValueError(f"projection must be one of {MODES}, got {mode!r}")
        why = conserved_quantities(asm)
        on = mode != "none"
        rows = ([0, 1, 2] if on and not why["linear"] else []) + \
            ([3, 4, 5] if on and not why["angular"] else [])
        xi = rigid_motion_generators(asm, q0)[rows]
        keep = np.linalg.norm(xi @ asm.mass(q0), axis=1) > 0.0   # directions with mass
        self.rows = [r for r, k in zip(rows, keep, strict=True) if k]
        self.energy = mode == "auto" and not dissipative and not why["energy"]
        self.momenta = self._momenta(asm, q0, v0)
        self.energy0 = total_energy(asm, q0, v0, t0)
        self.corrections = {"linear": 0.0, "angular": 0.0, "energy": 0.0}
        self.skipped = 0

    @property
    def active(self) -> bool:
        """Whether anything is projected."""
        return bool(self.rows) or self.energy

    @property
    def projected(self) -> str:
        """What is projected, in words ("" for nothing)."""
        names = ([] if not set(self.rows) & {0, 1, 2} else ["linear momentum"]) + \
            ([] if not set(self.rows) & {3, 4, 5} else ["angular momentum"]) + \
            (["energy"] if self.energy else [])
        return ", ".join(names)

    def _momenta(self, asm: Assembly, q, v) -> np.ndarray:
        return rigid_motion_generators(asm, q)[self.rows] @ asm.momentum(q, v)

    def __call__(self, asm: Assembly, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        """The projected velocities (full size) at the accepted state (q, v, t)."""
        M = asm.mass(q)
        xi = rigid_motion_generators(asm, q)[self.rows]
        Mxi = M @ xi.T
        J = xi @ Mxi
        p = Mxi.T @ v
        Mv = M @ v
        if self.rows:
            rigid = np.linalg.lstsq(J, p, rcond=1e-12)[0]
            target = np.linalg.lstsq(J, self.momenta, rcond=1e-12)[0]
            self._count(self.momenta - p)
        else:
            rigid = target = np.zeros(0)
        w = v - xi.T @ rigid
        sigma = 1.0
        if self.energy:
            potential = potential_energy(asm, q, t)
            kinetic_rel = 0.5 * (v @ Mv - rigid @ J @ rigid)     # w is M-orthogonal to ξ
            available = self.energy0 - potential - 0.5 * target @ J @ target
            if kinetic_rel > 0.0 and available > 0.0:
                sigma = float(np.sqrt(available / kinetic_rel))
            if abs(sigma - 1.0) <= MAX_SCALE:
                before = potential + 0.5 * v @ Mv
                self.corrections["energy"] += abs(self.energy0 - before) / \
                    max(abs(self.energy0), 1e-300)
            else:
                sigma = 1.0
                self.skipped += 1
        return sigma * w + xi.T @ target

    def _count(self, dp: np.ndarray) -> None:
        for name, rows in (("linear", (0, 1, 2)), ("angular", (3, 4, 5))):
            sel = [i for i, r in enumerate(self.rows) if r in rows]
            if sel:
                ref = max(np.linalg.norm(self.momenta[sel]), 1e-300)
                self.corrections[name] += float(np.linalg.norm(dp[sel])) / ref
