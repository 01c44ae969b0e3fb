"""Small helpers between NumPy blocks of owned rows and PETSc objects (collective).

A "block" is a NumPy array (n_owned, k): the rows of k global vectors that this rank
owns, in PETSc's local order.  Reduced quantities (Gram matrices) are summed over
ranks, so every rank holds the same numbers.
"""

from __future__ import annotations

from mpi4py import MPI
from petsc4py import PETSc

import numpy as np


def dense(A: PETSc.Mat, X: np.ndarray | None, *, like_columns: bool = False,
          columns: int = 0) -> PETSc.Mat:
    """A dense PETSc matrix holding the block X, row-distributed like the rows of ``A``.

    With ``like_columns`` it is distributed like the columns of ``A`` instead (the
    right operand of A·X for a rectangular ``A``).  X None: ``columns`` columns of zeros
    (PETSc allocates them zeroed; no block is copied).
    """
    n_local, n_global = A.getSizes()[1 if like_columns else 0]
    k = columns if X is None else X.shape[1]
    D = PETSc.Mat().createDense(((n_local, n_global), (PETSc.DECIDE, k)), comm=A.getComm())
    D.setUp()
    if X is not None:
        D.getDenseArray(readonly=False)[:] = X
    D.assemble()
    return D


def to_block(D: PETSc.Mat) -> np.ndarray:
    """Copy of the owned rows of a dense PETSc matrix."""
    return np.array(D.getDenseArray(), copy=True)


def apply(A: PETSc.Mat, X: np.ndarray) -> np.ndarray:
    """The block A X (one MatMatMult)."""
    D = dense(A, X)
    AD = A.matMult(D)
    D.destroy()  # before the copy: one block fewer at the peak
    out = to_block(AD)
    AD.destroy()
    return out


def gram(comm: MPI.Comm, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Xᵀ Y summed over ranks."""
    return comm.allreduce(X.T @ Y, op=MPI.SUM)
