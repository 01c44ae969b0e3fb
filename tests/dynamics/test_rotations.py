"""Euler-parameter functions: orthonormality, round trips, velocity maps, derivatives."""

import numpy as np
import pytest

from dynamics import rotations as rot

RNG = np.random.default_rng(20261214)
UNIT_LAMBDAS = [v / np.linalg.norm(v) for v in RNG.normal(size=(8, 4))]


@pytest.mark.parametrize("lam", UNIT_LAMBDAS)
def test_rotation_matrix_is_proper_orthonormal(lam):
    R = rot.rotation_matrix(lam)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)


def test_axis_angle_is_right_handed():
    # 90° about z maps e_x to e_y
    R = rot.rotation_matrix(rot.from_axis_angle([0, 0, 2.0], np.pi / 2))
    assert np.allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    axis, angle = rot.to_axis_angle(rot.from_axis_angle([1, 2, 3], 2.5))
    assert angle == pytest.approx(2.5)
    assert np.allclose(axis, np.array([1, 2, 3]) / np.sqrt(14))


def test_rotation_matrix_matches_rodrigues_formula():
    n, th = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]), 1.9
    K = rot.skew(n)
    rodrigues = np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K
    assert np.allclose(rot.rotation_matrix(rot.from_axis_angle(n, th)), rodrigues, atol=1e-14)


@pytest.mark.parametrize("lam", UNIT_LAMBDAS)
def test_round_trip_matrix_parameters(lam):
    back = rot.from_rotation_matrix(rot.rotation_matrix(lam))
    assert np.allclose(back, lam * np.sign(lam[0]), atol=1e-13)
    assert np.linalg.norm(back) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("angle", [0.0, 1e-9, np.pi - 1e-9, np.pi])
def test_round_trip_near_singular_angles(angle):
    for axis in np.eye(3):
        lam = rot.from_axis_angle(axis + 0.1, angle)
        R = rot.rotation_matrix(lam)
        assert np.allclose(rot.rotation_matrix(rot.from_rotation_matrix(R)), R, atol=1e-13)


def test_from_rotation_matrix_rejects_reflections():
    with pytest.raises(ValueError, match="proper"):
        rot.from_rotation_matrix(np.diag([1.0, 1.0, -1.0]))


@pytest.mark.parametrize("lam", UNIT_LAMBDAS)
def test_velocity_maps(lam):
    L, Lb, R = rot.lambda_matrix(lam), rot.lambda_bar_matrix(lam), rot.rotation_matrix(lam)
    assert np.allclose(L @ lam, 0.0, atol=1e-15)
    assert np.allclose(Lb @ lam, 0.0, atol=1e-15)
    assert np.allclose(R.T @ L, Lb, atol=1e-14)
    assert np.allclose(L @ L.T, np.eye(3), atol=1e-14)
    # ω = 2Λλ̇ is the axial vector of Ṙ Rᵀ for a tangent λ̇
    lam_dot = rot.tangent_basis(lam) @ RNG.normal(size=3)
    assert lam @ lam_dot == pytest.approx(0.0, abs=1e-14)
    W = rot.rotation_matrix_rate(lam, lam_dot) @ R.T
    omega = 2.0 * L @ lam_dot
    assert np.allclose(W, rot.skew(omega), atol=1e-13)


def test_velocity_maps_off_the_sphere():
    lam = 1.7 * UNIT_LAMBDAS[0]
    assert np.allclose(rot.rotation_matrix(lam).T @ rot.lambda_matrix(lam),
                       (lam @ lam) * rot.lambda_bar_matrix(lam), atol=1e-13)


@pytest.mark.parametrize("lam", [*UNIT_LAMBDAS[:3], np.array([0.4, -1.2, 0.3, 0.9])])
def test_rotate_jacobian_and_hessian_by_finite_differences(lam):
    a = np.array([0.7, -1.1, 0.4])
    h = 1e-6
    eye = np.eye(4)
    fd = np.column_stack([(rot.rotation_matrix(lam + h * e) @ a
                           - rot.rotation_matrix(lam - h * e) @ a) / (2 * h) for e in eye])
    assert np.allclose(rot.rotate_jacobian(lam, a), fd, rtol=0, atol=1e-9)
    fd2 = np.stack([(rot.rotate_jacobian(lam + h * e, a)
                     - rot.rotate_jacobian(lam - h * e, a)) / (2 * h) for e in eye], axis=2)
    H = rot.rotate_hessian(a)
    assert np.allclose(H, fd2, rtol=0, atol=1e-8)
    assert np.allclose(H, H.transpose(0, 2, 1))


def test_frame_from_axis():
    F = rot.frame_from_axis([0, 0, 3.0], y_hint=[1.0, 1.0, 5.0])
    assert np.allclose(F.T @ F, np.eye(3), atol=1e-15)
    assert np.allclose(F[:, 0], [0, 0, 1])
    assert np.allclose(F[:, 1], np.array([1, 1, 0]) / np.sqrt(2))
    default = rot.frame_from_axis([1.0, 0.2, 0.1])
    assert default[:, 1] @ [0, 0, 1] > 0.99  # smallest |component| is z
    with pytest.raises(ValueError, match="parallel"):
        rot.frame_from_axis([1.0, 0, 0], y_hint=[2.0, 0, 0])


def test_compose_is_matrix_product():
    a, b = UNIT_LAMBDAS[0], UNIT_LAMBDAS[1]
    assert np.allclose(rot.rotation_matrix(rot.compose(a, b)),
                       rot.rotation_matrix(a) @ rot.rotation_matrix(b), atol=1e-14)
    assert np.allclose(rot.compose(a, rot.conjugate(a)), [1, 0, 0, 0], atol=1e-15)
