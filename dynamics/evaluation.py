"""Vectorized evaluation of the global strains, stresses, residual and tangent.

The per-element loop of :class:`dynamics.assembly.Assembly` (the reference path)
calls three Python methods per element and state.  This module does the same sums
with one vectorized call per *group* of elements of one kind
(:mod:`dynamics.elements.batched`) and dense global arrays addressed by index
arrays fixed at set-up:

* all strains of all elements form one vector g (element e owns the rows
  ``offset[e] … offset[e] + n_strain``), with the global strain Jacobian D = ∂g/∂q
  (dense, n_g × n_q; the η̄ strains of superelements are the constant rows of I);
* the stress vector s (σ = S (g − g0) on the elastic strains, μ on the constrained
  ones, −Q on loaded ones) gives the residual Dᵀ s and the tangent
  D_Eᵀ S_EE D_E + Σ_e Σ_i s_i ∂²g_i/∂x² (the last term scattered with ``bincount``);
* the constraint Jacobian is the constrained rows of D plus the normalization rows.

Elements of no group (e.g. a user's own element class) are evaluated one by one
with their own methods, so every model works; the result equals the reference path
to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from dynamics.elements.base import NODE_SIZE
from dynamics.elements.batched import strain_groups
from dynamics.elements.batched_inertia import InertiaGroup, has_corotational_inertia
from dynamics.elements.superelement import Superelement
from dynamics.model import StrainKind


@dataclass
class Kinematics:
    """Global strains and their Jacobian at one state, with the Hessian pieces."""

    g: np.ndarray
    D: np.ndarray
    groups: list          # (group, GroupEvaluation)
    rest: list            # (element index, x_e)


class StrainEvaluator:
    """Index maps of the global strain vector and its vectorized evaluation.

    Args:
        asm: the assembly (its dofs, strain kinds, constraint rows and g0).
    """

    def __init__(self, asm):
        model = asm.model
        self.n_q = asm.n_q
        elements = [entry.element for entry in model.elements]
        sizes = [el.n_strain for el in elements]
        self.offset = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        self.n_g = int(self.offset[-1])
        self._elements = elements
        self.groups, rest = strain_groups(elements)
        self._setup_groups(asm, elements)
        self.rest = [(e, asm.dofs[e], self.offset[e] + np.arange(sizes[e])) for e in rest]
        self.g0 = np.concatenate([np.asarray(g, float) for g in asm.g0] or [np.zeros(0)])
        self._setup_stresses(asm)

    def _setup_groups(self, asm, elements) -> None:
        self.group_cols, self.group_rows, self.group_flat = [], [], []
        D0 = np.zeros((self.n_g, self.n_q))
        eta_rows, eta_cols = [], []
        for grp in self.groups:
            cols = np.array([asm.dofs[e][:grp.n_x] for e in grp.members], int)
            rows = np.array([self.offset[e] + np.arange(grp.n_s) for e in grp.members], int)
            self.group_cols.append(cols)
            self.group_rows.append(rows)
            self.group_flat.append((cols[:, :, None] * self.n_q + cols[:, None, :]).ravel())
            for e in grp.members:
                if isinstance(elements[e], Superelement):
                    k = np.arange(elements[e].n_eta)
                    eta_rows += list(self.offset[e] + 6 + k)
                    eta_cols += list(asm.dofs[e][14 + k])
        self.eta_rows, self.eta_cols = np.array(eta_rows, int), np.array(eta_cols, int)
        D0[self.eta_rows, self.eta_cols] = 1.0
        self.D0 = D0

    def _setup_stresses(self, asm) -> None:
        model = asm.model
        off = self.offset
        self.elastic = np.concatenate([off[e] + asm.elastic[e] for e in range(len(off) - 1)]
                                      or [np.zeros(0, int)]).astype(int)
        self.S_EE = scipy.linalg.block_diag(*[s for s in asm.stiff if s.size]) \
            if any(s.size for s in asm.stiff) else np.zeros((0, 0))
        self.constrained = np.concatenate(
            [off[e] + asm.constrained[e] for e in range(len(off) - 1)]
            or [np.zeros(0, int)]).astype(int)
        self.con_rows = np.concatenate([asm.row_of[e] for e in range(len(off) - 1)]
                                       or [np.zeros(0, int)]).astype(int)
        kinds = [k for entry in model.elements for k in entry.kinds]
        self.prescribed_pos = np.array([j for j, i in enumerate(self.constrained)
                                        if kinds[i] is StrainKind.PRESCRIBED], int)
        self.load_rows = np.array([off[s.element] + s.strain for s in model.strain_loads], int)
        self.load_values = np.array([s.value for s in model.strain_loads], float)
        self.norm_rot = np.array([NODE_SIZE * i + np.arange(3, 7) for i in asm.norm_nodes],
                                 int).reshape(len(asm.norm_nodes), 4)

    # ---------------------------------------------------------------- evaluation
    def kinematics(self, q: np.ndarray, jacobian: bool = True) -> Kinematics:
        """G and (if asked) D = ∂g/∂q of all elements."""
        g = np.empty(self.n_g)
        D = self.D0.copy() if jacobian else None
        evals, rest = [], []
        for grp, cols, rows in zip(self.groups, self.group_cols, self.group_rows, strict=True):
            X = q[cols]
            if jacobian:
                ev = grp.evaluate(X)
                g[rows] = ev.g
                D[rows[:, :, None], cols[:, None, :]] = ev.J
                evals.append((grp, ev))
            else:
                g[rows] = grp.strains(X)
        g[self.eta_rows] = q[self.eta_cols]
        for e, d, rows in self.rest:
            x = q[d]
            el = self._element(e)
            g[rows] = el.strains(x)
            if jacobian:
                D[rows[:, None], d[None, :]] = el.strain_jacobian(x)
            rest.append((e, x))
        return Kinematics(g, D, evals, rest)

    def _element(self, e: int):
        return self._elements[e]

    def stresses(self, g: np.ndarray, mu: np.ndarray, strain_load_factors) -> np.ndarray:
        """s: σ on elastic strains, μ on constrained ones, −Q on loaded ones."""
        s = np.zeros(self.n_g)
        if len(self.elastic):
            s[self.elastic] = self.S_EE @ (g[self.elastic] - self.g0[self.elastic])
        s[self.constrained] += mu[self.con_rows]
        if len(self.load_rows):
            np.add.at(s, self.load_rows, -self.load_values * strain_load_factors)
        return s

    def constraint_values(self, q: np.ndarray, g: np.ndarray, prescribed) -> np.ndarray:
        """c: normalization ½(λᵀλ − 1), then g_i − g_i0 (− Δg of prescribed strains)."""
        lam = q[self.norm_rot]
        c_strain = g[self.constrained] - self.g0[self.constrained]
        if len(self.prescribed_pos):
            c_strain[self.prescribed_pos] -= prescribed
        return np.concatenate([0.5 * (np.einsum("ij,ij->i", lam, lam) - 1.0), c_strain])

    def hessian_sum(self, kin: Kinematics, s: np.ndarray) -> np.ndarray:
        """Σ_e Σ_i s_i ∂²g_i/∂x² assembled (n_q, n_q)."""
        n2 = self.n_q * self.n_q
        K = np.zeros(n2)
        for (_, ev), rows, flat in zip(kin.groups, self.group_rows, self.group_flat,
                                         strict=True):
            K += np.bincount(flat, ev.hessian(s[rows]).ravel(), minlength=n2)
        K = K.reshape(self.n_q, self.n_q)
        for (e, x), (_, d, rows) in zip(kin.rest, self.rest, strict=True):
            K[np.ix_(d, d)] += self._element(e).strain_hessian(x, s[rows])
        return K


class InertiaEvaluator:
    """Vectorized mass, velocity forces and gravity of the co-rotational elements.

    Beams and superelements form one :class:`InertiaGroup` (padded to the largest η̄
    count); any other element with inertia or gravity (point masses, user elements)
    is evaluated with its own methods.

    Args:
        asm: the assembly.
    """

    def __init__(self, asm):
        self.n_q = asm.n_q
        elements = [entry.element for entry in asm.model.elements]
        members = [e for e, el in enumerate(elements) if has_corotational_inertia(el)]
        self.rest = [(e, elements[e], asm.dofs[e]) for e in range(len(elements))
                     if e not in set(members)]
        self.group = None
        if members:
            n_x = 14 + max(elements[e].n_eta for e in members)
            idx = np.full((len(members), n_x), self.n_q, int)   # padding: dummy slot n_q
            for k, e in enumerate(members):
                idx[k, :len(asm.dofs[e])] = asm.dofs[e]
            self.idx = idx
            n1 = self.n_q + 1
            self.flat = (idx[:, :, None] * n1 + idx[:, None, :]).ravel()
            self.group = InertiaGroup([elements[e] for e in members], n_x)

    def _gather(self, *vectors):
        return [np.append(v, 0.0)[self.idx] for v in vectors]

    def _scatter(self, values: np.ndarray) -> np.ndarray:
        return np.bincount(self.idx.ravel(), values.ravel(), minlength=self.n_q + 1)[:-1]

    def _scatter_matrix(self, values: np.ndarray) -> np.ndarray:
        n1 = self.n_q + 1
        M = np.bincount(self.flat, values.ravel(), minlength=n1 * n1).reshape(n1, n1)
        return M[:-1, :-1]

    def mass(self, q):
        """Global M(q)."""
        M = np.zeros((self.n_q, self.n_q))
        if self.group is not None:
            M += self._scatter_matrix(self.group.mass_matrices(*self._gather(q)))
        for _, el, d in self.rest:
            M[np.ix_(d, d)] += el.mass_matrix(q[d])
        return M

    def velocity_forces(self, q, v):
        """Global h(q, q̇)."""
        h = np.zeros(self.n_q)
        if self.group is not None:
            X, V = self._gather(q, v)
            h += self._scatter(self.group.velocity_forces(X, V))
        for _, el, d in self.rest:
            h[d] += el.velocity_forces(q[d], v[d])
        return h

    def inertia_forces(self, q, v, acc):
        """M(q) q̈ + h(q, q̇) without assembling M."""
        out = np.zeros(self.n_q)
        if self.group is not None:
            X, V, A = self._gather(q, v, acc)
            Me = self.group.mass_matrices(X)
            out += self._scatter(np.einsum("nij,nj->ni", Me, A)
                                 + self.group.velocity_forces(X, V))
        for _, el, d in self.rest:
            out[d] += el.mass_matrix(q[d]) @ acc[d] + el.velocity_forces(q[d], v[d])
        return out

    def velocity_tangent(self, q, v, rest_tangent):
        """∂h/∂q̇ (global); ``rest_tangent(el, x, xd)`` for elements outside the group."""
        Ct = np.zeros((self.n_q, self.n_q))
        if self.group is not None:
            Ct += self._scatter_matrix(self.group.velocity_tangent(*self._gather(q, v)))
        for _, el, d in self.rest:
            Ct[np.ix_(d, d)] += rest_tangent(el, q[d], v[d])
        return Ct

    def gravity_force(self, q, g):
        """Global gravity force for the acceleration field g (3,)."""
        f = np.zeros(self.n_q)
        if self.group is not None:
            f += self._scatter(self.group.gravity_forces(*self._gather(q), g))
        for _, el, d in self.rest:
            f[d] += el.gravity_force(q[d], g)
        return f

    def gravity_tangent(self, q, g, rel_step, rest_tangent):
        """∂f_g/∂q (global); ``rest_tangent(el, x)`` for elements outside the group."""
        K = np.zeros((self.n_q, self.n_q))
        if self.group is not None:
            K += self._scatter_matrix(self.group.gravity_tangent(*self._gather(q), g,
                                                                 rel_step))
        for _, el, d in self.rest:
            K[np.ix_(d, d)] += rest_tangent(el, q[d])
        return K
