"""Warping modes W_d^p, W_d^q (Sect. 2.1.3, Eqs. 4, 5).

For side s with outward unit normal n̄ (so n̄ ≈ +ēX at q and ≈ −ēX at p; the
project's sign convention, needed to share coordinates, Sect. 4.1) and the other
interface clamped:

* rigid torsion: u_i = n̄ × (r_i − r_s) on the interface (Eq. 4).  This is the
  combination Σ_j n̄_j V_(φ_j^s) of the constraint modes, so it costs nothing;
* free-normal torsion: the same tangential values, the normal component a_i of
  every interface node free.  With the interface DOFs u_c = g + N a, the normal
  amplitudes solve the interface Schur complement system
  S_N a = −Nᵀ (K u_rigid)_c,   S_N = Nᵀ (K_cc − K_cf K_ff⁻¹ K_fc) N,
  by Jacobi-preconditioned CG; every product with S_N is one solve with the
  clamped factorisation (K_ff⁻¹ is exactly what it applies; the single-vector
  form of ``solve_dirichlet``), so no second factorisation is needed;
* W_d^s = (rigid torsion) − (free-normal torsion) = −E a, with E a the harmonic
  extension of the normal field N a (other interface and tangential DOFs clamped).

The interface must be planar (one n̄ for all its nodes).
"""

from __future__ import annotations

from dataclasses import dataclass

from petsc4py import PETSc

import numpy as np

from dynamics.superelement_file import InterfaceTrace, trace_fingerprint
from reduce import linalg
from reduce.errors import ConvergenceError
from reduce.problem import Problem

#: Columns of V holding the rotations φ^p and φ^q (Eq. 3).
ROTATION_COLUMNS = {"p": slice(3, 6), "q": slice(9, 12)}


@dataclass(frozen=True)
class WarpingResult:
    """One warping mode and what it cost."""

    side: str
    mode: np.ndarray
    iterations: int
    solves: int
    residual: float


class _NormalField:
    """Normal amplitudes a (one per owned interface node, replicated over ranks)."""

    def __init__(self, problem: Problem, side: str):
        self.problem, self.side = problem, side
        self.n = problem.interfaces[side].normal
        self.dofs = problem.dofs[side].dofs
        counts = problem.comm.allgather(len(problem.dofs[side].owned))
        self.offset = int(sum(counts[: problem.comm.rank]))
        self.count = counts[problem.comm.rank]
        self.size = int(sum(counts))
        self.solves = 0
        self.fixed = problem.clamped_dofs
        self._z, self._b = problem.K.createVecs()
        self._x, self._kw = problem.K.createVecs()

    def gather(self, local: np.ndarray) -> np.ndarray:
        return np.concatenate(self.problem.comm.allgather(local))

    def normal_part(self, u: np.ndarray) -> np.ndarray:
        """Nᵀ u on the interface, gathered (length = number of interface nodes)."""
        return self.gather(u[self.dofs].reshape(-1, 3) @ self.n)

    def extend(self, ksp: PETSc.KSP, a: np.ndarray) -> np.ndarray:
        """E a: the harmonic extension of the normal field N a (owned values).

        The single-vector form of :func:`solve_dirichlet`: b = −K z on the free rows,
        b = z on the interface rows, x = K_clamped⁻¹ b.
        """
        z = self._z.getArray()
        z[:] = 0.0
        mine = a[self.offset: self.offset + self.count]
        z[self.dofs] = np.outer(mine, self.n).ravel()
        self.problem.K.mult(self._z, self._b)
        b = self._b.getArray()
        b *= -1.0
        b[self.fixed] = z[self.fixed]
        ksp.solve(self._b, self._x)
        self.solves += 1
        return self._x.getArray().copy()

    def schur(self, ksp: PETSc.KSP, a: np.ndarray) -> np.ndarray:
        """S_N a = Nᵀ (K E a)_c."""
        self.extend(ksp, a)
        self.problem.K.mult(self._x, self._kw)
        return self.normal_part(self._kw.getArray())

    def destroy(self) -> None:
        for v in (self._z, self._b, self._x, self._kw):
            v.destroy()

    def jacobi(self) -> np.ndarray:
        """diag(Nᵀ K_cc N) without the coupling of the components of one node."""
        d = self.problem.K.getDiagonal().getArray()
        return self.gather(d[self.dofs].reshape(-1, 3) @ (self.n ** 2))


def warping_mode(problem: Problem, ksp: PETSc.KSP, V: np.ndarray, side: str, *,
                 rtol: float = 1e-11, max_it: int = 5000) -> WarpingResult:
    """W_d of one side (Eq. 4 with the outward normal), as a block column (n_owned,)."""
    field = _NormalField(problem, side)
    u_rigid = V[:, ROTATION_COLUMNS[side]] @ field.n
    b = -field.normal_part(linalg.apply(problem.K, u_rigid[:, None])[:, 0])
    a, it, res = _pcg(lambda x: field.schur(ksp, x), b, 1.0 / field.jacobi(), rtol, max_it)
    if res > rtol:
        raise ConvergenceError(f"warping mode {side}: CG on the interface Schur complement "
                               f"stopped at relative residual {res:.2e} after {it} iterations "
                               f"(solver.warping_rtol = {rtol:g})")
    mode = -field.extend(ksp, a)
    field.destroy()
    return WarpingResult(side=side, mode=mode, iterations=it, solves=field.solves,
                         residual=res)


def _pcg(apply, b: np.ndarray, inv_diag: np.ndarray, rtol: float, max_it: int):
    """Preconditioned CG on replicated vectors; returns (x, iterations, relative residual)."""
    x = np.zeros_like(b)
    norm_b = float(np.linalg.norm(b))
    if norm_b == 0.0:
        return x, 0, 0.0
    r = b.copy()
    z = inv_diag * r
    p = z.copy()
    rz = float(r @ z)
    for it in range(1, max_it + 1):
        q = apply(p)
        alpha = rz / float(p @ q)
        x += alpha * p
        r -= alpha * q
        res = float(np.linalg.norm(r)) / norm_b
        if res <= rtol:
            return x, it, res
        z = inv_diag * r
        rz, rz_old = float(r @ z), rz
        p = z + (rz / rz_old) * p
    return x, max_it, res


def interface_trace(problem: Problem, side: str, mode: np.ndarray,
                    identifier: str | None = None) -> InterfaceTrace:
    """Points (relative to the boundary node) and displacements of a mode on one interface.

    Both in the local frame, gathered on every rank and sorted by point, so the trace
    does not depend on the number of ranks.
    """
    d = problem.dofs[side]
    comm = problem.comm
    points = np.vstack(comm.allgather(d.points - problem.interfaces[side].node))
    disp = np.vstack(comm.allgather(mode[d.dofs].reshape(-1, 3)))
    order = np.lexsort(np.round(points, 12).T[::-1])
    points, disp = points[order], disp[order]
    ident = identifier or trace_fingerprint(points, disp)
    return InterfaceTrace(side=side, identifier=ident, points=points, displacements=disp)

