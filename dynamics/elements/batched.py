"""Vectorized kinematics of many elements of one kind (the fast path of the assembly).

Elements whose strains are the same scalar map of the same dot-product primitives
(:mod:`dynamics.elements.kinematics`) differ only by constants: the body vectors c
(columns of their R0) and l0.  A :class:`StrainGroup` evaluates the strains g, the
Jacobians D = ∂g/∂x and the weighted Hessians Σ_i s_i ∂²g_i/∂x² of all of them at
once, with a leading element axis, instead of one Python call per element.  It uses
the very same scalar maps (:func:`~dynamics.elements.beam_strains.strain_map`,
the hinge map) as the per-element methods, so both paths agree to rounding
(``tests/dynamics/test_fast_paths.py``).

Groups cover the deformations ε (Eq. 14b) of every two-node element (beam, rigid
beam, superelement; the superelement's η̄ strains are linear and handled by the
assembly) and the hinge strains.  Any other element is evaluated per element.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynamics.elements.base import NODE_SIZE
from dynamics.elements.beam_strains import strain_map
from dynamics.elements.hinge import Hinge, hinge_map
from dynamics.elements.kinematics import BodyVector, Chord, DotProducts
from dynamics.elements.superelement import Superelement
from dynamics.elements.two_node import TwoNodeElement

#: Coordinates of the two nodes of a two-node element, x_e[:14].
N_NODAL = 2 * NODE_SIZE


class BatchedDotProducts:
    """The primitives of :class:`DotProducts` for n elements with equal structure.

    Args:
        prims: one DotProducts per element; same vectors (up to the constants c) and
            pairs, all vectors on the first ``n_x`` coordinates.
        n_x: coordinates per element used by the primitives.
    """

    def __init__(self, prims: list[DotProducts], n_x: int):
        first = prims[0]
        self.n_x = n_x
        self.pi, self.pj = first.left, first.right
        self.n_v = len(first.vectors)
        self.body = first.body
        self.lam_index = first.lambda_index
        self.chords = [(k, first.vectors[k]) for k in first.chords]
        self.H = np.stack([p.hessians for p in prims])            # (n, n_body, 3, 4, 4)
        jac0 = DotProducts(first.vectors, first.pairs, n_x).chord_jacobian
        self.jac0 = np.broadcast_to(jac0, (len(prims), self.n_v, 3, n_x))
        self.jac0_flat = jac0.reshape(self.n_v * 3, n_x)
        self.lam_select = np.zeros((len(self.body) * 4, n_x))
        self.lam_select[np.arange(len(self.body) * 4), self.lam_index.ravel()] = 1.0
        k = len(self.pi)
        self.Ai = np.zeros((k, self.n_v))
        self.Aj = np.zeros((k, self.n_v))
        self.Ai[np.arange(k), self.pi] = 1.0
        self.Aj[np.arange(k), self.pj] = 1.0

    def vectors(self, X: np.ndarray):
        """Values (n, n_v, 3) of every vector and ∂(Rc)/∂λ (n, n_body, 3, 4) of the body ones."""
        n = X.shape[0]
        vals = np.empty((n, self.n_v, 3))
        lams = X[:, self.lam_index]                            # (n, n_body, 4)
        jl = np.einsum("evijk,evk->evij", self.H, lams)
        vals[:, self.body] = 0.5 * np.einsum("evij,evj->evi", jl, lams)
        for k, v in self.chords:
            sq, sp = NODE_SIZE * v.q, NODE_SIZE * v.p
            vals[:, k] = X[:, sq:sq + 3] - X[:, sp:sp + 3]
        return vals, jl

    def vectors_at(self, X: np.ndarray):
        """Values (n, n_v, 3) and Jacobians (n, n_v, 3, n_x) of every vector."""
        vals, jl = self.vectors(X)
        jacs = self.jac0.copy()
        for m, k in enumerate(self.body):
            jacs[:, k, :, self.lam_index[m]] = jl[:, m].transpose(2, 0, 1)
        return vals, jacs

    def values(self, vals: np.ndarray) -> np.ndarray:
        """Primitives q (n, k) from the vectors of :meth:`vectors`."""
        return np.einsum("eki,eki->ek", vals[:, self.pi], vals[:, self.pj])

    def weighted_gradient(self, vals: np.ndarray, jl: np.ndarray, W: np.ndarray) -> np.ndarray:
        """Σ_k W_ek ∂q_k/∂x per element, (n, n_x), without forming ∂q/∂x.

        q_k = u·w gives Σ_k W_k (wᵀ ∂u/∂x + uᵀ ∂w/∂x): every vector's partners, weighted,
        times its own Jacobian (the constant chord one, or ∂(Rc)/∂λ on its node's λ).
        """
        partner = self.Ai.T @ (W[:, :, None] * vals[:, self.pj]) \
            + self.Aj.T @ (W[:, :, None] * vals[:, self.pi])      # (n, n_v, 3)
        n = W.shape[0]
        out = partner.reshape(n, -1) @ self.jac0_flat
        body = (partner[:, self.body, None, :] @ jl)[:, :, 0, :]  # (n, n_body, 4)
        out += body.reshape(n, -1) @ self.lam_select
        return out

    def evaluate(self, X: np.ndarray):
        """Q (n, k), Q = ∂q/∂x (n, k, n_x), and the vectors for the Hessian."""
        vals, jacs = self.vectors_at(X)
        vi, vj = vals[:, self.pi], vals[:, self.pj]
        q = np.einsum("eki,eki->ek", vi, vj)
        Q = np.einsum("eki,ekix->ekx", vj, jacs[:, self.pi]) \
            + np.einsum("eki,ekix->ekx", vi, jacs[:, self.pj])
        return q, Q, (vals, jacs)

    def weighted_hessian(self, cache, W: np.ndarray) -> np.ndarray:
        """Σ_k W_ek ∂²q_k/∂x² per element, (n, n_x, n_x) (batched matrix products)."""
        vals, jacs = cache
        n, k = W.shape
        Ji = (W[:, :, None, None] * jacs[:, self.pi]).reshape(n, 3 * k, self.n_x)
        cross = Ji.transpose(0, 2, 1) @ jacs[:, self.pj].reshape(n, 3 * k, self.n_x)
        out = cross + cross.transpose(0, 2, 1)
        partner = self.Ai.T @ (W[:, :, None] * vals[:, self.pj]) \
            + self.Aj.T @ (W[:, :, None] * vals[:, self.pi])      # (n, n_v, 3)
        nb = len(self.body)
        blocks = (partner[:, self.body, None, :] @ self.H.reshape(n, nb, 3, 16))
        blocks = blocks.reshape(n, nb, 4, 4)
        for m in range(nb):
            idx = self.lam_index[m]
            out[:, idx[:, None], idx[None, :]] += blocks[:, m]
        return out


@dataclass
class GroupEvaluation:
    """Strains, Jacobians and the pieces for weighted Hessians of one group at one state."""

    g: np.ndarray          # (n, n_s)
    J: np.ndarray          # (n, n_s, n_x)
    _group: StrainGroup
    _map: object
    _q: np.ndarray
    _Q: np.ndarray
    _cache: tuple

    def hessian(self, S: np.ndarray) -> np.ndarray:
        """Σ_i S_ei ∂²g_i/∂x² per element, (n, n_x, n_x) (cf. :func:`chain`)."""
        if self._map.hess is None:      # evaluated without: the map again, with
            self._map = self._group.scalar_map(self._q, True)
        n, k = self._Q.shape[:2]
        W = (S[:, None, :] @ self._map.grad)[:, 0]
        Hs = (S[:, None, :] @ self._map.hess.reshape(n, S.shape[1], k * k)).reshape(n, k, k)
        outer = self._Q.transpose(0, 2, 1) @ Hs @ self._Q
        return self._group.prims.weighted_hessian(self._cache, W) + outer


class StrainGroup:
    """Elements of one kind whose strains (or deformations ε) are evaluated together.

    Attributes:
        members: model element indices.
        n_s: strains per element covered by the group (6 for ε, 3 for a hinge).
        n_x: element coordinates used (the two nodes: 14).
    """

    n_x = N_NODAL

    def __init__(self, kind: tuple, members: list[int], elements: list):
        self.kind = kind
        self.members = list(members)
        self.prims = BatchedDotProducts([e.primitives for e in elements], self.n_x)
        if kind[0] == "two-node":
            self.n_s = 6
            l0 = np.array([e.l0 for e in elements])
            second = kind[1]
            self._phi = lambda q, hessian: strain_map(q, l0, second, hessian)
        else:
            self.n_s = 3
            self._phi = hinge_map

    def scalar_map(self, q: np.ndarray, hessian: bool):
        """The members' scalar map g = φ(q) of the primitives q (n, k)."""
        return self._phi(q, hessian)

    def evaluate(self, X: np.ndarray, hessian: bool = True) -> GroupEvaluation:
        """All members at once; X (n, ≥14) holds the element coordinates.

        Without ``hessian`` the second derivatives of the scalar map are evaluated
        only if :meth:`GroupEvaluation.hessian` is called.
        """
        q, Q, cache = self.prims.evaluate(X[:, :self.n_x])
        m = self._phi(q, hessian)
        return GroupEvaluation(m.value, m.grad @ Q, self, m, q, Q, cache)

    def strains(self, X: np.ndarray) -> np.ndarray:
        """G (n, n_s) only."""
        vals, _ = self.prims.vectors(X[:, :self.n_x])
        return self._phi(self.prims.values(vals), False).value

    def strains_for_gradient(self, X: np.ndarray):
        """G (n, n_s) and what :meth:`gradient` needs (no Jacobian is formed)."""
        vals, jl = self.prims.vectors(X[:, :self.n_x])
        m = self._phi(self.prims.values(vals), False)
        return m.value, (vals, jl, m.grad)

    def gradient(self, cache, S: np.ndarray) -> np.ndarray:
        """Σ_i S_ei ∂g_i/∂x per element (n, n_x) = D_eᵀ s_e: a vector–Jacobian product."""
        vals, jl, grad = cache
        W = (S[:, None, :] @ grad)[:, 0, :]
        return self.prims.weighted_gradient(vals, jl, W)


def batch_kind(element) -> tuple | None:
    """The group key of an element, or None if it must be evaluated on its own.

    Only the library's own two-node elements and hinges qualify (a subclass that
    overrides the kinematics falls back to the per-element path).
    """
    cls = type(element)
    if isinstance(element, TwoNodeElement) and cls.strain_hessian in (
            TwoNodeElement.strain_hessian, Superelement.strain_hessian) and \
            cls.strain_jacobian in (TwoNodeElement.strain_jacobian,
                                    Superelement.strain_jacobian) and \
            cls.deformations is TwoNodeElement.deformations and \
            cls.scalar_map is TwoNodeElement.scalar_map:
        return ("two-node", bool(element.second_order))
    if isinstance(element, Hinge) and cls.strain_hessian is Hinge.strain_hessian and \
            cls.strain_jacobian is Hinge.strain_jacobian:
        return ("hinge",)
    return None


def _is_simple(element) -> bool:
    vectors = element.primitives.vectors
    return all(isinstance(v, Chord | BodyVector) for v in vectors)


def strain_groups(elements) -> tuple[list[StrainGroup], list[int]]:
    """Split elements into vectorizable groups and the rest (indices)."""
    keys: dict[tuple, list[int]] = {}
    rest = []
    for e, el in enumerate(elements):
        kind = batch_kind(el)
        if kind is None or not _is_simple(el):
            rest.append(e)
        else:
            keys.setdefault(kind, []).append(e)
    groups = [StrainGroup(k, idx, [elements[e] for e in idx]) for k, idx in keys.items()]
    return groups, rest
