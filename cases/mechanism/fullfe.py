"""The full nonlinear solid FE model of the whole mechanism: the reference of Figs. 14, Table 3.

Three solids, each a `reduce.nonlinear.model.NonlinearModel` that is clamped where the
mechanism is clamped and otherwise free (no rigid body of its own):

- flexure 1–2 and flexure 3–4: 40 × 0.32 × 40 mm³ steel sheets of Q2 hexahedra
  (`dolfinx.mesh.create_box`, cells along l × t × h), placed as in `cases.mechanism.parameters`;
  the end face at node 1 (3) is clamped, the end face at node 2 (4) is rigid;
- the component: the `meshes.component` mesh (P2 tetrahedra, aluminium), moved so its p
  interface is at node 5; both interface faces are rigid.

Two rigid bodies couple them, both with the unknowns q = (u_b, θ) of `reduce.nonlinear.rigid`
(R = Rx(θx) Ry(θy) Rz(θz), the spherical joint of Sect. 5.1):

- B5 at node 5: the end faces of both flexures and the p face of the component (the rigid
  beams 2–5 and 4–5 of the multibody model); the moment M is the generalized force on its
  θz, the z-hinge angle, so the load is that of the multibody model;
- B6 at node 6: the q face of the component, with m = 0.01 kg at node 7 on a massless link.

The nodes of a rigid face follow Eq. (K1), u_i = u_b + (R(θ) − I)(X_i − X_b), for any
rotation.  With w = (q5, q6, u_rest) and A = ∂u_part/∂w of each part:

    R = Σ_parts Aᵀ r_part − Q − Q_g,      K = Σ_parts [Aᵀ K_part A + Σ_i r_i ∂²u_i/∂θ²] + K_g,
    M = Σ_parts Aᵀ M_part A + M_b(q6)

(our equation numbers N1–N3 of docs/nonlinear-reference.md, summed over the parts).  Newton
from the previous equilibrium; the pre-stressed eigenproblem (K − ω² M) φ = 0 is solved by
SLEPc shift-and-invert with MUMPS (`reduce.nonlinear.solvers.eigenmodes`).  Serial only.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx
import numpy as np
import scipy.sparse as sp

from cases.flexure.parameters import Flexure
from cases.mechanism.parameters import FLEXURES, GRAVITY, MASS, TABLE2
from meshes import dolfinx_io, groups
from meshes.component import ALUMINIUM
from reduce.nonlinear import rigid
from reduce.nonlinear.material import SaintVenantKirchhoff
from reduce.nonlinear.model import Load, NonlinearModel, boundary_nodes
from reduce.nonlinear.rigid import N_RIGID, RigidBody
from reduce.nonlinear.solvers import eigenmodes

#: The Sect. 5.1 sheet (geometry and steel).
FLEXURE = Flexure()
#: Rigid bodies: name -> (reference node, point mass, mass node).
BODIES = {"B5": ("5", 0.0, None), "B6": ("6", MASS, "7")}


class FEConvergenceError(RuntimeError):
    """Newton did not converge for the FE reference of the mechanism."""


def _frame(thickness_axis, p: str, q: str) -> np.ndarray:
    """Columns ēX (p → q), ēY (thickness), ēZ = ēX × ēY."""
    ex = np.subtract(TABLE2[q], TABLE2[p])
    ex = ex / np.linalg.norm(ex)
    ey = np.asarray(thickness_axis, float)
    return np.column_stack([ex, ey, np.cross(ex, ey)])


def flexure_mesh(p: str, q: str, thickness_axis, cells, flexure: Flexure = FLEXURE):
    """A Q2-ready hexahedral box of the sheet p → q in the mechanism's frame."""
    lo = [0.0, -flexure.thickness / 2, -flexure.height / 2]
    hi = [flexure.length, flexure.thickness / 2, flexure.height / 2]
    msh = dolfinx.mesh.create_box(MPI.COMM_SELF, [lo, hi], list(cells),
                                  dolfinx.mesh.CellType.hexahedron)
    x = msh.geometry.x
    x[:] = np.asarray(TABLE2[p]) + x @ _frame(thickness_axis, p, q).T
    return msh


def _face_marker(point, normal, tol: float = 1e-9):
    point, normal = np.asarray(point, float), np.asarray(normal, float)
    return lambda x: np.abs(normal @ (x - point[:, None])) < tol


@dataclasses.dataclass
class Part:
    """One solid with its interfaces.

    Attributes:
        name: Label.
        model: The solid (clamped faces only; w_part = its free DOFs).
        faces: Body name -> (indices into w_part (n, 3), node coordinates X_i (n, 3)).
        rest: Indices into w_part of the DOFs that are global unknowns.
    """

    name: str
    model: NonlinearModel
    faces: dict
    rest: np.ndarray = None


def _part(name, model: NonlinearModel, faces: dict[str, object]) -> Part:
    """Locate the interface DOFs of each body face within w_part."""
    free = np.asarray(model.layout.free)
    where = np.full(3 * model.space.dofmap.index_map.size_local, -1)
    where[free] = np.arange(free.size)
    coords = model.space.tabulate_dof_coordinates()
    out, used = {}, []
    for body, marker in faces.items():
        nodes = boundary_nodes(model.space, marker)
        idx = where[3 * nodes[:, None] + np.arange(3)]
        if np.any(idx < 0):
            raise ValueError(f"{name}: an interface node of {body} is clamped")
        out[body] = (idx, coords[nodes])
        used.append(idx.ravel())
    rest = np.setdiff1d(np.arange(free.size), np.concatenate(used))
    return Part(name, model, out, rest)


def build_parts(fe_cells, component_mesh: Path, flexure: Flexure = FLEXURE) -> list[Part]:
    """The three solids of the mechanism with their clamped and rigid faces."""
    parts = []
    steel = SaintVenantKirchhoff(flexure.young, flexure.poisson)
    for p, q, axis in FLEXURES:
        msh = flexure_mesh(p, q, axis, fe_cells, flexure)
        ex = _frame(axis, p, q)[:, 0]
        model = NonlinearModel(msh, steel, flexure.density, clamped=_face_marker(TABLE2[p], ex))
        parts.append(_part(f"flexure {p}-{q}", model, {"B5": _face_marker(TABLE2[q], ex)}))
    data = dolfinx_io.load(component_mesh, MPI.COMM_SELF)
    data.mesh.geometry.x[:] += np.asarray(TABLE2["5"])
    al = ALUMINIUM
    model = NonlinearModel(data.mesh, SaintVenantKirchhoff(al.E, al.nu), al.rho)
    parts.append(_part("component", model, {"B5": data.facet_tags.find(groups.P_TAG),
                                            "B6": data.facet_tags.find(groups.Q_TAG)}))
    return parts


def _to_scipy(mat: PETSc.Mat) -> sp.csr_matrix:
    indptr, indices, values = mat.getValuesCSR()
    return sp.csr_matrix((values, indices, indptr), shape=mat.getSize())


def _to_petsc(a: sp.csr_matrix) -> PETSc.Mat:
    a = sp.csr_matrix(a)
    a.sort_indices()
    mat = PETSc.Mat().createAIJ(a.shape, csr=(a.indptr, a.indices, a.data), comm=MPI.COMM_SELF)
    mat.assemble()
    return mat


@dataclasses.dataclass(frozen=True)
class FEState:
    """An equilibrium of the FE model.

    Attributes:
        moment: M on θz of B5 [N m] (nan when θz is prescribed).
        phi: θz of B5 [deg].
        z7: z-displacement of node 7 [m].
        frequencies: The lowest eigenfrequencies [Hz] (empty if not computed).
        iterations: Newton iterations of the last increment.
    """

    moment: float
    phi: float
    z7: float
    frequencies: np.ndarray
    iterations: int


class MechanismFE:
    """The assembled FE model of the mechanism (see the module docstring).

    Args:
        parts: From `build_parts`.
    """

    def __init__(self, parts: list[Part]):
        self.parts = parts
        self.bodies = {name: RigidBody(tuple(TABLE2[node]), mass=m,
                                       mass_point=None if at is None else tuple(TABLE2[at]))
                       for name, (node, m, at) in BODIES.items()}
        self.offset = {name: N_RIGID * k for k, name in enumerate(self.bodies)}
        start = N_RIGID * len(self.bodies)
        self.slices = []
        for part in parts:
            self.slices.append(slice(start, start + part.rest.size))
            start += part.rest.size
        self.n = start
        self._w_parts = [part.model.create_w() for part in parts]

    @property
    def n_solid_dofs(self) -> int:
        """Displacement DOFs of the three solids (clamped ones included)."""
        return sum(3 * p.model.space.dofmap.index_map.size_local for p in self.parts)

    def q(self, w: np.ndarray, body: str) -> np.ndarray:
        """Rigid unknowns (u_b, θ) of a body."""
        k = self.offset[body]
        return w[k:k + N_RIGID]

    def z7(self, w: np.ndarray) -> float:
        """z-displacement of node 7 [m]."""
        body = self.bodies["B6"]
        q = self.q(w, "B6")
        x = body.x_b + q[:3] + rigid.rotation_matrix(q[3:]) @ body.offset
        return float(x[2] - TABLE2["7"][2])

    def _part_state(self, k: int, w: np.ndarray) -> PETSc.Vec:
        part, vec = self.parts[k], self._w_parts[k]
        arr = vec.getArray()
        arr[part.rest] = w[self.slices[k]]
        for body, (idx, xi) in part.faces.items():
            arr[idx] = rigid.interface_displacement(self.q(w, body), xi - self.bodies[body].x_b)
        return vec

    def _a_matrix(self, k: int, w: np.ndarray) -> sp.csr_matrix:
        """A = ∂w_part/∂w (identity on the rest, Eq. (K1) Jacobians on the faces)."""
        part = self.parts[k]
        rows, cols, vals = [part.rest], [np.arange(self.slices[k].start, self.slices[k].stop)], \
            [np.ones(part.rest.size)]
        for body, (idx, xi) in part.faces.items():
            jac = rigid.interface_jacobian(self.q(w, body), xi - self.bodies[body].x_b)
            rows.append(np.repeat(idx.ravel(), N_RIGID))
            cols.append(np.tile(self.offset[body] + np.arange(N_RIGID), idx.size))
            vals.append(jac.ravel())
        n_part = part.model.layout.free.size
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                    np.concatenate(cols))),
                             shape=(n_part, self.n))

    def residual_tangent(self, w: np.ndarray, load: Load, tangent: bool = True):
        """R(w) and (optionally) K(w) of the module docstring."""
        r_total = np.zeros(self.n)
        k_total = sp.csr_matrix((self.n, self.n)) if tangent else None
        g = np.asarray(load.gravity, float)
        for k, part in enumerate(self.parts):
            vec = self._part_state(k, w)
            r = part.model.residual(vec, Load(gravity=load.gravity)).array_r.copy()
            a = self._a_matrix(k, w)
            r_total += a.T @ r
            if tangent:
                kp = _to_scipy(part.model.tangent(vec, Load(gravity=load.gravity)))
                k_total = k_total + (a.T @ kp @ a)
                k_total = k_total + self._hessian_terms(part, w, r)
        r_total[self.offset["B5"]:self.offset["B5"] + N_RIGID] -= np.asarray(load.rigid)
        b6, o6 = self.bodies["B6"], self.offset["B6"]
        r_total[o6:o6 + N_RIGID] -= rigid.gravity_force(b6, self.q(w, "B6"), g)
        if tangent:
            blk = rigid.gravity_stiffness(b6, self.q(w, "B6"), g)
            k_total = k_total + self._block(o6, blk)
        return r_total, k_total

    def _block(self, offset: int, block: np.ndarray) -> sp.csr_matrix:
        idx = offset + np.arange(block.shape[0])
        rr, cc = np.meshgrid(idx, idx, indexing="ij")
        return sp.csr_matrix((block.ravel(), (rr.ravel(), cc.ravel())), shape=(self.n, self.n))

    def _hessian_terms(self, part: Part, w: np.ndarray, r: np.ndarray) -> sp.csr_matrix:
        out = sp.csr_matrix((self.n, self.n))
        for body, (idx, xi) in part.faces.items():
            h = np.zeros((N_RIGID, N_RIGID))
            h[3:, 3:] = rigid.interface_hessian_contraction(
                self.q(w, body), xi - self.bodies[body].x_b, r[idx])
            out = out + self._block(self.offset[body], h)
        return out

    def mass(self, w: np.ndarray) -> sp.csr_matrix:
        """M(w) of the module docstring."""
        m_total = sp.csr_matrix((self.n, self.n))
        for k, part in enumerate(self.parts):
            vec = self._part_state(k, w)
            a = self._a_matrix(k, w)
            m_total = m_total + a.T @ _to_scipy(part.model.mass(vec, Load())) @ a
        b6 = self.bodies["B6"]
        return m_total + self._block(self.offset["B6"], rigid.rigid_mass(b6, self.q(w, "B6")))


def _solve(k: sp.csr_matrix, r: np.ndarray) -> np.ndarray:
    """K x = r with MUMPS (LU)."""
    mat = _to_petsc(k)
    ksp = PETSc.KSP().create(MPI.COMM_SELF)
    ksp.setOperators(mat)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType("mumps")
    b = PETSc.Vec().createWithArray(np.ascontiguousarray(r), comm=MPI.COMM_SELF)
    x = b.duplicate()
    ksp.solve(b, x)
    out = x.getArray().copy()
    for obj in (ksp, mat, b, x):
        obj.destroy()
    return out


def newton(fe: MechanismFE, w: np.ndarray, load: Load, fixed: np.ndarray,
           tol: float = 1e-11, max_iterations: int = 25) -> int:
    """Solve R(w) = 0 in place on the unknowns not in ``fixed``; returns the iterations.

    Convergence: the energy norm |Δwᵀ R| below ``tol`` times its first value.

    Raises:
        FEConvergenceError: not converged in ``max_iterations``.
    """
    free = np.setdiff1d(np.arange(fe.n), fixed)
    first = None
    for it in range(1, max_iterations + 1):
        r, k = fe.residual_tangent(w, load)
        kf = k[free][:, free]
        dw = _solve(sp.csr_matrix(kf), -r[free])
        w[free] += dw
        energy = abs(float(dw @ r[free]))
        first = first or max(energy, 1e-300)
        if energy <= tol * first or energy < 1e-24:
            return it
    raise FEConvergenceError(f"FE mechanism: Newton did not converge at {load} "
                             f"(energy norm {energy:.3e} after {max_iterations} iterations)")


def frequencies(fe: MechanismFE, w: np.ndarray, load: Load, n: int,
                fixed: np.ndarray = ()) -> np.ndarray:
    """The ``n`` lowest pre-stressed eigenfrequencies [Hz] at the equilibrium w."""
    free = np.setdiff1d(np.arange(fe.n), np.asarray(fixed, int))
    _, k = fe.residual_tangent(w, load)
    m = fe.mass(w)
    kp, mp = _to_petsc(k[free][:, free]), _to_petsc(m[free][:, free])
    try:
        modes = eigenmodes(kp, mp, n)
        out = np.array(modes.frequencies[:n])
        for v in modes.vectors:
            v.destroy()
    finally:
        kp.destroy()
        mp.destroy()
    return out


def theta_z_index(fe: MechanismFE) -> int:
    """Index of θz of B5 (the z-hinge angle ϕ) in w."""
    return fe.offset["B5"] + 5


def _increment(fe: MechanismFE, w: np.ndarray, load_at, fixed, set_fixed,
               predictor: np.ndarray | None = None, halvings: int = 4) -> int:
    """Go from s = 0 to 1 of ``load_at(s)`` (and ``set_fixed(w, s)``), halving on failure.

    ``predictor`` is the expected change of w over the whole increment (None: zero); a
    sub-increment from s to s + ds starts from w + ds · predictor.
    """
    s, ds, its = 0.0, 1.0, 0
    while s < 1.0:
        target = min(1.0, s + ds)
        trial = w.copy() if predictor is None else w + (target - s) * predictor
        set_fixed(trial, target)
        try:
            its = newton(fe, trial, load_at(target), fixed)
        except FEConvergenceError:
            if halvings == 0:
                raise
            halvings -= 1
            ds /= 2
            continue
        w[:] = trial
        s = target
    return its


def moment_path(fe: MechanismFE, moments, n_modes: int = 6, w: np.ndarray | None = None,
                progress=lambda s: None) -> list[FEState]:
    """Equilibria at the increasing |M| in ``moments`` (one sign), no gravity.

    ``w`` (default: a new zero vector, the unloaded state) is updated in place and holds the
    last equilibrium on return.
    """
    w = np.zeros(fe.n) if w is None else w
    out, previous = [], 0.0
    none = np.zeros(0, int)
    step = None  # (Δw, ΔM) of the previous increment: the secant predictor
    for m in moments:
        start = w.copy()
        guess = None if step is None else step[0] * (m - previous) / step[1]

        def load_at(s, a=previous, b=m):
            return Load.moment_z(a + s * (b - a))
        its = _increment(fe, w, load_at, none, lambda w, s: None, guess)
        if m != previous:
            step = (w - start, m - previous)
        previous = m
        f = frequencies(fe, w, Load.moment_z(m), n_modes) if n_modes else np.zeros(0)
        phi = float(np.degrees(w[theta_z_index(fe)]))
        out.append(FEState(m, phi, fe.z7(w), f, its))
        progress(f"FE: M = {m:+.3f} N m, ϕ = {phi:+.2f}°, {its} Newton iterations, f = "
                 f"{np.array2string(f, precision=2)}")
    return out


def sag_at(fe: MechanismFE, phi_deg: float, w: np.ndarray | None = None,
           states: list[FEState] = ()) -> float:
    """Table 3: z-displacement of node 7 due to gravity with θz of B5 held at ``phi_deg``.

    Without gravity the mechanism is first brought near ϕ by the moment (secant on the last
    two ``states`` of a `moment_path` that left its equilibrium in ``w``), then θz is
    prescribed to ϕ exactly (removed from the unknowns) and gravity is added; the sag is the
    change of z7.  ``w`` is overwritten.
    """
    i = theta_z_index(fe)
    fixed = np.array([i])
    w = np.zeros(fe.n) if w is None else w
    target = np.radians(phi_deg)
    if phi_deg != 0.0:
        (m0, p0), (m1, p1) = [(0.0, 0.0), *[(s.moment, s.phi) for s in states][-1:]] \
            if len(states) < 2 else [(s.moment, s.phi) for s in states[-2:]]
        m_star = m1 + (m1 - m0) * (phi_deg - p1) / (p1 - p0)
        _increment(fe, w, lambda s: Load.moment_z(m1 + s * (m_star - m1)), np.zeros(0, int),
                   lambda v, s: None)
        start = w[i]
        _increment(fe, w, lambda s: Load(), fixed,
                   lambda v, s: v.__setitem__(i, start + s * (target - start)))
    z0 = fe.z7(w)
    _increment(fe, w, lambda s: Load(gravity=(0.0, 0.0, -s * GRAVITY)), fixed,
               lambda v, s: None)
    return fe.z7(w) - z0
