"""The 60-DOF compliant mechanism of Sect. 5.3 (Fig. 13, Table 2), for tests and benchmarks.

Two SE-CW flexures (Sect. 5.1 data, four superelements each with shared warping,
warping suppressed at nodes 1-4) between nodes 1-2 and 3-4; the component between
5 and 6 as one superelement with six fixed-interface normal modes; rigid beams 2-5
and 4-5; a massless rigid link 6-7 with the point mass m = 0.01 kg at 7; a spherical
joint (three hinges) at node 5 with the actuating moment on its z-hinge.

Superelement data are beam theory (:mod:`beam_superelement`), not reduced FE files:
the component is a Craig–Bampton bar (steel, 10 × 4 mm², 0.25 m) with its first six
fixed-interface modes, so the DOF count and the structure of the model are those of
the paper, the numbers are not.
"""

from beam_superelement import craig_bampton_bar
from flexure_models import STEEL, flexure_data

from dynamics.api import Mechanism
from dynamics.elements.cross_section import rectangle
from dynamics.model import TimeFunction

#: Node coordinates of Table 2 [m].
TABLE2 = {"1": [0.02, 0.02, -0.02], "2": [0.02, -0.02, -0.02], "3": [0.0, 0.0, 0.02],
          "4": [0.04, 0.0, 0.02], "5": [0.04, 0.0, 0.0], "6": [0.29, 0.0, 0.0],
          "7": [0.29, -0.1, 0.0]}
COMPONENT = rectangle(0.01, 0.004)


def component_data():
    """Craig–Bampton data of the 0.25 m component with six normal modes."""
    s = COMPONENT
    return craig_bampton_bar(0.25, STEEL.E, STEEL.G, STEEL.rho, s.A, s.I_y, s.I_z, s.J,
                             n_elements=8, n_modes=6)


def cross_hinge_model(moment: float = 0.0, gravity: float = 0.0,
                      time_function: TimeFunction | None = None, mass: float = 0.01):
    """The Sect. 5.3 model; returns (model, index of the actuated z-hinge)."""
    mech = Mechanism("Sect. 5.3 cross-hinge mechanism")
    for name, r in TABLE2.items():
        mech.node(name, r)
    mech.fix("1")
    mech.fix("3")
    for p, q in (("1", "2"), ("3", "4")):
        ids = mech.superelement(p, q, flexure_data(4, warping=True), n=4, name=f"flexure {p}")
        mech.fix_eta(mech.eta_names(ids[0])[0])
        mech.fix_eta(mech.eta_names(ids[-1])[1])
    mech.superelement("5", "6", component_data(), name="component")
    mech.rigid_beam("2", "5")
    mech.rigid_beam("4", "5")
    mech.rigid_beam("6", "7")
    mech.point_mass("7", mass)
    joint = mech.spherical_joint("5")
    if moment:
        mech.strain_load(joint[2], 0, moment, time_function)
    if gravity:
        mech.gravity([0.0, 0.0, -gravity])
    return mech.build(), joint[2]
