"""A section's energy written through its second-order elongation ε1* (issue 17 item 2).

The first-order ε1 = l − l0 of Eq. (14b) is the chord of the section: bending shortens it
without stretching the section (ε1 ∝ M² on the flexure's path), so the energy ½ eᵀ S e
puts an axial force S₁₁ ε1 of hundreds of newtons into a bent section that carries none.
As the SPACAR beam does with its second-order elongation, the energy here is that of the
stretch

    ε1* = ε1 + ½ eᵀ A e,       ẽ = e + ½ (eᵀ A e) u1       (u1: the coordinate ε1),

    U(e) = Ũ(ẽ(e)),   Ũ(ẽ) = ½ ẽᵀ S ẽ + (1/6) C̃ ẽ³ + (1/24) Q̃ ẽ⁴,

with A (k × k, symmetric) the section's own geometric stiffness per unit axial force,
measured on its nonlinear solid at a pure stretch e = ±δ u1 (:func:`elongation_matrix`), and
C̃, Q̃ the remaining (soft) terms fitted as before, but to the samples carried over to ẽ
(:func:`to_stretch`).  ½ ẽᵀ S ẽ is a polynomial of degree 4 in e, so U stays of the form
½ eᵀ S e + (1/6) C e³ + (1/24) Q e⁴ of the file item (schema 1.1, no contract change);
:func:`expand` gives its C and Q, exact for the ε1* part, truncated after degree 4 for
the C̃, Q̃ part (its dropped terms are of degree 5 and higher, products of the soft C̃ with
eᵀAe).

With Ũ(ẽ) the reactions are σ = Jᵀ σ̃ and the Hessian ∂²U/∂e² = Jᵀ H̃ J + σ̃₁ A, J = ∂ẽ/∂e =
I + u1 (A e)ᵀ, σ̃ = ∂Ũ/∂ẽ, H̃ = ∂²Ũ/∂ẽ²: the axial force σ̃₁ = σ₁ enters the bending and twist
stiffness only through σ₁ A (as the geometric stiffness of a stretched beam), and the
large S₁₁ (A e)(A e)ᵀ parts of ∂²U/∂e² cancel exactly when ε1 is condensed out.

Pure NumPy.
"""

from __future__ import annotations

import numpy as np

from cases.flexure.higher_order_fit import symmetrize

#: Index of ε1 in e.
AXIAL = 0


def elongation_matrix(S: np.ndarray, delta: float, h_plus: np.ndarray,
                      h_minus: np.ndarray) -> np.ndarray:
    """A from the Hessians of the solid at e = +δ u1 and e = −δ u1.

    For the energy ½ ẽᵀ S ẽ, the Hessian at e = δ u1 is S + δ (S₁₁ A + a s1ᵀ + s1 aᵀ) + O(δ²)
    with a = A u1 and s1 = S u1; M = (H₊ − H₋)/(2δ) determines a (first its ε1 entry,
    a₁ = M₁₁ / (3 S₁₁), then a = (M u1 − s1 a₁) / (2 S₁₁)) and then A.
    """
    M = (np.asarray(h_plus, float) - np.asarray(h_minus, float)) / (2.0 * delta)
    M = 0.5 * (M + M.T)
    s1 = np.asarray(S, float)[:, AXIAL]
    s11 = s1[AXIAL]
    a = (M[:, AXIAL] - s1 * M[AXIAL, AXIAL] / (3.0 * s11)) / (2.0 * s11)
    A = (M - np.outer(a, s1) - np.outer(s1, a)) / s11
    return 0.5 * (A + A.T)


def stretch(A: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ẽ(e) and J = ∂ẽ/∂e = I + u1 (A e)ᵀ."""
    e = np.asarray(e, float)
    Ae = A @ e
    et = e.copy()
    et[AXIAL] += 0.5 * e @ Ae
    J = np.eye(len(e))
    J[AXIAL] += Ae
    return et, J


def to_stretch(A: np.ndarray, e: np.ndarray, sigma: np.ndarray, hessian: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The samples (e, σ, ∂²U/∂e²), rows of a batch, carried over to (ẽ, σ̃, H̃) of Ũ.

    σ̃ = J⁻ᵀ σ and H̃ = J⁻ᵀ (∂²U/∂e² − σ̃₁ A) J⁻¹ (module docstring): exact.
    """
    out_e, out_s, out_h = [], [], []
    for ei, si, hi in zip(np.atleast_2d(e), np.atleast_2d(sigma), np.asarray(hessian),
                          strict=True):
        et, J = stretch(A, ei)
        Ji = np.linalg.inv(J)
        st = Ji.T @ si
        ht = Ji.T @ (hi - st[AXIAL] * A) @ Ji
        out_e.append(et)
        out_s.append(st)
        out_h.append(0.5 * (ht + ht.T))
    return np.array(out_e), np.array(out_s), np.array(out_h)


def expand(S: np.ndarray, A: np.ndarray, C_t: np.ndarray, Q_t: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    """C and Q in e of U(e) = Ũ(ẽ(e)), to degree 4 (module docstring).

    ½ ẽᵀ S ẽ = ½ eᵀ S e + ½ (eᵀAe)(s1ᵀe) + ⅛ S₁₁ (eᵀAe)²  →  C = 3 sym(A ⊗ s1),
    Q = 3 S₁₁ sym(A ⊗ A); (1/6) C̃ ẽ³ adds C̃ and, at degree 4, ¼ C̃(u1, e, e)(eᵀAe) →
    6 sym(C̃(u1) ⊗ A); (1/24) Q̃ ẽ⁴ adds Q̃.
    """
    s1 = np.asarray(S, float)[:, AXIAL]
    C = 3.0 * symmetrize(np.einsum("ij,k->ijk", A, s1)) + C_t
    Q = 3.0 * S[AXIAL, AXIAL] * symmetrize(np.einsum("ij,kl->ijkl", A, A)) \
        + 6.0 * symmetrize(np.einsum("ij,kl->ijkl", C_t[AXIAL], A)) + Q_t
    return symmetrize(C), symmetrize(Q)


def fit_stretch(S: np.ndarray, A: np.ndarray, e: np.ndarray, sigma: np.ndarray,
                hessian: np.ndarray, n_directions: int = 1, weight: float = 100.0
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """C and Q in e of the section energy U(e) = Ũ(ẽ(e)) from samples (e, σ, ∂²U/∂e²).

    The samples go over to ẽ (:func:`to_stretch`); the remaining terms C̃, Q̃ act on the
    coordinates other than ε1 (the stretch ε1* keeps the quadratic energy only: on the
    flexure's path it stays ≈ 0, so no sample sees its higher terms, and a remaining term
    in ε1 would come back as a large axial force through ε1 − ε1*).  They are fitted by
    :func:`~cases.flexure.higher_order_fit.fit_symmetric` on the principal directions of the
    samples' ẽ in those coordinates (after the stretch is removed, the flexure's path
    is one-dimensional there: one direction).

    Returns:
        C, Q (:func:`expand`), the plane D̃ (k − 1, n) and the fit residual.
    """
    from cases.flexure import higher_order_fit as hf

    et, st, ht = to_stretch(A, e, sigma, hessian)
    rest = np.arange(len(S)) != AXIAL
    Sr = S[np.ix_(rest, rest)]
    Gr = st[:, rest] - np.outer(et[:, AXIAL], S[rest, AXIAL])  # σ̃ less its S ẽ1 part
    D, _ = hf.directions(Sr, et[:, rest], n_directions)
    cr, qr, residual = hf.fit_symmetric(Sr, D, et[:, rest] @ Sr @ D,
                                        ht[:, rest][:, :, rest], Gr, weight)
    k = len(S)
    C_t, Q_t = np.zeros((k,) * 3), np.zeros((k,) * 4)
    C_t[np.ix_(rest, rest, rest)] = cr
    Q_t[np.ix_(rest, rest, rest, rest)] = qr
    C, Q = expand(S, A, C_t, Q_t)
    return C, Q, D, residual
