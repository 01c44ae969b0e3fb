"""Vectorized co-rotational inertia and gravity of many two-node elements (Eqs. 26-31, 35b).

The same formulas as :class:`~dynamics.elements.corotational_mass.CorotationalInertia`
and :class:`~dynamics.elements.corotational_gravity.CorotationalGravity`, evaluated
for all beams and superelements of a model at once with a leading element axis.
Elements with fewer η̄ than the largest are padded with zero rows and columns of M̄
(their padded coordinates are a dummy zero slot), so one einsum serves all.

Tangents for the Newton iteration matrix:

* ∂h/∂q̇ is exact: h is a quadratic form in q̇ (Eq. 35b), so the central difference
  with a unit-size step, (h(q̇ + e_j) − h(q̇ − e_j))/2, has no truncation error;
* ∂f_g/∂q by central differences, all elements at once (each element's force
  depends on its own coordinates only, so one batched call per local coordinate).
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.batched import BatchedDotProducts
from dynamics.elements.beam import Beam
from dynamics.elements.superelement import Superelement
from dynamics.rotations import (
    lambda_bar_matrices,
    rotate_jacobians,
    rotation_matrices,
    rotation_rates,
)

_C = np.array([1.0, -1.0, -1.0, -1.0])
_LP, _LQ = slice(3, 7), slice(10, 14)


def has_corotational_inertia(element) -> bool:
    """True for the library's beams and superelements (methods not overridden)."""
    cls = type(element)
    return isinstance(element, Beam | Superelement) and \
        cls.mass_matrix in (Beam.mass_matrix, Superelement.mass_matrix) and \
        cls.velocity_forces in (Beam.velocity_forces, Superelement.velocity_forces) and \
        cls.gravity_force in (Beam.gravity_force, Superelement.gravity_force)


def _average(X):
    s = X[:, _LP] + X[:, _LQ]
    n = np.linalg.norm(s, axis=1)
    lam_r = s / n[:, None]
    N = (np.eye(4) - lam_r[:, :, None] * lam_r[:, None, :]) / n[:, None, None]
    return lam_r, N


class InertiaGroup:
    """Mass, velocity forces and gravity of n two-node elements.

    Args:
        elements: beams / superelements.
        n_x: padded coordinate count 14 + max n_eta.
    """

    def __init__(self, elements, n_x: int):
        n = len(elements)
        self.n, self.n_x = n, n_x
        self._elements, self._tile = list(elements), None
        m = n_x - 14
        self.R0t = np.stack([e.inertia.R0.T for e in elements])
        self.M_bar = np.zeros((n, 12 + m, 12 + m))
        for k, e in enumerate(elements):
            k_e = e.inertia.M_bar.shape[0]
            self.M_bar[k, :k_e, :k_e] = e.inertia.M_bar
        self.Mmm, self.Mme = self.M_bar[:, :12, :12], self.M_bar[:, :12, 12:]
        self.Q = self.M_bar[:, :, 0:3] + self.M_bar[:, :, 6:9]
        grav = [e.gravity for e in elements]
        self.mass = np.array([gr.mass for gr in grav])
        self.c0 = np.stack([gr.c0 for gr in grav])
        self.L = grav[0].selection
        self.offset = np.stack([gr.offset for gr in grav])
        self.prims = BatchedDotProducts([gr.primitives for gr in grav], 21)

    # ------------------------------------------------------------------ inertia
    def b_matrix(self, X, average=None):
        """B of Eq. (29), (n, 12, 14), and T = R0ᵀ Rrᵀ (``average``: (λr, N) if at hand)."""
        lam_r, _ = _average(X) if average is None else average
        T = self.R0t @ rotation_matrices(lam_r).transpose(0, 2, 1)
        B = np.zeros((self.n, 12, 14))
        B[:, 0:3, 0:3] = B[:, 6:9, 7:10] = T
        B[:, 3:6, _LP] = 2.0 * self.R0t @ lambda_bar_matrices(X[:, _LP])
        B[:, 9:12, _LQ] = 2.0 * self.R0t @ lambda_bar_matrices(X[:, _LQ])
        return B

    def mass_matrices(self, X):
        """M = [B; I]ᵀ M̄ [B; I] (Eq. 31), (n, n_x, n_x)."""
        T = np.zeros((self.n, self.M_bar.shape[1], self.n_x))
        T[:, :12, :14] = self.b_matrix(X)
        T[:, 12:, 14:] = np.eye(self.n_x - 14)
        return T.transpose(0, 2, 1) @ self.M_bar @ T

    def _b_dot_and_star(self, X, Xd):
        lam_r, N = _average(X)
        lam_r_dot = np.einsum("nij,nj->ni", N, Xd[:, _LP] + Xd[:, _LQ])
        Bd = np.zeros((self.n, 12, 14))
        Bs = np.zeros((self.n, 12, 14))
        Bd[:, 0:3, 0:3] = Bd[:, 6:9, 7:10] = \
            self.R0t @ rotation_rates(lam_r, lam_r_dot).transpose(0, 2, 1)
        conj = lam_r * _C
        CN = _C[None, :, None] * N
        for rows, r in ((slice(0, 3), slice(0, 3)), (slice(6, 9), slice(7, 10))):
            blk = self.R0t @ rotate_jacobians(conj, Xd[:, r]) @ CN
            Bs[:, rows, _LP] = Bs[:, rows, _LQ] = blk
        for rows, cols in ((slice(3, 6), _LP), (slice(9, 12), _LQ)):
            blk = 2.0 * self.R0t @ lambda_bar_matrices(Xd[:, cols])
            Bd[:, rows, cols] = blk
            Bs[:, rows, cols] = -blk
        return Bd, Bs

    def velocity_forces(self, X, Xd):
        """H of Eq. (35b), (n, n_x)."""
        B = self.b_matrix(X)
        Bd, Bs = self._b_dot_and_star(X, Xd)
        xd = Xd[:, :14]
        p = np.einsum("nij,nj->ni", self.Mmm, np.einsum("nij,nj->ni", B, xd)) \
            + np.einsum("nij,nj->ni", self.Mme, Xd[:, 14:])
        bdx = np.einsum("nij,nj->ni", Bd, xd)
        mb = np.einsum("nij,nj->ni", self.Mmm, bdx)
        h = np.empty((self.n, self.n_x))
        h[:, :14] = np.einsum("nij,ni->nj", Bd - Bs, p) + np.einsum("nij,ni->nj", B, mb)
        h[:, 14:] = np.einsum("nij,ni->nj", self.Mme, bdx)
        return h

    def momenta(self, X, Xd):
        """M ẋ per element, (n, n_x), without forming M: [Bᵀ (M̄ v̄)_μ; (M̄ v̄)_η]."""
        return self._momenta(self.b_matrix(X), Xd)[0]

    def _momenta(self, B, Xd):
        V = np.empty((self.n, self.M_bar.shape[1]))
        V[:, :12] = np.einsum("nij,nj->ni", B, Xd[:, :14])
        V[:, 12:] = Xd[:, 14:]
        P = np.einsum("nij,nj->ni", self.M_bar, V)
        out = np.empty((self.n, self.n_x))
        out[:, :14] = np.einsum("nij,ni->nj", B, P[:, :12])
        out[:, 14:] = P[:, 12:]
        return out, P

    def momentum_terms(self, X, Xd):
        """(M ẋ, ∂T/∂x at fixed ẋ) per element, (n, n_x) each.

        ∂T/∂x = (B*ᵀ (M̄μμ v̄ + M̄μη η̄̇), 0) (:mod:`~dynamics.elements.corotational_mass`),
        B*ᵀ P formed block by block (B* of :meth:`_b_dot_and_star` is not built).
        """
        average = _average(X)
        momenta, P = self._momenta(self.b_matrix(X, average), Xd)
        grad = np.zeros((self.n, self.n_x))
        grad[:, :14] = self._b_star_transpose(average, Xd, P[:, :12])
        return momenta, grad

    def _b_star_transpose(self, average, Xd, P):
        """B*ᵀ P (n, 14) for P (n, 12): the blocks of B* (:meth:`_b_dot_and_star`)."""
        lam_r, N = average
        conj = lam_r * _C
        PR = (P.reshape(self.n, 4, 1, 3) @ self.R0t[:, None])[:, :, 0, :]    # (n, 4, 3): R0 P
        lam = (PR[:, 0, None, :] @ rotate_jacobians(conj, Xd[:, 0:3]))[:, 0] \
            + (PR[:, 2, None, :] @ rotate_jacobians(conj, Xd[:, 7:10]))[:, 0]
        lam = ((lam * _C)[:, None, :] @ N)[:, 0]           # N is symmetric
        out = np.zeros((self.n, 14))
        out[:, _LP] = lam - 2.0 * (PR[:, 1, None, :] @ lambda_bar_matrices(Xd[:, _LP]))[:, 0]
        out[:, _LQ] = lam - 2.0 * (PR[:, 3, None, :] @ lambda_bar_matrices(Xd[:, _LQ]))[:, 0]
        return out

    def _central_columns(self, fun, X, step):
        """(fun(X + s e_j) − fun(X − s e_j)) / 2s of every column j, (n, n_out, n_x).

        All 2 n_x perturbed states in one call of ``fun(group, states)`` on this group
        repeated 2 n_x times (built once), instead of 2 n_x calls on n elements.
        """
        n, m = X.shape
        if self._tile is None:
            self._tile = InertiaGroup(self._elements * (2 * m), m)
        Xp = np.broadcast_to(X, (2, m, n, m)).copy()
        j = np.arange(m)
        Xp[0, j, :, j] += step
        Xp[1, j, :, j] -= step
        F = fun(self._tile, Xp.reshape(2 * m * n, m)).reshape(2, m, n, -1)
        return ((F[0] - F[1]) / (2.0 * step[None, :, None])).transpose(1, 2, 0)

    def momentum_jacobian(self, X, Xd, rel_step: float):
        """∂(M ẋ)/∂x at fixed ẋ (n, n_x, n_x) by central differences, all elements at once."""
        step = rel_step * np.maximum(1.0, np.abs(X).max(axis=1))
        Xd_all = np.tile(Xd, (2 * self.n_x, 1))
        return self._central_columns(lambda grp, Xs: grp.momenta(Xs, Xd_all), X, step)

    def velocity_tangent(self, X, Xd):
        """∂h/∂q̇ (n, n_x, n_x), exact (unit-step central differences of a quadratic)."""
        out = np.empty((self.n, self.n_x, self.n_x))
        step = max(1.0, float(np.abs(Xd).max(initial=0.0)))
        for j in range(self.n_x):
            d = np.zeros_like(Xd)
            d[:, j] = step
            out[:, :, j] = (self.velocity_forces(X, Xd + d)
                            - self.velocity_forces(X, Xd - d)) / (2.0 * step)
        return out

    # ------------------------------------------------------------------ gravity
    def _first_moments(self, X):
        """λr, N = ∂λr/∂λ, the vectors of the primitives and w (Eq. a) per element."""
        lam_r, N = _average(X)
        Xa = np.zeros((self.n, 21))
        Xa[:, :14] = X[:, :14]
        Xa[:, 17:21] = lam_r
        vals, jl = self.prims.vectors(Xa)
        mu = self.prims.values(vals) @ self.L.T + self.offset
        w = self.c0 + (mu[:, None, :] @ self.Q[:, :12])[:, 0] \
            + (X[:, None, 14:] @ self.Q[:, 12:])[:, 0]
        return lam_r, N, vals, jl, w

    def gravity_forces(self, X, g):
        """Conservative gravity f = −∂V/∂x (corotational_gravity), (n, n_x).

        f = (∂w/∂x)ᵀ t_g + (∂t_g/∂x)ᵀ w + m g on r^p, with (∂w/∂x)ᵀ t_g a vector–Jacobian
        product through the primitives (∂μ̄_loc/∂x is never formed).
        """
        g = np.asarray(g, float)
        lam_r, N, vals, jl, w = self._first_moments(X)
        t_g = (self.R0t @ rotation_matrices(lam_r).transpose(0, 2, 1)) @ g        # (n, 3)
        weights = (self.Q[:, :12] @ t_g[:, :, None])[:, :, 0] @ self.L           # (n, 15)
        fa = self.prims.weighted_gradient(vals, jl, weights)                      # (n, 21)
        f = np.empty((self.n, self.n_x))
        f[:, :14] = fa[:, :14]
        f[:, 14:] = (self.Q[:, 12:] @ t_g[:, :, None])[:, :, 0]
        f[:, :3] += self.mass[:, None] * g
        dt = self.R0t @ rotate_jacobians(lam_r * _C, np.broadcast_to(g, (self.n, 3))) \
            @ (_C[None, :, None] * N)
        lam = ((w[:, None, :] @ dt) + (fa[:, None, 17:21] @ N))[:, 0]   # N is symmetric
        f[:, _LP] += lam
        f[:, _LQ] += lam
        return f

    def gravity_potentials(self, X, g):
        """V = −m g·r^p − t_g·w per element [J] (corotational_gravity, Eq. a), (n,)."""
        g = np.asarray(g, float)
        lam_r, _, _, _, w = self._first_moments(X)
        t_g = (self.R0t @ rotation_matrices(lam_r).transpose(0, 2, 1)) @ g
        return -self.mass * (X[:, :3] @ g) - np.einsum("na,na->n", t_g, w)

    def gravity_tangent(self, X, g, rel_step: float):
        """∂f_g/∂x (n, n_x, n_x) by central differences, all elements at once."""
        step = rel_step * np.maximum(1.0, np.abs(X).max(axis=1))
        return self._central_columns(lambda grp, Xs: grp.gravity_forces(Xs, g), X, step)
