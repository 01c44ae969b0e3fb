"""The six deformation coordinates of a two-node element (Eq. 14b).

Optionally with the second-order terms of notes §2a.

With l = |r^q − r^p|, e_l = (r^q − r^p)/l and the triads of Eq. (12),

    ε1 = l − l0,              ε2 = l0 (e_z^p·e_y^q − e_y^p·e_z^q)/2,
    ε3 = −l0 e_l·e_z^p,       ε4 =  l0 e_l·e_z^q,
    ε5 =  l0 e_l·e_y^p,       ε6 = −l0 e_l·e_y^q.                       (14b)

Second-order (Jonker–Meijaard type) terms, for cubic lateral deflections in the chord
frame:

    ε1* = ε1 + (2ε3² + ε3ε4 + 2ε4² + 2ε5² + ε5ε6 + 2ε6²)/(30 l0)     (arc-length elongation)
    ε2* = ε2 + (ε4ε5 − ε3ε6)/l0                                      (l0 × material twist)

The primitives are q = (d·d, e_z^p·e_y^q, e_y^p·e_z^q, d·e_z^p, d·e_z^q, d·e_y^p,
d·e_y^q), d = r^q − r^p; see :mod:`dynamics.elements.kinematics`.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.kinematics import BodyVector, Chord, DotProducts, ScalarMap

#: Sign c_i of ε_i = c_i l0 (d·e)/l for i = 3..6, with e = e_z^p, e_z^q, e_y^p, e_y^q.
_BENDING_SIGN = np.array([-1.0, 1.0, 1.0, -1.0])
_C_BEND = np.array([[2.0, 0.5], [0.5, 2.0]])


def beam_primitives(R0: np.ndarray, n_x: int = 14) -> DotProducts:
    """The 7 primitives of Eq. (14b) for element nodes p = 0, q = 1 and frame R0."""
    R0 = np.asarray(R0, float)
    ey, ez = tuple(R0[:, 1]), tuple(R0[:, 2])
    vectors = (Chord(0, 1), BodyVector(0, ey), BodyVector(0, ez),
               BodyVector(1, ey), BodyVector(1, ez))
    pairs = ((0, 0), (2, 3), (1, 4), (0, 2), (0, 4), (0, 1), (0, 3))
    return DotProducts(vectors, pairs, n_x)


def first_order_map(q: np.ndarray, l0, hessian: bool = True) -> ScalarMap:
    """ε(q) of Eq. (14b) with ∂ε/∂q and (with ``hessian``, else None) ∂²ε/∂q².

    ``q`` may carry leading batch axes (…, 7), with ``l0`` a scalar or of shape (…);
    the results then have the same leading axes (one element per batch entry).
    """
    q = np.asarray(q, float)
    batch = q.shape[:-1]
    l0 = np.broadcast_to(np.asarray(l0, float), batch)
    ell = np.sqrt(q[..., 0])
    val = np.empty((*batch, 6))
    grad = np.zeros((*batch, 6, 7))
    val[..., 0] = ell - l0
    grad[..., 0, 0] = 0.5 / ell
    val[..., 1] = 0.5 * l0 * (q[..., 1] - q[..., 2])
    grad[..., 1, 1], grad[..., 1, 2] = 0.5 * l0, -0.5 * l0
    c = _BENDING_SIGN * l0[..., None]
    e1 = ell[..., None]
    k = np.arange(3, 7)
    i = np.arange(2, 6)
    val[..., 2:] = c * q[..., 3:] / e1
    grad[..., i, k] = c / e1
    grad[..., i, 0] = -0.5 * c * q[..., 3:] / e1**3
    if not hessian:
        return ScalarMap(val, grad, None)
    hess = np.zeros((*batch, 6, 7, 7))
    hess[..., 0, 0, 0] = -0.25 / ell**3
    hess[..., i, k, 0] = hess[..., i, 0, k] = -0.5 * c / e1**3
    hess[..., i, 0, 0] = 0.75 * c * q[..., 3:] / e1**5
    return ScalarMap(val, grad, hess)


def second_order_terms(eps: np.ndarray, l0, hessian: bool = True) -> ScalarMap:
    """ε* = ψ(ε) (notes §2a) with ∂ψ/∂ε (6, 6) and the constant ∂²ψ/∂ε² (6, 6, 6).

    Batch axes as in :func:`first_order_map`; without ``hessian`` ``hess`` is None.
    """
    eps = np.asarray(eps, float)
    batch = eps.shape[:-1]
    l0 = np.broadcast_to(np.asarray(l0, float), batch)
    val = eps.copy()
    grad = np.broadcast_to(np.eye(6), (*batch, 6, 6)).copy()
    f = 1.0 / (30.0 * l0)
    for b in (slice(2, 4), slice(4, 6)):
        e = eps[..., b]
        ce = e @ _C_BEND
        val[..., 0] += f * np.einsum("...i,...i->...", ce, e)
        grad[..., 0, b] = 2.0 * f[..., None] * ce
    val[..., 1] += (eps[..., 3] * eps[..., 4] - eps[..., 2] * eps[..., 5]) / l0
    grad[..., 1, 2:6] = np.stack([-eps[..., 5], eps[..., 4], eps[..., 3], -eps[..., 2]],
                                 axis=-1) / l0[..., None]
    if not hessian:
        return ScalarMap(val, grad, None)
    hess = np.zeros((*batch, 6, 6, 6))
    for b in (slice(2, 4), slice(4, 6)):
        hess[..., 0, b, b] = 2.0 * f[..., None, None] * _C_BEND
    hess[..., 1, 3, 4] = hess[..., 1, 4, 3] = 1.0 / l0
    hess[..., 1, 2, 5] = hess[..., 1, 5, 2] = -1.0 / l0
    return ScalarMap(val, grad, hess)


def strain_map(q: np.ndarray, l0, second_order: bool, hessian: bool = True) -> ScalarMap:
    """ε(q) or ε*(q) with derivatives (chain rule through :func:`second_order_terms`).

    Without ``hessian`` the second derivatives are left out (``hess`` is None).
    """
    m = first_order_map(q, l0, hessian)
    if not second_order:
        return m
    s = second_order_terms(m.value, l0, hessian)
    grad = s.grad @ m.grad
    if not hessian:
        return ScalarMap(s.value, grad, None)
    hess = np.einsum("...ij,...jab->...iab", s.grad, m.hess) \
        + np.einsum("...ijk,...ja,...kb->...iab", s.hess, m.grad, m.grad)
    return ScalarMap(s.value, grad, hess)
