"""The coordinates e = (ε, η̄) of one flexure section, and where a chain puts them on the load path.

:class:`SectionCoordinates` maps a pose of the section's q face (translation c, angles θ of
`solidfe.rotations`, p clamped) to the six deformations ε of Eq. (14b) exactly as `dynamics`
computes them for the superelement (:class:`dynamics.elements.superelement.Superelement`, first
order), with the first and second derivatives and the inverse map.  :func:`exact_path` sweeps
the FE flexure with its cuts held to the chain's coordinates
(:mod:`cases.flexure.cut_constrained`, the exact condensation) and returns, for every section
and load step, its boundary coordinates b = (c, θ, η_p, η_q) relative to its p face: the load
path of the exactly condensed chain.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from superelement.file import SuperelementData

#: Relative finite-difference steps of the ε derivatives (y = (c / l0, θ)).
FD_FIRST, FD_SECOND = 1e-6, 1e-4


def angles(R: np.ndarray) -> np.ndarray:
    """θ with R = Rx(θx) Ry(θy) Rz(θz) (`solidfe.rotations`), |θy| < π/2."""
    return np.array([np.arctan2(-R[1, 2], R[2, 2]), np.arcsin(np.clip(R[0, 2], -1.0, 1.0)),
                     np.arctan2(-R[0, 1], R[0, 0])])


class SectionCoordinates:
    """ε of Eq. (14b) of one section as a function of its q pose, p clamped at rest.

    Args:
        data: the section's superelement file (placed as stored: r_p, r_q, R0).
    """

    def __init__(self, data: SuperelementData):
        from dynamics.elements.superelement import Superelement

        self.data = data
        self.element = Superelement((0, 1), data, data.r_p, data.r_q)
        self.l0 = float(data.l0)

    def epsilon(self, y: np.ndarray) -> np.ndarray:
        """ε(y), y = (c / l0, θ): the q node at r_q + c turned by R(θ), p at rest."""
        from dynamics.rotations import from_rotation_matrix
        from solidfe.rotations import rotation_matrix

        x = np.zeros(self.element.n_x)
        x[:3] = self.data.r_p
        x[3] = 1.0
        x[7:10] = np.asarray(self.data.r_q) + self.l0 * np.asarray(y[:3])
        x[10:14] = from_rotation_matrix(rotation_matrix(np.asarray(y[3:6])))
        return self.element.deformations(x)

    def jacobian(self, y: np.ndarray) -> np.ndarray:
        """∂ε/∂y (6 × 6) by central differences."""
        out = np.empty((6, 6))
        for j in range(6):
            d = np.zeros(6)
            d[j] = FD_FIRST
            out[:, j] = (self.epsilon(y + d) - self.epsilon(y - d)) / (2 * FD_FIRST)
        return out

    def hessian(self, y: np.ndarray) -> np.ndarray:
        """∂²ε_i/∂y_j∂y_k (6 × 6 × 6) by central differences."""
        h = FD_SECOND
        out = np.empty((6, 6, 6))
        e0 = self.epsilon(y)
        for j in range(6):
            for k in range(j, 6):
                dj, dk = np.eye(6)[j] * h, np.eye(6)[k] * h
                if j == k:
                    v = (self.epsilon(y + dj) - 2 * e0 + self.epsilon(y - dj)) / h**2
                else:
                    v = (self.epsilon(y + dj + dk) - self.epsilon(y + dj - dk)
                         - self.epsilon(y - dj + dk) + self.epsilon(y - dj - dk)) / (4 * h**2)
                out[:, j, k] = out[:, k, j] = v
        return out

    def pose(self, eps: np.ndarray, tol: float = 1e-13) -> np.ndarray:
        """The pose y with ε(y) = ``eps`` (Newton from y = 0).

        Raises:
            ValueError: no convergence (ε too far from the range of a section).
        """
        y = np.zeros(6)
        bound = max(tol * float(np.abs(eps).max()), 1e-14 * self.l0)
        for _ in range(30):
            r = self.epsilon(y) - eps
            if np.abs(r).max() <= bound:
                return y
            y -= np.linalg.solve(self.jacobian(y), r)
        raise ValueError(f"no pose with ε = {eps}")

    def b_from_y(self, y: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Boundary coordinates b = (c, θ, η) of a held section (`cases.flexure.held_quarter`)."""
        return np.concatenate([self.l0 * np.asarray(y[:3]), y[3:6], eta])

    def y_from_b(self, b: np.ndarray) -> np.ndarray:
        """The inverse of :meth:`b_from_y` for the pose part."""
        return np.concatenate([np.asarray(b[:3]) / self.l0, b[3:6]])


def relative_pose(x_p, pose_p, x_q, pose_q) -> tuple[np.ndarray, np.ndarray]:
    """(c, θ) of q relative to p with p brought back to rest (both poses (c, θ) at X_p, X_q)."""
    from solidfe.rotations import rotation_matrix

    x_p, x_q = np.asarray(x_p, float), np.asarray(x_q, float)
    rp, rq = rotation_matrix(pose_p[3:6]), rotation_matrix(pose_q[3:6])
    c = rp.T @ (x_q + pose_q[:3] - x_p - pose_p[:3]) - (x_q - x_p)
    return c, angles(rp.T @ rq)


def exact_path(model, moments: Sequence[float], substeps: int = 2
               ) -> tuple[list[np.ndarray], np.ndarray]:
    """Each section's b = (c, θ, η_p, η_q) at every M of ``moments`` (ascending |M|), and ϕ.

    ``model`` is a :class:`~cases.flexure.cut_constrained.CutConstrained` with all cuts held;
    its unknowns give the poses of the clamp (rest), the cuts and the end body.

    Returns:
        one (len(moments), n_b) array per section, clamp side first; ϕ at each M [rad].
    """
    f = model.flexure
    w, previous, rows, phi = np.zeros(model.n), 0.0, [], []
    for m in moments:
        for s in range(1, substeps + 1):
            w, _ = model.solve(w, previous + (m - previous) * s / substeps)
        previous = m
        phi.append(w[model.phi_index])
        poses = [(np.zeros(3), np.zeros(6), np.zeros(0))]
        for (nodes, _, _), sl in zip(model.cuts, model.cut_slices, strict=True):
            centre = model.X[nodes].mean(axis=0)
            poses.append((centre, w[sl][:6], w[sl][6:]))
        poses.append((np.array([f.length, 0.0, 0.0]), w[model.body_slice], np.zeros(0)))
        row = []
        for (xp, pp, ep), (xq, pq, eq) in itertools.pairwise(poses):
            c, th = relative_pose(xp, pp, xq, pq)
            row.append(np.concatenate([c, th, ep, eq]))
        rows.append(row)
    return [np.array([r[k] for r in rows]) for k in range(len(rows[0]))], np.array(phi)
