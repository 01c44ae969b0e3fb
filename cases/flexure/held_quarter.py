"""One quarter of the flexure with its two faces held to superelement coordinates.

The enforced-deformation experiment of the higher-order identification
(:mod:`cases.flexure.higher_order`): the nonlinear solid of one section (Saint Venant–Kirchhoff,
Q2 hexahedra, the FE mesh of the flexure cut at x_p and x_q), with

    face p:  u_i = Φ^p_i η_p                                  (the p node clamped),
    face q:  u_i = c + R(θ) (X_i − X_q + Φ^q_i η_q) − (X_i − X_q),

R(θ) = Rx Ry Rz (`solidfe.rotations`), X_q the centre of the q face, Φ the interface fields of
the section's deformable-interface coordinates (both turned with their face, as in
:mod:`cases.flexure.cut_constrained`).  For given boundary coordinates
b = (c, θ, η_p, η_q) the interior is solved by Newton (implicit condensation, exact), which
gives the condensed energy V(b), its gradient (the reactions) and its Hessian, the Schur
complement H_bb − H_biH_ii⁻¹H_ib of the tangent of the held solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree

from cases.flexure.cut_constrained import CutFields, _to_scipy
from cases.flexure.parameters import Flexure
from superelement.errors import ConvergenceError


@dataclasses.dataclass(frozen=True)
class Condensed:
    """The condensed energy at one set of boundary coordinates b = (c, θ, η_p, η_q).

    Attributes:
        energy: V(b) = U of the solid at the interior equilibrium [J].
        gradient: ∂V/∂b (the reactions on c, θ, η_p, η_q).
        hessian: ∂²V/∂b², the Schur complement of the held solid's tangent.
        interior: the interior displacements (a start for a nearby solve).
        iterations: Newton iterations.
    """

    energy: float
    gradient: np.ndarray
    hessian: np.ndarray
    interior: np.ndarray
    iterations: int


class HeldQuarter:
    """A section x_p ≤ x ≤ x_q of the flexure mesh, p and q faces held (serial).

    Args:
        flexure: the physical data of the whole flexure.
        cells: Q2 hexahedra of the section (along its length, through t, along h).
        p, q: the faces, each a :class:`CutFields` (x of the face, points, fields).

    Raises:
        ValueError: the fields do not cover a face's nodes.
    """

    def __init__(self, flexure: Flexure, cells: tuple[int, int, int], p: CutFields,
                 q: CutFields):
        from mpi4py import MPI

        from solidfe.flexure import sheet_mesh
        from solidfe.material import SaintVenantKirchhoff
        from solidfe.solid import Solid

        part = dataclasses.replace(flexure, length=q.x - p.x)
        mesh = sheet_mesh(MPI.COMM_SELF, cells, part, origin=(p.x, 0.0, 0.0), frame=np.eye(3))
        self.solid = Solid(mesh, SaintVenantKirchhoff(flexure.young, flexure.poisson),
                           flexure.density)
        self.X = self.solid.coordinates()
        self.faces = []
        taken = np.zeros(len(self.X), bool)
        for face in (p, q):
            nodes = np.flatnonzero(np.isclose(self.X[:, 0], face.x, rtol=0, atol=1e-12))
            dist, idx = cKDTree(face.points).query(self.X[nodes])
            if len(nodes) == 0 or dist.max() > 1e-9:
                raise ValueError(f"face x = {face.x}: the fields do not cover its nodes")
            self.faces.append((nodes, np.asarray(face.fields, float)[idx]))
            taken[nodes] = True
        self.centre = np.array([q.x, 0.0, 0.0])
        free = np.flatnonzero(~taken)
        self.free_dofs = (3 * free[:, None] + np.arange(3)).ravel()
        self.m_p, self.m_q = (f[1].shape[2] for f in self.faces)
        self.n_b = 6 + self.m_p + self.m_q

    def _split(self, b: np.ndarray):
        b = np.asarray(b, float)
        return b[:3], b[3:6], b[6:6 + self.m_p], b[6 + self.m_p:]

    def displacement(self, b: np.ndarray, interior: np.ndarray) -> np.ndarray:
        """The displacements u (node-major, flat) of boundary coordinates b and the interior."""
        from solidfe.rotations import rotation_matrix

        c, th, eta_p, eta_q = self._split(b)
        u = np.zeros((len(self.X), 3))
        u.ravel()[self.free_dofs] = interior
        (np_, phi_p), (nq, phi_q) = self.faces
        u[np_] = phi_p @ eta_p
        dx = self.X[nq] - self.centre
        u[nq] = c + (dx + phi_q @ eta_q) @ rotation_matrix(th).T - dx
        return u.ravel()

    def boundary_jacobian(self, b: np.ndarray) -> sp.csr_matrix:
        """T_b = ∂u/∂b (3 n_nodes × n_b); the interior enters u with the identity."""
        from solidfe.rotations import rotation_derivatives, rotation_matrix

        _, th, _, eta_q = self._split(b)
        (np_, phi_p), (nq, phi_q) = self.faces
        y = self.X[nq] - self.centre + phi_q @ eta_q
        dr = rotation_derivatives(th)
        jq = np.empty((len(nq), 3, self.n_b))
        jq[:, :, :] = 0.0
        jq[:, :, :3] = np.eye(3)
        for k in range(3):
            jq[:, :, 3 + k] = y @ dr[k].T
        jq[:, :, 6 + self.m_p:] = np.einsum("ab,nbm->nam", rotation_matrix(th), phi_q)
        jp = np.zeros((len(np_), 3, self.n_b))
        jp[:, :, 6:6 + self.m_p] = phi_p
        rows, cols, vals = [], [], []
        for nodes, j in ((np_, jp), (nq, jq)):
            rr = np.broadcast_to((3 * nodes[:, None] + np.arange(3))[:, :, None], j.shape)
            cc = np.broadcast_to(np.arange(self.n_b), j.shape)
            rows.append(rr.ravel())
            cols.append(cc.ravel())
            vals.append(j.ravel())
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(3 * len(self.X), self.n_b))

    def _second_order(self, b: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Σ_i r_i·∂²u_i/∂b² (n_b × n_b): the (θ, θ) and (θ, η_q) blocks of the q face."""
        from solidfe.rotations import rotation_derivatives, rotation_second_derivatives

        _, th, _, eta_q = self._split(b)
        nq, phi = self.faces[1]
        y = self.X[nq] - self.centre + phi @ eta_q
        ri = r.reshape(-1, 3)[nq]
        out = np.zeros((self.n_b, self.n_b))
        out[3:6, 3:6] = np.einsum("klab,ab->kl", rotation_second_derivatives(th), ri.T @ y)
        g_te = np.einsum("kab,na,nbm->km", rotation_derivatives(th), ri, phi)
        out[3:6, 6 + self.m_p:] = g_te
        out[6 + self.m_p:, 3:6] = g_te.T
        return out

    def _interior(self, b: np.ndarray, start: np.ndarray, tol: float, max_it: int):
        """Newton on the interior displacements for fixed b (energy-norm criterion)."""
        w, first = start.copy(), None
        for it in range(1, max_it + 1):
            self.solid.set_displacement(self.displacement(b, w))
            r = self.solid.internal_force().getArray()[self.free_dofs]
            k = _to_scipy(self.solid.tangent_matrix())[self.free_dofs][:, self.free_dofs]
            dw = -spla.splu(k.tocsc()).solve(r)
            if not np.all(np.isfinite(dw)):
                raise ConvergenceError("held quarter: singular interior tangent")
            w += dw
            energy = abs(dw @ r)
            first = energy if first is None else first
            if energy <= tol * first or energy == 0.0:
                return w, it
        raise ConvergenceError(f"held quarter: Newton did not converge in {max_it} iterations")

    def condense(self, b: np.ndarray, start: np.ndarray | None = None, substeps: int = 1,
                 tol: float = 1e-12, max_it: int = 30) -> Condensed:
        """V(b), ∂V/∂b and ∂²V/∂b² at the interior equilibrium for boundary coordinates b.

        The boundary goes to b in ``substeps`` equal steps from zero (``start`` None) or in
        one step from the interior ``start`` (a solution at a nearby b).
        """
        b = np.asarray(b, float)
        if start is None:
            w, its = np.zeros(len(self.free_dofs)), 0
            for s in range(1, substeps + 1):
                w, n = self._interior(b * s / substeps, w, tol, max_it)
                its += n
        else:
            w, its = self._interior(b, start, tol, max_it)
        self.solid.set_displacement(self.displacement(b, w))
        r = self.solid.internal_force().getArray().copy()
        k = _to_scipy(self.solid.tangent_matrix())
        t = self.boundary_jacobian(b)
        kii = k[self.free_dofs][:, self.free_dofs].tocsc()
        kib = (k[self.free_dofs] @ t).toarray()
        h = (t.T @ k @ t).toarray() + self._second_order(b, r)
        h -= kib.T @ spla.splu(kii).solve(kib)
        return Condensed(self.solid.strain_energy(), t.T @ r, 0.5 * (h + h.T), w, its)
