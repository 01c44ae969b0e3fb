"""Common kinematics of the two-node elements (beam, rigid beam, superelement).

Placement: the reference length l0 = |r^q − r^p| and the initial orientation R0 of
Eq. (12), whose first column ēX points from p to q (notes §2a: ēY is the user's
y axis made orthogonal to ēX, by default the global axis along the smallest
|component| of ēX).  The strains are those of :mod:`dynamics.elements.beam_strains`.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.base import Element
from dynamics.elements.beam_strains import beam_primitives, strain_map
from dynamics.elements.corotational_gravity import CorotationalGravity
from dynamics.elements.corotational_mass import CorotationalInertia
from dynamics.elements.kinematics import chain
from dynamics.rotations import frame_from_axis
from superelement.errors import ModelError
from superelement.file import EPSILON_NAMES


def chord_frame(r_p, r_q, y_axis=None, name: str = "element") -> tuple[float, np.ndarray]:
    """l0 and R0 of a two-node element from its node positions (notes §2a).

    Raises:
        ModelError: coincident nodes, or a y axis parallel to the chord.
    """
    chord = np.asarray(r_q, float) - np.asarray(r_p, float)
    l0 = float(np.linalg.norm(chord))
    if not l0 > 0.0:
        raise ModelError(f"{name}: nodes p and q coincide (zero length)")
    try:
        R0 = frame_from_axis(chord, y_axis)
    except ValueError as exc:
        raise ModelError(f"{name}: {exc}") from None
    return l0, R0


class TwoNodeElement(Element):
    """Element with nodes (p, q) and the six strains of Eq. (14b).

    Coordinates x_e = (r^p, λ^p, r^q, λ^q, η̄); with ``second_order`` ε1, ε2 carry the
    second-order terms of notes §2a.

    Attributes:
        l0: reference length [m].
        R0: (3, 3) initial orientation, columns ēX, ēY, ēZ.
        second_order: whether ε1, ε2 carry the second-order terms of notes §2a.
        primitives: the dot products of Eq. (14b) (:func:`beam_primitives`), which with
            :meth:`scalar_map` give the strains (also evaluated in batches,
            :mod:`dynamics.elements.batched`).
    """

    n_strain = 6
    uses_position = (True, True)

    def __init__(self, nodes, l0: float, R0: np.ndarray, second_order: bool, n_eta: int = 0):
        if len(nodes) != 2:
            raise ModelError(f"a two-node element needs 2 nodes, got {nodes}")
        self.nodes = tuple(int(n) for n in nodes)
        self.l0 = float(l0)
        self.R0 = np.array(R0, float)
        self.second_order = bool(second_order)
        self.n_eta = int(n_eta)
        self.primitives = beam_primitives(self.R0, self.n_x)

    @property
    def strain_names(self) -> tuple[str, ...]:  # noqa: D102
        return EPSILON_NAMES + tuple(getattr(self, "eta_names", ()))

    def scalar_map(self, q, hessian: bool = True):
        """The scalar map ε = φ(q) of the primitives (:func:`strain_map`)."""
        return strain_map(q, self.l0, self.second_order, hessian)

    def deformations(self, x: np.ndarray) -> np.ndarray:
        """The six deformation coordinates ε (or ε*)."""
        return self.scalar_map(self.primitives.values(x), hessian=False).value

    def strains(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.deformations(x)

    def strain_jacobian(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        return chain(self.primitives, self.scalar_map, x)[1]

    def strain_hessian(self, x: np.ndarray, s: np.ndarray) -> np.ndarray:  # noqa: D102
        return chain(self.primitives, self.scalar_map, x)[2](s)


class CorotationalMassElement(TwoNodeElement):
    """A two-node element with a constant local mass matrix M̄ (the beam, the superelement).

    Its inertia is Eqs. (26)–(31) and (35b) and its gravity the conservative potential
    of the same M̄ (``corotational_gravity.py``); call :meth:`_set_mass` in ``__init__``.

    Attributes:
        inertia: the :class:`CorotationalInertia` of M̄.
        gravity: the :class:`CorotationalGravity` of M̄.
    """

    def _set_mass(self, M_bar: np.ndarray) -> None:
        self.inertia = CorotationalInertia(self.R0, M_bar)
        self.gravity = CorotationalGravity(self.R0, M_bar, self.l0)

    def mass_matrix(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.inertia.mass_matrix(x)

    def velocity_forces(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.inertia.velocity_forces(x, xd)

    def kinetic_gradient(self, x: np.ndarray, xd: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.inertia.kinetic_gradient(x, xd)

    def gravity_force(self, x: np.ndarray, g: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.gravity.force(x, g)

    def gravity_potential(self, x: np.ndarray, g: np.ndarray) -> float:  # noqa: D102
        return self.gravity.potential(x, g)
