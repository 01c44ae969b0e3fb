"""The plane fit of cubic and quartic energy terms (cases.flexure.higher_order_fit).

Reference: a random quartic energy U = ½eᵀSe + Ce³/6 + Qe⁴/24; its Hessians and gradients
sampled on a plane e = D s must give back, after the fit and the completion, a fully
symmetric C', Q' with the same Hessian, gradient and energy everywhere on the plane (and
not off it, where the samples see nothing).
"""

import numpy as np
import pytest

from cases.flexure import higher_order_fit as hf


@pytest.fixture()
def quartic():
    rng = np.random.default_rng(1)
    k, n = 8, 2
    a = rng.normal(size=(k, k))
    S = a @ a.T + k * np.eye(k)
    C = hf.symmetrize(rng.normal(size=(k,) * 3))
    Q = hf.symmetrize(rng.normal(size=(k,) * 4))
    D, _ = hf.directions(S, rng.normal(size=(5, k)), n)
    s = rng.uniform(-1, 1, size=(12, n))
    return rng, S, C, Q, D, s


@pytest.mark.parametrize("with_gradients", [False, True])
def test_a_quartic_is_recovered_on_its_plane(quartic, with_gradients):
    rng, S, C, Q, D, s = quartic
    H = np.array([hf.hessian(S, C, Q, D @ x) for x in s])
    G = np.array([hf.gradient(S, C, Q, D @ x) for x in s])
    fit = hf.fit_derivatives(S, D, s, H, G, 100.0) if with_gradients \
        else hf.fit_hessians(S, s, H)
    assert fit.residual < 1e-12
    C2, Q2 = hf.complete(S, D, fit)
    for T in (C2, Q2):
        assert np.abs(T - np.swapaxes(T, 0, 1)).max() < 1e-12 * np.abs(T).max()
        assert np.abs(T - np.swapaxes(T, 0, T.ndim - 1)).max() < 1e-12 * np.abs(T).max()
    for x in rng.uniform(-1, 1, size=(3, D.shape[1])):
        e = D @ x
        np.testing.assert_allclose(hf.hessian(S, C2, Q2, e), hf.hessian(S, C, Q, e), atol=1e-10)
        np.testing.assert_allclose(hf.gradient(S, C2, Q2, e), hf.gradient(S, C, Q, e), atol=1e-10)
        assert hf.energy(S, C2, Q2, e) == pytest.approx(hf.energy(S, C, Q, e), rel=1e-12)
    off = rng.normal(size=len(S))
    assert np.abs(hf.hessian(S, C2, Q2, off) - hf.hessian(S, C, Q, off)).max() > 1e-3


def test_directions_span_a_planar_path(quartic):
    rng, S, _, _, D, _ = quartic
    path = rng.normal(size=(10, 2)) @ D.T
    d, sv = hf.directions(S, path, 2)
    assert sv[2] < 1e-12 * sv[0]
    np.testing.assert_allclose(d.T @ S @ d, np.eye(2), atol=1e-12)


def test_symmetric_fit_recovers_a_quartic_on_its_plane(quartic):
    """fit_symmetric (the symmetric entries of C and Q as the unknowns, Hessians and
    gradients jointly) gives back the quartic on its plane."""
    rng, S, C, Q, D, s = quartic
    H = np.array([hf.hessian(S, C, Q, D @ x) for x in s])
    G = np.array([hf.gradient(S, C, Q, D @ x) for x in s])
    C2, Q2, residual = hf.fit_symmetric(S, D, s, H, G, 100.0)
    assert residual < 1e-10
    for x in rng.uniform(-1, 1, size=(3, D.shape[1])):
        e = D @ x
        np.testing.assert_allclose(hf.hessian(S, C2, Q2, e), hf.hessian(S, C, Q, e), atol=1e-9)
        np.testing.assert_allclose(hf.gradient(S, C2, Q2, e), hf.gradient(S, C, Q, e), atol=1e-9)
