"""Frequency curves f_k(ϕ) over the load path M = −max … +max (Fig. 10), one per model.

A :class:`Curves` holds the equilibria of one model in ascending M, the deflection angle
ϕ there and the lowest eigenfrequencies in ascending order (the paper's "first four
eigenfrequencies": a curve k is the k-th lowest frequency, so it stays continuous through
the veering of modes 4 and 5 near ϕ ≈ −2°, Sect. 5.1).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable

import numpy as np

from cases.flexure.multibody import FlexureModel
from cases.flexure.parameters import LoadPath
from dynamics.analyses.eigen import eigen_sweep, solve_eigen
from dynamics.assembly import Assembly

logger = logging.getLogger(__name__)


@dataclasses.dataclass(frozen=True)
class Curves:
    """Equilibria and frequencies of one model along the load path.

    Attributes:
        label: Model label ("SE-C", "SE-CW", "NLB", "FE").
        moment: (n,) M [N m], ascending.
        phi: (n,) deflection angle ϕ [rad] (z-hinge angle, or θz of the FE rigid face).
        frequencies: (n, k) lowest eigenfrequencies [Hz], ascending in each row.
        n_dof: Degrees of freedom of the model.
    """

    label: str
    moment: np.ndarray
    phi: np.ndarray
    frequencies: np.ndarray
    n_dof: int

    def at(self, moment: float) -> np.ndarray:
        """The frequencies at the load step M = ``moment`` (nearest stored step)."""
        return self.frequencies[int(np.argmin(np.abs(self.moment - moment)))]


def join(label: str, n_dof: int, sides: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]]
         ) -> Curves:
    """Join the negative and positive sweeps (each from M = 0) into one ascending curve.

    Args:
        label: Model label.
        n_dof: Degrees of freedom.
        sides: ``{−1: (M, ϕ, f), +1: (M, ϕ, f)}``, each starting at M = 0.
    """
    m_neg, p_neg, f_neg = sides[-1.0]
    m_pos, p_pos, f_pos = sides[1.0]
    return Curves(label, np.concatenate([m_neg[::-1], m_pos[1:]]),
                  np.concatenate([p_neg[::-1], p_pos[1:]]),
                  np.vstack([f_neg[::-1], f_pos[1:]]), n_dof)


def multibody_curves(fm: FlexureModel, loads: LoadPath, n_modes: int = 6,
                     progress: Callable[[str], None] | None = None) -> Curves:
    """Static equilibria (Newton, one load step per M) and stress-stiffened modes.

    The eigenproblem at each equilibrium is SPACAR's (K0 + G0) z = ω² M0 z on the
    degrees of freedom (dynamics.analyses.eigen).
    """
    asm = Assembly(fm.model)
    angle = lambda q: float(asm.strains(q)[fm.hinge_z][0])  # noqa: E731
    zero = solve_eigen(asm, n_modes=n_modes)
    sides = {}
    for sign in (-1.0, 1.0):
        moments = loads.moments(sign)
        sweep = eigen_sweep(asm, moments[1:], n_modes=n_modes, parameter=angle)
        phi = np.concatenate([[0.0], sweep.parameter])
        freq = np.vstack([zero.frequencies_hz, *(e.frequencies_hz for e in sweep.eigen)])
        sides[sign] = (moments, phi, freq)
        _say(progress, f"{fm.label}: M = {moments[-1]:+.2f} N m, ϕ = "
             f"{np.degrees(phi[-1]):+.2f}°, f = {np.round(freq[-1, :4], 2)} Hz")
    return join(fm.label, zero.n_dof, sides)


def _say(progress, text: str) -> None:
    logger.info("%s", text)
    if progress is not None:
        progress(text)
