"""Evaluators: the sums over the elements behind one small protocol.

Everything the analyses need from the elements at a global state is a sum of element
contributions scattered into the global coordinates (Sect. 3, Eqs. 16, 31, 35):

* the strain terms: Σ_e D_eᵀ s_e, the elastic tangent K0 = Σ_e D_Eᵀ S_EE D_E, the
  geometric tangent Σ_e Σ_i s_i ∂²g_i/∂x² (SPACAR's G0 with the reactions of the rigid
  strains), and the rows c_i = g_i − g_i0 (− Δg) of the rigid and prescribed strains
  with their Jacobian;
* the inertia: M(q), h(q, q̇), M q̈ + h, ∂h/∂q̇, the generalized momentum M q̇ and
  ∂T/∂q (the momentum form d(M q̇)/dt = ∂T/∂q + Q of the transient);
* gravity: its generalized force and tangent;
* the energies: the strain energy of Eq. (16) and the gravity potential.

An :class:`Evaluator` computes them.  There are two:

* :class:`~dynamics.evaluation.reference.ReferenceEvaluator`, a loop over the elements
  calling their own methods (the readable definition);
* :class:`~dynamics.evaluation.batched.BatchedEvaluator`, one vectorized call per group
  of elements of one kind, with index arrays fixed at set-up (the fast path).

They give the same numbers to rounding (``tests/dynamics/test_fast_paths.py``).  What
is not an element sum — the Euler-parameter normalization, nodal forces and moments,
the angle branch — stays in :class:`~dynamics.assembly.Assembly`, which owns the index
maps both evaluators read.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

#: Relative step of the central differences used for load tangents (gravity, ∂h/∂ẋ).
FD_STEP = 1e-7


@dataclass(frozen=True)
class StrainTerms:
    """The strain sums at one state (full coordinate size).

    Attributes:
        residual: Σ_e D_eᵀ s_e (n_q,).
        elastic: K0 = Σ_e D_Eᵀ S_EE D_E (n_q, n_q), or None if not asked for.
        geometric: Σ_e Σ_i s_i ∂²g_i/∂x² (n_q, n_q), or None if not asked for.
        jacobian: rows ∂g_i/∂q of the rigid and prescribed strains, in constraint order.
        values: their constraint values g_i − g_i0 (− Δg of the prescribed ones).
    """

    residual: np.ndarray
    elastic: np.ndarray | None
    geometric: np.ndarray | None
    jacobian: np.ndarray
    values: np.ndarray


class Evaluator(Protocol):
    """What an evaluator provides.

    ``loads`` is a :class:`~dynamics.assembly.LoadState` and ``angles`` the branch of
    the angle strains (:mod:`dynamics.angles`).
    """

    def strain_terms(self, q: np.ndarray, mu: np.ndarray, loads, angles: np.ndarray,
                     tangent: bool) -> StrainTerms:
        """Residual, constraint rows and (with ``tangent``) K0 and the geometric part."""

    def strain_residual(self, q: np.ndarray, mu: np.ndarray, loads,
                        angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Σ_e D_eᵀ s_e, constraint values): the residual part of :meth:`strain_terms`."""

    def strain_constraints(self, q: np.ndarray, loads, angles: np.ndarray) -> np.ndarray:
        """The values of the rigid and prescribed strain constraints only."""

    def strain_angles(self, q: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """Every angle strain (AngleMap order), continued from the branch ``angles``."""

    def mass(self, q: np.ndarray) -> np.ndarray:
        """M(q) (Eq. 31 per superelement)."""

    def velocity_forces(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """h(q, q̇) (Eq. 35b)."""

    def inertia_forces(self, q: np.ndarray, v: np.ndarray, acc: np.ndarray) -> np.ndarray:
        """M(q) q̈ + h(q, q̇)."""

    def velocity_tangent(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """∂h/∂q̇."""

    def momentum(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The generalized momentum M(q) q̇."""

    def momentum_terms(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(M(q) q̇, ∂T/∂q at fixed q̇) with T = ½ q̇ᵀ M(q) q̇, evaluated together."""

    def momentum_jacobian(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """∂(M(q) q̇)/∂q at fixed q̇ (the iteration matrix of the momentum form)."""

    def strain_energy(self, q: np.ndarray, angles: np.ndarray) -> float:
        """Σ_e ½ (g − g0)_Eᵀ S_EE (g − g0)_E (Eq. 16)."""

    def gravity_potential(self, q: np.ndarray, g: np.ndarray) -> float:
        """Potential of the uniform acceleration field g (3,) [J]."""

    def gravity_force(self, q: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Generalized force of the uniform acceleration field g (3,)."""

    def gravity_tangent(self, q: np.ndarray, g: np.ndarray) -> np.ndarray:
        """∂(gravity force)/∂q."""


def central_jacobian(fun, x: np.ndarray) -> np.ndarray:
    """∂fun/∂x by central differences with the step FD_STEP relative to |x|."""
    x = np.asarray(x, float)
    h = FD_STEP * max(1.0, float(np.abs(x).max()))
    cols = []
    for j in range(len(x)):
        dx = np.zeros_like(x)
        dx[j] = h
        cols.append((fun(x + dx) - fun(x - dx)) / (2.0 * h))
    return np.column_stack(cols)


def make_evaluator(asm, vectorized: bool = True) -> Evaluator:
    """The batched evaluator of an assembly, or the per-element reference one."""
    if vectorized:
        from dynamics.evaluation.batched import BatchedEvaluator

        return BatchedEvaluator(asm)
    from dynamics.evaluation.reference import ReferenceEvaluator

    return ReferenceEvaluator(asm)
