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
  by deflated Jacobi-preconditioned CG; every product with S_N is one solve with
  the clamped factorisation (K_ff⁻¹ is exactly what it applies; the single-vector
  form of ``solve_dirichlet``), so no second factorisation is needed.  The
  deflation space Z holds the polynomial normal fields s^a t^b (a + b ≤ degree,
  in-plane coordinates s, t): S_N Z costs one block solve, the coarse (Galerkin)
  solution comes first, and CG only iterates on what is left, without the smooth
  end of the spectrum that slows it down (Tang et al. 2009, DPCG);
* W_d^s = (rigid torsion) − (free-normal torsion) = −E a, with E a the harmonic
  extension of the normal field N a (other interface and tangential DOFs clamped).

The interface must be planar (one n̄ for all its nodes).
"""

from __future__ import annotations

from dataclasses import dataclass

from petsc4py import PETSc

import numpy as np
import scipy.linalg

from dynamics.superelement_file import InterfaceTrace, trace_fingerprint
from reduce import linalg
from reduce.errors import ConvergenceError
from reduce.modes.constraint import solve_dirichlet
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

    def schur_block(self, ksp: PETSc.KSP, Z: np.ndarray) -> np.ndarray:
        """S_N Z for a replicated block Z (k, m): one block solve."""
        mine = Z[self.offset: self.offset + self.count]
        block = np.zeros((self.problem.n_owned, Z.shape[1]))
        block[self.dofs] = (mine[:, None, :] * self.n[None, :, None]).reshape(-1, Z.shape[1])
        X = solve_dirichlet(self.problem, ksp, block)
        KX = linalg.apply(self.problem.K, X)[self.dofs].reshape(-1, 3, Z.shape[1])
        self.solves += Z.shape[1]
        return self.gather(np.einsum("ijk,j->ik", KX, self.n))

    def coarse_space(self, degree: int) -> np.ndarray:
        """Orthonormal polynomial fields s^a t^b, a + b ≤ degree, on the interface (k, m)."""
        points = self.gather(self.problem.dofs[self.side].points)
        t1 = np.cross(self.n, np.eye(3)[int(np.argmin(np.abs(self.n)))])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(self.n, t1)
        rel = points - points.mean(axis=0)
        s, t = rel @ t1, rel @ t2
        size = max(np.abs(s).max(), np.abs(t).max(), 1e-300)
        s, t = s / size, t / size
        cols = [s ** a * t ** (d - a) for d in range(degree + 1) for a in range(d + 1)]
        Q, R, _ = scipy.linalg.qr(np.column_stack(cols), mode="economic", pivoting=True)
        rank = int(np.sum(np.abs(np.diag(R)) > 1e-10 * abs(R[0, 0])))
        return Q[:, :rank]

    def destroy(self) -> None:
        for v in (self._z, self._b, self._x, self._kw):
            v.destroy()

    def jacobi(self) -> np.ndarray:
        """diag(Nᵀ K_cc N) without the coupling of the components of one node."""
        d = self.problem.K.getDiagonal().getArray()
        return self.gather(d[self.dofs].reshape(-1, 3) @ (self.n ** 2))


def warping_mode(problem: Problem, ksp: PETSc.KSP, V: np.ndarray, side: str, *,
                 rtol: float = 1e-11, max_it: int = 5000,
                 coarse_degree: int = 4) -> WarpingResult:
    """W_d of one side (Eq. 4 with the outward normal), as a block column (n_owned,)."""
    field = _NormalField(problem, side)
    try:
        u_rigid = V[:, ROTATION_COLUMNS[side]] @ field.n
        b = -field.normal_part(linalg.apply(problem.K, u_rigid[:, None])[:, 0])
        Z = field.coarse_space(coarse_degree) if coarse_degree >= 0 else np.zeros((len(b), 0))
        SZ = field.schur_block(ksp, Z) if Z.shape[1] else Z
        a, it, res = _deflated_pcg(lambda x: field.schur(ksp, x), b, 1.0 / field.jacobi(),
                                   Z, SZ, rtol, max_it)
        if res > rtol:
            raise ConvergenceError(
                f"warping mode {side}: CG on the interface Schur complement stopped at "
                f"relative residual {res:.2e} after {it} iterations "
                f"(solver.warping_rtol = {rtol:g})")
        mode = -field.extend(ksp, a)
    finally:
        field.destroy()
    return WarpingResult(side=side, mode=mode, iterations=it, solves=field.solves,
                         residual=res)


def _deflated_pcg(apply, b, inv_diag, Z, SZ, rtol: float, max_it: int):
    """Deflated PCG for S x = b with deflation space Z (SZ = S Z given).

    P = I − SZ E⁻¹ Zᵀ, E = Zᵀ S Z; x = Z E⁻¹ Zᵀ b + Pᵀ x̂ with x̂ from PCG on
    P S x̂ = P b.  The iterated residual is the true one.  Returns (x, iterations,
    relative residual); with an empty Z this is plain Jacobi-PCG.
    """
    norm_b = float(np.linalg.norm(b))
    if norm_b == 0.0:
        return np.zeros_like(b), 0, 0.0
    if Z.shape[1]:
        E = scipy.linalg.cho_factor(0.5 * (Z.T @ SZ + SZ.T @ Z))

        def coarse(y):
            return scipy.linalg.cho_solve(E, y)
    else:
        def coarse(y):
            return y

    def project(y):
        return y - SZ @ coarse(Z.T @ y)

    x_hat = np.zeros_like(b)
    r = project(b)
    res = float(np.linalg.norm(r)) / norm_b
    it = 0
    if res > rtol:
        x_hat, it, res = _pcg_loop(lambda p: project(apply(p)), r, inv_diag, norm_b,
                                   rtol, max_it)
    x = Z @ coarse(Z.T @ b) + x_hat - Z @ coarse(SZ.T @ x_hat)
    return x, it, res


def _pcg_loop(apply, r, inv_diag, norm_b: float, rtol: float, max_it: int):
    """Jacobi-PCG from x = 0 with initial residual r; returns (x, iterations, residual)."""
    x = np.zeros_like(r)
    z = inv_diag * r
    p = z.copy()
    rz = float(r @ z)
    res = float(np.linalg.norm(r)) / norm_b
    for it in range(1, max_it + 1):
        q = apply(p)
        alpha = rz / float(p @ q)
        x += alpha * p
        r = r - alpha * q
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

