"""The strains of a few elements only, vectorized: constraint values and angles.

The Newton test of the transient needs c(q) at every converged iterate and the angle
branch is moved after every accepted step; both need the strains of a few elements
(rigid beams and hinges with constrained strains, the hinges with angles), not of all.
A :class:`StrainSubset` evaluates those elements' strains with the groups of
:mod:`dynamics.elements.batched` (the same scalar maps as the element methods) and
writes them into their rows of the global strain vector.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.batched import strain_groups
from dynamics.elements.superelement import Superelement


class StrainSubset:
    """Vectorized strain values of the elements ``members`` (model indices).

    Args:
        asm: the assembly (dofs).
        elements: all elements of the model.
        offset: first global strain row of every element (and the total at the end).
        members: the elements to evaluate.
    """

    def __init__(self, asm, elements, offset: np.ndarray, members):
        members = list(members)
        self.n_g = int(offset[-1])
        groups, rest = strain_groups([elements[e] for e in members])
        self.groups = []
        eta_rows, eta_cols = [], []
        for grp in groups:
            model_index = [members[k] for k in grp.members]
            cols = np.array([asm.dofs[e][:grp.n_x] for e in model_index], int)
            rows = np.array([offset[e] + np.arange(grp.n_s) for e in model_index], int)
            self.groups.append((grp, cols, rows))
            for e in model_index:
                if isinstance(elements[e], Superelement):
                    k = np.arange(elements[e].n_eta)
                    eta_rows += list(offset[e] + 6 + k)
                    eta_cols += list(asm.dofs[e][14 + k])
        self.eta_rows, self.eta_cols = np.array(eta_rows, int), np.array(eta_cols, int)
        self.rest = [(elements[members[k]], asm.dofs[members[k]],
                      offset[members[k]] + np.arange(elements[members[k]].n_strain))
                     for k in rest]

    def strains(self, q: np.ndarray) -> np.ndarray:
        """The global strain vector (n_g,) with the members' rows filled (others zero)."""
        g = np.zeros(self.n_g)
        for grp, cols, rows in self.groups:
            g[rows] = grp.strains(q[cols])
        g[self.eta_rows] = q[self.eta_cols]
        for el, d, rows in self.rest:
            g[rows] = el.strains(q[d])
        return g
