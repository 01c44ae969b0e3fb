"""Euler parameters: rotation matrices and angular-velocity maps (paper Eqs. 12, 24, 25).

Euler parameters λ = (λ0, λ1, λ2, λ3), λ0 the scalar part, λ_v = (λ1, λ2, λ3) the
vector part.  Every function here is a polynomial in λ (no normalization), so it is
defined -- and its derivatives are exact -- off the unit sphere too; on the sphere
|λ| = 1 it is the usual rotation.

* R(λ) = (λ0² − λ_vᵀλ_v) I + 2 λ_v λ_vᵀ + 2 λ0 λ̃_v                       (Eq. 12; |λ|² R on
  the whole space is R of λ/|λ| times |λ|²);
* Λ(λ) of Eq. (25): spatial angular velocity ω = 2 Λ λ̇ (Eq. 24);
* Λ̄(λ): body angular velocity ω' = Rᵀω = 2 Λ̄ λ̇, with R(λ)ᵀ Λ(λ) = |λ|² Λ̄(λ);
* Λ(λ) λ = Λ̄(λ) λ = 0 and Λ Λᵀ = Λ̄ Λ̄ᵀ = |λ|² I, so ½ Λᵀ is a basis of the tangent
  space of the unit sphere and λ̇ = ½ Λᵀ ω on it.
"""

from __future__ import annotations

import numpy as np


def _as_lambda(lam) -> np.ndarray:
    lam = np.asarray(lam, dtype=float)
    if lam.shape != (4,):
        raise ValueError(f"Euler parameters must have shape (4,), got {lam.shape}")
    return lam


def skew(a) -> np.ndarray:
    """The cross-product matrix ã of a 3-vector: ã b = a × b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def conjugate(lam) -> np.ndarray:
    """The conjugate (λ0, −λ_v): R(conjugate(λ)) = R(λ)ᵀ."""
    lam = _as_lambda(lam)
    return np.array([lam[0], -lam[1], -lam[2], -lam[3]])


def rotation_matrix(lam) -> np.ndarray:
    """R(λ) = (λ0² − λ_vᵀλ_v) I + 2 λ_v λ_vᵀ + 2 λ0 λ̃_v (Eq. 12), shape (3, 3)."""
    lam = _as_lambda(lam)
    l0, v = lam[0], lam[1:]
    return (l0 * l0 - v @ v) * np.eye(3) + 2.0 * np.outer(v, v) + 2.0 * l0 * skew(v)


def lambda_matrix(lam) -> np.ndarray:
    """Λ(λ) of Eq. (25), shape (3, 4): spatial angular velocity ω = 2 Λ λ̇."""
    l0, l1, l2, l3 = _as_lambda(lam)
    return np.array([[-l1, l0, -l3, l2],
                     [-l2, l3, l0, -l1],
                     [-l3, -l2, l1, l0]])


def lambda_bar_matrix(lam) -> np.ndarray:
    """Λ̄(λ), shape (3, 4): body-frame angular velocity ω' = Rᵀ ω = 2 Λ̄ λ̇.

    R(λ)ᵀ Λ(λ) = |λ|² Λ̄(λ); Λ̄ is bilinear-antisymmetric: Λ̄(a) b = −Λ̄(b) a.
    """
    l0, l1, l2, l3 = _as_lambda(lam)
    return np.array([[-l1, l0, l3, -l2],
                     [-l2, -l3, l0, l1],
                     [-l3, l2, -l1, l0]])


def rotate_jacobian(lam, a) -> np.ndarray:
    """∂(R(λ) a)/∂λ for a constant 3-vector a, shape (3, 4).

    From R a = (λ0² − λ_v·λ_v) a + 2 λ_v (λ_v·a) + 2 λ0 λ_v × a:
    column 0 is 2 (λ0 a + λ_v × a), columns 1-3 are
    2 ((λ_v·a) I + λ_v aᵀ − a λ_vᵀ − λ0 ã).  The result is linear in λ.
    """
    lam = _as_lambda(lam)
    a0, a1, a2 = np.asarray(a, dtype=float)
    l0, v0, v1, v2 = lam
    va = v0 * a0 + v1 * a1 + v2 * a2
    return 2.0 * np.array([
        [l0 * a0 + v1 * a2 - v2 * a1, va, v0 * a1 - a0 * v1 + l0 * a2,
         v0 * a2 - a0 * v2 - l0 * a1],
        [l0 * a1 + v2 * a0 - v0 * a2, v1 * a0 - a1 * v0 - l0 * a2, va,
         v1 * a2 - a1 * v2 + l0 * a0],
        [l0 * a2 + v0 * a1 - v1 * a0, v2 * a0 - a2 * v0 + l0 * a1,
         v2 * a1 - a2 * v1 - l0 * a0, va]])


def rotate_hessian(a) -> np.ndarray:
    """∂²(R(λ) a)/∂λ², shape (3, 4, 4), constant and symmetric in the last two indices.

    Because :func:`rotate_jacobian` is linear in λ, the second derivative along λ_k is
    ``rotate_jacobian(e_k, a)``.
    """
    eye = np.eye(4)
    return np.stack([rotate_jacobian(eye[k], a) for k in range(4)], axis=2)


def rotation_matrix_rate(lam, lam_dot) -> np.ndarray:
    """Ṙ = Σ_k (∂R/∂λ_k) λ̇_k, shape (3, 3) (exact for any λ, λ̇)."""
    lam = _as_lambda(lam)
    lam_dot = _as_lambda(lam_dot)
    eye = np.eye(3)
    return np.column_stack([rotate_jacobian(lam, eye[j]) @ lam_dot for j in range(3)])


def compose(a, b) -> np.ndarray:
    """Euler parameters of the rotation R(a) R(b) (the quaternion product a ⊗ b)."""
    a, b = _as_lambda(a), _as_lambda(b)
    return np.concatenate([[a[0] * b[0] - a[1:] @ b[1:]],
                           a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])])


def from_axis_angle(axis, angle: float) -> np.ndarray:
    """Unit Euler parameters of a rotation ``angle`` [rad] about ``axis`` (any length > 0)."""
    axis = np.asarray(axis, dtype=float)
    n = np.linalg.norm(axis)
    if axis.shape != (3,) or not n > 0.0:
        raise ValueError(f"rotation axis must be a non-zero 3-vector, got {axis}")
    return np.concatenate([[np.cos(0.5 * angle)], np.sin(0.5 * angle) * axis / n])


def to_axis_angle(lam) -> tuple[np.ndarray, float]:
    """Unit axis and angle in [0, π] of the rotation R(λ/|λ|) (axis e_X for no rotation)."""
    lam = _as_lambda(lam)
    lam = lam / np.linalg.norm(lam)
    if lam[0] < 0.0:
        lam = -lam
    s = np.linalg.norm(lam[1:])
    if s < 1e-300:
        return np.array([1.0, 0.0, 0.0]), 0.0
    return lam[1:] / s, 2.0 * float(np.arctan2(s, lam[0]))


def from_rotation_matrix(R) -> np.ndarray:
    """Unit Euler parameters with λ0 ≥ 0 of a proper rotation matrix (Shepperd's method).

    Raises:
        ValueError: R is not 3×3 orthonormal with determinant +1 (tolerance 1e-8).
    """
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-8) \
            or np.linalg.det(R) < 0.0:
        raise ValueError("from_rotation_matrix needs a proper 3×3 rotation matrix")
    tr = np.trace(R)
    # the largest of 4λ0², 4λ_i² gives the best-conditioned square root
    cand = np.array([1.0 + tr, 1.0 + 2.0 * R[0, 0] - tr, 1.0 + 2.0 * R[1, 1] - tr,
                     1.0 + 2.0 * R[2, 2] - tr])
    k = int(np.argmax(cand))
    lam = np.empty(4)
    lam[k] = 0.5 * np.sqrt(cand[k])
    f = 0.25 / lam[k]
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])  # 4 λ0 λ_v
    if k == 0:
        lam[1:] = f * w
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        lam[0] = f * w[i]
        lam[1 + j] = f * (R[j, i] + R[i, j])
        lam[1 + m] = f * (R[m, i] + R[i, m])
    return lam if lam[0] >= 0.0 else -lam


def frame_from_axis(x_axis, y_hint=None) -> np.ndarray:
    """An orthonormal frame [ēX, ēY, ēZ] (columns) with ēX along ``x_axis``.

    ēY is ``y_hint`` made orthogonal to ēX; without a hint, the global unit vector
    along the smallest |component| of ēX is used (SPACAR's convention, notes §2a).

    Raises:
        ValueError: x_axis is zero or y_hint is (nearly) parallel to it.
    """
    x_axis = np.asarray(x_axis, dtype=float)
    n = np.linalg.norm(x_axis)
    if x_axis.shape != (3,) or not n > 0.0:
        raise ValueError(f"frame axis must be a non-zero 3-vector, got {x_axis}")
    ex = x_axis / n
    if y_hint is None:
        y = np.zeros(3)
        y[int(np.argmin(np.abs(ex)))] = 1.0
    else:
        y = np.asarray(y_hint, dtype=float)
        if y.shape != (3,):
            raise ValueError(f"y axis must be a 3-vector, got {y}")
    y_norm = np.linalg.norm(y)
    y = y - (y @ ex) * ex
    ny = np.linalg.norm(y)
    if not ny > 1e-8 * y_norm:
        raise ValueError(f"y axis {y_hint} is parallel to the frame axis {ex}")
    ey = y / ny
    return np.column_stack([ex, ey, np.cross(ex, ey)])


def tangent_basis(lam) -> np.ndarray:
    """½ Λ(λ)ᵀ, shape (4, 3): the tangent-space map λ̇ = ½ Λᵀ ω.

    It maps spatial angular velocities onto the tangent space of the unit sphere at λ
    (its columns are orthogonal to λ).
    """
    return 0.5 * lambda_matrix(lam).T


# ------------------------------------------------- batched forms (leading element axis)
def rotation_matrices(lam: np.ndarray) -> np.ndarray:
    """R(λ) of Eq. (12) for many λ, (n, 4) -> (n, 3, 3)."""
    l0, v = lam[:, 0], lam[:, 1:]
    R = 2.0 * v[:, :, None] * v[:, None, :]
    R += ((l0 * l0 - np.einsum("ni,ni->n", v, v))[:, None, None] * np.eye(3))
    R += 2.0 * l0[:, None, None] * skews(v)
    return R


def rotation_rates(lam: np.ndarray, lam_dot: np.ndarray) -> np.ndarray:
    """Ṙ for many (λ, λ̇), (n, 4) each -> (n, 3, 3): the polarization of Eq. (12)."""
    l0, v, d0, dv = lam[:, 0], lam[:, 1:], lam_dot[:, 0], lam_dot[:, 1:]
    R = 2.0 * (dv[:, :, None] * v[:, None, :] + v[:, :, None] * dv[:, None, :])
    R += (2.0 * (l0 * d0 - np.einsum("ni,ni->n", v, dv)))[:, None, None] * np.eye(3)
    R += 2.0 * (d0[:, None, None] * skews(v) + l0[:, None, None] * skews(dv))
    return R


def skews(a: np.ndarray) -> np.ndarray:
    """ã for many 3-vectors, (n, 3) -> (n, 3, 3)."""
    out = np.zeros((*a.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -a[..., 2], a[..., 1]
    out[..., 1, 0], out[..., 1, 2] = a[..., 2], -a[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -a[..., 1], a[..., 0]
    return out


def lambda_bar_matrices(lam: np.ndarray) -> np.ndarray:
    """Λ̄(λ) for many λ, (n, 4) -> (n, 3, 4)."""
    out = np.empty((lam.shape[0], 3, 4))
    for row, (signs, cols) in enumerate(_LAMBDA_BAR_PATTERN):
        out[:, row, :] = lam[:, cols] * signs
    return out


#: Λ̄ row k = signs * λ[cols] (from :func:`lambda_bar_matrix`).
_LAMBDA_BAR_PATTERN = (
    (np.array([-1.0, 1.0, 1.0, -1.0]), [1, 0, 3, 2]),
    (np.array([-1.0, -1.0, 1.0, 1.0]), [2, 3, 0, 1]),
    (np.array([-1.0, 1.0, -1.0, 1.0]), [3, 2, 1, 0]),
)


def rotate_jacobians(lam: np.ndarray, a: np.ndarray) -> np.ndarray:
    """∂(R(λ) a)/∂λ for many (λ, a), (n, 4) and (n, 3) -> (n, 3, 4) (:func:`rotate_jacobian`)."""
    l0, v = lam[:, 0], lam[:, 1:]
    va = np.einsum("ni,ni->n", v, a)
    out = np.empty((lam.shape[0], 3, 4))
    out[:, :, 0] = l0[:, None] * a + crosses(v, a)
    out[:, :, 1:] = va[:, None, None] * np.eye(3) + v[:, :, None] * a[:, None, :] \
        - a[:, :, None] * v[:, None, :] - l0[:, None, None] * skews(a)
    return 2.0 * out


def crosses(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a × b for (n, 3) arrays (a third of the cost of np.cross on a few rows)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
