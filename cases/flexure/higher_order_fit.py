"""Cubic and quartic strain-energy terms from condensed Hessians sampled on a load plane.

The energy of a section in its coordinates e = (ε, η̄) is modelled as (issue 17 item 2)

    U(e) = ½ eᵀ S e + (1/6) C_ijk e_i e_j e_k + (1/24) Q_ijkl e_i e_j e_k e_l,

so its Hessian is H(e) = S + C·e + ½ Q:ee.  The samples lie in the span of a few load
directions D = [d_1 … d_n] (e = D s): there H(Ds) = S + Σ_a s_a A_a + ½ Σ_ab s_a s_b B_ab
with A_a = C(d_a, ·, ·) and B_ab = Q(d_a, d_b, ·, ·).  Each entry of H is fitted by least
squares in the monomials of s (:func:`fit_hessians`).  The full symmetric C and Q follow in
the basis [D, N] with N the S-orthogonal complement of D: the entries of C with at least one
index in D and of Q with at least two are the fitted ones (averaged over the index
positions, which makes them fully symmetric), the others, which no sample on the plane can
see, are zero (:func:`complete`).  Along the plane the model then has exactly the fitted
Hessian, and its gradient S e + ½ C:ee + (1/6) Q:eee is the fit's integral, which the
validation compares with the measured reactions.

Pure NumPy; the samples come from :mod:`cases.flexure.higher_order`.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import scipy.linalg as sla


def energy(S, C, Q, e) -> float:
    """U(e) of the polynomial energy."""
    e = np.asarray(e, float)
    return float(0.5 * e @ S @ e + np.einsum("ijk,i,j,k->", C, e, e, e) / 6.0
                 + np.einsum("ijkl,i,j,k,l->", Q, e, e, e, e) / 24.0)


def gradient(S, C, Q, e) -> np.ndarray:
    """σ = ∂U/∂e = S e + ½ C:ee + (1/6) Q:eee."""
    e = np.asarray(e, float)
    return S @ e + 0.5 * np.einsum("ijk,j,k->i", C, e, e) \
        + np.einsum("ijkl,j,k,l->i", Q, e, e, e) / 6.0


def hessian(S, C, Q, e) -> np.ndarray:
    """∂²U/∂e² = S + C·e + ½ Q:ee."""
    e = np.asarray(e, float)
    return S + np.einsum("ijk,k->ij", C, e) + 0.5 * np.einsum("ijkl,k,l->ij", Q, e, e)


def directions(S: np.ndarray, path: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The n principal load directions of the path points (rows of ``path``) in the energy norm.

    Returns:
        D (k × n), columns of unit energy ‖d‖_S = 1, and all singular values of the path
        in that norm (their decay says how many directions the path needs).
    """
    L = np.linalg.cholesky(S)
    _, sv, vt = np.linalg.svd(np.asarray(path, float) @ L, full_matrices=False)
    d = sla.solve_triangular(L.T, vt[:n].T, lower=False)
    return d, sv


def monomials(s: np.ndarray) -> np.ndarray:
    """Design rows of the Hessian model: s_a, then ½ s_a² and s_a s_b (a < b) per pair."""
    s = np.atleast_2d(np.asarray(s, float))
    cols = [s[:, a] for a in range(s.shape[1])]
    for a, b in itertools.combinations_with_replacement(range(s.shape[1]), 2):
        cols.append((0.5 if a == b else 1.0) * s[:, a] * s[:, b])
    return np.stack(cols, axis=1)


@dataclasses.dataclass(frozen=True)
class PlaneFit:
    """The fitted Hessian on the plane e = D s.

    Attributes:
        A: (n, k, k) the C(d_a, ·, ·).
        B: (n, n, k, k) the Q(d_a, d_b, ·, ·), symmetric in (a, b).
        residual: largest fit residual over the samples, relative to the largest
            |H − S| of the samples (both in the energy-scaled entries L⁻¹ H L⁻ᵀ).
    """

    A: np.ndarray
    B: np.ndarray
    residual: float


def fit_hessians(S: np.ndarray, s: np.ndarray, H: np.ndarray) -> PlaneFit:
    """Least-squares fit of H(Ds) − S by the monomials of s (one fit per entry)."""
    s = np.atleast_2d(np.asarray(s, float))
    n, k = s.shape[1], S.shape[0]
    delta = np.asarray(H, float) - S
    X = monomials(s)
    coef, *_ = np.linalg.lstsq(X, delta.reshape(len(s), -1), rcond=None)
    coef = coef.reshape(-1, k, k)
    A = coef[:n]
    B = np.empty((n, n, k, k))
    for c, (a, b) in enumerate(itertools.combinations_with_replacement(range(n), 2), start=n):
        B[a, b] = B[b, a] = coef[c]
    rel = (X @ coef.reshape(coef.shape[0], -1)).reshape(delta.shape) - delta
    Li = sla.solve_triangular(np.linalg.cholesky(S), np.eye(k), lower=True)
    res = np.abs(np.einsum("ij,njk,lk->nil", Li, rel, Li)).max()
    ref = np.abs(np.einsum("ij,njk,lk->nil", Li, delta, Li)).max()
    return PlaneFit(0.5 * (A + A.transpose(0, 2, 1)), 0.5 * (B + B.transpose(0, 1, 3, 2)),
                    float(res / ref) if ref > 0 else 0.0)


@dataclasses.dataclass(frozen=True)
class Shortening:
    """ẽ = e + q(e) u₁ with q = ½ eᵀ P e: ε1 made the second-order elongation of notes §2a.

    q = (2ε3² + ε3ε4 + 2ε4² + 2ε5² + ε5ε6 + 2ε6²) / (30 l0), the chord shortening of a
    section bent by cubic lateral deflections (:mod:`dynamics.elements.beam_strains`).  In
    ẽ the large axial stiffness no longer couples to the bending through the chord, so the
    remaining energy is much closer to quadratic; :meth:`to_e` expands the energy back into
    a quartic in e.

    Attributes:
        P: (k, k) the symmetric matrix of q, nonzero in the (ε3, ε4) and (ε5, ε6) blocks.
    """

    P: np.ndarray

    @classmethod
    def of(cls, l0: float, k: int) -> Shortening:
        """The map for a section of length l0 and k coordinates (ε first)."""
        P = np.zeros((k, k))
        block = np.array([[4.0, 1.0], [1.0, 4.0]]) / (30.0 * l0)
        for i in (2, 4):
            P[i:i + 2, i:i + 2] = block
        return cls(P)

    def forward(self, e, gradient, hessian):
        """ẽ, ∂U/∂ẽ and ∂²U/∂ẽ² from e, ∂U/∂e and ∂²U/∂e²."""
        e = np.asarray(e, float)
        J = np.eye(len(e))
        J[0] += self.P @ e
        et = e.copy()
        et[0] += 0.5 * e @ self.P @ e
        g = np.linalg.solve(J.T, gradient)
        Ji = np.linalg.inv(J)
        return et, g, Ji.T @ (hessian - g[0] * self.P) @ Ji

    def to_e(self, S, Ct, Qt) -> tuple[np.ndarray, np.ndarray]:
        """C and Q in e of U = ½ ẽᵀSẽ + C̃ẽ³/6 + Q̃ẽ⁴/24, terms of degree > 4 dropped.

        ½ ẽᵀSẽ is exactly ½ eᵀSe + ½ (eᵀPe)(S₁·e) + ⅛ S₁₁ (eᵀPe)²; C̃ẽ³/6 adds
        ¼ (eᵀPe)(eᵀC̃₁e) to the quartic.
        """
        P = self.P
        C = Ct + 3.0 * symmetrize(np.einsum("ij,k->ijk", P, S[0]))
        Q = Qt + 3.0 * S[0, 0] * symmetrize(np.einsum("ij,kl->ijkl", P, P)) \
            + 6.0 * symmetrize(np.einsum("ij,kl->ijkl", P, Ct[0]))
        return symmetrize(C), symmetrize(Q)


def _symmetric_fill(blocks: np.ndarray, n: int, k: int) -> np.ndarray:
    """The symmetric tensor whose entries with the leading indices of ``blocks`` (< n) are known.

    ``blocks`` has m leading axes of length n and two trailing of length k; the tensor is of
    order m + 2.  Every entry with at least m indices below n is the mean of its estimates
    over the index positions; the others are zero.
    """
    m = blocks.ndim - 2
    order = m + 2
    full, mask = np.zeros((k,) * order), np.zeros((k,) * order)
    full[(slice(0, n),) * m] = blocks
    mask[(slice(0, n),) * m] = 1.0
    total, count = np.zeros_like(full), np.zeros_like(full)
    for perm in itertools.permutations(range(order)):
        total += np.transpose(full, perm)
        count += np.transpose(mask, perm)
    return np.divide(total, count, out=np.zeros_like(total), where=count > 0)


def complete(S: np.ndarray, D: np.ndarray, fit: PlaneFit) -> tuple[np.ndarray, np.ndarray]:
    """Fully symmetric C (k, k, k) and Q (k, k, k, k) in e from the plane fit (module docstring)."""
    k, n = D.shape
    basis = np.hstack([D, sla.null_space(D.T @ S)])
    inv = np.linalg.inv(basis)
    az = np.einsum("ip,aij,jq->apq", basis, fit.A, basis)
    bz = np.einsum("ip,abij,jq->abpq", basis, fit.B, basis)
    cz = _symmetric_fill(az, n, k)
    qz = _symmetric_fill(bz, n, k)
    C = np.einsum("pqr,pi,qj,rk->ijk", cz, inv, inv, inv, optimize=True)
    Q = np.einsum("pqrs,pi,qj,rk,sl->ijkl", qz, inv, inv, inv, inv, optimize=True)
    return symmetrize(C), symmetrize(Q)


def symmetrize(T: np.ndarray) -> np.ndarray:
    """The mean of T over all permutations of its indices (removes round-off asymmetry)."""
    perms = list(itertools.permutations(range(T.ndim)))
    return sum(np.transpose(T, p) for p in perms) / len(perms)
