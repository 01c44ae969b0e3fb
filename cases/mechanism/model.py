"""The 60-DOF multibody model of Sect. 5.3 (Fig. 13, Table 2).

Nodes 1 and 3 clamped; each flexure four SE-CW superelements in series (the warping
coordinate η̄_d shared at the three cuts, Sect. 4.1, and suppressed at nodes 1, 2, 3, 4);
the component SE-CF6 from 5 to 6; rigid beams 2–5 and 4–5; a massless rigid beam 6–7 with
m = 0.01 kg at 7; a spherical joint (hinges x, y, z in series) from the fixed world to node
5 with the moment M on the z-hinge, whose angle is the deflection angle ϕ.  The hinges have
no stiffness, so they add three coordinates and no constraint.

DOF count: the rigid body at node 5 (6) + 2 × 3 interior nodes × 6 + 2 × 3 warping
coordinates + 6 normal modes; nodes 6 and 7 follow node 5 through the component and the
link, their six motions being the component's constraint modes:
6 + 36 + 6 + 6 + 6 = 60 (Sect. 5.3).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cases.mechanism.parameters import FLEXURES, GRAVITY, MASS, TABLE2
from cases.mechanism.superelements import Superelements
from dynamics.api import Mechanism
from dynamics.elements.base import NODE_SIZE
from dynamics.model import Model, TimeFunction

#: Superelements per flexure (Sect. 5.1).
N_SEGMENTS = 4


@dataclasses.dataclass(frozen=True)
class MechanismModel:
    """A built model and where to read its outputs.

    Attributes:
        model: The immutable model.
        hinge_z: Element index of the z-hinge (strain 0 = ϕ, the loaded angle).
        node5: Node index of node 5 (the spherical joint).
        node7: Node index of the point mass.
    """

    model: Model
    hinge_z: int
    node5: int
    node7: int

    def phi(self, q: np.ndarray) -> float:
        """ϕ [rad]: the angle of the x axis of node 5 about z (atan2(R_yx, R_xx))."""
        i = NODE_SIZE * self.node5 + 3
        l0, l1, l2, l3 = q[i:i + 4]
        r_xx = l0 * l0 + l1 * l1 - l2 * l2 - l3 * l3
        r_yx = 2.0 * (l1 * l2 + l0 * l3)
        return float(np.arctan2(r_yx, r_xx))

    def z7(self, q: np.ndarray) -> float:
        """z-displacement of node 7 [m]."""
        return float(q[NODE_SIZE * self.node7 + 2] - TABLE2["7"][2])


def build(se: Superelements, moment: float = 0.0, time_function: TimeFunction | None = None,
          gravity: bool = False, prescribe_phi: float | None = None) -> MechanismModel:
    """The Sect. 5.3 model.

    Args:
        se: The superelement data.
        moment: M on the z-hinge [N m] (the load factor multiplies it).
        time_function: Time dependence of M (Eq. 40: `CosinePulse`).
        gravity: Add g = 9.81 m/s² along −z.
        prescribe_phi: Instead of a moment, prescribe the z-hinge angle ϕ = this·f(s) [rad].
    """
    mech = Mechanism("Sect. 5.3 compliant mechanism")
    for name, r in TABLE2.items():
        mech.node(name, r)
    mech.fix("1")
    mech.fix("3")
    for p, q, thickness_axis in FLEXURES:
        ids = mech.superelement(p, q, se.flexure, n=N_SEGMENTS, y_axis=thickness_axis,
                                name=f"flexure {p}-{q}")
        mech.fix_eta(mech.eta_names(ids[0])[0])
        mech.fix_eta(mech.eta_names(ids[-1])[1])
    mech.superelement("5", "6", se.component, name="component")
    mech.rigid_beam("2", "5", name="rigid 2-5")
    mech.rigid_beam("4", "5", name="rigid 4-5")
    mech.rigid_beam("6", "7", name="link 6-7")
    mech.point_mass("7", MASS, name="m")
    joint = mech.spherical_joint("5")
    if prescribe_phi is not None:
        mech.prescribe(joint[2], 0, prescribe_phi)
    elif moment:
        mech.strain_load(joint[2], 0, moment, time_function)
    if gravity:
        mech.gravity([0.0, 0.0, -GRAVITY])
    return MechanismModel(mech.build(), joint[2], mech.index("5"), mech.index("7"))
