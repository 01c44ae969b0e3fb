"""Shared checks for element tests: rigid motions and finite differences."""

import numpy as np

from dynamics import rotations as rot
from dynamics.elements.base import NODE_SIZE


def random_unit_lambda(rng):
    v = rng.normal(size=4)
    return v / np.linalg.norm(v)


def reference_x(positions, n_eta=0):
    """x_e with the given node positions, λ = (1, 0, 0, 0) and η̄ = 0."""
    parts = [np.concatenate([p, [1.0, 0.0, 0.0, 0.0]]) for p in np.asarray(positions, float)]
    return np.concatenate([*parts, np.zeros(n_eta)])


def rigid_motion(x, n_nodes, t, lam):
    """Apply r -> t + R(lam) r, λ -> lam ⊗ λ to every node of x_e (η̄ untouched)."""
    y = np.array(x, float)
    R = rot.rotation_matrix(lam)
    for i in range(n_nodes):
        s = NODE_SIZE * i
        y[s:s + 3] = t + R @ x[s:s + 3]
        y[s + 3:s + 7] = rot.compose(lam, x[s + 3:s + 7])
    return y


def perturb_rotation(x, node, omega):
    """Rotate node `node` of x_e by the rotation vector omega (spatial, left-multiplied)."""
    y = np.array(x, float)
    s = NODE_SIZE * node + 3
    ang = np.linalg.norm(omega)
    if ang > 0:
        y[s:s + 4] = rot.compose(rot.from_axis_angle(omega, ang), y[s:s + 4])
    return y


def fd_jacobian(f, x, h=1e-6):
    cols = []
    for i in range(len(x)):
        e = np.zeros(len(x))
        e[i] = h
        cols.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.array(cols).T


def kinetic_energy(elem, x, xd):
    return 0.5 * xd @ elem.mass_matrix(x) @ xd


def lagrange_h(elem, x, xd, h=1e-6):
    """h = Ṁẋ − ∂T/∂x by central differences (Lagrange's equations)."""
    Md = (elem.mass_matrix(x + h * xd) - elem.mass_matrix(x - h * xd)) / (2 * h)
    dT = fd_jacobian(lambda y: np.array([kinetic_energy(elem, y, xd)]), x, h)[0]
    return Md @ xd - dT


def assert_close(a, b, rel, what):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(np.abs(b).max(), 1e-300)
    err = np.abs(a - b).max() / scale
    assert err < rel, f"{what}: relative error {err:.2e} ≥ {rel:.0e}"


def local_deformation_state(elem, mu_e, base=None):
    """x_e with p at rest and the six μ̄_e = (u_X^q, φ_X^q, φ_Y^p, φ_Y^q, φ_Z^p, φ_Z^q)
    applied in the element frame R0 (Eq. 6c); ``base`` = (t, λ) adds a rigid motion."""
    R0, l0 = elem.R0, elem.l0
    mu = np.zeros(12)
    mu[[6, 9, 4, 10, 5, 11]] = mu_e
    x = reference_x([np.zeros(3), l0 * R0[:, 0]], elem.n_eta)
    x[7:10] += R0 @ mu[6:9]
    for node, phi in ((0, mu[3:6]), (1, mu[9:12])):
        x = perturb_rotation(x, node, R0 @ phi)
    if base is not None:
        x = rigid_motion(x, 2, *base)
    return x
