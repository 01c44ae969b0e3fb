"""Cantilever helpers shared by the static and eigen tests."""

import numpy as np

from dynamics.analyses.static import solve_static
from dynamics.api import Mechanism
from dynamics.assembly import Assembly
from dynamics.elements.beam import Material
from dynamics.elements.cross_section import circle, rectangle

ALU = Material(E=70e9, G=26e9, rho=2700.0)


def cantilever_moment(n: int, angle: float, length: float = 0.04):
    """n SPACAR beams, clamped, tip moment M = angle·EI/L on the z-hinge of a spherical joint.

    Returns (tip rotation from the hinge angle, tip position, exact arc tip position).
    """
    sec = rectangle(0.32e-3, 0.04)
    EI = ALU.E * sec.I_z
    mech = Mechanism()
    mech.node("root", [0, 0, 0])
    mech.node("tip", [length, 0, 0])
    mech.fix("root")
    mech.beam("root", "tip", ALU, sec, n=n)
    joint = mech.spherical_joint("tip")
    mech.strain_load(joint[2], 0, angle * EI / length)
    model = mech.build()
    asm = Assembly(model)
    result = solve_static(asm, max(4, int(np.ceil(np.rad2deg(angle) / 20))))
    assert result.success, result.message
    q = result.final_q
    radius = length / angle
    exact = np.array([radius * np.sin(angle), radius * (1 - np.cos(angle)), 0.0])
    return asm.strains(q)[joint[2]][0], q[7:10], exact


def straight_cantilever(n: int, length=0.5, diameter=0.002, axial_force=0.0):
    """A round cantilever along x with n beams and an optional tip force along −x."""
    sec = circle(diameter)
    mech = Mechanism()
    mech.node("root", [0, 0, 0])
    mech.node("tip", [length, 0, 0])
    mech.fix("root")
    mech.beam("root", "tip", ALU, sec, n=n)
    if axial_force:
        mech.force("tip", [-axial_force, 0, 0])
    return mech.build(), sec
