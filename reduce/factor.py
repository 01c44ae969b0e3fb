"""The clamped factorisation as the mode stages use it: exact, or approximate and corrected.

A full-rank MUMPS factor of K (the clamped stiffness) solves K X = B in one pass over
the factor, to a normwise backward error of about 1e-16 (5e-17 to 7e-17 measured at
84k DOFs).  A block low-rank (BLR) factor, ICNTL(35) = 1 with dropping parameter
CNTL(7), is cheaper to compute and to store but is only an approximate inverse P:
one pass leaves a forward error of 5e-7 at CNTL(7) = 1e-8 and 1e-1 at 1e-4 (84k
DOFs), which the warping Schur products and the eigenpair checks magnify (issue 15).

:class:`Factor` hides the difference.  With an approximate factor every solve is
preconditioned CG on the **exact** K with P as the preconditioner, the columns of a
block in lockstep, so each CG step is one block pass over the factor and one
product with K.  It stops when every column's normwise backward error
ω = ‖b − K x‖ / (‖K‖∞ ‖x‖ + ‖b‖) is below :data:`BACKWARD_ERROR`, the level of a
full-rank solve, so the stages see solves as accurate as the exact path's and their
results do not change; how many steps that takes follows from the factor's accuracy
(measured at 84k DOFs: 2 passes per solve at CNTL(7) = 1e-8, 8 at 1e-4).  A column
whose ω is not halved in two consecutive steps has stagnated and stops; if its ω is
above :data:`ACCEPTED_BACKWARD_ERROR` the solve raises, naming the setting to change.
"""

from __future__ import annotations

from collections.abc import Callable

from mpi4py import MPI
from petsc4py import PETSc

import numpy as np

from reduce import linalg, solvers
from superelement.errors import ConvergenceError

#: Backward error at which a CG-corrected solve stops: a full-rank solve reaches
#: 5e-17 to 7e-17 here.
BACKWARD_ERROR = 1e-15
#: A column that stagnates is accepted up to this backward error.
ACCEPTED_BACKWARD_ERROR = 1e-13
#: CG steps allowed per solve (a usable factor needs far fewer).
MAX_STEPS = 50


class Factor:
    """A MUMPS factorisation of K and solves with K as accurate as a full-rank factor's.

    Attributes:
        ksp: the KSP holding the factor (``preonly``, Cholesky, MUMPS).
        approximate: whether the factor is approximate (BLR): solves are corrected by CG.
        passes: block passes over the factor so far (one per MatMatSolve).
        columns: right-hand-side columns over all passes.
        cg_steps: CG steps of the corrected solves (0 for an exact factor).
        solves: calls of :meth:`solve`.
        worst_backward_error: the largest final ω of a corrected solve.
    """

    def __init__(self, ksp: PETSc.KSP, *, approximate: bool = False,
                 product: Callable[[np.ndarray], np.ndarray] | None = None):
        self.ksp, self.approximate = ksp, approximate
        self.A = ksp.getOperators()[0]
        self._product = product
        self.comm = self.A.getComm().tompi4py()
        self.norm = self.A.norm(PETSc.NormType.INFINITY) if approximate else 0.0
        self.passes = self.columns = self.cg_steps = self.solves = 0
        self.worst_backward_error = 0.0

    def release_matrix(self, layout: PETSc.Mat) -> None:
        """Let go of the factorised matrix, so that its owner can free it.

        The factor needs only MUMPS's own copy to solve; the KSP keeps its
        preconditioner (``PCSetReusePreconditioner``, so nothing is factorised again)
        and takes ``layout``, a matrix with the same rows, as its operator.  Products
        with K then go through ``product``, which the constructor must have been given.
        """
        if self._product is None:
            raise ValueError("release_matrix needs the product with K (Factor(product=...))")
        self.ksp.getPC().setReusePreconditioner(True)
        self.ksp.setOperators(layout)
        self.A = layout

    def product(self, X: np.ndarray) -> np.ndarray:
        """K X with the factorised K (the constructor's ``product``, else the KSP's matrix)."""
        return linalg.apply(self.A, X) if self._product is None else self._product(X)

    def apply(self, B: np.ndarray, *, sparse: bool = False) -> np.ndarray:
        """One pass over the factor: P B (= K⁻¹ B for an exact factor).

        ``sparse``: B goes to MUMPS as a sparse right-hand side
        (:func:`reduce.solvers.solve_block`, for interface lifts).
        """
        self.passes += 1
        self.columns += B.shape[1]
        if sparse:
            return solvers.solve_block(self.ksp, self.A, B)
        D = linalg.dense(self.A, B)
        Y = solvers.block_solve(self.ksp, D)
        D.destroy()  # before the copy: one block fewer at the peak
        out = linalg.to_block(Y)
        Y.destroy()
        return out

    def solve(self, B: np.ndarray, *, sparse: bool = False) -> np.ndarray:
        """K⁻¹ B for a block B (n_owned, k), to the accuracy of a full-rank solve.

        Raises:
            ConvergenceError: an approximate factor too inexact for the CG to reach
                :data:`ACCEPTED_BACKWARD_ERROR`.
        """
        self.solves += 1
        if not self.approximate or B.shape[1] == 0:
            return self.apply(B, sparse=sparse)
        return self._corrected(B, sparse)

    def _colsum(self, X: np.ndarray) -> np.ndarray:
        return self.comm.allreduce(np.sum(X, axis=0), op=MPI.SUM)

    def _omega(self, R: np.ndarray, X: np.ndarray, b_norm: np.ndarray) -> np.ndarray:
        r = np.sqrt(self._colsum(R * R))
        x = np.sqrt(self._colsum(X * X))
        return r / np.maximum(self.norm * x + b_norm, 1e-300)

    def _corrected(self, B: np.ndarray, sparse: bool) -> np.ndarray:
        """Lockstep PCG on K X = B, P the factor; columns stop on their own."""
        k = B.shape[1]
        b_norm = np.sqrt(self._colsum(B * B))
        X, R = np.zeros_like(B), B.copy()
        Z = self.apply(B, sparse=sparse)
        D, rz = Z.copy(), self._colsum(R * Z)
        omega, stalls = np.full(k, np.inf), np.zeros(k, int)
        active = np.flatnonzero(b_norm > 0)
        omega[b_norm == 0] = 0.0
        for _ in range(MAX_STEPS):
            if not active.size:
                break
            self.cg_steps += 1
            W = self.product(D[:, active])
            alpha = rz[active] / self._colsum(D[:, active] * W)
            X[:, active] += alpha * D[:, active]
            R[:, active] -= alpha * W
            new = self._omega(R[:, active], X[:, active], b_norm[active])
            stalls[active] = np.where(new > 0.5 * omega[active], stalls[active] + 1, 0)
            omega[active] = new
            active = active[(new > BACKWARD_ERROR) & (stalls[active] < 2)]
            if active.size:
                Z = self.apply(R[:, active])
                rz_new = self._colsum(R[:, active] * Z)
                D[:, active] = Z + (rz_new / rz[active]) * D[:, active]
                rz[active] = rz_new
        return self._verified(B, X, b_norm)

    def _verified(self, B: np.ndarray, X: np.ndarray, b_norm: np.ndarray) -> np.ndarray:
        """Check the true backward error of the result (one product with K)."""
        omega = self._omega(B - self.product(X), X, b_norm)
        worst = float(omega.max(initial=0.0))
        self.worst_backward_error = max(self.worst_backward_error, worst)
        if worst > ACCEPTED_BACKWARD_ERROR:
            raise ConvergenceError(
                f"clamped solve with the block low-rank factor: backward error {worst:.1e} "
                f"> {ACCEPTED_BACKWARD_ERROR:.0e} after CG on the exact stiffness; the "
                "factor is too inexact (lower solver.blr_tolerance or set solver.blr = false)")
        return X

    def stats(self) -> dict:
        """Counters for the record (passes, columns, CG steps, worst backward error)."""
        return {"passes": self.passes, "columns": self.columns, "solves": self.solves,
                "cg_steps": self.cg_steps, "worst_backward_error": self.worst_backward_error}

    def destroy(self) -> None:
        """Free the KSP and its factor."""
        self.ksp.destroy()


def as_factor(ksp: Factor | PETSc.KSP) -> Factor:
    """``ksp`` itself if it is a :class:`Factor`, else an exact Factor around the KSP."""
    return ksp if isinstance(ksp, Factor) else Factor(ksp)
