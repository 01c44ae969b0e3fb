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


def fit_derivatives(S: np.ndarray, D: np.ndarray, s: np.ndarray, H: np.ndarray,
                    G: np.ndarray, weight: float = 1.0) -> PlaneFit:
    """Joint least-squares fit of the Hessians H and the reactions G on the plane e = D s.

    In the energy-scaled coordinates ê = Lᵀe (S = L Lᵀ) every entry of H − S and of
    σ − S e is an equation in the unknown rows of A_a, B_ab (the monomials of
    :func:`monomials` for H; for σ, ½ Σ s_a s_b A_a d_b + (1/6) Σ s_a s_b s_c B_ab d_c).  The
    reaction equations get ``weight`` / max|s|.  Unlike the Hessians alone, this holds the
    reactions on the path (e.g. the axial force of the bent section, which sets the stress
    stiffening of its bending).
    """
    s = np.atleast_2d(np.asarray(s, float))
    n, k = s.shape[1], S.shape[0]
    L = np.linalg.cholesky(S)
    Li = np.linalg.inv(L)
    Dh = L.T @ D
    Hh = np.einsum("ij,njk,lk->nil", Li, np.asarray(H, float), Li) - np.eye(k)
    Gh = (np.asarray(G, float) - s @ D.T @ S) @ Li.T
    pairs = list(itertools.combinations_with_replacement(range(n), 2))
    mono = monomials(s)                                      # (N, n_m)
    nm = mono.shape[1]
    lam = weight / np.abs(s).max()
    w = np.zeros((len(s), nm, k))                            # σ design per unknown block
    for a in range(n):
        w[:, a] = 0.5 * s[:, a, None] * (s @ Dh.T)
    for c, (a, b) in enumerate(pairs, start=n):
        w[:, c] = (1.0 if a == b else 2.0) / 6.0 * (s[:, a] * s[:, b])[:, None] * (s @ Dh.T)
    X = np.vstack([np.kron(mono, np.eye(k)), lam * w.reshape(len(s), nm * k)])
    coef = np.empty((k, nm, k))
    for i in range(k):
        y = np.concatenate([Hh[:, i, :].ravel(), lam * Gh[:, i]])
        coef[i] = np.linalg.lstsq(X, y, rcond=None)[0].reshape(nm, k)
    blocks = np.einsum("ai,icj,bj->cab", L, coef, L)        # back to e: L X̂ Lᵀ
    A = blocks[:n]
    B = np.empty((n, n, k, k))
    for c, (a, b) in enumerate(pairs, start=n):
        B[a, b] = B[b, a] = blocks[c]
    res = np.abs(np.einsum("nc,icj->nij", mono, coef) - Hh).max() / max(np.abs(Hh).max(), 1e-300)
    return PlaneFit(0.5 * (A + A.transpose(0, 2, 1)), 0.5 * (B + B.transpose(0, 1, 3, 2)),
                    float(res))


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


def s_orthonormal_basis(S: np.ndarray, D: np.ndarray) -> np.ndarray:
    """[D, N]: D (S-orthonormal columns) completed by an S-orthonormal basis N of its complement."""
    N = sla.null_space(D.T @ S)
    N = N @ np.linalg.inv(np.linalg.cholesky(N.T @ S @ N)).T
    return np.hstack([D, N])


def plane_unknowns(k: int, n: int) -> list[tuple[int, ...]]:
    """The entries of C and Q (index multisets in the basis [D, N]) that the plane sees.

    C with at least one index below n (a direction of the plane), Q with at least two.
    """
    out = []
    for order, need in ((3, 1), (4, 2)):
        out += [m for m in itertools.combinations_with_replacement(range(k), order)
                if sum(i < n for i in m) >= need]
    return out


def _plane_design(s: np.ndarray, k: int, unknowns) -> tuple[np.ndarray, np.ndarray]:
    """Per unknown: its part of the Hessian (upper triangle) and of σ at the samples z = (s, 0).

    H(z) − I = C(·, ·, z) + ½ Q(·, ·, z, z) and σ(z) − z = ½ C(·, z, z) + (1/6) Q(·, z, z, z),
    summed over the distinct orderings of each unknown's indices.
    """
    n, ns = s.shape[1], len(s)
    upper = {pq: i for i, pq in enumerate(itertools.combinations_with_replacement(range(k), 2))}
    XH = np.zeros((ns, len(upper), len(unknowns)))
    XG = np.zeros((ns, k, len(unknowns)))
    for u, m in enumerate(unknowns):
        fH, fG = (1.0, 0.5) if len(m) == 3 else (0.5, 1.0 / 6.0)
        for perm in set(itertools.permutations(m)):
            if perm[0] <= perm[1] and all(i < n for i in perm[2:]):
                XH[:, upper[perm[:2]], u] += fH * np.prod(s[:, list(perm[2:])], axis=1)
            if all(i < n for i in perm[1:]):
                XG[:, perm[0], u] += fG * np.prod(s[:, list(perm[1:])], axis=1)
    return XH, XG


def fit_symmetric(S: np.ndarray, D: np.ndarray, s: np.ndarray, H: np.ndarray, G: np.ndarray,
                  weight: float = 1.0) -> tuple[np.ndarray, np.ndarray, float]:
    """C and Q, fully symmetric from the start, by least squares on the Hessians and reactions.

    In the S-orthonormal basis [D, N] (:func:`s_orthonormal_basis`) the unknowns are the
    entries the plane sees (:func:`plane_unknowns`), each once; the equations are the
    upper triangles of H − S and the reactions σ − S e at the samples e = D s, the
    reactions weighted by ``weight`` / max|s|.  Unlike :func:`fit_derivatives` (one fit per
    row, symmetrized afterwards) the fitted reactions are those of the returned C and Q.

    Returns:
        C, Q in e, and the largest Hessian residual relative to the largest |H − S|.
    """
    s = np.atleast_2d(np.asarray(s, float))
    k = len(S)
    B = s_orthonormal_basis(S, D)
    Bi = np.linalg.inv(B)
    unknowns = plane_unknowns(k, D.shape[1])
    XH, XG = _plane_design(s, k, unknowns)
    rows, cols = np.triu_indices(k)  # the order of combinations_with_replacement
    yH = (np.einsum("ip,nij,jq->npq", B, np.asarray(H, float), B) - np.eye(k))[:, rows, cols]
    yG = (np.asarray(G, float) - s @ D.T @ S) @ B
    lam = weight / np.abs(s).max()
    X = np.vstack([XH.reshape(-1, len(unknowns)), lam * XG.reshape(-1, len(unknowns))])
    coef = np.linalg.lstsq(X, np.concatenate([yH.ravel(), lam * yG.ravel()]), rcond=None)[0]
    cz, qz = np.zeros((k,) * 3), np.zeros((k,) * 4)
    for value, m in zip(coef, unknowns, strict=True):
        for perm in set(itertools.permutations(m)):
            (cz if len(m) == 3 else qz)[perm] = value
    C = np.einsum("pqr,pi,qj,rk->ijk", cz, Bi, Bi, Bi, optimize=True)
    Q = np.einsum("pqrs,pi,qj,rk,sl->ijkl", qz, Bi, Bi, Bi, Bi, optimize=True)
    residual = np.abs(XH.reshape(-1, len(unknowns)) @ coef - yH.ravel()).max()
    return symmetrize(C), symmetrize(Q), float(residual / max(np.abs(yH).max(), 1e-300))
