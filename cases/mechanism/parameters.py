"""Data of the Sect. 5.3 case: Table 2, the orientation of the flexures, loads, resolutions.

Table 2 gives the node coordinates only.  The flexure 1–2 runs from (0.02, 0.02, −0.02) to
(0.02, −0.02, −0.02), i.e. along −y at z = −0.02 m, and the flexure 3–4 from (0, 0, 0.02) to
(0.04, 0, 0.02), along +x at z = +0.02 m.  For the pair to be a cross-hinge about z (Fig. 13,
a moment M about z deflects the mechanism by ϕ) both sheets must be thin in the x–y plane:
flexure 1–2 has its thickness along x (local ēY = +x, so ēZ = ēX × ēY = +z) and flexure 3–4
along y (ēY = +y, ēZ = +z); the 40 mm height of both is along z.  The sheets therefore span
z ∈ [−0.04, 0] and z ∈ [0, 0.04]: stacked, as the photograph of Fig. 8 suggests.  Nodes 2 and
4 are joined to node 5 by rigid beams, the component runs from 5 to 6 along +x with its thin
direction along z (Sect. 5.2), and the massless link 6–7 runs 0.1 m along −y.
"""

from __future__ import annotations

import dataclasses

import numpy as np

#: Node coordinates of Table 2 [m].
TABLE2 = {"1": (0.02, 0.02, -0.02), "2": (0.02, -0.02, -0.02), "3": (0.0, 0.0, 0.02),
          "4": (0.04, 0.0, 0.02), "5": (0.04, 0.0, 0.0), "6": (0.29, 0.0, 0.0),
          "7": (0.29, -0.1, 0.0)}
#: The two flexures: (p node, q node, local ēY = the thickness direction).
FLEXURES = (("1", "2", (1.0, 0.0, 0.0)), ("3", "4", (0.0, 1.0, 0.0)))
#: Point mass at node 7 [kg] (Sect. 5.3).
MASS = 0.01
#: Gravity [m/s²] along −z (Sect. 5.3).
GRAVITY = 9.81
#: Degrees of freedom of the model (Sect. 5.3).
PAPER_DOFS = 60
#: Table 3 of the paper: static z-displacement of node 7 [m] at ϕ = 0, −30°, +30°.
PAPER_TABLE3 = {"FE-ANSYS": (-1.54e-4, -5.30e-4, -3.70e-4),
                "SE model": (-1.47e-4, -5.06e-4, -3.32e-4)}
#: Angles of Table 3 [deg].
TABLE3_ANGLES = (0.0, -30.0, 30.0)


@dataclasses.dataclass(frozen=True)
class Actuation:
    """Eq. (40): M(t) = Mmax/2 (1 − cos 2πt/T) for 0 ≤ t ≤ T, 0 after.

    Attributes:
        max_moment: Mmax [N m].
        period: The set-up time T [s].
        t_end: Simulated time [s] (Figs. 15/16 span about 0.4 s).
    """

    max_moment: float = 0.5
    period: float = 0.1
    t_end: float = 0.4


@dataclasses.dataclass(frozen=True)
class LoadPath:
    """M = 0, ±step, …, ±max_moment on the z-hinge (Sect. 5.3: 0.02 N m steps to ±0.6)."""

    max_moment: float = 0.6
    step: float = 0.02

    def moments(self) -> np.ndarray:
        """All load levels, ascending (61 for the paper's path) [N m]."""
        n = round(self.max_moment / self.step)
        return self.step * np.arange(-n, n + 1)


@dataclasses.dataclass(frozen=True)
class Resolution:
    """Meshes of the superelements and of the FE reference, and the simulated time.

    Attributes:
        quarter_size: In-plane brick edge of the flexure quarter (SE-CW) [m].
        component_size: Element size of the component mesh (SE-CF6) [m].
        fe_cells: Q2 hexahedra of each full flexure in the FE reference (l × t × h).
        fe_component_size: Element size of the component in the FE reference [m].
        loads: The load path of the eigenfrequency sweep.
        actuation: Eq. (40) and the simulated time.
    """

    quarter_size: float
    component_size: float
    fe_cells: tuple[int, int, int]
    fe_component_size: float
    loads: LoadPath = LoadPath()
    actuation: Actuation = Actuation()


#: The reported run (the committed docs/cases/mechanism outputs).
FULL = Resolution(quarter_size=1e-3, component_size=3e-3, fe_cells=(16, 2, 16),
                  fe_component_size=3e-3)
#: A fast run for CI and ``--coarse``.
COARSE = Resolution(quarter_size=5e-3, component_size=6e-3, fe_cells=(4, 2, 4),
                    fe_component_size=6e-3, loads=LoadPath(0.6, 0.2),
                    actuation=Actuation(t_end=0.15))
