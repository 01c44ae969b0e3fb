"""The element protocol shared by every element of `dynamics`.

An element connects ``n_nodes`` nodes and may own ``n_eta`` generalized
coordinates η̄ (superelement modes, Eq. 15).  Its coordinate vector is

    x_e = (r^1, λ^1, r^2, λ^2, …, r^n, λ^n, η̄_e)        (7 n + n_eta entries)

with positions r [m] and Euler parameters λ = (λ0, λ1, λ2, λ3) of each node
(Eqs. 12, 13, 25).  Positions of nodes the element does not use (e.g. of a hinge)
are simply not referenced: their rows and columns in every derivative are zero.

The element describes itself by *generalized strains* g(x_e) (SPACAR's
deformations; for the superelement g = (ε, η̄), Eqs. 14-15) and, optionally, a
constant stiffness S_e so that its potential is ½ (g − g0)ᵀ S_e (g − g0) and its
stress resultants are σ = S_e (g − g0) (Eq. 37); a superelement may add cubic and
quartic terms to that potential (:meth:`Element.higher_order_terms`,
:mod:`dynamics.evaluation.higher_order`).  Which strains are elastic,
rigid (constraints), free or prescribed is decided by the model, not the element.

Every method takes its state as arguments and returns arrays: elements hold no
evolving state.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

#: Coordinates per node: position (3) + Euler parameters (4).
NODE_SIZE = 7


class Element(ABC):
    """Base class: class data plus a handful of pure methods.

    Attributes:
        nodes: indices of the element's nodes in the model, in element order.
        n_eta: number of generalized coordinates η̄ owned by the element.
        n_strain: number of generalized strains g.
        uses_position: per node, whether the element references its position r.
        angle_strains: indices of the strains that are angles, known from the
            configuration only modulo 2π (a hinge angle); the analyses continue them
            along the solution path (:meth:`dynamics.assembly.Assembly.angles`).
    """

    nodes: tuple[int, ...]
    n_eta: int = 0
    n_strain: int = 0
    uses_position: tuple[bool, ...] = ()
    angle_strains: tuple[int, ...] = ()

    @property
    def n_x(self) -> int:
        """Length of the element coordinate vector x_e."""
        return NODE_SIZE * len(self.nodes) + self.n_eta

    @property
    def strain_names(self) -> tuple[str, ...]:
        """Names of the generalized strains, for reports (default ``g1``, ``g2``, …)."""
        return tuple(f"g{i + 1}" for i in range(self.n_strain))

    # -- kinematics ------------------------------------------------------------------
    @abstractmethod
    def strains(self, x: np.ndarray) -> np.ndarray:
        """Generalized strains g(x_e), shape (n_strain,)."""

    @abstractmethod
    def strain_jacobian(self, x: np.ndarray) -> np.ndarray:
        """∂g/∂x_e, shape (n_strain, n_x) (D,x of Eq. 33, plus I for η̄)."""

    @abstractmethod
    def strain_hessian(self, x: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Σ_i s_i ∂²g_i/∂x_e², shape (n_x, n_x) (the σ·D,xx of stress stiffening)."""

    # -- constitutive ----------------------------------------------------------------
    def stiffness(self) -> np.ndarray | None:
        """Constant stiffness S_e (n_strain × n_strain), or None for a massless rigid link."""
        return None

    def higher_order_terms(self):
        """Cubic and quartic terms of the strain energy in g − g0, or None (quadratic).

        A :class:`superelement.higher_order.HigherOrderTerms` whose coordinates index the
        element's strains g; the energy is then ½ eᵀ S_e e + (1/6) C e e e + (1/24) Q e e e e.
        """
        return None

    # -- inertia ---------------------------------------------------------------------
    def mass_matrix(self, x: np.ndarray) -> np.ndarray:
        """M(x_e), shape (n_x, n_x), so that T = ½ ẋ_eᵀ M ẋ_e (Eqs. 21, 31)."""
        return np.zeros((self.n_x, self.n_x))

    def velocity_forces(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:
        """h(x_e, ẋ_e): inertia forces quadratic in the velocities (Eq. 35b)."""
        return np.zeros(self.n_x)

    def kinetic_gradient(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:
        """∂T/∂x_e at fixed ẋ_e, T = ½ ẋ_eᵀ M(x_e) ẋ_e (so that h = Ṁ ẋ_e − ∂T/∂x_e).

        The momentum form of the equations of motion, d(M ẋ)/dt = ∂T/∂x + Q, needs it.
        Default: central differences of T (exact to rounding where M is at most
        quadratic in x; zero where M does not depend on x, e.g. on the positions).
        """
        if type(self).mass_matrix is Element.mass_matrix:
            return np.zeros(self.n_x)
        xd = np.asarray(xd, float)
        step = 1e-6 * max(1.0, float(np.abs(x).max()))
        out = np.zeros(self.n_x)
        for j in range(self.n_x):
            dx = np.zeros(self.n_x)
            dx[j] = step
            out[j] = xd @ (self.mass_matrix(x + dx) - self.mass_matrix(x - dx)) @ xd \
                / (4.0 * step)
        return out

    def gravity_force(self, x: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Generalized force of a uniform gravity field g (3,) [m/s²] on the element's mass."""
        return np.zeros(self.n_x)

    def gravity_potential(self, x: np.ndarray, g: np.ndarray) -> float:
        """Potential V of gravity [J], with gravity_force = −∂V/∂x_e (0 for no mass)."""
        return 0.0
