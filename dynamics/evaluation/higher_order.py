"""The cubic and quartic strain energy of elements with higher-order terms (issue 17, item 2).

An element may carry, besides its constant stiffness S, the cubic and quartic terms
of :class:`superelement.higher_order.HigherOrderTerms` (a superelement file of schema
1.1 with ``/higher_order``).  Its strain energy in e = g − g0 (for a superelement
e = (ε, η̄), Eqs. 14b, 15) is then

    U(e) = ½ e_Eᵀ S_EE e_E + (1/6) C_abc e_a e_b e_c + (1/24) Q_abcd e_a e_b e_c e_d,

so that the stress σ = ∂U/∂e replaces S e in the residual Dᵀσ (Eqs. 33–38) and the
elastic tangent becomes D_Eᵀ (∂²U/∂e²) D_E; the geometric part Σ σ_i ∂²g_i keeps its
form with the new σ.  As for S, only the elastic strains E of the element enter
(the others count as e = 0): terms on a rigid, free or prescribed strain are dropped.

:func:`elastic_terms` restricts the terms of one element to its elastic strains (used
per element by the reference evaluator); :class:`HigherOrderGroups` evaluates all of
them on the global strain vector, one batched call per group of elements that share
their terms (the batched evaluator).  :func:`range_excess` finds the coordinate that
leaves the identification range furthest, for the runner's warning.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from superelement.higher_order import HigherOrderTerms


@dataclass(frozen=True)
class ElasticHigherOrder:
    """The higher-order terms of one element on its elastic strains.

    Attributes:
        strains: (k,) indices into the element's strains g of the terms' coordinates.
        terms: the terms on those coordinates, in that order.
    """

    strains: np.ndarray
    terms: HigherOrderTerms


def elastic_terms(element, elastic: np.ndarray, cache: dict | None = None
                  ) -> ElasticHigherOrder | None:
    """The element's higher-order terms restricted to its elastic strains, or None.

    ``cache`` (one dict per assembly) returns the same restricted terms for elements of
    one file with the same elastic strains, so that they form one batched group.
    """
    method = getattr(element, "higher_order_terms", None)
    terms = None if method is None else method()
    if terms is None:
        return None
    keep = np.flatnonzero(np.isin(terms.coordinates, elastic))
    if not len(keep):
        return None
    if len(keep) < terms.k:
        key = (id(terms), tuple(keep))
        if cache is not None and key in cache:
            terms = cache[key][1]
        else:
            restricted = HigherOrderTerms(terms.coordinates[keep],
                                          terms.cubic[np.ix_(keep, keep, keep)],
                                          terms.quartic[np.ix_(keep, keep, keep, keep)],
                                          terms.method, terms.range[keep])
            if cache is not None:
                cache[key] = (terms, restricted)     # terms kept alive: its id stays unique
            terms = restricted
    return ElasticHigherOrder(np.asarray(terms.coordinates, int), terms)


class HigherOrderGroups:
    """The higher-order terms of all elements, on the global strain vector g.

    Elements whose restricted terms are the same object (one superelement file placed
    several times) form one group, evaluated with a leading element axis.

    Args:
        per_element: :func:`elastic_terms` of every element (None: none).
        offset: first row of each element in the global strain vector.
    """

    def __init__(self, per_element, offset: np.ndarray):
        groups: dict[int, tuple[HigherOrderTerms, list]] = {}
        for e, item in enumerate(per_element):
            if item is not None:
                groups.setdefault(id(item.terms), (item.terms, []))[1].append(
                    offset[e] + item.strains)
        self.groups = [(terms, np.array(rows, int)) for terms, rows in groups.values()]

    def __bool__(self) -> bool:
        return bool(self.groups)

    def add_stress(self, s: np.ndarray, dg: np.ndarray) -> None:
        """s[rows] += ∂(U3 + U4)/∂e of every element (dg = g − g0, global)."""
        for terms, rows in self.groups:
            s[rows] += terms.gradient(dg[rows])

    def tangent(self, D: np.ndarray, dg: np.ndarray) -> np.ndarray:
        """Σ_e D_hᵀ ∂²(U3 + U4)/∂e² D_h (n_q, n_q), D the global strain Jacobian."""
        K = np.zeros((D.shape[1], D.shape[1]))
        for terms, rows in self.groups:
            Dh = D[rows]                                        # (n, k, n_q)
            HD = np.einsum("nab,nbj->naj", terms.hessian(dg[rows]), Dh)
            K += Dh.reshape(-1, D.shape[1]).T @ HD.reshape(-1, D.shape[1])
        return K

    def energy(self, dg: np.ndarray) -> float:
        """Σ_e (U3 + U4)(e) [J]."""
        return float(sum(terms.energy(dg[rows]).sum() for terms, rows in self.groups))


def range_excess(asm, qs) -> tuple[float, int, int, int, float, float]:
    """The largest |e_a| / range_a over the states ``qs`` of the elements' terms.

    Returns:
        (ratio, element, strain index, state index, |e_a|, range_a); ratio 0 without
        any terms.
    """
    worst = (0.0, 0, 0, 0, 0.0, 0.0)
    items = [(e, h) for e, h in enumerate(asm.higher) if h is not None]
    for k, q in enumerate(qs):
        g = asm.strains(q) if items else ()
        for e, h in items:
            amplitude = np.abs(g[e][h.strains] - asm.g0[e][h.strains])
            ratio = amplitude / h.terms.range
            a = int(np.argmax(ratio))
            if ratio[a] > worst[0]:
                worst = (float(ratio[a]), e, int(h.strains[a]), k, float(amplitude[a]),
                         float(h.terms.range[a]))
    return worst
