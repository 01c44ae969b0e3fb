"""Dot products of nodal vectors and their exact first and second derivatives.

SPACAR's strains (Eq. 14b, the hinge of notes §2b) are functions of a few scalar
*primitives* q_k = u·w, where u and w are

* the chord d = r^q − r^p (linear in x), or
* a body-fixed vector R(λ^n) c of node n, with c a constant column of R0
  (quadratic in λ^n; see :mod:`dynamics.rotations`).

:class:`DotProducts` evaluates q, ∂q/∂x and Σ_k w_k ∂²q_k/∂x² for an element
coordinate vector x_e = (r^1, λ^1, r^2, λ^2, …).  An element then only supplies the
scalar map g = φ(q) with its derivatives, and :func:`chain` composes them:

    ∂g/∂x = φ,q Q,        Σ_i s_i ∂²g_i/∂x² = Σ_k (sᵀφ,q)_k ∂²q_k/∂x² + Qᵀ (Σ_i s_i φ_i,qq) Q.

All formulas are exact polynomials in λ, valid off the unit sphere, so they agree
with finite differences in every direction of x_e.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynamics.elements.base import NODE_SIZE
from dynamics.rotations import rotate_hessian, rotate_jacobian, rotation_matrix


@dataclass(frozen=True)
class Chord:
    """d = r^q − r^p between element nodes ``p`` and ``q`` (slots in x_e)."""

    p: int = 0
    q: int = 1


@dataclass(frozen=True)
class BodyVector:
    """R(λ^node) c, carried by the rotation of element node ``node``.

    c holds the global components of the vector at λ = (1, 0, 0, 0).
    """

    node: int
    c: tuple[float, float, float]


class DotProducts:
    """A fixed list of dot products u_k·w_k of :class:`Chord` / :class:`BodyVector` s.

    Args:
        vectors: the distinct vectors used.
        pairs: (i, j) indices into ``vectors`` of every primitive q_k.
        n_x: length of the element coordinate vector.
    """

    def __init__(self, vectors, pairs, n_x: int):
        self.vectors = tuple(vectors)
        self.pairs = tuple((int(i), int(j)) for i, j in pairs)
        self.n_x = n_x
        self._hess = [rotate_hessian(np.asarray(v.c, float)) if isinstance(v, BodyVector)
                      else None for v in self.vectors]
        self._chord_jac = []
        for v in self.vectors:
            jac = np.zeros((3, n_x))
            if isinstance(v, Chord):
                jac[:, NODE_SIZE * v.p:NODE_SIZE * v.p + 3] = -np.eye(3)
                jac[:, NODE_SIZE * v.q:NODE_SIZE * v.q + 3] = np.eye(3)
            self._chord_jac.append(jac)

    def _lam(self, x, node):
        return x[NODE_SIZE * node + 3:NODE_SIZE * node + 7]

    def vectors_at(self, x: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Values (3,) and Jacobians (3, n_x) of every vector at x."""
        vals, jacs = [], []
        for v, jac0 in zip(self.vectors, self._chord_jac, strict=True):
            if isinstance(v, Chord):
                vals.append(x[NODE_SIZE * v.q:NODE_SIZE * v.q + 3]
                            - x[NODE_SIZE * v.p:NODE_SIZE * v.p + 3])
                jacs.append(jac0)
            else:
                lam = self._lam(x, v.node)
                vals.append(rotation_matrix(lam) @ np.asarray(v.c, float))
                jac = np.zeros((3, self.n_x))
                jac[:, NODE_SIZE * v.node + 3:NODE_SIZE * v.node + 7] = rotate_jacobian(lam, v.c)
                jacs.append(jac)
        return vals, jacs

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Primitives q (k,) and their Jacobian Q = ∂q/∂x (k, n_x)."""
        vals, jacs = self.vectors_at(x)
        q = np.array([vals[i] @ vals[j] for i, j in self.pairs])
        Q = np.array([vals[j] @ jacs[i] + vals[i] @ jacs[j] for i, j in self.pairs])
        return q, Q

    def weighted_hessian(self, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Σ_k w_k ∂²q_k/∂x², shape (n_x, n_x)."""
        vals, jacs = self.vectors_at(x)
        out = np.zeros((self.n_x, self.n_x))
        # weight of the second derivative of every vector, contracted with its partner
        partner = [np.zeros(3) for _ in self.vectors]
        for wk, (i, j) in zip(w, self.pairs, strict=True):
            if wk == 0.0:
                continue
            cross = wk * (jacs[i].T @ jacs[j])
            out += cross + cross.T
            partner[i] += wk * vals[j]
            partner[j] += wk * vals[i]
        for v, h, p in zip(self.vectors, self._hess, partner, strict=True):
            if h is not None and np.any(p):
                s = NODE_SIZE * v.node + 3
                out[s:s + 4, s:s + 4] += np.tensordot(p, h, axes=1)
        return out


@dataclass(frozen=True)
class ScalarMap:
    """g = φ(q) at one point: values (n,), φ,q (n, k) and φ,qq (n, k, k)."""

    value: np.ndarray
    grad: np.ndarray
    hess: np.ndarray


def chain(prims: DotProducts, phi, x: np.ndarray):
    """Compose primitives and a scalar map.

    Args:
        prims: the primitives of the element.
        phi: callable q -> :class:`ScalarMap`.
        x: element coordinates.

    Returns:
        (g, ∂g/∂x, hessian) where ``hessian(s)`` returns Σ_i s_i ∂²g_i/∂x².
    """
    q, Q = prims.evaluate(x)
    m = phi(q)

    def hessian(s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, float)
        outer = Q.T @ np.tensordot(s, m.hess, axes=1) @ Q
        return prims.weighted_hessian(x, s @ m.grad) + outer

    return m.value, m.grad @ Q, hessian
