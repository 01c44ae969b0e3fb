"""Comparing deformable-interface traces of two placed superelements (Sect. 4.1)."""

import numpy as np
from beam_superelement import beam_superelement

from dynamics import rotations as rot
from dynamics.elements.interface_traces import compare_traces
from dynamics.elements.superelement import Superelement
from dynamics.superelement_file import InterfaceTrace, SuperelementData

L = 0.1
RNG = np.random.default_rng(8)
POINTS = RNG.normal(size=(12, 3)) * [0.0, 0.02, 0.005]     # an interface in the local Y-Z plane
WARP = np.column_stack([POINTS[:, 1] * POINTS[:, 2] * 1e3, 0 * POINTS[:, 1], 0 * POINTS[:, 1]])


def with_trace(side, points, disp, R0):
    base = beam_superelement(L, 1e9, 4e8, 1000.0, 1e-4, 1e-9, 1e-9, 2e-9, R0=R0,
                             extra=(("warp", f"deformable_{side}", 1.0, 1e-6),))
    tr = InterfaceTrace(side=side, identifier="w", points=points, displacements=disp)
    return SuperelementData(l0=base.l0, r_p=base.r_p, r_q=base.r_q, R0=base.R0,
                            S_bar=base.S_bar, M_bar=base.M_bar, eta_names=base.eta_names,
                            eta_kinds=base.eta_kinds, traces={"warp": tr})


def test_traces_of_two_superelements_meeting_at_a_node():
    # A: from its own file frame; B: a file in a different global frame, and shuffled points
    R_a = np.eye(3)
    R_b = rot.rotation_matrix(rot.from_axis_angle([1.0, 0.0, 0.0], 0.7)) @ \
        rot.rotation_matrix(rot.from_axis_angle([0.0, 0.0, 1.0], 1.1))
    a = Superelement((0, 1), with_trace("q", POINTS, WARP, R_a), [0, 0, 0], [L, 0, 0])
    perm = RNG.permutation(len(POINTS))
    # B's ēY is turned by 0.7 about ēX relative to its file: give it A's y axis
    b_file = with_trace("p", POINTS[perm] @ np.eye(3), WARP[perm], R_b)
    b = Superelement((1, 2), b_file, [L, 0, 0], [2 * L, 0, 0], y_axis=a.R0[:, 1])
    res = compare_traces(a.trace_in_model("warp"), b.trace_in_model("warp"))
    assert res.compatible, res.message
    assert res.point_error < 1e-12 and res.displacement_error < 1e-12
    # a different shear modulus scales the warping: incompatible (Fig. 6b)
    c = Superelement((1, 2), with_trace("p", POINTS, 1.2 * WARP, R_a), [L, 0, 0], [2 * L, 0, 0])
    res = compare_traces(a.trace_in_model("warp"), c.trace_in_model("warp"))
    assert not res.compatible and 0.1 < res.displacement_error < 0.2
    # a twisted placement turns the points: incompatible
    d = Superelement((1, 2), with_trace("p", POINTS, WARP, R_a), [L, 0, 0], [2 * L, 0, 0],
                     y_axis=[0.0, 1.0, 1.0])
    res = compare_traces(a.trace_in_model("warp"), d.trace_in_model("warp"))
    assert not res.compatible and "points" in res.message
