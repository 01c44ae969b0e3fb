"""The batched evaluator: the element sums with one vectorized call per element kind.

The per-element loop of :mod:`dynamics.evaluation.reference` calls three Python
methods per element and state.  This module does the same sums with one vectorized
call per *group* of elements of one kind (:mod:`dynamics.elements.batched`,
:mod:`dynamics.elements.batched_inertia`) and dense global arrays addressed by index
arrays fixed at set-up:

* all strains of all elements form one vector g (element e owns the rows
  ``offset[e] … offset[e] + n_strain``), with the global strain Jacobian D = ∂g/∂q
  (dense, n_g × n_q; the η̄ strains of superelements are the constant rows of I);
* the stress vector s (σ = S (g − g0) on the elastic strains, μ on the constrained
  ones, −Q on loaded ones) gives the residual Dᵀ s, K0 = D_Eᵀ S_EE D_E and the
  geometric part Σ_e Σ_i s_i ∂²g_i/∂x² (scattered with ``bincount``); the cubic and
  quartic terms of superelements that have them add to σ and K0, one call per group
  of elements sharing their terms (:mod:`dynamics.evaluation.higher_order`);
* the constraint rows are the constrained rows of D;
* beams and superelements form one inertia group (M, h, gravity, Eqs. 26-31, 35b).

Elements of no group (e.g. a user's own element class) are evaluated one by one
with their own methods, so every model works; the result equals the reference path
to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from dynamics.angles import continue_angles
from dynamics.elements.base import Element
from dynamics.elements.batched import strain_groups
from dynamics.elements.batched_inertia import InertiaGroup, has_corotational_inertia
from dynamics.elements.superelement import Superelement
from dynamics.evaluation import FD_STEP, StrainTerms, central_jacobian
from dynamics.evaluation.higher_order import HigherOrderGroups
from dynamics.evaluation.strain_subset import StrainSubset
from dynamics.model import StrainKind


@dataclass
class Kinematics:
    """Global strains and their Jacobian at one state, with the Hessian pieces."""

    g: np.ndarray
    D: np.ndarray
    groups: list          # (group, GroupEvaluation)
    rest: list            # (element index, x_e)


class BatchedStrains:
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
        self.angle_rows = asm.angle_map.rows
        self._setup_stresses(asm)
        constrained = [e for e in range(len(elements)) if len(asm.constrained[e])]
        with_angles = sorted({e for e, _ in asm.angle_map.items})
        self._constrained_elements = StrainSubset(asm, elements, self.offset, constrained)
        self._angle_elements = StrainSubset(asm, elements, self.offset, with_angles)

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
        self.higher = HigherOrderGroups(asm.higher, off)

    # ---------------------------------------------------------------- evaluation
    def kinematics(self, q: np.ndarray, angles: np.ndarray,
                   jacobian: bool = True, hessian: bool = True) -> Kinematics:
        """G (angles continued from the branch) and (if asked) D = ∂g/∂q of all elements.

        ``hessian=False``: the groups' scalar maps without second derivatives (they are
        evaluated if :meth:`hessian_sum` asks for them after all).
        """
        g = np.empty(self.n_g)
        D = self.D0.copy() if jacobian else None
        evals, rest = [], []
        for grp, cols, rows in zip(self.groups, self.group_cols, self.group_rows, strict=True):
            X = q[cols]
            if jacobian:
                ev = grp.evaluate(X, hessian)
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
        if len(self.angle_rows):
            g[self.angle_rows] = continue_angles(g[self.angle_rows], angles)
        return Kinematics(g, D, evals, rest)

    def _element(self, e: int):
        return self._elements[e]

    def residual(self, q: np.ndarray, mu: np.ndarray, strain_load_factors, prescribed,
                 angles: np.ndarray):
        """(Dᵀ s, constraint values) without forming D: vector–Jacobian products per group."""
        g = np.empty(self.n_g)
        caches = []
        for grp, cols, rows in zip(self.groups, self.group_cols, self.group_rows, strict=True):
            g[rows], cache = grp.strains_for_gradient(q[cols])
            caches.append(cache)
        g[self.eta_rows] = q[self.eta_cols]
        for e, d, rows in self.rest:
            g[rows] = self._element(e).strains(q[d])
        if len(self.angle_rows):
            g[self.angle_rows] = continue_angles(g[self.angle_rows], angles)
        s = self.stresses(g, mu, strain_load_factors)
        r = np.zeros(self.n_q)
        if len(self.eta_cols):
            r += np.bincount(self.eta_cols, s[self.eta_rows], minlength=self.n_q)
        for grp, cols, rows, cache in zip(self.groups, self.group_cols, self.group_rows, caches,
                                          strict=True):
            r += np.bincount(cols.ravel(), grp.gradient(cache, s[rows]).ravel(),
                             minlength=self.n_q)
        for e, d, rows in self.rest:
            r[d] += self._element(e).strain_jacobian(q[d]).T @ s[rows]
        return r, self.constraint_values(g, prescribed)

    def constraint_strains(self, q: np.ndarray, prescribed, angles: np.ndarray) -> np.ndarray:
        """The constraint values of the strains, from the constrained elements only."""
        g = self._constrained_elements.strains(q)
        if len(self.angle_rows):
            g[self.angle_rows] = continue_angles(g[self.angle_rows], angles)
        return self.constraint_values(g, prescribed)

    def angles(self, q: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """The angle strains continued from the branch ``angles``, from their elements only."""
        return continue_angles(self._angle_elements.strains(q)[self.angle_rows], angles)

    def stresses(self, g: np.ndarray, mu: np.ndarray, strain_load_factors) -> np.ndarray:
        """s: σ on elastic strains, μ on constrained ones, −Q on loaded ones."""
        s = np.zeros(self.n_g)
        if len(self.elastic):
            s[self.elastic] = self.S_EE @ (g[self.elastic] - self.g0[self.elastic])
        if self.higher:
            self.higher.add_stress(s, g - self.g0)
        s[self.constrained] += mu[self.con_rows]
        if len(self.load_rows):
            np.add.at(s, self.load_rows, -self.load_values * strain_load_factors)
        return s

    def constraint_values(self, g: np.ndarray, prescribed) -> np.ndarray:
        """g_i − g_i0 of the constrained strains (− Δg of the prescribed ones)."""
        c_strain = g[self.constrained] - self.g0[self.constrained]
        if len(self.prescribed_pos):
            c_strain[self.prescribed_pos] -= prescribed
        return c_strain

    def strain_energy(self, q: np.ndarray, angles: np.ndarray) -> float:
        """½ (g − g0)_Eᵀ S_EE (g − g0)_E of all elements (Eq. 16), plus higher-order terms."""
        if not len(self.elastic):
            return 0.0
        g = self.kinematics(q, angles, False).g
        dg = g[self.elastic] - self.g0[self.elastic]
        energy = float(0.5 * dg @ (self.S_EE @ dg))
        return energy + self.higher.energy(g - self.g0) if self.higher else energy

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


_INERTIA_METHODS = ("mass_matrix", "velocity_forces", "kinetic_gradient", "gravity_force",
                    "gravity_potential")


def has_inertia_or_gravity(element) -> bool:
    """False for an element whose class keeps every inertia method of the base (zeros)."""
    cls = type(element)
    return any(getattr(cls, m) is not getattr(Element, m) for m in _INERTIA_METHODS)


class BatchedInertia:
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
        if len(members) < 2:
            members = []        # one element: its own methods are cheaper than a group
        self.rest = [(e, elements[e], asm.dofs[e]) for e in range(len(elements))
                     if e not in set(members) and has_inertia_or_gravity(elements[e])]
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

    def velocity_tangent(self, q, v):
        """∂h/∂q̇ (global): exact for the group, differences for the other elements."""
        Ct = np.zeros((self.n_q, self.n_q))
        if self.group is not None:
            Ct += self._scatter_matrix(self.group.velocity_tangent(*self._gather(q, v)))
        for _, el, d in self.rest:
            x = q[d]
            Ct[np.ix_(d, d)] += central_jacobian(
                lambda xd, el=el, x=x: el.velocity_forces(x, xd), v[d])
        return Ct

    def momentum(self, q, v):
        """Global M(q) q̇ without assembling M."""
        p = np.zeros(self.n_q)
        if self.group is not None:
            p += self._scatter(self.group.momenta(*self._gather(q, v)))
        for _, el, d in self.rest:
            p[d] += el.mass_matrix(q[d]) @ v[d]
        return p

    def momentum_terms(self, q, v):
        """Global (M(q) q̇, ∂T/∂q) with one evaluation of B and B* per group."""
        p, dT = np.zeros(self.n_q), np.zeros(self.n_q)
        if self.group is not None:
            P, G = self.group.momentum_terms(*self._gather(q, v))
            p += self._scatter(P)
            dT += self._scatter(G)
        for _, el, d in self.rest:
            p[d] += el.mass_matrix(q[d]) @ v[d]
            dT[d] += el.kinetic_gradient(q[d], v[d])
        return p, dT

    def momentum_jacobian(self, q, v):
        """∂(M q̇)/∂q at fixed q̇: central differences, all group members at once."""
        G = np.zeros((self.n_q, self.n_q))
        if self.group is not None:
            G += self._scatter_matrix(self.group.momentum_jacobian(*self._gather(q, v),
                                                                   FD_STEP))
        for _, el, d in self.rest:
            xd = v[d]
            G[np.ix_(d, d)] += central_jacobian(lambda x, el=el, xd=xd: el.mass_matrix(x) @ xd,
                                                q[d])
        return G

    def gravity_potential(self, q, g) -> float:
        """Potential of gravity [J]."""
        value = 0.0
        if self.group is not None:
            value += float(self.group.gravity_potentials(*self._gather(q), g).sum())
        for _, el, d in self.rest:
            value += el.gravity_potential(q[d], g)
        return value

    def gravity_force(self, q, g):
        """Global gravity force for the acceleration field g (3,)."""
        f = np.zeros(self.n_q)
        if self.group is not None:
            f += self._scatter(self.group.gravity_forces(*self._gather(q), g))
        for _, el, d in self.rest:
            f[d] += el.gravity_force(q[d], g)
        return f

    def gravity_tangent(self, q, g):
        """∂f_g/∂q (global), central differences (all group members at once)."""
        K = np.zeros((self.n_q, self.n_q))
        if self.group is not None:
            K += self._scatter_matrix(self.group.gravity_tangent(*self._gather(q), g,
                                                                 FD_STEP))
        for _, el, d in self.rest:
            K[np.ix_(d, d)] += central_jacobian(lambda x, el=el: el.gravity_force(x, g), q[d])
        return K


class BatchedEvaluator:
    """The :class:`~dynamics.evaluation.Evaluator` of the strain and inertia groups.

    Args:
        asm: the assembly (its dofs, strain kinds, constraint rows, g0, angle map).
    """

    def __init__(self, asm):
        self.strains = BatchedStrains(asm)
        self.inertia = BatchedInertia(asm)

    def strain_terms(self, q, mu, loads, angles, tangent: bool) -> StrainTerms:  # noqa: D102
        st = self.strains
        kin = st.kinematics(q, angles, hessian=tangent)
        s = st.stresses(kin.g, mu, loads.strain_loads)
        K0 = G = None
        if tangent:
            G = st.hessian_sum(kin, s)
            if len(st.elastic):
                DE = kin.D[st.elastic]
                K0 = DE.T @ (st.S_EE @ DE)
            else:
                K0 = np.zeros_like(G)
            if st.higher:
                K0 += st.higher.tangent(kin.D, kin.g - st.g0)
        return StrainTerms(kin.D.T @ s, K0, G, kin.D[st.constrained],
                           st.constraint_values(kin.g, loads.prescribed))

    def strain_residual(self, q, mu, loads, angles):  # noqa: D102
        return self.strains.residual(q, mu, loads.strain_loads, loads.prescribed, angles)

    def strain_constraints(self, q, loads, angles) -> np.ndarray:  # noqa: D102
        st = self.strains
        if not len(st.constrained):
            return np.zeros(0)
        return st.constraint_strains(q, loads.prescribed, angles)

    def strain_angles(self, q, angles) -> np.ndarray:  # noqa: D102
        return self.strains.angles(q, angles)

    def mass(self, q) -> np.ndarray:  # noqa: D102
        return self.inertia.mass(q)

    def velocity_forces(self, q, v) -> np.ndarray:  # noqa: D102
        return self.inertia.velocity_forces(q, v)

    def inertia_forces(self, q, v, acc) -> np.ndarray:  # noqa: D102
        return self.inertia.inertia_forces(q, v, acc)

    def velocity_tangent(self, q, v) -> np.ndarray:  # noqa: D102
        return self.inertia.velocity_tangent(q, v)

    def momentum(self, q, v) -> np.ndarray:  # noqa: D102
        return self.inertia.momentum(q, v)

    def momentum_terms(self, q, v):  # noqa: D102
        return self.inertia.momentum_terms(q, v)

    def momentum_jacobian(self, q, v) -> np.ndarray:  # noqa: D102
        return self.inertia.momentum_jacobian(q, v)

    def strain_energy(self, q, angles) -> float:  # noqa: D102
        return self.strains.strain_energy(q, angles)

    def gravity_potential(self, q, g) -> float:  # noqa: D102
        return self.inertia.gravity_potential(q, g)

    def gravity_force(self, q, g) -> np.ndarray:  # noqa: D102
        return self.inertia.gravity_force(q, g)

    def gravity_tangent(self, q, g) -> np.ndarray:  # noqa: D102
        return self.inertia.gravity_tangent(q, g)
