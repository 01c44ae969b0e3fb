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
  by deflated preconditioned CG; every product with S_N is one solve with
  the clamped factorisation (K_ff⁻¹ is exactly what it applies), so the clamped stiffness
  is factorised once.  The CGs of both sides run in lockstep, so each step
  is one block solve with two right-hand sides (MatMatSolve shares the passes
  over the factor).  K itself enters only through its interface rows K_c (the
  lift K_fc N a = K_cᵀ N a and (K E a)_c), a few rows instead of a full K X.  The
  deflation space Z holds the polynomial normal fields s^a t^b (a + b ≤ degree,
  in-plane coordinates s, t): S_N Z costs one block solve, the coarse (Galerkin)
  solution comes first, and the search directions are kept S-orthogonal to Z
  (Saad et al. 2000; A-DEF2 of Tang et al. 2009), which removes the smooth end of the
  spectrum.  The preconditioner is the Schur complement of a layer of the body next to
  the interface (:mod:`reduce.modes.interface_layer`), exact for the rough end, so the
  step count does not grow with refinement (4 per side at 44k-170k DOFs, Jacobi: 31-41);
  ``layer = 0`` gives the Jacobi preconditioner diag(Nᵀ K_cc N) instead;
* W_d^s = (rigid torsion) − (free-normal torsion) = −E a, with E a the harmonic
  extension of the normal field N a (other interface and tangential DOFs clamped).  Each
  CG product also returns the extension of its direction, so E a is accumulated along the
  CG and needs no final solve: 1 + (steps) passes over the factor in all.

The CG of a side stops when its relative residual reaches ``rtol`` or has not been
halved in :data:`STAGNATION_STEPS` steps (then the mode fails at once instead of after
``max_it`` steps).  With an approximate (BLR) factor every extension is a CG-corrected
solve (:mod:`reduce.factor`), so the products are as accurate as with the exact factor.

The interface must be planar (one n̄ for all its nodes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from petsc4py import PETSc

import numpy as np
import scipy.linalg

from reduce.modes.constraint import InterfaceRows, rigid_interface_values, solve_dirichlet
from reduce.modes.interface_layer import LAYER_THICKNESS, LayerPreconditioner, apply_all
from reduce.problem import Problem
from superelement.errors import ConvergenceError
from superelement.file import InterfaceTrace, trace_fingerprint

#: Columns of V holding the rotations φ^p and φ^q (Eq. 3).
ROTATION_COLUMNS = {"p": slice(3, 6), "q": slice(9, 12)}
#: The CG of a side has stagnated when its residual has not fallen below half its best
#: value for this many steps (to 1e-11 the layer-preconditioned CG takes 4 steps at
#: 44k-170k DOFs, the Jacobi one 35-58 at 50k-1M DOFs).
STAGNATION_STEPS = 25


@dataclass(frozen=True)
class WarpingResult:
    """One warping mode and what it cost."""

    side: str
    mode: np.ndarray
    iterations: int
    solves: int
    residual: float
    block_solves: int = 0
    preconditioner: dict = field(default_factory=dict)


class _NormalField:
    """Normal amplitudes a (one per owned interface node, replicated over ranks)."""

    def __init__(self, problem: Problem, side: str):
        self.problem, self.side = problem, side
        self.n = problem.interfaces[side].normal
        self.dofs = problem.dofs[side].dofs
        counts = problem.comm.allgather(len(problem.dofs[side].owned))
        self.offset = int(sum(counts[: problem.comm.rank]))
        self.count = counts[problem.comm.rank]

    def gather(self, local: np.ndarray) -> np.ndarray:
        return np.concatenate(self.problem.comm.allgather(local))

    def normal_part(self, U: np.ndarray) -> np.ndarray:
        """Nᵀ U on the interface for a block U (n_owned, m), gathered -> (k, m)."""
        local = np.einsum("ijk,j->ik", U[self.dofs].reshape(self.count, 3, U.shape[1]),
                          self.n)
        return self.gather(local)

    def scatter(self, A: np.ndarray) -> np.ndarray:
        """The block of normal fields N A (n_owned, m) for replicated amplitudes A (k, m)."""
        mine = A[self.offset: self.offset + self.count]
        block = np.zeros((self.problem.n_owned, A.shape[1]))
        block[self.dofs] = (mine[:, None, :] * self.n[None, :, None]).reshape(
            3 * self.count, A.shape[1])
        return block

    def jacobi(self) -> np.ndarray:
        """diag(Nᵀ K_cc N) without the coupling of the components of one node."""
        d = self.problem.K.getDiagonal().getArray()
        return self.gather(d[self.dofs].reshape(-1, 3) @ (self.n ** 2))

    def coarse_space(self, degree: int) -> tuple[np.ndarray, int]:
        """Orthonormal polynomial fields s^a t^b, a + b ≤ degree, on the interface (k, m).

        Returns the fields and how many of the first ones span the degrees ≤ 1: the
        normal fields α + β s + γ t, which are rigid motions of the (planar) interface.
        """
        k = self.gather(np.zeros(self.count)).size
        if degree < 0:
            return np.zeros((k, 0)), 0
        points = self.gather(self.problem.dofs[self.side].points)
        t1 = np.cross(self.n, np.eye(3)[int(np.argmin(np.abs(self.n)))])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(self.n, t1)
        rel = points - points.mean(axis=0)
        s, t = rel @ t1, rel @ t2
        size = max(np.abs(s).max(), np.abs(t).max(), 1e-300)
        s, t = s / size, t / size
        cols = [s ** a * t ** (d - a) for d in range(degree + 1) for a in range(d + 1)]
        low = _orthonormal(np.column_stack(cols[:3]), np.zeros((k, 0)))
        return np.hstack([low, _orthonormal(np.column_stack(cols[3:] or [np.zeros(k)]),
                                            low)]), low.shape[1]


def _orthonormal(A: np.ndarray, against: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the columns of A orthogonal to the orthonormal ``against``.

    Projected twice, then pivoted QR; directions below 1e-10 of the largest are dropped.
    """
    norm = np.abs(A).max(initial=0.0)
    for _ in range(2):
        A = A - against @ (against.T @ A)
    Q, R, _ = scipy.linalg.qr(A, mode="economic", pivoting=True)
    rank = int(np.sum(np.abs(np.diag(R)) > 1e-10 * max(norm, 1e-300))) if R.size else 0
    return Q[:, :rank]


def rigid_extensions(problem: Problem, field: _NormalField, V: np.ndarray,
                     fields: np.ndarray) -> np.ndarray | None:
    """E N A for normal fields A of degree ≤ 1 from the constraint modes, or None.

    On a planar interface n (α + β s + γ t) is a rigid motion of the interface, so its
    harmonic extension (other interface clamped) is V_s C, with C the rigid motion
    (6 coefficients) that reproduces it: no solve.  None if the rigid motions do not
    reproduce the fields to 1e-12 (an interface that is planar only within the
    planarity tolerance).
    """
    cols = slice(0, 6) if field.side == "p" else slice(6, 12)
    comm = problem.comm
    G = np.vstack(comm.allgather(rigid_interface_values(problem, field.side)[field.dofs]))
    F = np.vstack(comm.allgather(field.scatter(fields)[field.dofs]))
    C = np.linalg.lstsq(G, F, rcond=None)[0]
    if np.linalg.norm(G @ C - F) > 1e-12 * np.linalg.norm(F):
        return None
    return V[:, cols] @ C


class _Extension:
    """Harmonic extensions E A and Schur products S_N A for several sides, blocked."""

    def __init__(self, problem: Problem, ksp: PETSc.KSP, fields: list[_NormalField]):
        self.problem, self.ksp, self.fields = problem, ksp, fields
        self.rows = InterfaceRows(problem)
        self.solves = self.passes = 0

    def extend(self, amplitudes: list[np.ndarray]) -> np.ndarray:
        """[E_1 A_1, E_2 A_2, ...] as one block (one block solve)."""
        G = np.hstack([f.scatter(A) for f, A in zip(self.fields, amplitudes, strict=True)])
        self.solves += G.shape[1]
        self.passes += 1
        return solve_dirichlet(self.problem, self.ksp, G, self.rows)

    def schur_extend(self, amplitudes: list[np.ndarray]):
        """([S_N1 A_1, ...], [E_1 A_1, ...]) with S_N A = Nᵀ (K E A)_c (one block solve)."""
        X = self.extend(amplitudes)
        KX = self.rows.product_rows(X)
        products, extensions, start = [], [], 0
        for f, A in zip(self.fields, amplitudes, strict=True):
            cols = slice(start, start + A.shape[1])
            products.append(f.normal_part(KX[:, cols]))
            extensions.append(X[:, cols])
            start += A.shape[1]
        return products, extensions

    def destroy(self) -> None:
        """Free the interface rows of K."""
        self.rows.destroy()


def _preconditioners(problem: Problem, fields: list[_NormalField], layer: float) -> list:
    """Per side: a :class:`LayerPreconditioner` (``layer`` > 0) or Jacobi (``layer`` = 0)."""
    if layer <= 0:
        return [_Jacobi(1.0 / f.jacobi()) for f in fields]
    precs = [LayerPreconditioner(problem, f.side, layer, root=j) for j, f in enumerate(fields)]
    for p in precs:
        p.factor()
    return precs


class _Jacobi:
    """diag(Nᵀ K_cc N)⁻¹ (the preconditioner before the layer; ``warping_layer = 0``)."""

    def __init__(self, inv_diag: np.ndarray):
        self.inv_diag = inv_diag

    def solve_local(self, r: np.ndarray) -> np.ndarray:
        """D⁻¹ r."""
        return self.inv_diag * r

    def share(self, local: np.ndarray) -> np.ndarray:
        """``local`` (every rank has it)."""
        return local

    def info(self) -> dict:
        """For the provenance."""
        return {}

    def destroy(self) -> None:
        """Nothing to free."""


def warping_modes(problem: Problem, ksp: PETSc.KSP, V: np.ndarray, sides: list[str], *,
                  rtol: float = 1e-11, max_it: int = 5000, coarse_degree: int = 4,
                  layer: float = LAYER_THICKNESS) -> list[WarpingResult]:
    """W_d of the given sides (Eq. 4 with the outward normals), block columns (n_owned,).

    ``layer``: thickness of the preconditioner's layer over the interface's radius of
    gyration (:mod:`reduce.modes.interface_layer`); 0: Jacobi.
    """
    if not sides:
        return []
    fields = [_NormalField(problem, s) for s in sides]
    ext = _Extension(problem, ksp, fields)
    u_rigid = np.column_stack([V[:, ROTATION_COLUMNS[f.side]] @ f.n for f in fields])
    K_rigid = ext.rows.product_rows(u_rigid)
    rhs = [-f.normal_part(K_rigid[:, [j]])[:, 0] for j, f in enumerate(fields)]
    Z, known = _coarse_spaces(problem, fields, V, coarse_degree, ext.rows)
    precs = []
    try:
        precs = _preconditioners(problem, fields, layer)
        solver = LockstepDPCG(ext, rhs, precs, Z, known)
        _, extensions, its, res = solver.solve(rtol, max_it)
    finally:
        ext.destroy()
        info = [p.info() for p in precs]
        for p in precs:
            p.destroy()
    for f, it, r, stalled in zip(fields, its, res, solver.stalled, strict=True):
        if r > rtol:
            why = f"stagnated ({STAGNATION_STEPS} steps without halving it)" if stalled else \
                "reached solver.warping_max_it"
            raise ConvergenceError(
                f"warping mode {f.side}: CG on the interface Schur complement stopped at "
                f"relative residual {r:.2e} after {it} iterations, {why} "
                f"(solver.warping_rtol = {rtol:g})")
    kind = "layer" if layer > 0 else "jacobi"
    zero = np.zeros(problem.n_owned)
    return [WarpingResult(side=f.side, mode=zero if extensions[j] is None else -extensions[j],
                          iterations=its[j],
                          solves=ext.solves, residual=res[j], block_solves=ext.passes,
                          preconditioner={"kind": kind, **info[j]})
            for j, f in enumerate(fields)]


def _coarse_spaces(problem: Problem, fields: list[_NormalField], V: np.ndarray, degree: int,
                   rows: InterfaceRows):
    """Per side the deflation space Z and (S_N, E) of its rigid columns (None: solve them)."""
    Z, known = [], []
    for f in fields:
        z, low = f.coarse_space(degree)
        ez = rigid_extensions(problem, f, V, z[:, :low]) if low else None
        Z.append(z)
        known.append(None if ez is None else (f.normal_part(rows.product_rows(ez)), ez))
    return Z, known


class LockstepDPCG:
    """Deflated PCG for several systems S_j x_j = b_j at once, with the extensions E x_j.

    The deflated CG of Saad et al. (2000) (Tang et al. 2009: A-DEF2) with a
    preconditioner M_j: with E_j = Z_jᵀ S_j Z_j, the start x = Z E⁻¹ Zᵀ b makes the
    residual orthogonal to Z, and every search direction is made S-orthogonal to Z,
    p = z − Z E⁻¹ (S Z)ᵀ z, so the iterates never re-enter the coarse space; the
    residual is the true one, b − S x.  All systems advance together, so each step
    applies every S_j in one blocked product (``ext.schur_extend``); a converged system
    stops moving.  The product also returns the extension E p of each direction, so
    E x = Σ α E p (+ the coarse part) is accumulated and the modes need no final solve.

    ``known``: per system None or (S_j Z_j', E_j Z_j') for the first columns Z_j' of Z_j,
    computed elsewhere (the rigid fields, from the constraint modes); only the others are
    extended.

    Passes over the factor: one for S Z (skipped when every column is known) and one per
    step.
    """

    def __init__(self, ext, rhs, precs, Z, known=None):
        self.ext, self.b, self.precs, self.Z = ext, rhs, precs, Z
        self.known = known or [None] * len(rhs)
        self.stalled = [False] * len(rhs)

    def _coarse_products(self):
        """S_j Z_j and E_j Z_j of every system, solving only the columns not known."""
        done = [0 if k is None else k[0].shape[1] for k in self.known]
        rest = [z[:, d:] for z, d in zip(self.Z, done, strict=True)]
        if sum(r.shape[1] for r in rest):
            SZ, EZ = self.ext.schur_extend(rest)
        else:
            SZ, EZ = list(rest), [None] * len(rest)
        for j, k in enumerate(self.known):
            if k is not None:
                SZ[j] = np.hstack([k[0], SZ[j]])
                EZ[j] = k[1] if EZ[j] is None else np.hstack([k[1], EZ[j]])
        return SZ, EZ

    def _start(self):
        """x, E x, r of the coarse solution, and the coarse data (E⁻¹ factor, S Z)."""
        n = len(self.b)
        if sum(z.shape[1] for z in self.Z):
            SZ, EZ = self._coarse_products()
        else:
            SZ, EZ = self.Z, [None] * n
        self.SZ = SZ
        self.E = [scipy.linalg.cho_factor(0.5 * (z.T @ sz + sz.T @ z)) if z.shape[1] else None
                  for z, sz in zip(self.Z, SZ, strict=True)]
        x, ex, r = [], [], []
        for j in range(n):
            c = self._coarse(j, self.Z[j].T @ self.b[j])
            x.append(self.Z[j] @ c)
            ex.append(EZ[j] @ c if EZ[j] is not None else None)
            r.append(self.b[j] - SZ[j] @ c)
        return x, ex, r

    def _coarse(self, j, y):
        return scipy.linalg.cho_solve(self.E[j], y) if self.E[j] is not None else 0.0 * y

    def _direction(self, j, z):
        """The direction z made S-orthogonal to Z_j."""
        return z - self.Z[j] @ self._coarse(j, self.SZ[j].T @ z)

    def solve(self, rtol: float, max_it: int):
        """(x, E x, iterations, relative residuals) of every system (E x None if x = 0)."""
        n = len(self.b)
        norm_b = [max(float(np.linalg.norm(b)), 1e-300) for b in self.b]
        self.x, self.ex, self.r = self._start()
        res = [float(np.linalg.norm(self.r[j])) / norm_b[j] for j in range(n)]
        its, best, since = [0] * n, list(res), [0] * n
        self.z = apply_all(self.precs, self.r)
        self.p = [self._direction(j, self.z[j]) for j in range(n)]
        self.rz = [float(self.r[j] @ self.z[j]) for j in range(n)]
        for _ in range(max_it):
            active = [j for j in range(n) if res[j] > rtol and not self.stalled[j]]
            if not active:
                break
            for j in self._step(active):
                res[j] = float(np.linalg.norm(self.r[j])) / norm_b[j]
                its[j] += 1
                best[j], since[j] = (res[j], 0) if res[j] < 0.5 * best[j] else (best[j],
                                                                              since[j] + 1)
                self.stalled[j] = since[j] >= STAGNATION_STEPS
        return self.x, self.ex, its, res

    def _step(self, active: list[int]) -> list[int]:
        """One CG step of the active systems (one blocked product); returns them."""
        n, p = len(self.b), self.p
        q, e = self.ext.schur_extend([p[j][:, None] if j in active else
                                      np.zeros((len(p[j]), 0)) for j in range(n)])
        for j in active:
            w = q[j][:, 0]
            alpha = self.rz[j] / float(p[j] @ w)
            self.x[j] = self.x[j] + alpha * p[j]
            step = alpha * e[j][:, 0]
            self.ex[j] = step if self.ex[j] is None else self.ex[j] + step
            self.r[j] = self.r[j] - alpha * w
        z = apply_all([self.precs[j] for j in active], [self.r[j] for j in active])
        for j, zj in zip(active, z, strict=True):
            rz_new = float(self.r[j] @ zj)
            p[j] = self._direction(j, zj + (rz_new / self.rz[j]) * p[j])
            self.rz[j] = rz_new
        return active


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

