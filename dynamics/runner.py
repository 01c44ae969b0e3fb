"""Run the analysis of a model file and write its results (HDF5, CSV, PNG).

The command line (:mod:`dynamics.cli`) is a thin wrapper over :func:`run`.  Before the
analysis the result paths are checked (not an input file, a writable folder); after it
the axial strains of the beams and superelements are compared with the limits of their
small-strain linear-elastic law (:data:`AXIAL_STRAIN_WARN`, :data:`AXIAL_STRAIN_LIMIT`).
Every result file is written atomically.
"""

from __future__ import annotations

import dataclasses
import logging
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dynamics.analyses.campbell import campbell
from dynamics.analyses.eigen import eigen_sweep, solve_eigen
from dynamics.analyses.static import solve_static
from dynamics.analyses.steady_motion import Spin
from dynamics.analyses.transient import GeneralizedAlpha, TransientSettings, solve_transient
from dynamics.assembly import Assembly, LoadState
from dynamics.elements.hinge import Hinge
from dynamics.elements.two_node import CorotationalMassElement
from dynamics.evaluation.higher_order import range_excess
from dynamics.modelfile import ModelFile
from dynamics.report import (
    describe_mode,
    describe_state,
    mode_columns,
    mode_shapes,
    motion_columns,
)
from dynamics.results import write_csv, write_hdf5
from superelement.atomic import check_output
from superelement.errors import ConvergenceError, ModelError

logger = logging.getLogger(__name__)

#: |ε1/l0| of a beam or superelement above which a warning is printed: the elastic
#: range of structural metals ends below 1 %, so the result is the linear model's only.
AXIAL_STRAIN_WARN = 0.01
#: |ε1/l0| above which the state is refused: the small-strain law (σ = S ε, Eq. 37) has
#: no physical meaning there (a rod under 4.5 EA "converges" at 450 % strain, and under
#: −4.5 EA to a rod turned inside out at +250 %).
AXIAL_STRAIN_LIMIT = 0.1
#: |e_a| / range_a above which a coordinate of a superelement's higher-order strain energy
#: is reported: its cubic and quartic terms were identified within range_a only.
RANGE_WARN_FACTOR = 1.5


@dataclass(frozen=True)
class RunOutcome:
    """What a run produced.

    Attributes:
        success: the analysis reached its end.
        message: summary in words.
        result: the result object.
        files: files written.
        summary: short lines for a terminal.
    """

    success: bool
    message: str
    result: object
    files: tuple[Path, ...] = ()
    summary: tuple[str, ...] = field(default_factory=tuple)


def _strain_reader(mf: ModelFile, asm: Assembly):
    """(name with unit, (q, angles) -> value) of the analysis' sweep strain, or None.

    An angle strain is read from the continued angles of the result (any number of turns).
    """
    spec = mf.analysis.sweep_strain
    if spec is None:
        return None
    e, i = mf.element_names[spec[0]], spec[1]
    hinge = isinstance(mf.model.elements[e].element, Hinge) and i == 0
    scale = np.rad2deg(1.0) if hinge else 1.0
    label = f"{spec[0]} strain {i} " + ("[deg]" if hinge else "[-]")
    if (e, i) in asm.angle_map.items:
        k = asm.angle_map.items.index((e, i))
        return label, lambda q, angles: scale * angles[k]
    return label, lambda q, angles: scale * asm.strains(q)[e][i]


def run(mf: ModelFile, output_dir: Path | None = None, plots: bool = True,
        progress: Callable | None = None) -> RunOutcome:
    """Run ``mf.analysis`` on ``mf.model``; write files if ``mf.analysis.output`` is set.

    Raises:
        OutputPathError: a result file would overwrite an input or cannot be written
            (checked before the analysis).
        ModelError: the loads take an element past :data:`AXIAL_STRAIN_LIMIT`.
    """
    asm = Assembly(mf.model)
    kind = mf.analysis.type
    base = (output_dir or mf.path.parent) / mf.analysis.output if mf.analysis.output else None
    if base is not None:
        inputs = [("model file" if i == 0 else "superelement file", f)
                  for i, f in enumerate(mf.inputs or (mf.path,))]
        for suffix in result_suffixes(kind, plots):
            check_output(base.with_suffix(suffix), inputs, what="result file")
    runner = {"static": _static, "eigen": _eigen, "sweep": _sweep, "transient": _transient,
              "campbell": _campbell}[kind]
    outcome = runner(mf, asm, progress)
    if outcome.result is None:
        return outcome
    check_strains(mf, asm, outcome.result)
    check_higher_order_range(mf, asm, outcome.result)
    if base is None:
        return outcome
    files = [write_hdf5(base.with_suffix(".h5"), outcome.result, mf.model.name)]
    files += _write_extras(mf, asm, outcome.result, base, plots)
    return RunOutcome(outcome.success, outcome.message, outcome.result, tuple(files),
                      outcome.summary)


def result_suffixes(kind: str, plots: bool) -> tuple[str, ...]:
    """The suffixes of the files an analysis of ``kind`` writes next to its output stem."""
    extra = {"static": (".csv",), "eigen": (".csv",), "sweep": (".csv", ".png"),
             "transient": (".csv", ".png"), "campbell": (".csv", ".png")}[kind]
    return (".h5", *(e for e in extra if plots or e != ".png"))


def _states(result) -> tuple[np.ndarray, np.ndarray, str, str]:
    """(parameters, coordinates) of the states of a result, the parameter's name and unit."""
    if hasattr(result, "static"):  # SweepResult
        result = result.static
    if hasattr(result, "load_factors"):
        return result.load_factors, result.q, "load factor", ""
    if hasattr(result, "t"):
        return result.t, result.q, "t =", " s"
    if hasattr(result, "speeds"):  # CampbellResult
        return result.speeds, result.q, "speed", " rad/s"
    return np.ones(1), np.atleast_2d(result.q), "load factor", ""


def check_strains(mf: ModelFile, asm: Assembly, result, max_states: int = 200) -> float:
    """Largest |ε1/l0| of the beams and superelements over the states of ``result``.

    Warns above :data:`AXIAL_STRAIN_WARN`; raises :class:`ModelError` above
    :data:`AXIAL_STRAIN_LIMIT`, naming the element, the strain and the load level.
    """
    params, qs, what, unit = _states(result)
    elastic = [e for e, entry in enumerate(mf.model.elements)
               if isinstance(entry.element, CorotationalMassElement)]
    if not elastic or len(qs) == 0:
        return 0.0
    picks = _picks(len(qs), max_states)
    worst = (0.0, 0, 0)
    for k in picks:
        g = asm.strains(qs[k])
        for e in elastic:
            strain = float(g[e][0]) / mf.model.elements[e].element.l0
            if abs(strain) > abs(worst[0]):
                worst = (strain, e, int(k))
    strain, e, k = worst
    names = {i: n for n, i in mf.element_names.items()}
    where = (f"element {names.get(e, e)!r} has an axial strain ε1/l0 = {100 * strain:.3g} % "
             f"at {what} {params[k]:.6g}{unit}")
    if abs(strain) > AXIAL_STRAIN_LIMIT:
        raise ModelError(f"{mf.path}: the loads exceed the physical limit of the model: {where}; "
                         f"the small-strain elastic law of beams and superelements allows "
                         f"|ε1/l0| <= {100 * AXIAL_STRAIN_LIMIT:g} % (reduce the loads)")
    if abs(strain) > AXIAL_STRAIN_WARN:
        warnings.warn(f"{where}, beyond the {100 * AXIAL_STRAIN_WARN:g} % elastic range of "
                      "metals: the model is elastic (no yielding), so the result holds only if the "
                      "material stays elastic", stacklevel=2)
    return abs(strain)


def _picks(n: int, max_states: int) -> np.ndarray:
    """At most ``max_states`` evenly spread indices of n states, the last one included."""
    return np.unique(np.r_[np.linspace(0, n - 1, min(n, max_states)).astype(int), n - 1])


def check_higher_order_range(mf: ModelFile, asm: Assembly, result,
                             max_states: int = 200) -> float:
    """Largest |e_a| / range_a of the higher-order strain energies over the result's states.

    Warns once (the worst coordinate) above :data:`RANGE_WARN_FACTOR`: the polynomial
    energy of schema 1.1 is extrapolated beyond the amplitudes it was identified over.
    """
    if not any(h is not None for h in asm.higher):
        return 0.0
    params, qs, what, unit = _states(result)
    if len(qs) == 0:
        return 0.0
    picks = _picks(len(qs), max_states)
    ratio, e, i, k, value, allowed = range_excess(asm, qs[picks])
    if ratio > RANGE_WARN_FACTOR:
        names = {j: n for n, j in mf.element_names.items()}
        strain = mf.model.elements[e].element.strain_names[i]
        warnings.warn(f"element {names.get(e, e)!r}: its coordinate {strain!r} reaches "
                      f"|e| = {value:.3g} at {what} {params[picks[k]]:.6g}{unit}, {ratio:.3g} "
                      f"times the range {allowed:.3g} over which its higher-order strain "
                      "energy was identified: the cubic and quartic terms are extrapolated",
                      stacklevel=2)
    return ratio


def _static(mf, asm, progress) -> RunOutcome:
    res = solve_static(asm, mf.analysis.load_path, progress=progress)
    lines = [str(s) for s in res.steps]
    if len(res.q):
        lines += [f"at load factor {res.load_factors[-1]:.6g}:"]
        lines += ["  " + line for line in describe_state(mf.model, res.q, mf.report_nodes)]
    return RunOutcome(res.success, res.message, res, summary=tuple(lines))


def _eigen(mf, asm, progress) -> RunOutcome:
    q, mu, s, angles = asm.q0, np.zeros(asm.n_c), 0.0, None
    loaded = mf.model.forces or mf.model.moments or mf.model.strain_loads or \
        np.any(mf.model.gravity)
    if loaded:
        st = solve_static(asm, mf.analysis.load_path, progress=progress)
        if not st.success:
            return RunOutcome(False, st.message, st)
        q, mu, s, angles = st.final_q, st.final_mu, 1.0, st.angles[-1]
    res = solve_eigen(asm, q, mu, s, mf.analysis.n_modes, angles)
    shapes = mode_shapes(asm, res)
    lines = [f"{res.n_dof} degrees of freedom"] + [
        describe_mode(mf.model, k, shape) for k, shape in enumerate(shapes)]
    return RunOutcome(True, f"{len(res.frequencies_hz)} modes, {res.n_dof} DOFs", res,
                      summary=tuple(lines))


def _sweep(mf, asm, progress) -> RunOutcome:
    res = eigen_sweep(asm, mf.analysis.load_path, mf.analysis.n_modes)
    reader = _strain_reader(mf, asm)
    if reader:
        x = [reader[1](q, a) for q, a in zip(res.static.q, res.static.angles, strict=True)]
        res = dataclasses.replace(res, parameter=np.array(x, float), parameter_name=reader[0])
    n = mf.analysis.n_modes
    lines = [f"{res.parameter_name}: frequencies f1 ... f{n} [Hz]"] + [
        f"{x:10.4g}: " + " ".join(f"{f:9.4g}" for f in row)
        for x, row in zip(res.parameter, res.frequencies(n), strict=True)]
    return RunOutcome(True, f"{len(res.eigen)} equilibria", res, summary=tuple(lines))


def _transient(mf, asm, progress) -> RunOutcome:
    a = mf.analysis
    q0 = mu0 = angles0 = None
    if a.start_from_equilibrium:
        start = LoadState.at_time(mf.model, 0.0)
        st = solve_static(asm, a.load_steps, load_path=start.scaled)
        if not st.success:
            return RunOutcome(False, "initial equilibrium: " + st.message, st)
        q0, mu0, angles0 = st.final_q, st.final_mu, st.angles[-1]
    settings = TransientSettings(h0=a.h0_s, rtol=a.rtol, atol=a.atol,
                                 natural_atol=a.natural_atol, projection=a.projection,
                                 scheme=GeneralizedAlpha(a.rho_inf))
    res = solve_transient(asm, a.t_end_s, q0=q0, mu0=mu0, settings=settings, progress=progress,
                          angles0=angles0)
    lines = [res.message, f"max constraint violation {res.constraint_violation.max():.2e}",
             *(res.invariants.summary() if res.invariants is not None else ()),
             f"counters {res.counters}"]
    return RunOutcome(res.success, res.message, res, summary=tuple(lines))


def _campbell(mf, asm, progress) -> RunOutcome:
    a = mf.analysis
    if a.spin_hinge is not None:
        spin = Spin.about_hinge(mf.model, mf.element_names[a.spin_hinge])
    else:
        spin = Spin(a.spin_axis, a.spin_point_m)
    try:
        res = campbell(asm, spin, a.speeds_rad_per_s, a.n_modes)
    except ConvergenceError as exc:
        return RunOutcome(False, str(exc), None)
    lines = [f"{res.n_dof} degrees of freedom; frequencies [Hz] in the rotating frame"] + [
        f"{w:10.4g} rad/s: " + " ".join(f"{f:9.4g}" for f in row)
        for w, row in zip(res.speeds, res.frequencies_hz, strict=True)]
    return RunOutcome(True, f"{len(res.speeds)} speeds, {res.n_dof} DOFs", res,
                      summary=tuple(lines))


def campbell_columns(result) -> dict[str, np.ndarray]:
    """CSV columns of a Campbell diagram: speed, frequencies, largest growth rate."""
    cols = {"speed [rad/s]": result.speeds, "speed [rpm]": result.speeds * 30.0 / np.pi}
    cols.update({f"f{k + 1} [Hz]": result.frequencies_hz[:, k]
                 for k in range(result.frequencies_hz.shape[1])})
    cols["max growth rate [1/s]"] = np.nanmax(result.growth_rates, axis=1, initial=0.0)
    return cols


def _write_extras(mf, asm, result, base: Path, plots: bool) -> list[Path]:
    from dynamics.plotting import plot_campbell, plot_sweep, plot_time_history  # when used

    files = []
    kind = mf.analysis.type
    nodes = mf.report_nodes
    if kind == "static":
        cols = {"load factor [-]": result.load_factors}
        cols.update(motion_columns(mf.model, result.q, nodes))
        files.append(write_csv(base.with_suffix(".csv"), cols))
    elif kind == "sweep":
        cols = {result.parameter_name: result.parameter}
        freq = result.frequencies(mf.analysis.n_modes)
        cols.update({f"f{k + 1} [Hz]": freq[:, k] for k in range(freq.shape[1])})
        cols.update(motion_columns(mf.model, result.static.q, nodes))
        files.append(write_csv(base.with_suffix(".csv"), cols))
        if plots:
            files.append(plot_sweep(result, base.with_suffix(".png"), mf.analysis.n_modes,
                                    mf.model.name))
    elif kind == "transient":
        cols = {"t [s]": result.t, "max |c| [-]": result.constraint_violation}
        reader = _strain_reader(mf, asm)
        if reader:
            cols[reader[0]] = np.array([reader[1](q, a)
                                        for q, a in zip(result.q, result.angles, strict=True)])
        cols.update(motion_columns(mf.model, result.q, nodes))
        files.append(write_csv(base.with_suffix(".csv"), cols))
        if plots:
            series = {k: v for k, v in cols.items() if k != "t [s]"}
            files.append(plot_time_history(result.t, series, base.with_suffix(".png"),
                                           mf.model.name))
    elif kind == "campbell":
        files.append(write_csv(base.with_suffix(".csv"), campbell_columns(result)))
        if plots:
            files.append(plot_campbell(result, base.with_suffix(".png"), mf.analysis.n_modes,
                                       mf.model.name))
    elif kind == "eigen":
        cols = {"mode [-]": np.arange(1, len(result.frequencies_hz) + 1),
                "frequency [Hz]": result.frequencies_hz,
                "eigenvalue [rad2/s2]": result.eigenvalues}
        cols.update(mode_columns(mf.model, mode_shapes(asm, result),
                                 nodes))
        files.append(write_csv(base.with_suffix(".csv"), cols))
    return files
