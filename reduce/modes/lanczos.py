"""Block Lanczos with shift-and-invert about 0 for the fixed-interface normal modes (Sect. 2.1.4).

The generalized eigenproblem K_ii φ = λ M_ii φ of the clamped component is solved
through the one clamped factorisation the caller owns: the Krylov space of
T = K⁻¹ M is built a block of b columns at a time, so every step is one block solve
(MatMatSolve), which passes over the factor once for all b columns; a block of 6–12
columns costs about 1.5–2.5 single solves (docs/benchmarks.md), where a single-vector
Krylov–Schur needs one pass per vector (22–28 for six modes).

* Start block: smooth fields cos(2π (a·x̂ + c)) of the DOF coordinates with fixed
  pseudo-random a, c, so the start, and hence the result, does not depend on the
  partition or the number of ranks; one application of T removes the clamped rows
  (their λ is infinite, M = 0 there) from the space.
* Full reorthogonalisation in the M inner product (classical block Gram–Schmidt,
  twice) and rank-revealing orthonormalisation, so a block that falls into the span
  (a small problem, an invariant subspace) is dropped instead of breaking down.
* Rayleigh–Ritz on H = Qᵀ M T Q after every block; a pair (μ = 1/λ, x) is converged
  when its Lanczos residual ‖T x − μ x‖_M ≤ tol μ (the shift-and-invert criterion,
  as SLEPc's).  Without convergence after ``max_blocks`` blocks the method restarts
  explicitly from the Ritz vectors.  The returned errors are those of the original
  pencil, ‖K x − λ M x‖ / ‖K x‖, which round-off bounds below by about ε κ(K).
"""

from __future__ import annotations

from petsc4py import PETSc

import numpy as np
import scipy.linalg

from reduce.factor import Factor
from reduce.modes.pencil import (
    LanczosResult,
    Pencil,
    combine,
    orthonormalize,
    start_block,
    symmetric,
    true_errors,
)
from reduce.problem import Problem
from superelement.errors import ConvergenceError

__all__ = ["LanczosResult", "block_lanczos"]


class _Krylov:
    """The M-orthonormal block Krylov basis Q of T and H = Qᵀ M T Q (Lanczos relation).

    T Q = Q H + Q_next B E_lastᵀ: the residual of a Ritz pair (μ, Q y) of H is
    ‖B y_last‖, the relative one ‖B y_last‖ / μ (the shift-and-invert criterion).
    Q and M Q are kept as lists of blocks (no copying as the basis grows; two vectors
    per basis vector, about 0.5 GB for 60 vectors at 1M DOFs), so a step costs one
    block solve, one product with M and dense algebra.
    """

    def __init__(self, pencil: Pencil, start: np.ndarray):
        self.pencil = pencil
        Q0, MQ0, _ = orthonormalize(pencil, start, pencil.M_times(start))
        self.Q, self.MQ = [Q0], [MQ0]
        self.H = np.zeros((Q0.shape[1],) * 2)
        self.current = slice(0, Q0.shape[1])
        self.B = np.zeros((0, Q0.shape[1]))
        self.next = self.M_next = np.zeros((Q0.shape[0], 0))

    @property
    def size(self) -> int:
        """Number of basis vectors."""
        return sum(q.shape[1] for q in self.Q)

    def combine(self, Y: np.ndarray, blocks: list[np.ndarray] | None = None) -> np.ndarray:
        """Q Y (or the same combination of ``blocks``, e.g. M Q)."""
        return combine(Y, self.Q if blocks is None else blocks)

    def step(self) -> None:
        """Apply T to the newest block and extend Q and H (one block solve)."""
        pencil = self.pencil
        if self.next.shape[1]:
            m = self.size
            self.Q.append(self.next)
            self.MQ.append(self.M_next)
            H = np.zeros((self.size,) * 2)
            H[:m, :m] = self.H
            H[m:, self.current] = self.B
            self.H, self.current = H, slice(m, self.size)
        W = pencil.solve(self.MQ[-1])
        MW = pencil.M_times(W)
        length2 = float(np.trace(pencil.gram(W, MW)))
        C = np.zeros((self.size, W.shape[1]))
        for _ in range(2):  # block classical Gram–Schmidt, twice
            D = np.vstack([pencil.gram(q, MW) for q in self.Q])
            W, MW, C = W - self.combine(D), MW - self.combine(D, self.MQ), C + D
        self.H[:, self.current] = C
        self.next, self.M_next, self.B = orthonormalize(pencil, W, MW, length2)

    @property
    def exhausted(self) -> bool:
        """No new direction: span(Q) is invariant under T."""
        return not self.next.shape[1]

    def ritz(self, nev: int):
        """λ = 1/μ of the nev largest μ of H, their coefficients y, relative residuals."""
        mu, Y = np.linalg.eigh(symmetric(self.H))
        mu, Y = mu[::-1][:nev], Y[:, ::-1][:, :nev]
        res = np.linalg.norm(self.B @ Y[self.current], axis=0) / np.maximum(np.abs(mu), 1e-300)
        return 1.0 / mu, Y, res


def block_lanczos(problem: Problem, ksp: Factor | PETSc.KSP, nev: int, *, tol: float = 1e-10,
                  block: int | None = None, max_blocks: int = 12,
                  max_restarts: int = 30) -> LanczosResult:
    """The ``nev`` smallest eigenpairs of K_ii φ = λ M_ii φ (clamped component).

    The caller checks the returned errors and the sign of λ
    (:func:`reduce.solvers.check_eigenpairs`).

    Raises:
        ConvergenceError: not converged after ``max_restarts`` restarts, or fewer
            free directions than ``nev``.
    """
    if nev < 1:
        raise ValueError(f"nev must be positive, got {nev}")
    b = block or nev + 2
    pencil = Pencil(problem, ksp)
    start = pencil.solve(pencil.M_times(start_block(problem, b)))
    res = np.array([np.inf])
    for restart in range(max_restarts + 1):
        krylov = _Krylov(pencil, start)
        for _ in range(max_blocks):
            krylov.step()
            if krylov.size < nev:
                continue
            _, Y, res = krylov.ritz(nev)
            if res.max() <= tol or krylov.exhausted:
                return _result(pencil, krylov.combine(Y), restart)
        if krylov.size < nev:
            raise ConvergenceError(f"the clamped component has only {krylov.size} "
                                   f"free directions, {nev} normal modes were asked for")
        X = krylov.combine(Y)  # explicit restart: the Ritz vectors and the newest directions
        start = np.hstack([X, krylov.next[:, :b - nev]]) if b > nev else X
    raise ConvergenceError(f"block Lanczos: {nev} normal modes not converged after "
                           f"{max_restarts} restarts (largest relative residual "
                           f"{res.max():.2e} > {tol:.1e})")


def _result(pencil: Pencil, X: np.ndarray, restarts: int) -> LanczosResult:
    """Purify the Ritz vectors (x ← T x, one more block solve), then Rayleigh–Ritz on them.

    T damps the round-off components along the stiff modes that would otherwise
    dominate ‖K x − λ M x‖ (SLEPc's purification, for the same reason).
    """
    X = pencil.solve(pencil.M_times(X))
    MX = pencil.M_times(X)
    KX = pencil.K_times(X)
    lam, Y = scipy.linalg.eigh(symmetric(pencil.gram(X, KX)), symmetric(pencil.gram(X, MX)))
    X = X @ Y
    return LanczosResult(eigenvalues=lam, vectors=X, errors=true_errors(pencil, lam, X),
                         block_solves=pencil.block_solves, columns_solved=pencil.columns,
                         restarts=restarts)
