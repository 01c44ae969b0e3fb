"""Hinge element: exact angle, misalignment strains, invariance, derivatives, spherical joint."""

import numpy as np
import pytest
from element_checks import (
    fd_jacobian,
    random_unit_lambda,
    reference_x,
    rigid_motion,
)

from dynamics import rotations as rot
from dynamics.elements.hinge import Hinge

RNG = np.random.default_rng(7)
AXIS = np.array([0.3, -0.4, 0.85])


def hinge_x(lam_p, lam_q):
    x = reference_x(np.zeros((2, 3)))
    x[3:7], x[10:14] = lam_p, lam_q
    return x


@pytest.mark.parametrize("theta", [0.0, 0.3, -1.2, 2.0, 3.1, -3.1])
def test_angle_is_exact_and_misalignment_zero_for_rotation_about_axis(theta):
    h = Hinge((0, 1), AXIS)
    common = random_unit_lambda(RNG)
    # R_q = R_c R_axis(θ): q turned by θ about the hinge axis carried by p
    x = hinge_x(common, rot.compose(common, rot.from_axis_angle(AXIS, theta)))
    assert np.allclose(h.strains(x), [theta, 0.0, 0.0], atol=1e-13)


def test_coincident_triads_give_zero_and_common_rotation_invariance():
    h = Hinge((0, 1), AXIS, y_axis=[1.0, 0.0, 0.0])
    common = random_unit_lambda(RNG)
    assert np.allclose(h.strains(hinge_x(common, common)), 0.0, atol=1e-14)
    lp, lq = random_unit_lambda(RNG), random_unit_lambda(RNG)
    e = h.strains(hinge_x(lp, lq))
    c = random_unit_lambda(RNG)
    e_moved = h.strains(rigid_motion(hinge_x(lp, lq), 2, np.array([1.0, 2, 3]), c))
    assert np.allclose(e, e_moved, atol=1e-13)


def test_misalignment_strains_are_the_small_rotations_about_ey_ez():
    h = Hinge((0, 1), AXIS)
    ey, ez = h.R0[:, 1], h.R0[:, 2]
    psi = 1e-4
    for k, axis in ((1, ey), (2, ez)):
        e = h.strains(hinge_x(np.array([1.0, 0, 0, 0]), rot.from_axis_angle(axis, psi)))
        expected = np.zeros(3)
        expected[k] = np.sin(psi)
        assert np.allclose(e, expected, atol=1e-12)


@pytest.mark.parametrize("on_sphere", [True, False])
def test_jacobian_and_hessian_by_finite_differences(on_sphere):
    h = Hinge((0, 1), AXIS)
    lp = rot.from_axis_angle([1, 2, 0.5], 0.4)
    lq = rot.compose(lp, rot.from_axis_angle(AXIS + np.array([0.1, 0, 0.05]), 1.3))
    x = hinge_x(lp, lq)
    if not on_sphere:
        x[3:7] *= 1.2
        x[10:14] *= 0.9
    J = h.strain_jacobian(x)
    assert np.allclose(J, fd_jacobian(h.strains, x), atol=1e-8)
    assert not J[:, :3].any() and not J[:, 7:10].any()   # positions unused
    s = np.array([0.7, -1.3, 0.4])
    H = h.strain_hessian(x, s)
    assert np.allclose(H, fd_jacobian(lambda y: s @ h.strain_jacobian(y), x), atol=1e-7)
    assert np.allclose(H, H.T, atol=1e-12)


def test_three_hinges_in_series_form_a_spherical_joint():
    """Intrinsic X-Y-Z angles (a, b, c) are recovered exactly by hinges x, y, z (Sect. 5.1)."""
    a, b, c = 0.7, -1.1, 2.4
    hx, hy, hz = Hinge((0, 1), [1, 0, 0]), Hinge((1, 2), [0, 1, 0]), Hinge((2, 3), [0, 0, 1])
    l0 = np.array([1.0, 0, 0, 0])
    l1 = rot.from_axis_angle([1, 0, 0], a)
    l2 = rot.compose(l1, rot.from_axis_angle([0, 1, 0], b))
    l3 = rot.compose(l2, rot.from_axis_angle([0, 0, 1], c))
    got = [hx.strains(hinge_x(l0, l1)), hy.strains(hinge_x(l1, l2)), hz.strains(hinge_x(l2, l3))]
    assert np.allclose(np.array(got), [[a, 0, 0], [b, 0, 0], [c, 0, 0]], atol=1e-13)
    # and the end orientation equals Rx(a) Ry(b) Rz(c)
    Rx, Ry, Rz = (rot.rotation_matrix(rot.from_axis_angle(e, t))
                  for e, t in zip(np.eye(3), (a, b, c), strict=True))
    assert np.allclose(rot.rotation_matrix(l3), Rx @ Ry @ Rz, atol=1e-14)


def test_stiffness():
    assert Hinge((0, 1), AXIS).stiffness() is None
    assert np.allclose(Hinge((0, 1), AXIS, stiffness=2.5).stiffness(), 2.5 * np.eye(3))
