"""The energy in the second-order elongation (cases.flexure.elongation) and the symmetric fit.

References: an energy built as Ũ(ẽ) = ½ ẽᵀSẽ + (1/6) C̃ ẽ³ + (1/24) Q̃ ẽ⁴ with
ẽ = e + ½ (eᵀAe) u1 and C̃, Q̃ off ε1, differentiated exactly by the chain rule.  (The
symmetric plane fit is tested in test_flexure_higher_order_fit.py.)
"""

import numpy as np
import pytest

from cases.flexure import elongation as el
from cases.flexure import higher_order_fit as hf

K = 6


@pytest.fixture()
def model():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(K, K))
    S = a @ a.T + K * np.eye(K)
    S[0, 0] *= 1e4                      # a stiff axial coordinate, as the sections'
    S[0, 1:] = S[1:, 0] = 0.1 * S[0, 1:]
    A = hf.symmetrize(rng.normal(size=(K, K)))
    Ct, Qt = np.zeros((K,) * 3), np.zeros((K,) * 4)
    Ct[1:, 1:, 1:] = hf.symmetrize(rng.normal(size=(K - 1,) * 3))
    Qt[1:, 1:, 1:, 1:] = hf.symmetrize(rng.normal(size=(K - 1,) * 4))
    return rng, S, A, Ct, Qt


def _exact(S, A, Ct, Qt, e):
    """U(e) = Ũ(ẽ(e)), σ = Jᵀσ̃ and ∂²U/∂e² = JᵀH̃J + σ̃₁A."""
    et, J = el.stretch(A, e)
    st, ht = hf.gradient(S, Ct, Qt, et), hf.hessian(S, Ct, Qt, et)
    return hf.energy(S, Ct, Qt, et), J.T @ st, J.T @ ht @ J + st[0] * A


def test_quadratic_stretch_energy_is_a_quartic_in_e(model):
    rng, S, A, _, _ = model
    zero3, zero4 = np.zeros((K,) * 3), np.zeros((K,) * 4)
    C, Q = el.expand(S, A, zero3, zero4)
    for e in rng.normal(size=(4, K)):
        U, sigma, H = _exact(S, A, zero3, zero4, e)
        assert hf.energy(S, C, Q, e) == pytest.approx(U, rel=1e-12)
        np.testing.assert_allclose(hf.gradient(S, C, Q, e), sigma, rtol=1e-11,
                                   atol=1e-11 * np.abs(sigma).max())
        np.testing.assert_allclose(hf.hessian(S, C, Q, e), H, rtol=1e-11,
                                   atol=1e-11 * np.abs(H).max())


def test_elongation_matrix_from_a_pure_stretch_pair(model):
    _, S, A, Ct, Qt = model
    delta = 1e-5
    h = [_exact(S, A, Ct, Qt, sign * delta * np.eye(K)[0])[2] for sign in (1.0, -1.0)]
    np.testing.assert_allclose(el.elongation_matrix(S, delta, *h), A, rtol=0,
                               atol=1e-6 * np.abs(A).max())


def test_samples_carried_over_to_the_stretch_are_those_of_its_energy(model):
    rng, S, A, Ct, Qt = model
    e = 0.1 * rng.normal(size=(3, K))
    exact = [_exact(S, A, Ct, Qt, x) for x in e]
    et, st, ht = el.to_stretch(A, e, [x[1] for x in exact], [x[2] for x in exact])
    for x, s, h in zip(et, st, ht, strict=True):
        np.testing.assert_allclose(s, hf.gradient(S, Ct, Qt, x), atol=1e-10 * np.abs(s).max())
        np.testing.assert_allclose(h, hf.hessian(S, Ct, Qt, x), atol=1e-10 * np.abs(h).max())


def test_fit_stretch_recovers_the_energy_and_its_axial_reaction_on_a_line(model):
    rng, S, A, Ct, Qt = model
    d = rng.normal(size=K)
    d[0] = 0.0
    d /= np.sqrt(d @ S @ d)
    ts = np.linspace(-1.0, 1.0, 9) * 1e-2
    # the path: the line in the soft coordinates, ε1 such that the stretch is zero
    e = np.array([t * d for t in ts])
    e[:, 0] = -0.5 * np.einsum("ni,ij,nj->n", e, A, e)
    exact = [_exact(S, A, Ct, Qt, x) for x in e]
    C, Q, _, residual = el.fit_stretch(S, A, e, np.array([x[1] for x in exact]),
                                       np.array([x[2] for x in exact]))
    assert residual < 1e-6
    for x, (_, sigma, H) in zip(e, exact, strict=True):
        # equal up to the dropped terms of degree ≥ 5 (products of C̃ with eᵀAe ~ 1e-4)
        scale = S[0, 0] * np.abs(x).max() ** 2
        assert abs(hf.gradient(S, C, Q, x)[0] - sigma[0]) <= 1e-6 * scale
        np.testing.assert_allclose(hf.hessian(S, C, Q, x)[1:, 1:], H[1:, 1:], rtol=0,
                                   atol=1e-3 * np.abs(H[1:, 1:] - S[1:, 1:]).max() + 1e-12)
