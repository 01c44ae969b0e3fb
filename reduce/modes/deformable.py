"""Deformable-interface modes from a prescribed interface field (Sect. 4.2).

The steps of Sect. 4.2 that act on one section: take interface displacements
ū_interface (e.g. from an FE model of the assembled sections), remove their rigid
motion (Eq. 39) so the mode is independent of the constraint modes, and prescribe
them on one interface of a section with the other interface clamped.  The trace of
the resulting mode is the prescribed field, so two sections that share the field
share the coordinate (Sect. 4.1).
"""

from __future__ import annotations

from mpi4py import MPI
from petsc4py import PETSc

import numpy as np
import scipy.spatial

from reduce.errors import InterfaceError
from reduce.modes.constraint import solve_dirichlet
from reduce.operators import rigid_body_modes
from reduce.problem import Problem


def remove_rigid_motion(points: np.ndarray, displacements: np.ndarray) -> np.ndarray:
    """ū^d = ū − U_r U_rᵀ ū (Eq. 39), U_r the orthonormalised rigid motions of the points.

    Args:
        points: (k, 3) interface node positions (any origin).
        displacements: (k, 3) displacements at those nodes.
    """
    U = rigid_body_modes(np.asarray(points) - np.mean(points, axis=0)).reshape(-1, 6)
    Q, _ = np.linalg.qr(U)
    u = np.asarray(displacements, float).ravel()
    return (u - Q @ (Q.T @ u)).reshape(-1, 3)


def prescribed_interface_mode(problem: Problem, ksp: PETSc.KSP, side: str, points: np.ndarray,
                              displacements: np.ndarray, *, tol: float = 1e-8) -> np.ndarray:
    """The static response to the given displacements on interface ``side`` (other clamped).

    Args:
        problem: the FE model (local frame).
        ksp: the clamped factorisation.
        side: "p" or "q".
        points: (k, 3) node positions relative to the boundary node of ``side``, local
            frame (as in an InterfaceTrace); every interface node must be among them.
        displacements: (k, 3) local-frame displacements at those points.
        tol: matching tolerance relative to the interface diameter.

    Returns:
        The mode as a block column (n_owned,).
    """
    d = problem.dofs[side]
    rel = d.points - problem.interfaces[side].node
    scale = problem.interfaces[side].diameter
    dist, idx = scipy.spatial.cKDTree(np.asarray(points) / scale).query(rel / scale)
    worst = problem.comm.allreduce(float(dist.max()) if len(dist) else 0.0, op=MPI.MAX)
    if worst > tol:
        raise InterfaceError(f"interface {side}: the prescribed field does not cover every "
                             f"interface node (nearest point {worst:.1e} diameters away)")
    values = np.zeros((problem.n_owned, 1))
    values[d.dofs, 0] = np.asarray(displacements, float)[idx].ravel()
    return solve_dirichlet(problem, ksp, values)[:, 0]

