"""Block Davidson for the normal modes when the factor is approximate (Sect. 2.1.4).

Block Lanczos (:mod:`reduce.modes.lanczos`) needs T = K⁻¹ M applied exactly: its
Lanczos relation, and so its Ritz values, are those of whatever operator the factor
applies.  With a block low-rank factor P ≈ K⁻¹ that would give the eigenpairs of
P M, off by the factor's error (issue 15: 1.4e-3 in the eigenpair check at 403k
DOFs), and correcting every solve by CG doubles the passes over the factor.

The Davidson method uses P only to *expand* the search space and does everything
else with the exact K and M, so P changes the speed, not the answer:

* the search space Q is M-orthonormal; Rayleigh–Ritz on the exact pencil,
  H = Qᵀ K Q, gives Ritz pairs (θ, x) with exact residuals r = K x − θ M x;
* the next block is P R, the preconditioned residuals of the b = n lowest Ritz pairs
  that have not converged yet, one pass over the factor.  With P = K⁻¹,
  P r = x − θ T x, so the space grows by T X: a block Krylov space, so an exact
  factor would give block Lanczos' convergence;
* convergence: ‖P r‖_M ≤ tol for x M-normalised, the shift-and-invert criterion of
  the Lanczos and SLEPc solvers (K⁻¹ r = −θ (T x − x/θ)), evaluated with P instead
  of K⁻¹, which changes the test by the factor's relative error, not the pair;
* a pair that has met it is *locked*: its residual leaves the block (fewer columns in
  the later passes) as long as its exact residual ‖K x − θ M x‖ has not grown since
  it converged (otherwise it is tested again; Rayleigh–Ritz in the growing space
  normally shrinks it);
* the space restarts from the b Ritz vectors when it reaches ``max_size``.

Block size (measured, CNTL(7) = 1e-8, 6 modes): b = n and locking take 9 passes and
47 columns at 44k and 170k DOFs of the bench's bar, where b = n + 2 (the Lanczos block)
took 9 passes and 72 columns; on a 16k-DOF cube, 16 passes and 78 columns against 14
and 112.  A column costs about as much as a pass at 1M DOFs (docs/reduce.md), so the
smaller block is the default.

Each step costs one pass over the factor, two products with K (of the new block and
of the Ritz block) and one with M.
"""

from __future__ import annotations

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


class _Space:
    """M-orthonormal Q (blocks), M Q and H = Qᵀ K Q."""

    def __init__(self, pencil: Pencil, W: np.ndarray):
        self.pencil = pencil
        self.Q, self.MQ, self.H = [], [], np.zeros((0, 0))
        self.add(W, pencil.M_times(W))

    @property
    def size(self) -> int:
        return sum(q.shape[1] for q in self.Q)

    def add(self, W: np.ndarray, MW: np.ndarray) -> int:
        """M-orthogonalise W against Q (twice), orthonormalise, append; new columns."""
        pencil = self.pencil
        length2 = float(np.trace(pencil.gram(W, MW)))
        for _ in range(2 if self.Q else 0):
            D = np.vstack([pencil.gram(q, MW) for q in self.Q])
            W, MW = W - combine(D, self.Q), MW - combine(D, self.MQ)
        W, MW, _ = orthonormalize(pencil, W, MW, length2)
        if not W.shape[1]:
            return 0
        KW = pencil.K_times(W)
        cross = np.vstack([pencil.gram(q, KW) for q in self.Q]) if self.Q else \
            np.zeros((0, W.shape[1]))
        m = self.size
        H = np.zeros((m + W.shape[1],) * 2)
        H[:m, :m], H[:m, m:], H[m:, :m] = self.H, cross, cross.T
        H[m:, m:] = symmetric(pencil.gram(W, KW))
        self.Q.append(W)
        self.MQ.append(MW)
        self.H = H
        return W.shape[1]

    def ritz(self, b: int):
        """The b lowest Ritz values θ and vectors X, M X of the exact pencil."""
        theta, Y = scipy.linalg.eigh(symmetric(self.H))
        Y = Y[:, :b]
        return theta[:b], combine(Y, self.Q), combine(Y, self.MQ)


def block_davidson(problem: Problem, factor: Factor, nev: int, *, tol: float = 1e-10,
                   block: int | None = None, max_size: int | None = None,
                   max_steps: int = 300, lock: bool = True) -> LanczosResult:
    """The ``nev`` smallest eigenpairs of K_ii φ = λ M_ii φ with an approximate factor.

    ``block``: Ritz pairs whose residuals expand the space (default ``nev``); ``lock``:
    a pair whose preconditioned residual has met ``tol`` stops expanding it (its column
    leaves the pass) while its exact residual ‖K x − θ M x‖ does not grow past the one
    it had then.  The caller checks the returned errors and the sign of λ
    (:func:`reduce.solvers.check_eigenpairs`).

    Raises:
        ConvergenceError: not converged in ``max_steps`` steps (passes over the factor).
    """
    if nev < 1:
        raise ValueError(f"nev must be positive, got {nev}")
    b = max(block or nev, nev)
    max_size = max_size or 13 * b
    pencil = Pencil(problem, factor)
    space = _Space(pencil, _pass(pencil, pencil.M_times(start_block(problem, b))))
    if space.size < nev:
        raise ConvergenceError(f"the clamped component has only {space.size} free "
                               f"directions, {nev} normal modes were asked for")
    est, locked = np.full(b, np.inf), np.full(b, np.inf)  # locked: ‖r‖ when it converged
    for _ in range(max_steps):
        theta, X, MX = space.ritz(b)
        R = pencil.K_times(X) - MX * theta
        r = np.sqrt(np.maximum(np.diag(pencil.gram(R, R)), 0.0))
        held = np.isfinite(locked) & (r <= locked) & lock
        active = np.flatnonzero(~held)
        locked[active] = np.inf
        Z = _pass(pencil, R[:, active])
        MZ = pencil.M_times(Z)
        est[active] = np.sqrt(np.maximum(np.diag(pencil.gram(Z, MZ)), 0.0))
        met = active[est[active] <= tol]
        locked[met] = r[met]
        if est[:nev].max() <= tol:
            return LanczosResult(eigenvalues=theta[:nev], vectors=X[:, :nev],
                                 errors=true_errors(pencil, theta[:nev], X[:, :nev]),
                                 block_solves=pencil.block_solves,
                                 columns_solved=pencil.columns, restarts=0)
        keep = est[active] > tol
        Z, MZ = Z[:, keep], MZ[:, keep]
        if space.size + Z.shape[1] > max_size:
            space = _Space(pencil, X)
        if not space.add(Z, MZ):
            break
    raise ConvergenceError(f"block Davidson: {nev} normal modes not converged after "
                           f"{max_steps} steps (largest preconditioned residual "
                           f"{est[:nev].max():.2e} > {tol:.1e})")


def _pass(pencil: Pencil, B: np.ndarray) -> np.ndarray:
    """P B: one pass over the (approximate) factor, uncorrected."""
    pencil.block_solves += 1
    pencil.columns += B.shape[1]
    return pencil.factor.apply(B)
