"""The reference evaluator: one loop over the elements, each with its own methods.

The definition of every sum of :mod:`dynamics.evaluation`, written as it reads in the
paper: per element e with coordinates x_e = q[dofs_e],

    s_e = σ on the elastic strains (S_EE (g − g0)_E, Eq. 37, plus ∂(U3 + U4)/∂e of
          higher-order terms), μ on the constrained ones, −Q on the loaded ones;
    residual += D_eᵀ s_e,   K0 += D_Eᵀ S_EE D_E (+ D_hᵀ ∂²(U3 + U4)/∂e² D_h),
    geometric += Σ_i s_i ∂²g_i/∂x_e²,
    M += M_e (Eq. 31),      h += h_e (Eq. 35b).

Velocity and gravity tangents are central differences of the element functions.
"""

from __future__ import annotations

import numpy as np

from dynamics.evaluation import StrainTerms, central_jacobian
from dynamics.model import StrainKind


class ReferenceEvaluator:
    """Per-element evaluation of the element sums.

    Args:
        asm: the assembly (its dofs, strain kinds, constraint rows, g0, angle map).
    """

    def __init__(self, asm):
        self.n_q = asm.n_q
        self.model = asm.model
        self.dofs = asm.dofs
        self.g0 = asm.g0
        self.elastic, self.stiff, self.higher = asm.elastic, asm.stiff, asm.higher
        self.constrained, self.row_of = asm.constrained, asm.row_of
        self.strain_load_of = asm.strain_load_of
        self.angle_map = asm.angle_map
        self.n_norm = len(asm.norm_nodes)
        self.elements = [entry.element for entry in asm.model.elements]

    def _strains(self, e: int, x: np.ndarray, angles: np.ndarray) -> np.ndarray:
        return self.angle_map.continue_element(e, self.elements[e].strains(x), angles)

    def _stress(self, e: int, g: np.ndarray, mu: np.ndarray, loads) -> np.ndarray:
        """s_e: σ on elastic strains, μ on constrained, −Q on loaded ones."""
        s = np.zeros(self.elements[e].n_strain)
        el = self.elastic[e]
        if len(el):
            s[el] = self.stiff[e] @ (g[el] - self.g0[e][el])
        h = self.higher[e]
        if h is not None:
            s[h.strains] += h.terms.gradient(g[h.strains] - self.g0[e][h.strains])
        s[self.constrained[e]] += mu[self.row_of[e]]
        for i, k in self.strain_load_of[e]:
            s[i] -= self.model.strain_loads[k].value * loads.strain_loads[k]
        return s

    def _constraint_values(self, e: int, g: np.ndarray, loads, out: np.ndarray, p: int) -> int:
        """Write g_i − g_i0 (− Δg) of element e's constrained strains into ``out``."""
        kinds = self.model.elements[e].kinds
        rows = self.row_of[e] - self.n_norm
        for j, i in enumerate(self.constrained[e]):
            out[rows[j]] = g[i] - self.g0[e][i]
            if kinds[i] is StrainKind.PRESCRIBED:
                out[rows[j]] -= loads.prescribed[p]
                p += 1
        return p

    def strain_residual(self, q, mu, loads, angles):  # noqa: D102
        t = self.strain_terms(q, mu, loads, angles, tangent=False)
        return t.residual, t.values

    def strain_terms(self, q, mu, loads, angles, tangent: bool) -> StrainTerms:  # noqa: D102
        n_s = sum(len(c) for c in self.constrained)
        r = np.zeros(self.n_q)
        K0 = np.zeros((self.n_q, self.n_q)) if tangent else None
        G = np.zeros((self.n_q, self.n_q)) if tangent else None
        C, c, p = np.zeros((n_s, self.n_q)), np.zeros(n_s), 0
        for e, el in enumerate(self.elements):
            d, x = self.dofs[e], q[self.dofs[e]]
            g = self._strains(e, x, angles)
            s = self._stress(e, g, mu, loads)
            J = el.strain_jacobian(x)
            r[d] += J.T @ s
            if tangent:
                dd = np.ix_(d, d)
                G[dd] += el.strain_hessian(x, s)
                E = self.elastic[e]
                if len(E):
                    K0[dd] += J[E].T @ self.stiff[e] @ J[E]
                h = self.higher[e]
                if h is not None:
                    Jh = J[h.strains]
                    K0[dd] += Jh.T @ h.terms.hessian(g[h.strains] - self.g0[e][h.strains]) @ Jh
            C[np.ix_(self.row_of[e] - self.n_norm, d)] = J[self.constrained[e]]
            p = self._constraint_values(e, g, loads, c, p)
        return StrainTerms(r, K0, G, C, c)

    def strain_angles(self, q, angles) -> np.ndarray:  # noqa: D102
        return np.array([self._strains(e, q[self.dofs[e]], angles)[i]
                         for e, i in self.angle_map.items])

    def strain_constraints(self, q, loads, angles) -> np.ndarray:  # noqa: D102
        c, p = np.zeros(sum(len(con) for con in self.constrained)), 0
        for e in range(len(self.elements)):
            if len(self.constrained[e]):
                g = self._strains(e, q[self.dofs[e]], angles)
                p = self._constraint_values(e, g, loads, c, p)
        return c

    # ---------------------------------------------------------------------- inertia
    def mass(self, q) -> np.ndarray:  # noqa: D102
        M = np.zeros((self.n_q, self.n_q))
        for el, d in zip(self.elements, self.dofs, strict=True):
            M[np.ix_(d, d)] += el.mass_matrix(q[d])
        return M

    def velocity_forces(self, q, v) -> np.ndarray:  # noqa: D102
        h = np.zeros(self.n_q)
        for el, d in zip(self.elements, self.dofs, strict=True):
            h[d] += el.velocity_forces(q[d], v[d])
        return h

    def inertia_forces(self, q, v, acc) -> np.ndarray:  # noqa: D102
        return self.mass(q) @ acc + self.velocity_forces(q, v)

    def velocity_tangent(self, q, v) -> np.ndarray:  # noqa: D102
        Ct = np.zeros((self.n_q, self.n_q))
        for el, d in zip(self.elements, self.dofs, strict=True):
            x = q[d]
            Ct[np.ix_(d, d)] += central_jacobian(
                lambda xd, el=el, x=x: el.velocity_forces(x, xd), v[d])
        return Ct

    def momentum(self, q, v) -> np.ndarray:  # noqa: D102
        return self.mass(q) @ v

    def momentum_terms(self, q, v):  # noqa: D102
        out = np.zeros(self.n_q)
        for el, d in zip(self.elements, self.dofs, strict=True):
            out[d] += el.kinetic_gradient(q[d], v[d])
        return self.momentum(q, v), out

    def momentum_jacobian(self, q, v) -> np.ndarray:  # noqa: D102
        G = np.zeros((self.n_q, self.n_q))
        for el, d in zip(self.elements, self.dofs, strict=True):
            xd = v[d]
            G[np.ix_(d, d)] += central_jacobian(lambda x, el=el, xd=xd: el.mass_matrix(x) @ xd,
                                                q[d])
        return G

    # --------------------------------------------------------------------- energies
    def strain_energy(self, q, angles) -> float:  # noqa: D102
        energy = 0.0
        for e in range(len(self.elements)):
            E = self.elastic[e]
            if len(E):
                g = self._strains(e, q[self.dofs[e]], angles)
                dg = g[E] - self.g0[e][E]
                energy += 0.5 * dg @ self.stiff[e] @ dg
                h = self.higher[e]
                if h is not None:
                    energy += float(h.terms.energy(g[h.strains] - self.g0[e][h.strains]))
        return energy

    def gravity_potential(self, q, g) -> float:  # noqa: D102
        return float(sum(el.gravity_potential(q[d], g)
                         for el, d in zip(self.elements, self.dofs, strict=True)))

    # ---------------------------------------------------------------------- gravity
    def gravity_force(self, q, g) -> np.ndarray:  # noqa: D102
        f = np.zeros(self.n_q)
        for el, d in zip(self.elements, self.dofs, strict=True):
            f[d] += el.gravity_force(q[d], g)
        return f

    def gravity_tangent(self, q, g) -> np.ndarray:  # noqa: D102
        K = np.zeros((self.n_q, self.n_q))
        for el, d in zip(self.elements, self.dofs, strict=True):
            K[np.ix_(d, d)] += central_jacobian(lambda x, el=el: el.gravity_force(x, g), q[d])
        return K
