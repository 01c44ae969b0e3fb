"""Static analysis: exact solutions, the elastica of a tip moment, clear failure modes."""

import numpy as np
import pytest
from flexure_data_helpers import cantilever_moment
from toy_elements import Truss

from dynamics.analyses.static import solve_static
from dynamics.api import Mechanism
from dynamics.exceptions import MechanismError


def _v_truss(force):
    mech = Mechanism()
    mech.node("left", [0, 0, 0])
    mech.node("apex", [1, -0.5, 0])
    mech.node("right", [2, 0, 0])
    mech.fix("left")
    mech.fix("right")
    mech.fix("apex", position="z", orientation=False)
    mech.element(Truss(0, 1, 100.0))
    mech.element(Truss(1, 2, 100.0))
    mech.force("apex", [0, -force, 0])
    return mech.build()


def test_v_truss_equilibrium():
    """Two springs (k = 100 N/m) under a 10 N apex load: 2 k (l − l0) sin α = F."""
    result = solve_static(_v_truss(10.0), 5)
    assert result.success, result.message
    y = result.final_q[8]
    length = np.hypot(1.0, y)
    vertical = 2 * 100.0 * (length - np.hypot(1.0, 0.5)) * (-y) / length
    assert vertical == pytest.approx(10.0, rel=1e-10)
    assert len(result.load_factors) == 5 and all(s.converged for s in result.steps)


@pytest.mark.parametrize("angle_deg", [60.0, 120.0])
def test_tip_moment_gives_circular_arc(angle_deg):
    """Tip rotation → M L/EI as beams are added, also past 90° (second-order convergence)."""
    errors, tip_errors = [], []
    for n in (4, 8, 16):
        rotation, tip, exact_tip = cantilever_moment(n, np.deg2rad(angle_deg))
        errors.append(abs(rotation - np.deg2rad(angle_deg)))
        tip_errors.append(np.linalg.norm(tip - exact_tip) / np.linalg.norm(exact_tip))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    tip_rates = np.log2(np.array(tip_errors[:-1]) / np.array(tip_errors[1:]))
    assert errors[-1] < 0.01 * np.deg2rad(angle_deg)
    assert tip_errors[-1] < 0.01
    assert np.all(rates > 1.7), rates
    assert np.all(tip_rates > 1.7), tip_rates


def test_free_dof_is_reported():
    """A straight, unloaded string is a mechanism: the error names the free coordinate."""
    mech = Mechanism()
    for i in range(3):
        mech.node(str(i), [i, 0, 0])
    mech.fix("0")
    mech.fix("2")
    mech.fix("1", position="z", orientation=False)
    mech.element(Truss(0, 1, 100.0))
    mech.element(Truss(1, 2, 100.0))
    mech.force("1", [0, -1.0, 0])
    with pytest.raises(MechanismError, match=r"free degree.*node '1' r_y"):
        solve_static(mech.build())


def test_redundant_constraints_are_reported():
    mech = Mechanism()
    mech.node("a", [0, 0, 0])
    mech.node("b", [1, 0, 0])
    mech.fix("a")
    mech.fix("b", position="yz", orientation=False)
    mech.element(Truss(0, 1, None))
    mech.element(Truss(0, 1, None), name="twin")
    with pytest.raises(MechanismError, match="redundant constraint"):
        solve_static(mech.build())


def test_non_convergence_returns_result():
    """Newton limited to one iteration cannot converge: a result, not an exception."""
    from dynamics.analyses.static import NewtonSettings

    result = solve_static(_v_truss(10.0), 1, NewtonSettings(max_iterations=1, min_increment=0.2))
    assert not result.success
    assert "no convergence" in result.message
    assert not result.steps[-1].converged


def _se_cantilever(n, angle, path):
    """n beam-theory superelements (via a superelement file), tip moment on a hinge angle."""
    from beam_superelement import beam_superelement
    from flexure_data_helpers import ALU

    from dynamics.assembly import Assembly
    from dynamics.elements.cross_section import rectangle
    from dynamics.superelement_file import read, write

    length, sec = 0.04, rectangle(0.32e-3, 0.04)
    write(path, beam_superelement(length / n, ALU.E, ALU.G, ALU.rho, sec.A, sec.I_y, sec.I_z,
                                  sec.J))
    mech = Mechanism()
    mech.node("root", [0, 0, 0])
    mech.node("tip", [length, 0, 0])
    mech.fix("root")
    mech.superelement("root", "tip", read(path), n=n)
    joint = mech.spherical_joint("tip")
    mech.strain_load(joint[2], 0, angle * ALU.E * sec.I_z / length)
    asm = Assembly(mech.build())
    result = solve_static(asm, int(np.ceil(np.rad2deg(angle) / 10)))
    assert result.success, result.message
    return asm.strains(result.final_q)[joint[2]][0]


def test_superelement_cantilever_tip_moment(tmp_path):
    """Beam-theory superelements (first-order strains, Eq. 14b) converge to M L/EI too."""
    angle = np.deg2rad(100.0)
    errors = [abs(_se_cantilever(n, angle, tmp_path / f"se{n}.h5") - angle) for n in (4, 8, 16)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 0.01 * angle
    assert np.all(rates > 1.7), (errors, rates)
