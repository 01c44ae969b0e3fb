"""Assembly: global coordinates, constraints, residual, tangent, mass and h.

Global coordinates (Sect. 3, Eqs. 12-15)::

    q = (r¹, λ¹, r², λ², …, rⁿ, λⁿ, η̄)        7 per node + the global η̄

Shared η̄ (Sect. 4.1) are simply one global index used by two elements.

Constraints c(q, t) = 0, with multipliers μ:

* Euler-parameter normalization ½ (λᵀλ − 1) of every node whose orientation is
  neither fixed nor unreferenced (the statement after Eq. 13);
* rigid strains g_i(x) − g_i0 and prescribed strains g_i(x) − g_i0 − a·f(t).

Fixed coordinates (supports, suppressed warping) and coordinates no element
references (e.g. the position of a node used only by hinges) are eliminated
directly: the analyses work on ``Assembly.free`` only.

Potential (Eq. 16 and the loads; σ by Eq. 37)::

    P(q) = Σ_e ½ (g − g0)_Eᵀ S_EE (g − g0)_E − Σ Fᵀ r − Σ Q g_i        (E: elastic)

plus, for a superelement with higher-order terms, their cubic and quartic energy in
(g − g0)_E (σ = ∂U/∂e, tangent D_Eᵀ ∂²U/∂e² D_E; :mod:`dynamics.evaluation.higher_order`).

Every element contributes through one stress-like vector s_e (σ = S (g − g0) on the
elastic strains, μ on the constrained ones, −Q on loaded ones), so that the
stationarity residual of L = P + μᵀ c is Σ_e D_eᵀ s_e + (normalization) − f and
the tangent is Σ_e (D_Eᵀ S_EE D_E + Σ_i s_i ∂²g_i) + μ_λ I − ∂f/∂q (SPACAR's
K0 + G0 and the load terms, notes §2d).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from dynamics.angles import AngleMap
from dynamics.elements.base import NODE_SIZE
from dynamics.evaluation import Evaluator, make_evaluator
from dynamics.evaluation.higher_order import elastic_terms
from dynamics.model import ORIENTATION, POSITION, Model, StrainKind
from dynamics.rotations import lambda_matrix
from superelement.errors import ModelError


@dataclass(frozen=True)
class LoadState:
    """Amplitude factors of every load and the prescribed strain values at one instant.

    Attributes:
        forces, moments, strain_loads: factor per load (1 = the model's amplitude).
        gravity: factor of the gravity field.
        prescribed: Δg of every prescribed strain, in constraint order; with
            ``prescribed_rate`` and ``prescribed_acc`` its time derivatives.
    """

    forces: np.ndarray
    moments: np.ndarray
    strain_loads: np.ndarray
    gravity: float
    prescribed: np.ndarray
    prescribed_rate: np.ndarray
    prescribed_acc: np.ndarray

    @classmethod
    def static(cls, model: Model, factor: float) -> LoadState:
        """All amplitudes (loads, gravity, prescribed strains) times one load factor."""
        pres = [a for e in model.elements for _, (a, _f) in sorted(e.prescribed.items())]
        return cls(np.full(len(model.forces), factor), np.full(len(model.moments), factor),
                   np.full(len(model.strain_loads), factor), factor,
                   factor * np.array(pres, float), np.zeros(len(pres)), np.zeros(len(pres)))

    def scaled(self, factor: float) -> LoadState:
        """Every amplitude (and prescribed value, rate, acceleration) times ``factor``."""
        return LoadState(factor * self.forces, factor * self.moments, factor * self.strain_loads,
                         factor * self.gravity, factor * self.prescribed,
                         factor * self.prescribed_rate, factor * self.prescribed_acc)

    @classmethod
    def at_time(cls, model: Model, t: float) -> LoadState:
        """Amplitudes times their time functions f(t)."""
        pres = [(a, f) for e in model.elements for _, (a, f) in sorted(e.prescribed.items())]
        return cls(np.array([f.time_function.value(t) for f in model.forces]),
                   np.array([m.time_function.value(t) for m in model.moments]),
                   np.array([s.time_function.value(t) for s in model.strain_loads]),
                   model.gravity_function.value(t),
                   np.array([a * f.value(t) for a, f in pres]),
                   np.array([a * f.rate(t) for a, f in pres]),
                   np.array([a * f.acceleration(t) for a, f in pres]))


@dataclass(frozen=True)
class StaticSystem:
    """Residual, tangent and constraints at one state (full coordinate size)."""

    residual: np.ndarray
    tangent: np.ndarray
    constraints: np.ndarray
    jacobian: np.ndarray


class Assembly:
    """Index maps of a model and pure evaluation functions of the global state.

    The sums over the elements are an :class:`~dynamics.evaluation.Evaluator`'s; the
    assembly adds the Euler-parameter normalization, the nodal loads and the angle
    branch.

    Args:
        model: the model to assemble.
        vectorized: evaluate the element sums with one vectorized call per element kind
            (:class:`~dynamics.evaluation.batched.BatchedEvaluator`); False: the
            per-element reference loop
            (:class:`~dynamics.evaluation.reference.ReferenceEvaluator`).  Both give
            the same numbers to rounding.

    Attributes:
        evaluator: the evaluator of the element sums.
    """

    def __init__(self, model: Model, vectorized: bool = True):
        self.model = model
        self.n_q = model.n_q
        self.q0 = model.initial_coordinates()
        self.dofs = [model.element_dofs(e) for e in range(len(model.elements))]
        self.g0 = [entry.element.strains(self.q0[d])
                   for entry, d in zip(model.elements, self.dofs, strict=True)]
        self.angle_map = AngleMap(model, self.g0)
        self.angle_ref = self.angle_map.initial.copy()
        self._setup_strains()
        self._setup_free()
        self._setup_constraints()
        self.evaluator: Evaluator = make_evaluator(self, vectorized)

    # ----------------------------------------------------------------------- set-up
    def _setup_strains(self) -> None:
        self.elastic, self.stiff, self.constrained, self.higher = [], [], [], []
        restricted: dict = {}
        for entry in self.model.elements:
            kinds = entry.kinds
            el = np.array([i for i, k in enumerate(kinds) if k is StrainKind.ELASTIC], int)
            S = entry.element.stiffness()
            self.elastic.append(el)
            self.higher.append(elastic_terms(entry.element, el, restricted))
            self.stiff.append(np.asarray(S)[np.ix_(el, el)] if len(el) else np.zeros((0, 0)))
            self.constrained.append(np.array(
                [i for i, k in enumerate(kinds)
                 if k in (StrainKind.RIGID, StrainKind.PRESCRIBED)], int))
        self.strain_load_of = [[] for _ in self.model.elements]
        for k, load in enumerate(self.model.strain_loads):
            self.strain_load_of[load.element].append((load.strain, k))

    def _referenced(self) -> np.ndarray:
        """Mask of global coordinates some element actually uses."""
        used = np.zeros(self.n_q, bool)
        for entry, d in zip(self.model.elements, self.dofs, strict=True):
            el = entry.element
            x = self.q0[d]
            cols = np.abs(el.strain_jacobian(x)).sum(axis=0) + np.abs(el.mass_matrix(x)).sum(0)
            use_pos = el.uses_position or (True,) * len(el.nodes)
            use_rot = getattr(el, "uses_orientation", None)
            for k in range(len(el.nodes)):
                base = NODE_SIZE * k
                if use_pos[k]:
                    used[d[base:base + 3]] = True
                rot = cols[base + 3: base + 7] > 0 if use_rot is None else [use_rot[k]] * 4
                if np.any(rot):
                    used[d[base + 3: base + 7]] = True
            used[d[NODE_SIZE * len(el.nodes):]] = True
        return used

    def _setup_free(self) -> None:
        fixed = np.zeros(self.n_q, bool)
        fixed[list(self.model.fixed)] = True
        self.unreferenced = ~self._referenced()
        fixed |= self.unreferenced
        for i in range(self.model.n_nodes):
            rot = NODE_SIZE * i + np.array(ORIENTATION)
            if fixed[rot].any() and not fixed[rot].all():
                raise ModelError(f"node {self.model.nodes[i].name!r}: fix all four Euler "
                                 "parameters or none (fix the orientation as a whole)")
        self.fixed_mask = fixed
        self.free = np.flatnonzero(~fixed)

    def _setup_constraints(self) -> None:
        names, self.norm_nodes = [], []
        for i, node in enumerate(self.model.nodes):
            if not self.fixed_mask[NODE_SIZE * i + 3]:
                self.norm_nodes.append(i)
                names.append(f"node {node.name!r} Euler-parameter normalization")
        self.row_of = []  # per element: constraint row of each constrained strain
        row = len(self.norm_nodes)
        for entry, con in zip(self.model.elements, self.constrained, strict=True):
            self.row_of.append(np.arange(row, row + len(con)))
            row += len(con)
            names += [f"element {entry.name!r} strain {i} ({entry.kinds[i].value})" for i in con]
        self.constraint_names = tuple(names)
        self.n_c = row
        self.norm_rot = np.array([NODE_SIZE * i + np.arange(3, 7) for i in self.norm_nodes],
                                 int).reshape(len(self.norm_nodes), 4)

    # ---------------------------------------------------------------- angle branch
    def angles(self, q: np.ndarray) -> np.ndarray:
        """Every angle strain at q, continued from this assembly's branch (``angle_ref``)."""
        if not len(self.angle_map):
            return np.zeros(0)
        return self.evaluator.strain_angles(q, self.angle_ref)

    def on_branch(self, angles) -> Assembly:
        """The same assembly with the angle strains continued from ``angles`` [rad].

        A shallow copy: index maps and evaluators are shared, only the branch differs.
        """
        out = copy.copy(self)
        out.angle_ref = self.angle_map.check(angles).copy()
        return out

    def following(self, q: np.ndarray) -> Assembly:
        """The assembly on the branch of q (its angles continued from the current branch)."""
        return self.on_branch(self.angles(q)) if len(self.angle_map) else self

    def _element_strains(self, e: int, x: np.ndarray) -> np.ndarray:
        return self.angle_map.continue_element(e, self.model.elements[e].element.strains(x),
                                               self.angle_ref)

    # ------------------------------------------------------------------ evaluations
    def _normalization(self, q: np.ndarray) -> np.ndarray:
        lam = q[self.norm_rot]
        return 0.5 * (np.einsum("ij,ij->i", lam, lam) - 1.0)

    def _jacobian(self, q: np.ndarray, strain_rows: np.ndarray) -> np.ndarray:
        """C = ∂c/∂q: the normalization rows λᵀ, then the constrained strain rows."""
        rot = self.norm_rot
        C = np.zeros((self.n_c, self.n_q))
        C[np.arange(len(rot))[:, None], rot] = q[rot]
        C[len(rot):] = strain_rows
        return C

    def _add_normalization(self, q, mu, r, K=None) -> None:
        """μ_k λ_k in the residual and μ_k I in the tangent of every normalized node."""
        rot = self.norm_rot
        n = len(rot)
        r[rot] += mu[:n, None] * q[rot]
        if K is not None:
            K[rot, rot] += mu[:n, None]

    def constraints(self, q: np.ndarray, loads: LoadState) -> np.ndarray:
        """c(q, t): normalization, then rigid and prescribed strains."""
        return np.concatenate([self._normalization(q), self.evaluator.strain_constraints(
            q, loads, self.angle_ref)])

    def prescribed_rows(self) -> np.ndarray:
        """Constraint rows of the prescribed strains, in LoadState.prescribed order."""
        rows = []
        for e, entry in enumerate(self.model.elements):
            rows += [r for r, i in zip(self.row_of[e], self.constrained[e], strict=True)
                     if entry.kinds[i] is StrainKind.PRESCRIBED]
        return np.array(rows, int)

    def static_system(self, q: np.ndarray, mu: np.ndarray, loads: LoadState,
                      load_tangent: bool = True) -> StaticSystem:
        """Residual ∇P + Cᵀμ, its tangent, c and C = ∂c/∂q (full size).

        With ``load_tangent=False`` the tangent omits −∂f/∂q (gravity by differences,
        nodal moments), which a caller may evaluate less often.
        """
        t = self.evaluator.strain_terms(q, mu, loads, self.angle_ref, tangent=True)
        r = t.residual - self.external_force(q, loads)
        K = t.geometric
        if load_tangent:
            K -= self.external_tangent(q, loads)
        K += t.elastic
        self._add_normalization(q, mu, r, K)
        return StaticSystem(r, K, np.concatenate([self._normalization(q), t.values]),
                            self._jacobian(q, t.jacobian))

    def tangent(self, q: np.ndarray, mu: np.ndarray,
                loads: LoadState) -> tuple[np.ndarray, np.ndarray]:
        """(K, C): the tangent of ∇P + Cᵀμ without the −∂f/∂q terms, and C (full size).

        What :meth:`static_system` returns with ``load_tangent=False``, without the
        residual and the constraint values (for refreshing an iteration matrix).
        """
        t = self.evaluator.strain_terms(q, mu, loads, self.angle_ref, tangent=True)
        K = t.geometric
        K += t.elastic
        rot = self.norm_rot
        K[rot, rot] += mu[:len(rot), None]
        return K, self._jacobian(q, t.jacobian)

    def residual(self, q: np.ndarray, mu: np.ndarray, loads: LoadState):
        """(∇P + Cᵀμ − f, c) without any tangent (full size).

        The cheap evaluation of a modified Newton iteration.
        """
        r, values = self.evaluator.strain_residual(q, mu, loads, self.angle_ref)
        r = r - self.external_force(q, loads)
        self._add_normalization(q, mu, r)
        return r, np.concatenate([self._normalization(q), values])

    # ------------------------------------------------------------------------ loads
    def external_force(self, q: np.ndarray, loads: LoadState) -> np.ndarray:
        """Generalized external force f(q, t): forces, moments 2ΛᵀM, gravity."""
        f = np.zeros(self.n_q)
        for k, load in enumerate(self.model.forces):
            f[NODE_SIZE * load.node + np.array(POSITION)] += loads.forces[k] * load.force
        for k, load in enumerate(self.model.moments):
            rot = NODE_SIZE * load.node + np.array(ORIENTATION)
            f[rot] += 2.0 * lambda_matrix(q[rot]).T @ (loads.moments[k] * load.moment)
        g = loads.gravity * np.asarray(self.model.gravity, float)
        if np.any(g):
            f += self.evaluator.gravity_force(q, g)
        return f

    def external_tangent(self, q: np.ndarray, loads: LoadState) -> np.ndarray:
        """∂f/∂q: the moment terms exactly (Λ is linear in λ), gravity by differences."""
        K = np.zeros((self.n_q, self.n_q))
        for k, load in enumerate(self.model.moments):
            rot = NODE_SIZE * load.node + np.array(ORIENTATION)
            m = loads.moments[k] * load.moment
            K[np.ix_(rot, rot)] += 2.0 * np.column_stack(
                [lambda_matrix(np.eye(4)[j]).T @ m for j in range(4)])
        g = loads.gravity * np.asarray(self.model.gravity, float)
        if np.any(g):
            K += self.evaluator.gravity_tangent(q, g)
        return K

    def is_conservative(self) -> bool:
        """False if nodal moments on Euler-parameter nodes make the tangent unsymmetric."""
        return not any(np.any(m.moment) for m in self.model.moments)

    # ---------------------------------------------------------------------- inertia
    def mass(self, q: np.ndarray) -> np.ndarray:
        """Global mass matrix M(q) (Eq. 31 per superelement), full size."""
        return self.evaluator.mass(q)

    def inertia_forces(self, q: np.ndarray, v: np.ndarray, acc: np.ndarray) -> np.ndarray:
        """M(q) q̈ + h(q, q̇) (Eq. 35), full size."""
        return self.evaluator.inertia_forces(q, v, acc)

    def velocity_forces(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """h(q, q̇) of Eq. (35b), summed over the elements."""
        return self.evaluator.velocity_forces(q, v)

    def momentum(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Generalized momentum p = M(q) q̇ (= ∂T/∂q̇), full size."""
        return self.evaluator.momentum(q, v)

    def momentum_terms(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(p, ∂T/∂q): the momentum M q̇ and the gradient of T at fixed q̇, full size.

        Lagrange's equations in momentum form are ṗ = ∂T/∂q + Q (h = Ṁ q̇ − ∂T/∂q).
        """
        return self.evaluator.momentum_terms(q, v)

    def momentum_jacobian(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """G = ∂(M(q) q̇)/∂q at fixed q̇ (differences); ∂h/∂q̇ = G + Ṁ − Gᵀ."""
        if not np.any(v):
            return np.zeros((self.n_q, self.n_q))
        return self.evaluator.momentum_jacobian(q, v)

    def velocity_tangent(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """∂h/∂q̇ (gyroscopic matrix).

        Exact for the co-rotational elements on the vectorized path (see
        :mod:`dynamics.elements.batched_inertia`), else central differences.
        """
        if not np.any(v):
            return np.zeros((self.n_q, self.n_q))
        return self.evaluator.velocity_tangent(q, v)

    def constraint_curvature(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """vᵀ ∇²c_k v per constraint: the acceleration-level term of c̈ = C a + (…)."""
        out = np.zeros(self.n_c)
        for k, rot in enumerate(self.norm_rot):
            out[k] = v[rot] @ v[rot]
        for e, entry in enumerate(self.model.elements):
            d, x = self.dofs[e], q[self.dofs[e]]
            for row, i in zip(self.row_of[e], self.constrained[e], strict=True):
                unit = np.zeros(entry.element.n_strain)
                unit[i] = 1.0
                out[row] = v[d] @ entry.element.strain_hessian(x, unit) @ v[d]
        return out

    # ------------------------------------------------------------- energies, strains
    def elastic_energy(self, q: np.ndarray) -> float:
        """Σ_e U_e: ½ (g − g0)_Eᵀ S_EE (g − g0)_E (Eq. 16) plus any higher-order terms."""
        return self.evaluator.strain_energy(q, self.angle_ref)

    def gravity_potential(self, q: np.ndarray, loads: LoadState) -> float:
        """Potential of the gravity field of ``loads`` [J] (gravity force = its −gradient)."""
        g = loads.gravity * np.asarray(self.model.gravity, float)
        return self.evaluator.gravity_potential(q, g) if np.any(g) else 0.0

    def load_potential(self, q: np.ndarray, loads: LoadState) -> float:
        """−Σ Fᵀ(r − r0) − Σ Q (g_i − g_i0): potential of the conservative point loads."""
        value = 0.0
        for k, load in enumerate(self.model.forces):
            pos = NODE_SIZE * load.node + np.array(POSITION)
            value -= loads.forces[k] * load.force @ (q[pos] - self.q0[pos])
        for k, load in enumerate(self.model.strain_loads):
            d = self.dofs[load.element]
            g = self._element_strains(load.element, q[d])[load.strain]
            value -= loads.strain_loads[k] * load.value * (g - self.g0[load.element][load.strain])
        return value

    def strains(self, q: np.ndarray) -> list[np.ndarray]:
        """Generalized strains g of every element (angles continued on this branch)."""
        return [self._element_strains(e, q[d]) for e, d in enumerate(self.dofs)]
