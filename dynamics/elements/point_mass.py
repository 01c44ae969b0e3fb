"""A point mass with rotational inertia at one node.

    T = ½ m ṙᵀṙ + ½ ω'ᵀ J ω',     ω' = 2 Λ̄(λ) λ̇   (body-frame angular velocity)

so, with x_e = (r, λ),

    M = blockdiag(m I, 4 Λ̄ᵀ J Λ̄),     h = (0, 4 Λ̄(λ̇)ᵀ J ω'),

the quadratic velocity forces h = Ṁẋ − ∂T/∂x of Lagrange's equations (using
Λ̄(λ̇) λ̇ = 0 and ∂(Λ̄(λ) λ̇)/∂λ = −Λ̄(λ̇)), with ∂T/∂x = (0, −2 Λ̄(λ̇)ᵀ J ω').  J is
given in the node's body frame R(λ) (at λ = (1,0,0,0) the global frame).  Gravity:
f = (m g, 0), the gradient of V = −m g·r.  A point mass has no strains.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.base import Element
from dynamics.rotations import lambda_bar_matrix
from superelement.errors import ModelError


class PointMass(Element):
    """Mass m [kg] and rotational inertia J [kg m²] (3×3, body frame) at one node."""

    n_strain = 0
    uses_position = (True,)

    def __init__(self, node: int, mass: float, inertia=None):
        self.nodes = (int(node),)
        self.mass = float(mass)
        J = np.zeros((3, 3)) if inertia is None else np.array(inertia, float)
        if J.shape == (3,):
            J = np.diag(J)
        if not (np.isfinite(self.mass) and self.mass >= 0.0):
            raise ModelError(f"point mass at node {node}: mass must be ≥ 0, got {mass}")
        if J.shape != (3, 3) or not np.allclose(J, J.T) or np.linalg.eigvalsh(J).min() < 0:
            raise ModelError(f"point mass at node {node}: inertia must be a symmetric "
                             "positive semi-definite 3×3 matrix")
        self.inertia = J
        self._rotational = bool(np.any(J))   # J = 0: the λ rows and columns are zero

    def strains(self, x):  # noqa: D102
        return np.zeros(0)

    def strain_jacobian(self, x):  # noqa: D102
        return np.zeros((0, self.n_x))

    def strain_hessian(self, x, s):  # noqa: D102
        return np.zeros((self.n_x, self.n_x))

    def mass_matrix(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        M = np.zeros((7, 7))
        M[:3, :3] = self.mass * np.eye(3)
        if not self._rotational:
            return M
        Lb = lambda_bar_matrix(x[3:7])
        M[3:, 3:] = 4.0 * Lb.T @ self.inertia @ Lb
        return M

    def velocity_forces(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:  # noqa: D102
        h = np.zeros(7)
        if not self._rotational:
            return h
        omega = 2.0 * lambda_bar_matrix(x[3:7]) @ xd[3:7]
        h[3:] = 4.0 * lambda_bar_matrix(xd[3:7]).T @ self.inertia @ omega
        return h

    def kinetic_gradient(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:  # noqa: D102
        out = np.zeros(7)
        if not self._rotational:
            return out
        omega = 2.0 * lambda_bar_matrix(x[3:7]) @ xd[3:7]
        out[3:] = -2.0 * lambda_bar_matrix(xd[3:7]).T @ self.inertia @ omega
        return out

    def gravity_potential(self, x: np.ndarray, g: np.ndarray) -> float:  # noqa: D102
        return float(-self.mass * np.asarray(g, float) @ x[:3])

    def gravity_force(self, x: np.ndarray, g: np.ndarray) -> np.ndarray:  # noqa: D102
        f = np.zeros(7)
        f[:3] = self.mass * np.asarray(g, float)
        return f
