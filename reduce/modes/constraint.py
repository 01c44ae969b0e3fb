"""The 12 constraint modes V (Sect. 2.1.2), columns in the order of Eq. (3).

Each interface is rigidly attached to its boundary node: on every DOF of its facets
u_i = u_b + φ_b × (r_i − r_b) (exact for Lagrange elements, whose DOFs are point
values).  Column j of V is the static response to a unit value of μ̄_j with all other
boundary coordinates zero.  All 12 right-hand sides are solved as one block with
the clamped factorisation (MatMatSolve).

:func:`solve_dirichlet` is the reusable step: "these displacements on the interface
DOFs (zero = clamped), K u = 0 elsewhere".  :class:`InterfaceRows` holds K's interface rows for
callers that lift interface fields many times (the warping CG).
"""

from __future__ import annotations

from petsc4py import PETSc

import numpy as np

from reduce import linalg
from reduce.factor import Factor, as_factor
from reduce.operators import rigid_body_modes
from reduce.problem import Problem


def rigid_interface_values(problem: Problem, side: str) -> np.ndarray:
    """Block (n_owned, 6): the rigid motions of interface ``side`` about its node.

    Columns: u_X, u_Y, u_Z, φ_X, φ_Y, φ_Z of the boundary node (local frame); rows
    outside the interface are zero.
    """
    d = problem.dofs[side]
    rel = d.points - problem.interfaces[side].node
    G = np.zeros((problem.n_owned, 6))
    G[d.dofs] = rigid_body_modes(rel).reshape(-1, 6)
    return G


class InterfaceRows:
    """K restricted to the interface rows c of both sides: K_c = K[c, :].

    The warping CG needs K only next to the interfaces: the Dirichlet lift K_(·c) g of
    a field g on c (= K_cᵀ g, K symmetric) and the interface rows (K X)_c of a
    response.  K_c has the few rows of c, so both products cost a small fraction of a
    full K X, and using K_cᵀ for the lift makes the Schur product symmetric to
    round-off.
    """

    def __init__(self, problem: Problem):
        K = problem.K
        start, end = K.getOwnershipRange()
        self.rows = np.sort(problem.clamped_dofs)
        comm = K.getComm()
        is_rows = PETSc.IS().createGeneral((start + self.rows).astype(PETSc.IntType), comm=comm)
        is_cols = PETSc.IS().createStride(end - start, start, 1, comm=comm)
        self.Kc = K.createSubMatrix(is_rows, is_cols)
        is_rows.destroy()
        is_cols.destroy()

    def product_rows(self, X: np.ndarray) -> np.ndarray:
        """(K X) on the interface rows, other rows zero (n_owned, k)."""
        out = np.zeros_like(X)
        D = linalg.dense(self.Kc, X, like_columns=True)
        KD = self.Kc.matMult(D)
        out[self.rows] = linalg.to_block(KD)
        D.destroy()
        KD.destroy()
        return out

    def lift(self, G: np.ndarray) -> np.ndarray:
        """K G for a block G that vanishes off the interface rows (n_owned, k).

        Only G's interface rows are read, so G may hold anything elsewhere.
        """
        D = linalg.dense(self.Kc, G[self.rows])
        KD = self.Kc.transposeMatMult(D)
        out = linalg.to_block(KD)
        D.destroy()
        KD.destroy()
        return out

    def destroy(self) -> None:
        """Free K_c."""
        self.Kc.destroy()


def solve_dirichlet(problem: Problem, ksp: Factor | PETSc.KSP, values: np.ndarray,
                    rows: InterfaceRows | None = None) -> np.ndarray:
    """Static responses to prescribed interface displacements (one block solve).

    Args:
        problem: the FE model.
        ksp: the factorisation of ``problem.clamped_stiffness()`` (a KSP: exact; a
            :class:`~reduce.factor.Factor`: exact or corrected by CG).
        values: block (n_owned, k) of prescribed displacements; only its rows on the
            interface DOFs of both sides are used (zeros there = clamped).
        rows: K's interface rows, for a lift K_cᵀ g instead of a full K g (callers
            that solve many times build it once).

    Returns:
        Block (n_owned, k): K u = 0 on the free DOFs, u = values on the interfaces.
    """
    fixed = problem.clamped_dofs
    if rows is None:
        G = np.zeros_like(values)
        G[fixed] = values[fixed]
        B = -linalg.apply(problem.K, G)
        del G
    else:  # the lift reads the interface rows only: no copy of the block
        B = -rows.lift(values)
    B[fixed] = values[fixed]
    return as_factor(ksp).solve(B, sparse=True)


def constraint_modes(problem: Problem, ksp: Factor | PETSc.KSP) -> np.ndarray:
    """V as a block (n_owned, 12), columns (u^p, φ^p, u^q, φ^q) of Eq. (3)."""
    G = np.hstack([rigid_interface_values(problem, "p"), rigid_interface_values(problem, "q")])
    return solve_dirichlet(problem, ksp, G)
