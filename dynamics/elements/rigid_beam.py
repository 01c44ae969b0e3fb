"""SPACAR's rigid beam: the six strains of Eq. (14b), no stiffness and no mass.

The model makes all six strains rigid (constraints ε = 0), which keeps the two nodes
at a fixed distance and their triads at a fixed relative orientation.
"""

from __future__ import annotations

from dynamics.elements.two_node import TwoNodeElement, chord_frame


class RigidBeam(TwoNodeElement):
    """Massless rigid link between nodes p and q (first-order strains of Eq. 14b).

    Args:
        nodes: model indices (p, q).
        r_p, r_q: initial node positions [m].
        y_axis: optional local y direction (notes §2a).
    """

    def __init__(self, nodes, r_p, r_q, y_axis=None):
        l0, R0 = chord_frame(r_p, r_q, y_axis, name=f"rigid beam {tuple(nodes)}")
        super().__init__(nodes, l0, R0, second_order=False)
