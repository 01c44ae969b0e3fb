"""What the normal-mode solvers share: the clamped pencil (K, M) and its block algebra.

Block Lanczos (:mod:`reduce.modes.lanczos`, exact factor) and block Davidson
(:mod:`reduce.modes.davidson`, approximate factor) both work on blocks of owned rows
with M inner products summed over ranks: :class:`Pencil` holds K, M and the factor,
:func:`start_block` the partition-independent start, :func:`orthonormalize` the
rank-revealing M-orthonormalisation, :func:`true_errors` the check on the original pencil,
:func:`combine` a combination of a list of blocks.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpi4py import MPI
from petsc4py import PETSc

import numpy as np

from reduce import linalg
from reduce.factor import Factor, as_factor
from reduce.problem import Problem

#: Directions whose M-norm falls below this fraction of their norm before the
#: reorthogonalisation are taken to be in the span already.
SPAN_TOLERANCE = 1e-8


@dataclass(frozen=True)
class LanczosResult:
    """The ``nev`` lowest eigenpairs (M-orthonormal vectors) and what they cost."""

    eigenvalues: np.ndarray
    vectors: np.ndarray
    errors: np.ndarray
    block_solves: int
    columns_solved: int
    restarts: int


class Pencil:
    """K, M of the clamped component, T = K⁻¹ M through the factor, M inner products.

    ``M`` is the unconstrained mass; :meth:`K_times` and :meth:`M_times` apply the clamped
    stiffness and mass (neither is stored).
    """

    def __init__(self, problem: Problem, ksp: Factor | PETSc.KSP):
        self.problem, self.factor = problem, as_factor(ksp)
        self.M = problem.M
        self.free = problem.free_mask[:, None]
        self.block_solves = self.columns = 0

    def solve(self, MX: np.ndarray) -> np.ndarray:
        """K⁻¹ (M X) for a block M X (one block solve, corrected if the factor is approximate)."""
        out = self.factor.solve(MX)
        self.block_solves += 1
        self.columns += MX.shape[1]
        return out

    def K_times(self, X: np.ndarray) -> np.ndarray:
        """K_clamped X, as K with the clamped entries masked (the same numbers bit for bit)."""
        return self.problem.clamped_stiffness_times(X)

    def M_times(self, X: np.ndarray) -> np.ndarray:
        """M_clamped X, as M with the clamped entries masked (the same numbers bit for bit)."""
        out = linalg.apply(self.M, self.free * X)
        out *= self.free  # in place: one block fewer than free * (M (free X))
        return out

    def gram(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Xᵀ Y summed over ranks."""
        return linalg.gram(self.problem.comm, X, Y)


def start_block(problem: Problem, b: int, seed: int = 20261217) -> np.ndarray:
    """The b smooth fields of the DOF coordinates, independent of the partition (n_owned, b)."""
    n_nodes = problem.V.dofmap.index_map.size_local
    x = problem.V.tabulate_dof_coordinates()[:n_nodes]
    lo, hi = np.empty(3), np.empty(3)
    problem.comm.Allreduce(x.min(axis=0) if n_nodes else np.full(3, np.inf), lo, op=MPI.MIN)
    problem.comm.Allreduce(x.max(axis=0) if n_nodes else np.full(3, -np.inf), hi, op=MPI.MAX)
    xs = (x - lo) / np.maximum(hi - lo, 1e-300)
    rng = np.random.default_rng(seed)
    a = rng.uniform(0.3, 2.0, size=(b, 3, 3))  # column, component, direction
    c = rng.uniform(0.0, 1.0, size=(b, 3))
    X = np.cos(2 * np.pi * (np.einsum("nd,jcd->ncj", xs, a) + c.T[None, :, :]))
    return X.reshape(3 * n_nodes, b)


def orthonormalize(pencil: Pencil, W: np.ndarray, MW: np.ndarray,
                   length2: float | None = None):
    """(Ŵ, MŴ, B): Ŵ M-orthonormal with W = Ŵ B; directions below round-off dropped.

    An eigen-decomposition of the Gram matrix G = Wᵀ M W drops directions below
    round-off or below ``SPAN_TOLERANCE`` of the block's length (``length2``: its
    squared M-length before a projection, default trace G), then a Cholesky pass
    restores orthonormality to working accuracy; M Ŵ is updated, not recomputed, and
    B = Ŵᵀ M W.
    """
    G = symmetric(pencil.gram(W, MW))
    s, U = np.linalg.eigh(G)
    length2 = float(np.trace(G)) if length2 is None else length2
    keep = (s > 1e-12 * s.max(initial=0.0)) & (s > SPAN_TOLERANCE ** 2 * length2)
    F = U[:, keep] / np.sqrt(s[keep])
    if F.shape[1]:
        L = np.linalg.cholesky(symmetric(F.T @ G @ F))
        F = np.linalg.solve(L, F.T).T
    return W @ F, MW @ F, F.T @ G


def symmetric(G: np.ndarray) -> np.ndarray:
    """(G + Gᵀ) / 2."""
    return 0.5 * (G + G.T)


def true_errors(pencil: Pencil, lam: np.ndarray, X: np.ndarray) -> np.ndarray:
    """‖K x − λ M x‖ / ‖K x‖ of each pair (the check on the original pencil)."""
    KX, MX = pencil.K_times(X), pencil.M_times(X)
    R = KX - MX * lam
    return np.sqrt(np.diag(pencil.gram(R, R)) / np.diag(pencil.gram(KX, KX)))


def combine(Y: np.ndarray, blocks: list[np.ndarray]) -> np.ndarray:
    """Σ_i blocks[i] Y_i for the row blocks Y_i of Y (a basis kept as a list of blocks)."""
    out, start = np.zeros((blocks[0].shape[0], Y.shape[1])), 0
    for q in blocks:
        out += q @ Y[start: start + q.shape[1]]
        start += q.shape[1]
    return out
