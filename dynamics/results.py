"""Result objects of the analyses, and their HDF5 / CSV output.

Results are plain arrays in frozen dataclasses: a solver that does not converge
returns ``success=False`` with a message instead of raising.
Coordinates are always the full global vector q (see :mod:`dynamics.assembly`);
``coordinate_names`` labels its entries.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from superelement.atomic import atomic_path
from superelement.errors import ConvergenceError

RESULTS_FORMAT = "dynamics-results"
RESULTS_VERSION = "1.0"


@dataclass(frozen=True)
class StepReport:
    """One load increment (static) or time step (transient) as it was solved.

    Attributes:
        index: step number (accepted steps count from 1).
        parameter: load factor (static) or time [s] (transient).
        increment: load-factor increment or time step [s].
        iterations: Newton iterations used.
        residual: final residual norm (free coordinates).
        converged: whether Newton converged within the iteration limit.
    """

    index: int
    parameter: float
    increment: float
    iterations: int
    residual: float
    converged: bool

    def __str__(self) -> str:
        state = "ok" if self.converged else "FAILED"
        return (f"step {self.index:4d}  at {self.parameter:.6g} (Δ {self.increment:.3g})  "
                f"{self.iterations:2d} it  |r| = {self.residual:.3e}  {state}")


@dataclass(frozen=True)
class StaticResult:
    """Equilibria along a load path (Newton with load increments).

    Attributes:
        success: True if the final load factor was reached.
        message: what happened, in words.
        iterations: total Newton iterations.
        load_factors: (n,) load factors of the accepted equilibria.
        q: (n, n_q) coordinates of each equilibrium.
        mu: (n, n_c) Lagrange multipliers (reaction stress resultants of rigid strains).
        steps: every attempted step, in order.
        coordinate_names, constraint_names: labels.
        angles: (n, n_a) the angle strains (hinge angles) of each equilibrium [rad],
            continued over any number of turns along the path (:mod:`dynamics.angles`).
        angle_names: their labels.
    """

    success: bool
    message: str
    iterations: int
    load_factors: np.ndarray
    q: np.ndarray
    mu: np.ndarray
    steps: tuple[StepReport, ...] = ()
    coordinate_names: tuple[str, ...] = ()
    constraint_names: tuple[str, ...] = ()
    angles: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    angle_names: tuple[str, ...] = ()

    @property
    def final_q(self) -> np.ndarray:
        """Coordinates of the last converged equilibrium."""
        self._require_one()
        return self.q[-1]

    @property
    def final_mu(self) -> np.ndarray:
        """Multipliers of the last converged equilibrium."""
        self._require_one()
        return self.mu[-1]

    def _require_one(self) -> None:
        if len(self.q) == 0:
            raise ConvergenceError(f"no converged equilibrium: {self.message}")


@dataclass(frozen=True)
class EigenResult:
    """Linearized free vibration about one state (SPACAR eig(K0+N0+G0, M0)).

    Attributes:
        eigenvalues: ω² [rad²/s²], ascending; negative values mean an unstable state.
        frequencies_hz: sign(ω²)·√|ω²| / 2π [Hz] (negative = unstable, not hidden).
        modes: (n_q, k) mass-normalized mode shapes in all coordinates (zero where fixed).
        n_dof: number of degrees of freedom (columns of the null-space basis N).
        q: the state linearized about.
        coordinate_names: labels of the rows of ``modes``.
        n_massless: number of DOFs without inertia (infinite eigenvalues, dropped).
    """

    eigenvalues: np.ndarray
    frequencies_hz: np.ndarray
    modes: np.ndarray
    n_dof: int
    q: np.ndarray
    coordinate_names: tuple[str, ...] = ()
    n_massless: int = 0


@dataclass(frozen=True)
class Invariants:
    """Energy and momenta along a time history, and how far they drifted.

    Attributes:
        energy: (n,) T + strain energy + potential of the point loads and gravity [J].
        linear: (n, 3) linear momentum [kg m/s].
        angular: (n, 3) angular momentum about the origin [kg m²/s].
        energy_drift, linear_drift, angular_drift: max_t |x(t) − x(t0)| relative to
            max_t |x(t)| (:mod:`dynamics.analyses.invariants`).
        energy_broken_by, linear_broken_by, angular_broken_by: "" if the model conserves
            the quantity (then its drift is the integration error), else why not
            (supports, external loads, time-dependent loads, …).
        projected: what the integrator projected back to its initial value after every
            step ("" for nothing; :mod:`dynamics.analyses.projection`); its drift is then
            rounding, and what the integrator itself would have made of it is bounded by
        energy_correction, linear_correction, angular_correction: the sum over the steps
            of the relative corrections the projection made.
    """

    energy: np.ndarray
    linear: np.ndarray
    angular: np.ndarray
    energy_drift: float
    linear_drift: float
    angular_drift: float
    energy_broken_by: str = ""
    linear_broken_by: str = ""
    angular_broken_by: str = ""
    projected: str = ""
    energy_correction: float = 0.0
    linear_correction: float = 0.0
    angular_correction: float = 0.0

    def summary(self) -> tuple[str, ...]:
        """One line per quantity: its drift and whether the model conserves it."""
        out = []
        for name, drift, why in (("energy", self.energy_drift, self.energy_broken_by),
                                 ("linear momentum", self.linear_drift, self.linear_broken_by),
                                 ("angular momentum", self.angular_drift,
                                  self.angular_broken_by)):
            state = "conserved by the model" if not why else f"not conserved: {why}"
            out.append(f"{name} drift {drift:.2e} ({state})")
        if self.projected:
            sums = ", ".join(f"{name} {value:.1e}" for name, value in (
                ("linear momentum", self.linear_correction),
                ("angular momentum", self.angular_correction),
                ("energy", self.energy_correction)) if name in self.projected)
            out.append(f"projected after every step: {self.projected} (sum of the relative "
                       f"corrections: {sums})")
        return tuple(out)


@dataclass(frozen=True)
class TransientResult:
    """A time history.

    Attributes:
        success: True if the end time was reached.
        message: what happened.
        t: (n,) times [s] of the accepted steps, starting with t0.
        q, v: (n, n_q) coordinates and velocities.
        mu: (n, n_c) Lagrange multipliers.
        constraint_violation: (n,) max |c(q, t)| after each step.
        steps: every attempted step.
        counters: numbers of residual evaluations, factorizations, rejected steps.
        coordinate_names, constraint_names: labels.
        angles: (n, n_a) the angle strains (hinge angles) at each step [rad], continued
            over any number of turns (:mod:`dynamics.angles`).
        angle_names: their labels.
        invariants: energy and momenta along the history and their drifts
            (:class:`Invariants`).
    """

    success: bool
    message: str
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    mu: np.ndarray
    constraint_violation: np.ndarray
    steps: tuple[StepReport, ...] = ()
    counters: dict = field(default_factory=dict)
    coordinate_names: tuple[str, ...] = ()
    constraint_names: tuple[str, ...] = ()
    angles: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    angle_names: tuple[str, ...] = ()
    invariants: Invariants | None = None


@dataclass(frozen=True)
class SweepResult:
    """Eigenfrequencies along a static load path (e.g. frequency vs deflection, Fig. 10).

    Attributes:
        static: the static result.
        eigen: one EigenResult per equilibrium.
        parameter: (n,) the quantity plotted on the abscissa (e.g. deflection [rad]).
        parameter_name: its label with unit.
    """

    static: StaticResult
    eigen: tuple[EigenResult, ...]
    parameter: np.ndarray
    parameter_name: str = "load factor [-]"

    def frequencies(self, k: int) -> np.ndarray:
        """(n, k) the first k frequencies [Hz] at every equilibrium (NaN if fewer)."""
        out = np.full((len(self.eigen), k), np.nan)
        for i, e in enumerate(self.eigen):
            m = min(k, len(e.frequencies_hz))
            out[i, :m] = e.frequencies_hz[:m]
        return out


@dataclass(frozen=True)
class CampbellResult:
    """Frequencies of a steady rotation against its speed (a Campbell diagram).

    Attributes:
        speeds: (n,) Ω [rad/s].
        frequencies_hz: (n, k) per speed, ascending, in the rotating frame (NaN if fewer
            modes); a negative value is a divergent (unstable) real pair −Re s/2π.
        growth_rates: (n, k) Re s [1/s] (0 for stable undamped modes).
        eigenvalues: (n, k) s [1/s] (complex; Im s ≥ 0).
        q, mu: (n, n_q), (n, n_c) the steady states (rotating frame at t = 0).
        angles: (n, n_a) their angle strains [rad].
        skew_error: (n,) max |C + Cᵀ| / max |C| of the reduced velocity matrix.
        symmetry_error: (n,) max |K − Kᵀ| / max |K| of the reduced stiffness.
        iterations: (n,) Newton iterations of each steady state.
        n_dof: degrees of freedom.
        axis, point: the spin axis (unit) and a point of it [m].
        coordinate_names, angle_names: labels.
    """

    speeds: np.ndarray
    frequencies_hz: np.ndarray
    growth_rates: np.ndarray
    eigenvalues: np.ndarray
    q: np.ndarray
    mu: np.ndarray
    angles: np.ndarray
    skew_error: np.ndarray
    symmetry_error: np.ndarray
    iterations: np.ndarray
    n_dof: int
    axis: np.ndarray
    point: np.ndarray
    coordinate_names: tuple[str, ...] = ()
    angle_names: tuple[str, ...] = ()


# ---------------------------------------------------------------------------- output
def _strings(values) -> np.ndarray:
    return np.array(list(values), dtype=h5py.string_dtype("utf-8"))


def write_hdf5(path: str | Path, result, model_name: str = "") -> Path:
    """Write a Static/Eigen/Transient/Sweep result to an HDF5 file (SI units), atomically."""
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["format"] = RESULTS_FORMAT
        f.attrs["version"] = RESULTS_VERSION
        f.attrs["model"] = model_name
        f.attrs["units"] = "SI: m, kg, s, N, rad; Euler parameters dimensionless"
        _write_result(f.create_group(type(result).__name__), result)
    return path


def _write_result(g: h5py.Group, result) -> None:
    if isinstance(result, SweepResult):
        _write_result(g.create_group("static"), result.static)
        g["parameter"] = result.parameter
        g.attrs["parameter_name"] = result.parameter_name
        g["frequencies_hz"] = result.frequencies(max((len(e.frequencies_hz)
                                                      for e in result.eigen), default=0))
        for i, e in enumerate(result.eigen):
            _write_result(g.create_group(f"eigen/{i:04d}"), e)
        return
    for name, value in vars(result).items():
        if isinstance(value, np.ndarray):
            g[name] = value
        elif isinstance(value, bool | int | float | str):
            g.attrs[name] = value
        elif name in ("coordinate_names", "constraint_names", "angle_names"):
            g[name] = _strings(value)
        elif name == "steps":
            g["steps"] = np.array([[s.index, s.parameter, s.increment, s.iterations,
                                    s.residual, s.converged] for s in value], float)
            g["steps"].attrs["columns"] = "index,parameter,increment,iterations,residual,converged"
        elif name == "counters":
            g.attrs["counters_json"] = json.dumps(value)
        elif isinstance(value, Invariants):
            _write_result(g.create_group(name), value)


def write_csv(path: str | Path, columns: dict[str, np.ndarray]) -> Path:
    """Write equal-length 1-D arrays as CSV columns (header = the names, with units), atomically."""
    path = Path(path)
    names = list(columns)
    data = np.column_stack([np.asarray(columns[n], float) for n in names])
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in data:
            w.writerow([f"{x:.12g}" for x in row])
    return path
