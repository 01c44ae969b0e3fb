"""The full FE model with rigid and clamped interfaces (the reference for Craig–Bampton).

u = T w keeps every DOF off the interfaces, replaces the DOFs of each rigid
interface by the 6 motions (u_b, φ_b) of its boundary node (u_i = u_b + φ_b ×
(r_i − r_b)) and drops those of each clamped interface.  The six master unknowns
of a rigid side live in the slots of six of its own DOFs; the other slots are left
empty and get K = 1, M = 0 (infinite spurious eigenvalues).  K_T = TᵀKT and
M_T = TᵀMT are formed by MatPtAP and solved by shift-and-invert.  This costs one
extra factorisation; it is a verification capability, not part of a reduction.
"""

from __future__ import annotations

from petsc4py import PETSc

import numpy as np

from reduce import solvers
from reduce.modes.constraint import rigid_interface_values
from reduce.problem import Problem


def rigid_interface_frequencies(problem: Problem, rigid: tuple[str, ...], n: int, *,
                                tol: float = 1e-10) -> np.ndarray:
    """The ``n`` lowest natural frequencies [Hz] of the full FE model.

    Args:
        problem: the FE model.
        rigid: sides whose interface is rigid and free to move; the others are clamped.
        n: number of frequencies.
        tol: eigen-solver tolerance.
    """
    T, empty = _transformation(problem, rigid)
    K_T, M_T = problem.K.ptap(T), problem.M.ptap(T)
    D = _diagonal(problem.K, empty)
    K_T.axpy(1.0, D, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
    ksp = solvers.make_cholesky_ksp(K_T, prefix="reduce_full_")
    eps = solvers.make_eps(K_T, M_T, ksp, n, tol=tol, prefix="reduce_full_modes_")
    try:
        lam, _ = solvers.solve_eps(eps, n, tol)
    finally:
        eps.destroy()
        for A in (ksp, T, K_T, M_T, D):
            A.destroy()
    return np.sqrt(lam) / (2 * np.pi)


def _transformation(problem: Problem, rigid: tuple[str, ...]):
    """T (AIJ) and the owned global rows left empty."""
    K = problem.K
    start = K.getOwnershipRange()[0]
    T = PETSc.Mat().createAIJ(K.getSizes(), comm=K.getComm())
    T.setPreallocationNNZ((7, 7))
    T.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
    interface = problem.clamped_dofs
    free = np.setdiff1d(np.arange(problem.n_owned), interface)
    for i in free:
        T.setValue(start + i, start + i, 1.0)
    masters_all = []
    for side in rigid:
        dofs = problem.dofs[side].dofs
        glob = np.sort(np.concatenate(problem.comm.allgather(start + dofs)))
        masters = glob[:6]
        G = rigid_interface_values(problem, side)
        for i in dofs:
            for j in np.flatnonzero(G[i]):
                T.setValue(start + i, masters[j], G[i, j])
        masters_all.append(masters)
    T.assemble()
    owned = start + interface
    masters_all = np.concatenate(masters_all) if masters_all else np.zeros(0, dtype=int)
    return T, owned[~np.isin(owned, masters_all)]


def _diagonal(K: PETSc.Mat, rows: np.ndarray) -> PETSc.Mat:
    """AIJ matrix with 1 on the given owned global rows."""
    D = PETSc.Mat().createAIJ(K.getSizes(), comm=K.getComm())
    D.setPreallocationNNZ((1, 0))
    for i in rows:
        D.setValue(int(i), int(i), 1.0)
    D.assemble()
    return D
