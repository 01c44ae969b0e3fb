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
from dynamics.rotations import rotate_hessian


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

    A body vector is evaluated through its constant second derivative H_c = ∂²(Rc)/∂λ²:
    since R(λ)c is a homogeneous quadratic in λ, ∂(Rc)/∂λ = H_c λ and R(λ)c = ½ (H_c λ) λ.

    Args:
        vectors: the distinct vectors used.
        pairs: (i, j) indices into ``vectors`` of every primitive q_k.
        n_x: length of the element coordinate vector.

    Attributes:
        left, right: (k,) indices into ``vectors`` of the two factors of every q_k.
        body: indices of the body vectors in ``vectors``; ``chords`` those of the chords.
        hessians: (n_body, 3, 4, 4) the constant H_c of every body vector.
        lambda_index: (n_body, 4) the coordinates λ of the node carrying each body vector.
        chord_jacobian: (n_v, 3, n_x) the constant Jacobians of the chords (zero rows
            for the body vectors).
    """

    def __init__(self, vectors, pairs, n_x: int):
        self.vectors = tuple(vectors)
        self.pairs = tuple((int(i), int(j)) for i, j in pairs)
        self.n_x = n_x
        self.left = np.array([i for i, _ in self.pairs], dtype=int)
        self.right = np.array([j for _, j in self.pairs], dtype=int)
        self.body = np.array([k for k, v in enumerate(self.vectors)
                               if isinstance(v, BodyVector)], dtype=int)
        self.chords = [k for k, v in enumerate(self.vectors) if isinstance(v, Chord)]
        body = [self.vectors[k] for k in self.body]
        self.hessians = np.array([rotate_hessian(np.asarray(v.c, float)) for v in body])
        self.lambda_index = np.array([np.arange(NODE_SIZE * v.node + 3, NODE_SIZE * v.node + 7)
                                    for v in body], dtype=int).reshape(len(body), 4)
        self.chord_jacobian = np.zeros((len(self.vectors), 3, n_x))
        for k in self.chords:
            v = self.vectors[k]
            self.chord_jacobian[k, :, NODE_SIZE * v.p:NODE_SIZE * v.p + 3] = -np.eye(3)
            self.chord_jacobian[k, :, NODE_SIZE * v.q:NODE_SIZE * v.q + 3] = np.eye(3)

    def vectors_at(self, x: np.ndarray, with_jacobian: bool = True):
        """Values (n_v, 3) and, if asked, Jacobians (n_v, 3, n_x) of every vector at x."""
        vals = np.empty((len(self.vectors), 3))
        lams = x[self.lambda_index]
        jl = np.einsum("vijk,vk->vij", self.hessians, lams)         # ∂(Rc)/∂λ, (n_body, 3, 4)
        vals[self.body] = 0.5 * np.einsum("vij,vj->vi", jl, lams)
        for k in self.chords:
            v = self.vectors[k]
            sq, sp = NODE_SIZE * v.q, NODE_SIZE * v.p
            vals[k] = x[sq:sq + 3] - x[sp:sp + 3]
        if not with_jacobian:
            return vals, None
        jacs = self.chord_jacobian.copy()
        for n, k in enumerate(self.body):
            jacs[k][:, self.lambda_index[n]] = jl[n]
        return vals, jacs

    def values(self, x: np.ndarray) -> np.ndarray:
        """Primitives q (k,)."""
        vals, _ = self.vectors_at(x, with_jacobian=False)
        return np.einsum("ki,ki->k", vals[self.left], vals[self.right])

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Primitives q (k,) and their Jacobian Q = ∂q/∂x (k, n_x)."""
        vals, jacs = self.vectors_at(x)
        vi, vj = vals[self.left], vals[self.right]
        q = np.einsum("ki,ki->k", vi, vj)
        Q = np.einsum("ki,kix->kx", vj, jacs[self.left]) + np.einsum("ki,kix->kx", vi,
                                                                     jacs[self.right])
        return q, Q

    def weighted_hessian(self, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Σ_k w_k ∂²q_k/∂x², shape (n_x, n_x)."""
        vals, jacs = self.vectors_at(x)
        cross = np.einsum("k,kix,kiy->xy", w, jacs[self.left], jacs[self.right])
        out = cross + cross.T
        # Σ_k w_k (w·∂²u + u·∂²w): the partner of every vector, weighted
        partner = np.zeros((len(self.vectors), 3))
        np.add.at(partner, self.left, w[:, None] * vals[self.right])
        np.add.at(partner, self.right, w[:, None] * vals[self.left])
        blocks = np.einsum("vi,vijk->vjk", partner[self.body], self.hessians)
        for n in range(len(self.body)):
            idx = self.lambda_index[n]
            out[np.ix_(idx, idx)] += blocks[n]
        return out


@dataclass(frozen=True)
class ScalarMap:
    """g = φ(q) at one point: values (n,), φ,q (n, k) and φ,qq (n, k, k) (None: not asked)."""

    value: np.ndarray
    grad: np.ndarray
    hess: np.ndarray | None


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
