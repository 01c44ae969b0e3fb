"""Point mass: kinetic energy, Lagrange's equations, gravity."""

import numpy as np
import pytest
from element_checks import assert_close, fd_jacobian, lagrange_h, random_unit_lambda

from dynamics import rotations as rot
from dynamics.elements.point_mass import PointMass

RNG = np.random.default_rng(3)
J = np.array([[2.0, 0.3, -0.1], [0.3, 1.5, 0.2], [-0.1, 0.2, 0.8]])


def state():
    lam = random_unit_lambda(RNG)
    x = np.concatenate([RNG.normal(size=3), lam])
    omega = RNG.normal(size=3)
    xd = np.concatenate([RNG.normal(size=3), rot.tangent_basis(lam) @ omega])
    return x, xd, omega


def test_kinetic_energy_is_translational_plus_rotational():
    pm = PointMass(0, 0.7, J)
    x, xd, omega = state()
    T = 0.5 * xd @ pm.mass_matrix(x) @ xd
    R = rot.rotation_matrix(x[3:])
    body = R.T @ omega
    assert T == pytest.approx(0.5 * 0.7 * xd[:3] @ xd[:3] + 0.5 * body @ J @ body, rel=1e-12)


def test_velocity_forces_satisfy_lagrange_equations():
    pm = PointMass(0, 0.7, J)
    for _ in range(3):
        x, xd, _ = state()
        assert_close(pm.velocity_forces(x, xd), lagrange_h(pm, x, xd), 1e-7, "h")


def test_velocity_forces_give_euler_equations():
    """Torque-free: ω'̇ = −J⁻¹ (ω' × J ω') from M λ̈ = −h projected on the sphere."""
    pm = PointMass(0, 1.0, J)
    x, xd, _ = state()
    lam, lam_d = x[3:], xd[3:]
    Lb = rot.lambda_bar_matrix(lam)
    # λ̈ = ½ Λ̄ᵀ ω̇' − |λ̇|² λ for a unit λ; solve 4Λ̄ᵀJΛ̄ λ̈ + h = ν λ (multiplier ν)
    M = pm.mass_matrix(x)[3:, 3:]
    h = pm.velocity_forces(x, xd)[3:]
    A = np.block([[M, -lam[:, None]], [lam[None, :], np.zeros((1, 1))]])
    sol = np.linalg.solve(A, np.concatenate([-h, [-lam_d @ lam_d]]))
    wb = 2 * Lb @ lam_d
    wb_dot = 2 * Lb @ sol[:4]   # Λ̄(λ̇) λ̇ = 0
    assert_close(wb_dot, -np.linalg.solve(J, np.cross(wb, J @ wb)), 1e-10, "Euler equations")


def test_gravity_is_gradient_of_potential():
    pm = PointMass(0, 0.7, J)
    x, _, _ = state()
    g = np.array([0.0, 0.0, -9.81])
    V = lambda y: np.array([-0.7 * g @ y[:3]])  # noqa: E731
    assert np.allclose(pm.gravity_force(x, g), -fd_jacobian(V, x)[0], atol=1e-9)
