"""Tiny elements for testing the model machinery independently of dynamics.elements.

* :class:`Truss`: one strain, the distance |r_q − r_p| (axial spring), lumped mass.
* :class:`RigidBody`: a node with mass m and body-frame inertia J, T = ½ m ṙ² + ½ ω'ᵀJω',
  ω' = 2Λ̄(λ)λ̇; h = 8 Λ̄(λ̇)ᵀ J Λ̄(λ) λ̇ (Lagrange's equations; derived in the docstring).
* :class:`Torsion`: relative rotation of two nodes about a fixed global axis (small-angle
  strain 2 (Λ(λ_p)λ_q)·a), used for rotational supports in tests.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.base import Element


def lambda_bar(lam):
    l0, l1, l2, l3 = lam
    return np.array([[-l1, l0, l3, -l2],
                     [-l2, -l3, l0, l1],
                     [-l3, l2, -l1, l0]])


def rotation(lam):
    l0, v = lam[0], np.asarray(lam[1:])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return (l0 * l0 - v @ v) * np.eye(3) + 2 * np.outer(v, v) + 2 * l0 * vx


class Truss(Element):
    """Axial spring between the positions of nodes p and q: g = |r_q − r_p|."""

    n_strain = 1

    def __init__(self, p, q, ea_over_l=None, mass=0.0):
        self.nodes = (p, q)
        self.uses_position = (True, True)
        self.k = ea_over_l
        self.m = mass

    def _d(self, x):
        return x[7:10] - x[0:3]

    def strains(self, x):
        return np.array([np.linalg.norm(self._d(x))])

    def strain_jacobian(self, x):
        d = self._d(x)
        e = d / np.linalg.norm(d)
        J = np.zeros((1, 14))
        J[0, 0:3], J[0, 7:10] = -e, e
        return J

    def strain_hessian(self, x, s):
        d = self._d(x)
        n = np.linalg.norm(d)
        e = d / n
        h = s[0] * (np.eye(3) - np.outer(e, e)) / n
        H = np.zeros((14, 14))
        for a, sa in ((0, -1), (7, 1)):
            for b, sb in ((0, -1), (7, 1)):
                H[a:a + 3, b:b + 3] = sa * sb * h
        return H

    def stiffness(self):
        return None if self.k is None else np.array([[self.k]])

    def mass_matrix(self, x):
        M = np.zeros((14, 14))
        M[0:3, 0:3] = M[7:10, 7:10] = 0.5 * self.m * np.eye(3)
        return M

    def gravity_force(self, x, g):
        f = np.zeros(14)
        f[0:3] = f[7:10] = 0.5 * self.m * np.asarray(g)
        return f


class RigidBody(Element):
    """Mass m at a node and inertia J (body frame); no strains."""

    n_strain = 0

    def __init__(self, node, mass, inertia):
        self.nodes = (node,)
        self.uses_position = (True,)
        self.m = mass
        self.J = np.asarray(inertia, float)

    def strains(self, x):
        return np.zeros(0)

    def strain_jacobian(self, x):
        return np.zeros((0, 7))

    def strain_hessian(self, x, s):
        return np.zeros((7, 7))

    def mass_matrix(self, x):
        M = np.zeros((7, 7))
        M[0:3, 0:3] = self.m * np.eye(3)
        Lb = lambda_bar(x[3:7])
        M[3:7, 3:7] = 4.0 * Lb.T @ self.J @ Lb
        return M

    def velocity_forces(self, x, xd):
        h = np.zeros(7)
        h[3:7] = 8.0 * lambda_bar(xd[3:7]).T @ self.J @ lambda_bar(x[3:7]) @ xd[3:7]
        return h

    def gravity_force(self, x, g):
        f = np.zeros(7)
        f[0:3] = self.m * np.asarray(g)
        return f

    def angular_momentum(self, x, xd):
        """Spatial angular momentum about the origin: m r × ṙ + R J ω'."""
        w_body = 2.0 * lambda_bar(x[3:7]) @ xd[3:7]
        return self.m * np.cross(x[0:3], xd[0:3]) + rotation(x[3:7]) @ self.J @ w_body


class Torsion(Element):
    """Rotation of node q relative to node p about global axes, small-angle: 3 strains
    g = 2 Λ̄(λ_p) λ_q-type relative rotation vector (exact for rotations about one axis up to
    sin). Here g = 2 * vector part of conj(λ_p) ⊗ λ_q (= 2 sin(θ/2) a)."""

    n_strain = 3

    def __init__(self, p, q, k):
        self.nodes = (p, q)
        self.uses_position = (False, False)
        self.k = k

    @staticmethod
    def _rel(x):
        return 2.0 * lambda_bar(x[3:7]) @ x[10:14]

    def strains(self, x):
        return self._rel(x)

    def strain_jacobian(self, x):
        J = np.zeros((3, 14))
        J[:, 10:14] = 2.0 * lambda_bar(x[3:7])
        J[:, 3:7] = np.column_stack([2.0 * lambda_bar(np.eye(4)[j]) @ x[10:14]
                                     for j in range(4)])
        return J

    def strain_hessian(self, x, s):
        H = np.zeros((14, 14))
        B = np.column_stack([2.0 * s @ lambda_bar(np.eye(4)[j]) for j in range(4)])
        H[10:14, 3:7] = B
        H[3:7, 10:14] = B.T
        return H

    def stiffness(self):
        return self.k * np.eye(3)
