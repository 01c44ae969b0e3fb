"""The nonlinear two-node superelement (Sect. 3) placed between two model nodes.

Coordinates x_e = (r^p, λ^p, r^q, λ^q, η̄) (Eqs. 13, 15); generalized strains
g = (ε, η̄) with ε of Eq. (14b) (first order, as in the paper), so

    D,x = [∂ε/∂x, 0; 0, I],     Σ_i s_i ∂²g_i/∂x² = Σ_{i≤6} s_i ∂²ε_i/∂x²  (η̄ enters linearly);

stiffness S = [A; I]ᵀ S̄ [A; I] (Eq. 20) from the file, with the optional cubic and
quartic energy terms of a schema-1.1 file (:meth:`Superelement.higher_order_terms`,
evaluated by :mod:`dynamics.evaluation.higher_order`); mass M(x) = [B; I]ᵀ M̄ [B; I]
(Eq. 31) and the velocity forces h (Eq. 35b) of
:mod:`dynamics.elements.corotational_mass`; gravity: the conservative co-rotational
potential of :mod:`dynamics.elements.corotational_gravity` (equal to the consistent
load [B; I]ᵀ M̄ {t_g, 0, t_g, 0, 0} at undeformed configurations).

Placement.  The model gives the node positions r^p, r^q; |r^q − r^p| must equal the
file's l0 (relative 1e-6).  R0 (Eq. 12) is

* the file's R0 when the model chord is parallel to the file's ēX and no y axis is
  given;
* otherwise, without a y axis, the file's R0 turned by the smallest rotation that maps
  the file chord onto the model chord (an antiparallel chord needs a y axis);
* with a y axis: ēX along the model chord and ēY the y axis made orthogonal to it
  (the file's local frame is then placed with its ēY along that direction).
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.two_node import CorotationalMassElement
from dynamics.rotations import frame_from_axis, from_axis_angle, rotation_matrix
from superelement.errors import ModelError
from superelement.file import InterfaceTrace, SuperelementData, read

#: Relative tolerance on |r^q − r^p| = l0 at placement.
LENGTH_TOLERANCE = 1e-6


def place_frame(data: SuperelementData, r_p, r_q, y_axis=None, name: str = "superelement"):
    """R0 of a superelement placed between r_p and r_q (rules in the module docstring).

    Raises:
        ModelError: the node distance differs from l0, or the placement is ambiguous.
    """
    chord = np.asarray(r_q, float) - np.asarray(r_p, float)
    length = float(np.linalg.norm(chord))
    if abs(length - data.l0) > LENGTH_TOLERANCE * data.l0:
        raise ModelError(f"{name}: node distance {length:.9g} m differs from the "
                         f"superelement's l0 = {data.l0:.9g} m (relative tolerance "
                         f"{LENGTH_TOLERANCE:g})")
    e_model = chord / length
    if y_axis is not None:
        try:
            return frame_from_axis(e_model, y_axis)
        except ValueError as exc:
            raise ModelError(f"{name}: {exc}") from None
    e_file = data.R0[:, 0]
    axis = np.cross(e_file, e_model)
    s, c = float(np.linalg.norm(axis)), float(e_file @ e_model)
    if s < 1e-12 and c > 0.0:
        return data.R0.copy()
    if s < 1e-12:
        raise ModelError(f"{name}: the model chord is opposite to the file's ēX; "
                         "give a y_axis to place the superelement")
    turn = rotation_matrix(from_axis_angle(axis, np.arctan2(s, c)))
    return turn @ data.R0


class Superelement(CorotationalMassElement):
    """A superelement from a :class:`SuperelementData` between model nodes (p, q).

    Args:
        nodes: model indices (p, q).
        data: the superelement file's content.
        r_p, r_q: initial model positions of the boundary nodes [m].
        y_axis: optional ēY direction (see the module docstring).
        name: label used in error messages.

    Attributes:
        data: the file data (S̄, M̄, traces, provenance …).
        R0: placed initial orientation (columns ēX, ēY, ēZ in the model frame).
        eta_names, eta_kinds: names and kinds of the element's η̄ (Eq. 15), in order.
    """

    def __init__(self, nodes, data: SuperelementData, r_p, r_q, y_axis=None,
                 name: str | None = None):
        self.name = name or f"superelement {tuple(nodes)}"
        R0 = place_frame(data, r_p, r_q, y_axis, self.name)
        super().__init__(nodes, data.l0, R0, second_order=False, n_eta=data.n_eta)
        self.data = data
        self.n_strain = 6 + data.n_eta
        self.eta_names = tuple(data.eta_names)
        self.eta_kinds = tuple(data.eta_kinds)
        self._S = data.S
        self._set_mass(data.M_bar)

    @classmethod
    def from_file(cls, nodes, path, r_p, r_q, y_axis=None, name: str | None = None):
        """Read a superelement file (:func:`superelement.file.read`) and place it."""
        return cls(nodes, read(path), r_p, r_q, y_axis=y_axis, name=name or f"{path}")

    @property
    def placement_rotation(self) -> np.ndarray:
        """Q = R0 R0_fileᵀ: maps the file's global frame onto the model's."""
        return self.R0 @ self.data.R0.T

    def trace_in_model(self, eta_name: str) -> InterfaceTrace:
        """The interface trace of a deformable-interface coordinate, in model components.

        Points (relative to the boundary node) and displacements are rotated from the
        local frame to the model's global frame at the initial configuration, so two
        superelements that meet at a node can compare the traces directly (Sect. 4.1).

        Raises:
            ModelError: ``eta_name`` is not a deformable-interface coordinate.
        """
        tr = self.data.traces.get(eta_name)
        if tr is None:
            raise ModelError(f"{self.name}: {eta_name!r} is not a deformable-interface "
                             f"coordinate (have {sorted(self.data.traces)})")
        return InterfaceTrace(side=tr.side, identifier=tr.identifier,
                              points=tr.points @ self.R0.T,
                              displacements=tr.displacements @ self.R0.T)

    def strains(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        return np.concatenate([self.deformations(x), x[14:]])

    def strain_jacobian(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        J = np.zeros((self.n_strain, self.n_x))
        J[:6] = super().strain_jacobian(x)
        J[6:, 14:] = np.eye(self.n_eta)
        return J

    def strain_hessian(self, x: np.ndarray, s: np.ndarray) -> np.ndarray:  # noqa: D102
        return super().strain_hessian(x, np.asarray(s, float)[:6])

    def stiffness(self) -> np.ndarray:  # noqa: D102
        return self._S.copy()

    def higher_order_terms(self):
        """The file's cubic and quartic strain-energy terms (schema 1.1), or None."""
        return self.data.higher_order
