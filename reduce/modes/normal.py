"""Fixed-interface normal modes W_f (Sect. 2.1.4).

GHEP K_ii φ = λ M_ii φ with both interfaces clamped, solved with shift-and-invert
about 0 through the clamped factorisation the caller owns: by block Lanczos
(:mod:`reduce.modes.lanczos`, the default) or by SLEPc Krylov–Schur.
The clamped rows carry diagonal 1 in K and 0 in M, so their spurious eigenvalues
are infinite.  Every pair's relative error is checked, the modes
are mass-normalised (φᵀ M φ = 1) and their sign fixed (largest component positive),
so they do not depend on the number of ranks.
"""

from __future__ import annotations

from dataclasses import dataclass

from mpi4py import MPI
from petsc4py import PETSc

import numpy as np

from reduce import linalg, solvers
from reduce.factor import Factor, as_factor
from reduce.modes.davidson import block_davidson
from reduce.modes.lanczos import block_lanczos
from reduce.problem import Problem
from reduce.spec import EIGEN_METHODS


@dataclass(frozen=True)
class NormalModes:
    """Eigenvalues λ = ω² [rad²/s²], frequencies [Hz] and the mass-normalised modes."""

    eigenvalues: np.ndarray
    frequencies_hz: np.ndarray
    modes: np.ndarray


def normal_modes(problem: Problem, ksp: Factor | PETSc.KSP, n: int, *, tol: float = 1e-10,
                 method: str = "block-lanczos") -> NormalModes:
    """The ``n`` lowest fixed-interface normal modes (block (n_owned, n)).

    ``method``: "block-lanczos" (:mod:`reduce.modes.lanczos`, n + 2 right-hand sides per
    pass over the factor) or "krylov-schur" (SLEPc, one per pass).
    """
    if method == "block-lanczos":
        lam, modes = _block_lanczos(problem, ksp, n, tol)
    elif method == "krylov-schur":
        lam, modes = _krylov_schur(problem, ksp, n, tol)
    else:
        raise ValueError(f"unknown eigen method {method!r}; choose from {EIGEN_METHODS}")
    modes = _normalise(problem, modes)
    return NormalModes(eigenvalues=lam, frequencies_hz=np.sqrt(lam) / (2 * np.pi), modes=modes)


def _block_lanczos(problem: Problem, ksp: Factor | PETSc.KSP, n: int, tol: float):
    factor = as_factor(ksp)
    run = block_davidson if factor.approximate else block_lanczos
    r = run(problem, factor, n, tol=tol)
    solvers.check_eigenpairs(r.eigenvalues, r.errors, tol)
    return r.eigenvalues, r.vectors


def _krylov_schur(problem: Problem, ksp: Factor | PETSc.KSP, n: int, tol: float):
    factor = as_factor(ksp)
    inner = _corrected_ksp(factor) if factor.approximate else factor.ksp
    stiffness, mass = problem.clamped_stiffness(), problem.clamped_mass()
    eps = solvers.make_eps(stiffness, mass, inner, n, tol=tol)
    try:
        lam, vecs = solvers.solve_eps(eps, n, tol)
        modes = np.column_stack([v.getArray().copy() for v in vecs])
    finally:
        # Destroying the EPS would reset the KSP and drop the factor (solver-notes.md),
        # so the ST lets go of our KSP first.
        eps.getST().setKSP(PETSc.KSP().create(problem.comm))
        eps.destroy()
        if inner is not factor.ksp:
            inner.destroy()
        stiffness.destroy()
        mass.destroy()
    return lam, modes


class _CorrectedSolve:
    """PETSc python PC: y = K⁻¹ x by :meth:`reduce.factor.Factor.solve` (CG-corrected)."""

    def __init__(self, factor: Factor):
        self.factor = factor

    def apply(self, pc, x: PETSc.Vec, y: PETSc.Vec) -> None:
        y.setArray(self.factor.solve(x.getArray(readonly=True)[:, None])[:, 0])


def _corrected_ksp(factor: Factor) -> PETSc.KSP:
    """A KSP whose solve is the corrected solve of an approximate factor (for SLEPc's ST)."""
    ksp = PETSc.KSP().create(factor.A.getComm())
    ksp.setOperators(factor.A)
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    pc.setType(PETSc.PC.Type.PYTHON)
    pc.setPythonContext(_CorrectedSolve(factor))
    return ksp


def _normalise(problem: Problem, modes: np.ndarray) -> np.ndarray:
    """Scale to φᵀ M φ = 1 and make the largest-magnitude component positive."""
    mass = np.diag(linalg.gram(problem.comm, modes, linalg.apply(problem.M, modes)))
    modes = modes / np.sqrt(mass)
    return modes * sign_of_largest(problem.comm, modes, _dof_keys(problem))


def _dof_keys(problem: Problem) -> np.ndarray:
    """(n_owned, 4): local-frame coordinates of each owned DOF's node and its component."""
    n_nodes = problem.V.dofmap.index_map.size_local
    x = problem.V.tabulate_dof_coordinates()[:n_nodes]
    return np.column_stack([np.repeat(x, 3, axis=0), np.tile(np.arange(3.0), n_nodes)])


#: Entries within this fraction of a column's largest magnitude count as tied.
SIGN_TIE = 1e-6


def sign_of_largest(comm: MPI.Comm, modes: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Per column, the sign of its largest-magnitude entry over all ranks.

    Entries within :data:`SIGN_TIE` of the largest magnitude are tied (a mode of a
    mirror-symmetric mesh has pairs of equal magnitude and opposite sign, which
    round-off would decide); the tie goes to the entry with the smallest ``keys`` row
    (node coordinates x, y, z, then the component), which does not depend on the
    partition.
    """
    k = modes.shape[1]
    biggest = np.abs(modes).max(axis=0, initial=0.0)
    biggest = np.max(comm.allgather(biggest), axis=0)
    out = np.ones(k)
    for j in range(k):
        tied = np.flatnonzero(np.abs(modes[:, j]) >= (1.0 - SIGN_TIE) * biggest[j])
        local = [(tuple(np.round(keys[i], 12)), float(modes[i, j])) for i in tied]
        first = min((c for part in comm.allgather(local) for c in part), default=((), 1.0))
        out[j] = -1.0 if first[1] < 0 else 1.0
    return out
