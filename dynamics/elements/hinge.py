"""SPACAR's hinge: relative rotation of two nodal triads about an axis (notes §2b).

The triads e^p = R(λ^p) R0, e^q = R(λ^q) R0 (Eq. 12) coincide initially, with ēX along
the hinge axis.  The three strains (reconstructed, see ``docs/elements.md``) are

    ε1 = atan2(e_z^p·e_y^q − e_y^p·e_z^q,  e_y^p·e_y^q + e_z^p·e_z^q)   (hinge angle)
    ε2 = −e_z^p·e_x^q,    ε3 = e_y^p·e_x^q                           (axis misalignment)

ε1 is the exact relative angle for any rotation about the axis.  The element returns
it in (−π, π]; it declares ε1 an angle (``angle_strains``), and the assembly continues
it over any number of turns along the solution path (the branch of the last accepted
state, :meth:`dynamics.assembly.Assembly.angles`).  ε2, ε3 vanish for every rotation
about the axis.  All three are invariant under a common rigid rotation of both nodes.
Positions are not used.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.base import Element
from dynamics.elements.kinematics import BodyVector, DotProducts, ScalarMap, chain
from dynamics.rotations import frame_from_axis
from superelement.errors import ModelError


def hinge_map(q: np.ndarray, hessian: bool = True) -> ScalarMap:
    """The hinge strains ε(q) and their derivatives (leading batch axes allowed).

    q = (e_z^p·e_y^q, e_y^p·e_z^q, e_y^p·e_y^q, e_z^p·e_z^q, e_z^p·e_x^q, e_y^p·e_x^q).
    Without ``hessian`` the second derivatives are left out (``hess`` is None).
    """
    q = np.asarray(q, float)
    batch = q.shape[:-1]
    y, x = q[..., 0] - q[..., 1], q[..., 2] + q[..., 3]
    r2 = x * x + y * y
    if not np.all(r2 > 0.0):
        raise ModelError("hinge: the angle is undefined (hinge axes perpendicular)")
    val = np.stack([np.arctan2(y, x), -q[..., 4], q[..., 5]], axis=-1)
    grad = np.zeros((*batch, 3, 6))
    dy, dx = np.array([1.0, -1.0, 0, 0, 0, 0]), np.array([0, 0, 1.0, 1.0, 0, 0])
    grad[..., 0, :] = (x[..., None] * dy - y[..., None] * dx) / r2[..., None]
    grad[..., 1, 4], grad[..., 2, 5] = -1.0, 1.0
    if not hessian:
        return ScalarMap(val, grad, None)
    hess = np.zeros((*batch, 3, 6, 6))
    hyy, hxx, hxy = -2 * x * y / r2**2, 2 * x * y / r2**2, (y * y - x * x) / r2**2
    hess[..., 0, :, :] = hyy[..., None, None] * np.outer(dy, dy) \
        + hxx[..., None, None] * np.outer(dx, dx) \
        + hxy[..., None, None] * (np.outer(dx, dy) + np.outer(dy, dx))
    return ScalarMap(val, grad, hess)


class Hinge(Element):
    """Hinge between the orientations of nodes p and q.

    Args:
        nodes: model indices (p, q).
        axis: hinge axis in the global frame at the initial configuration.
        y_axis: optional ēY (made orthogonal to the axis); sets the zero of nothing
            physical, only the directions of ε2, ε3.
        stiffness: optional diagonal stiffness (k1 [N m/rad], k2, k3 [N m]) of
            (ε1, ε2, ε3); ``None`` if the hinge has no elastic strains.

    Attributes:
        R0: (3, 3) the frame ēX (axis), ēY, ēZ at the initial configuration.
        primitives: the six dot products of :func:`hinge_map`.
    """

    n_strain = 3
    uses_position = (False, False)
    angle_strains = (0,)

    def __init__(self, nodes, axis, y_axis=None, stiffness=None):
        if len(nodes) != 2:
            raise ModelError(f"hinge needs 2 nodes, got {nodes}")
        self.nodes = tuple(int(n) for n in nodes)
        try:
            self.R0 = frame_from_axis(axis, y_axis)
        except ValueError as exc:
            raise ModelError(f"hinge {self.nodes}: {exc}") from None
        self._S = None if stiffness is None else np.diag(np.broadcast_to(
            np.asarray(stiffness, float), (3,)))
        ex, ey, ez = (tuple(c) for c in self.R0.T)
        vectors = (BodyVector(0, ey), BodyVector(0, ez), BodyVector(1, ex),
                   BodyVector(1, ey), BodyVector(1, ez))
        pairs = ((1, 3), (0, 4), (0, 3), (1, 4), (1, 2), (0, 2))
        self.primitives = DotProducts(vectors, pairs, self.n_x)

    @property
    def strain_names(self) -> tuple[str, ...]:  # noqa: D102
        return ("angle", "misalignment_Y", "misalignment_Z")

    @property
    def axis(self) -> np.ndarray:
        """Unit hinge axis ēX (global components, initial configuration)."""
        return self.R0[:, 0].copy()

    def strains(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        return hinge_map(self.primitives.values(x), hessian=False).value

    def strain_jacobian(self, x: np.ndarray) -> np.ndarray:  # noqa: D102
        return chain(self.primitives, hinge_map, x)[1]

    def strain_hessian(self, x: np.ndarray, s: np.ndarray) -> np.ndarray:  # noqa: D102
        return chain(self.primitives, hinge_map, x)[2](s)

    def stiffness(self) -> np.ndarray | None:  # noqa: D102
        return None if self._S is None else self._S.copy()
