"""All variants of the Sect. 5.1 flexure side by side on one mesh (issue 17 item 3).

The page's Fig. 10 compares SE-C, SE-CW and NLB with FE on its reference mesh; the
compatible-mode chain (SE-CD) and the chain with cubic and quartic energy (SE-CDH) are
measured in later sections, on other meshes or load paths.  This module puts all six on
the one mesh where every one of them exists: the 16 × 2 × 16 FE mesh of the cut study and
the SE-CDH study (:mod:`cases.flexure.higher_order_study`), whose quarters are that mesh cut
in four (2.5 mm bricks), with the load path M = 0, ±0.1, …, ±0.4 N m.

- FE (the free solid), SE-CD and SE-CDH are the rows of the SE-CDH study, read back from the
  work folder (stored FE sweeps, samples and exact path; the identification and the two
  chain sweeps are redone in seconds), so a new fit of that study shows here on the next run;
- SE-C and SE-CW are the chains of the same quarter files with rigid cuts and with the
  compatible torsion field only (:func:`cases.flexure.cut_study.linear_chains`);
- NLB is the four-beam model, which has no mesh;
- FE on the page's 32 × 2 × 32 reference mesh is read from ``docs/cases/flexure/
  frequencies.csv`` (Fig. 10) and compared with the 16 × 2 × 16 FE, as the mesh's share.

``python -m cases.flexure.side_by_side`` writes the figure and replaces the section between
its markers in flexure.md (or puts it before the discussion of Fig. 10).  No FE model is
solved when the study's results are stored.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cases.common import splice_section
from cases.flexure.curves import Curves
from cases.flexure.parameters import Flexure

BEGIN, END = "<!-- side:begin -->", "<!-- side:end -->"
#: The variants in the order of the table and the figure: label -> what it is.
VARIANTS = {
    "FE": "free nonlinear solid (`solidfe`)",
    "SE-C": "4 superelements, rigid cuts",
    "SE-CW": "4 superelements, rigid cuts but for the compatible torsion field",
    "SE-CD": "compatible-mode chain: 6 static + 3 whole-flexure fields at each cut, "
             "4 normal modes per quarter",
    "SE-CDH": "higher-order chain: SE-CD with the identified cubic + quartic energy",
    "NLB": "4 SPACAR beams (Saint-Venant torsion)",
}
#: The FE model of Fig. 10's mesh, compared with the study mesh's FE as a mesh check.
PAGE_FE = "FE (Fig. 10 mesh)"
#: The rows of the table: the variants, then the mesh check.
ROWS = {**VARIANTS, PAGE_FE: "the same free solid on Fig. 10's mesh, against FE here: what "
        "the mesh changes"}
#: Targets of issue 17 item 2: modes 1–4 within 2 %, ϕ(M) within 1 %.
F_TARGET, PHI_TARGET = 0.02, 0.01
N_MODES = 4


@dataclasses.dataclass(frozen=True)
class Worst:
    """The largest differences of one curve to a reference at the same M.

    Attributes:
        modes: (n,) signed f_k / f_k,ref − 1 of largest magnitude, per mode k.
        modes_at: (n,) the reference's ϕ [rad] where each occurs.
        phi: signed ϕ / ϕ_ref − 1 of largest magnitude over M ≠ 0.
        phi_at: the reference's ϕ [rad] where it occurs.
        steps: number of load steps compared.
    """

    modes: np.ndarray
    modes_at: np.ndarray
    phi: float
    phi_at: float
    steps: int


def paired(curve: Curves, reference: Curves, atol: float = 1e-9) -> tuple[np.ndarray, ...]:
    """Indices (into ``curve``, into ``reference``) of the load steps with the same M.

    Raises:
        ValueError: the two curves have no load step in common.
    """
    close = np.abs(curve.moment[:, None] - reference.moment[None, :]) <= atol
    i, j = np.nonzero(close)
    if i.size == 0:
        raise ValueError(f"{curve.label} and {reference.label}: no load step M in common")
    return i, j


def worst(curve: Curves, reference: Curves, n_modes: int = N_MODES) -> Worst:
    """Largest difference per mode and in ϕ(M) over the common load steps.

    Mode k is the k-th lowest frequency at each step in both curves (the numbering of the
    page's Fig. 10), compared at the same M.
    """
    i, j = paired(curve, reference)
    rel = curve.frequencies[i, :n_modes] / reference.frequencies[j, :n_modes] - 1.0
    at = np.abs(rel).argmax(axis=0)
    phi_ref = reference.phi[j]
    nz = np.abs(phi_ref) > 0
    if not nz.any():
        raise ValueError(f"{curve.label}: no load step M ≠ 0 in common with {reference.label}")
    dphi = curve.phi[i][nz] / phi_ref[nz] - 1.0
    k = int(np.abs(dphi).argmax())
    return Worst(rel[at, np.arange(n_modes)], phi_ref[at], float(dphi[k]),
                 float(phi_ref[nz][k]), int(i.size))


def phi_at(curve: Curves, moment: float, atol: float = 1e-9) -> float | None:
    """ϕ [rad] of ``curve`` at the load step M = ``moment`` (None if it has none)."""
    k = np.flatnonzero(np.abs(curve.moment - moment) <= atol)
    return float(curve.phi[k[0]]) if k.size else None


def fe_dofs(cells: tuple[int, int, int]) -> int:
    """Unknowns of the free FE flexure on a ``cells`` mesh of Q2 bricks.

    3 per node off the clamped face x = 0 and the rigid end face x = l, plus the 6 of the
    end face's rigid motion ((2 nx − 1)(2 nt + 1)(2 nz + 1) such nodes; 61431 for 32 × 2 × 32,
    as `solidfe` reports for Fig. 10).
    """
    nx, nt, nz = cells
    return 3 * (2 * nx - 1) * (2 * nt + 1) * (2 * nz + 1) + 6


def _pct(v: float, digits: int = 1) -> str:
    return f"{100 * v:+.{digits}f} %"


def _deg(phi: float | None) -> str:
    return "n/a" if phi is None else f"{np.degrees(phi):+.2f}"


def _cell(value: float, at: float) -> str:
    return f"{_pct(value)} ({np.degrees(at):+.1f}°)"


def table(curves: dict[str, Curves], meshes: dict[str, str], reference: str = "FE",
          top: float = 0.4) -> list[str]:
    """The side-by-side table: per variant its mesh, DOFs, ϕ at ±top and worst differences.

    Args:
        curves: the curves by label; the rows follow :data:`ROWS`, then any other label.
        meshes: label -> the mesh it was measured on (as the table says it).
        reference: the label all others are compared with.
        top: |M| [N m] of the ϕ column.
    """
    ref = curves[reference]
    head = (f"| model | what | mesh | DOFs | ϕ at −{top:g} / +{top:g} N m [°] | mode 1 | "
            "mode 2 | mode 3 | mode 4 | ϕ(M) |")
    rows = [head, "|---|---|---|---|---|---|---|---|---|---|"]
    zero = ref.frequencies[int(np.argmin(np.abs(ref.moment)))]
    labels = [k for k in ROWS if k in curves] + [k for k in curves if k not in ROWS]
    for label in labels:
        c = curves[label]
        lead = (f"| {label} | {ROWS.get(label, '')} | {meshes.get(label, 'n/a')} | "
                f"{c.n_dof or 'n/a'} | {_deg(phi_at(c, -top))} / {_deg(phi_at(c, top))} | ")
        if label == reference:
            rows.append(lead + " | ".join(f"{f:.4g} Hz (M = 0)" for f in zero[:N_MODES])
                        + " | |")
            continue
        w = worst(c, ref)
        rows.append(lead + " | ".join(_cell(v, a) for v, a in zip(w.modes, w.modes_at,
                                                                   strict=True))
                    + f" | {_cell(w.phi, w.phi_at)} |")
    return rows


def meets(w: Worst) -> bool:
    """Within the targets of issue 17 (modes 1–4 within 2 %, ϕ(M) within 1 %)?"""
    return bool(np.abs(w.modes).max() <= F_TARGET and abs(w.phi) <= PHI_TARGET)


#: Fig. 10's curves, committed by ``python -m cases flexure`` (FE on its reference mesh).
FREQUENCIES = Path(__file__).resolve().parents[2] / "docs" / "cases" / "flexure" \
    / "frequencies.csv"


@dataclasses.dataclass(frozen=True)
class Collected:
    """The curves of the section and what they were measured on.

    Attributes:
        curves: label -> curve (:data:`VARIANTS`, and :data:`PAGE_FE` if its file exists).
        meshes: label -> the mesh, as the table states it.
        cells: the study's FE mesh.
        top: the largest |M| of the study's load path [N m].
        step: its step [N m].
        sweep_check: largest relative difference of ϕ and f1..f4 between the study's SE-CD
            sweep (4 increments per step) and the same chain swept one step per load step.
    """

    curves: dict[str, Curves]
    meshes: dict[str, str]
    cells: tuple[int, int, int]
    top: float
    step: float
    sweep_check: float


def _curve(row, n_dof: int) -> Curves:
    """A study row (:class:`cases.flexure.cut_study.Row`) as a curve with its DOFs."""
    return Curves(row.label, row.moment, row.phi, row.frequencies, n_dof)


def _sweep_check(one: Curves, fine: Curves) -> float:
    """Largest relative difference of ϕ (M ≠ 0) and f1..f4 of two sweeps of one chain."""
    i, j = paired(one, fine)
    nz = np.abs(fine.phi[j]) > 0
    return float(max(np.abs(one.phi[i][nz] / fine.phi[j][nz] - 1).max(initial=0.0),
                     np.abs(one.frequencies[i, :N_MODES] / fine.frequencies[j, :N_MODES]
                            - 1).max()))


def collect(flexure: Flexure, work: Path, reuse: bool = True,
            progress: Callable[[str], None] | None = None,
            page_csv: Path = FREQUENCIES) -> Collected:
    """The six variants on the SE-CDH study's mesh and load path (module docstring)."""
    from cases.flexure import compatible as cm
    from cases.flexure import cut_study as cs
    from cases.flexure import higher_order_study as hs
    from cases.flexure.compatible_page import read_curves
    from cases.flexure.curves import multibody_curves
    from cases.flexure.multibody import beam_model
    from cases.flexure.parameters import FULL

    study = hs.run(flexure, work, reuse, progress)
    resolution = cs.study_resolution(flexure, study.cells, study.loads)
    sections = cm.reduce_quarters(flexure, resolution, work, hs.setup(flexure), reuse,
                                  progress)
    chains = cs.linear_chains(sections, flexure, study.loads)
    dofs = chains["SE-CD"].n_dof  # the energy terms add no coordinate
    curves = {"FE": _curve(study.rows["FE"], fe_dofs(study.cells)),
              "SE-C": chains["SE-C"], "SE-CW": chains["SE-CW"],
              "SE-CD": _curve(study.rows["SE-CD"], dofs),
              "SE-CDH": _curve(study.rows["SE-CDH"], dofs),
              "NLB": multibody_curves(beam_model(flexure), study.loads, n_modes=N_MODES)}
    check = _sweep_check(chains["SE-CD"], curves["SE-CD"])
    cells = "×".join(map(str, study.cells))
    size = f"{1e3 * flexure.length / study.cells[0]:g}"
    meshes = {"FE": f"{cells} Q2 bricks", "NLB": "none (beam elements)",
              **{k: f"quarters of the {cells} mesh ({size} mm)"
                 for k in ("SE-C", "SE-CW", "SE-CD", "SE-CDH")}}
    if Path(page_csv).exists():
        page = read_curves(Path(page_csv), ("FE",))["FE"]
        curves[PAGE_FE] = dataclasses.replace(page, label=PAGE_FE, n_dof=fe_dofs(FULL.fe_cells))
        meshes[PAGE_FE] = f"{'×'.join(map(str, FULL.fe_cells))} Q2 bricks"
    return Collected(curves, meshes, tuple(study.cells), study.loads.max_moment,
                     study.loads.step, check)


def _styles() -> dict[str, dict]:
    """One colour and marker per variant: Fig. 10's for FE, SE-C, SE-CW and NLB."""
    from cases.flexure.plots import STYLE

    return {**STYLE, "SE-CD": dict(color="tab:red", ls="-", marker="D", ms=3),
            "SE-CDH": dict(color="tab:purple", ls="-.", marker="v", ms=4),
            PAGE_FE: dict(color="0.45", ls="--", lw=1.0)}


def _difference(c: Curves, ref: Curves, k: int) -> tuple[np.ndarray, np.ndarray]:
    """ϕ_ref [°] and f_k / f_k,ref − 1 (k < N_MODES) or ϕ / ϕ_ref − 1 [%] at the same M."""
    i, j = paired(c, ref)
    if k < N_MODES:
        d = c.frequencies[i, k] / ref.frequencies[j, k] - 1
    else:
        nz = np.abs(ref.phi[j]) > 0
        d = np.where(nz, c.phi[i] / np.where(nz, ref.phi[j], 1.0) - 1, np.nan)
    return np.degrees(ref.phi[j]), 100 * d


def figure(curves: dict[str, Curves], path: Path, reference: str = "FE") -> Path:
    """Left: f1..f4 and M against each model's own ϕ; right: the differences to FE [%].

    One row per mode and a last row for the static curve ϕ(M), so each panel is readable
    at the width of the page.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from superelement.atomic import save_figure

    styles, ref = _styles(), curves[reference]
    fig, axes = plt.subplots(N_MODES + 1, 2, figsize=(12, 17), sharex="col",
                             constrained_layout=True)
    for label, c in curves.items():
        st = styles.get(label, {})
        for k in range(N_MODES):
            axes[k, 0].plot(np.degrees(c.phi), c.frequencies[:, k], **st, label=label)
        axes[N_MODES, 0].plot(np.degrees(c.phi), c.moment, **st, label=label)
        if label != reference:
            for k in range(N_MODES + 1):
                axes[k, 1].plot(*_difference(c, ref, k), **st, label=label)
    for k in range(N_MODES + 1):
        name = f"mode {k + 1}" if k < N_MODES else "static curve ϕ(M)"
        band = 100 * (F_TARGET if k < N_MODES else PHI_TARGET)
        axes[k, 0].set(title=name, ylabel=f"f{k + 1} [Hz]" if k < N_MODES else "M [N m]")
        axes[k, 1].set(title=f"{name}: difference to {reference} at the same M",
                       ylabel=f"f{k + 1} / f{k + 1},{reference} − 1 [%]" if k < N_MODES
                       else f"ϕ / ϕ_{reference} − 1 [%]")
        axes[k, 1].axhspan(-band, band, color="tab:green", alpha=0.1)
        if k in (1, 3):  # the torsion modes: SE-C up to +160 %, NLB down to −56 %
            axes[k, 1].set_yscale("symlog", linthresh=10.0, linscale=2.0)
            ticks = (-50, -10, -5, -2, 0, 2, 5, 10, 20, 50, 100, 200)
            axes[k, 1].set_yticks(ticks, [f"{t:g}" for t in ticks])
    axes[N_MODES, 0].set_xlabel("deflection angle ϕ of the model [°]")
    axes[N_MODES, 1].set_xlabel(f"deflection angle ϕ of {reference} [°]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncols=4)
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


TEXT = """\
## All variants side by side

The six models of issue 17 on one mesh: the {cells} FE mesh of the cut study and of the
SE-CDH study below, ν = {nu:g}, load path M = 0, ±{step:g}, …, ±{top:g} N m
(`cases/flexure/side_by_side.py`).
- FE is the free solid on that mesh. The four chains are built from the same mesh cut in
  four ({size} mm bricks, `reduce.sections`; section "Compatible interface modes" below):
  - SE-C: rigid cuts;
  - SE-CW: rigid cuts but for the compatible torsion field of the whole flexure (Sect. 4.2).
    Fig. 10's SE-CW has the warping modes of one 0.5 mm quarter instead (Sect. 2.1.3);
  - SE-CD: every coordinate of the compatible-mode chain;
  - SE-CDH: SE-CD with the cubic and quartic energy of section "SE-CDH" below, as that
    study's fit stands when this section is written.
- NLB, the beam model of Fig. 10, has no mesh.
- Each cell is the largest difference to FE over the path at the same M, with ϕ of FE where
  it occurs. Mode k is the k-th lowest frequency at each step, as in Fig. 10.

{rows}

![All variants against FE](flexure/side_by_side.png)

Left: f1–f4 and M against each model's own ϕ. Right: the differences to FE at the same M
(green: ±2 % for the frequencies, ±1 % for ϕ; modes 2 and 4 linear within ±10 %,
logarithmic beyond). SE-C lies under SE-CW in modes 1 and 3 and in ϕ(M).

- **Targets of issue 17 item 2** (modes 1–4 within 2 %, ϕ(M) within 1 %, over the whole
  path): {meeting}.
- **Ordered by the worst frequency difference** (modes 1–4): {ranking}.
- **Higher-order terms:** SE-CD → SE-CDH, worst mode 2 {cd_2} → {cdh_2}, mode 4 {cd_4} →
  {cdh_4}, ϕ(M) {cd_phi} → {cdh_phi}.
- **The mesh:** the chains' quarters are the FE mesh cut in four, so the comparison is like
  for like. {mesh}
- **The sweeps:** the SE-CDH study sweeps SE-CD with {substeps} Newton increments per load
  step; swept with one increment per step, the same chain agrees within {check}
  (relative) in ϕ and f1–f4: the curves do not depend on the load increments.
- **Run:** `python -m cases.flexure.side_by_side` reads the study's results back from the
  work folder (no FE solve when they are stored) and sweeps the chains again: {seconds:.0f} s
  wall on 2 shared cores.
"""


def _worst_text(label: str, w: Worst) -> str:
    k = int(np.abs(w.modes).argmax())
    return f"{label} {_pct(w.modes[k])} (mode {k + 1})"


def section(found: Collected, seconds: float, flexure: Flexure | None = None) -> list[str]:
    """The page section (Markdown lines)."""
    from cases.flexure import higher_order_study as hs
    from cases.flexure.parameters import FULL

    flexure = flexure or Flexure()
    curves, fe = found.curves, found.curves["FE"]
    worsts = {k: worst(c, fe) for k, c in curves.items() if k in VARIANTS and k != "FE"}
    ok = [k for k, w in worsts.items() if meets(w)]
    order = sorted(worsts, key=lambda k: np.abs(worsts[k].modes).max())
    nums = {"cells": "×".join(map(str, found.cells)), "nu": flexure.poisson,
            "step": found.step, "top": found.top,
            "size": f"{1e3 * flexure.length / found.cells[0]:g}",
            "page_cells": "×".join(map(str, FULL.fe_cells)),
            "rows": "\n".join(table(curves, found.meshes, top=found.top)),
            "meeting": ", ".join(ok) if ok else "none of the variants",
            "ranking": ", ".join(_worst_text(k, worsts[k]) for k in order),
            "substeps": hs.SUBSTEPS, "check": f"{found.sweep_check:.1e}",
            "seconds": seconds, "mesh": f"Fig. 10's FE curves ({FREQUENCIES.name}) were not "
            "found, so how far the mesh is from a finer one is not shown."}
    for key, label in (("cd", "SE-CD"), ("cdh", "SE-CDH")):
        w = worsts[label]
        nums.update({f"{key}_2": _pct(w.modes[1]), f"{key}_4": _pct(w.modes[3]),
                     f"{key}_phi": _pct(w.phi)})
    if PAGE_FE in curves:
        w = worst(curves[PAGE_FE], fe)
        nums["mesh"] = (f"How far that mesh is from a finer one is the last row: FE on "
                        f"Fig. 10's {nums['page_cells']} mesh differs from FE on {nums['cells']} "
                        f"by up to {100 * np.abs(w.modes).max():.1f} % in f1–f4 and "
                        f"{100 * abs(w.phi):.1f} % in ϕ.")
    return TEXT.format_map(nums).splitlines()


def splice(page: str, lines: list[str]) -> str:
    """The page with this section replaced, or put before the discussion of Fig. 10."""
    return splice_section(page, BEGIN, END, lines, before="## Discussion: ours against the paper")


def main(argv: list[str] | None = None) -> int:
    """``python -m cases.flexure.side_by_side [--out DIR] [--docs DIR] [--no-reuse]``.

    Returns:
        0 (errors are raised).
    """
    import time

    from cases import common
    from cases.flexure.cut_study import study_arguments, study_options
    from superelement.atomic import write_text_atomic

    args = study_options(study_arguments("python -m cases.flexure.side_by_side", __doc__), argv)
    say = common.progress_printer(False, sys.stderr, prefix="flexure: ")
    t0 = time.perf_counter()
    found = collect(Flexure(), Path(args.out), not args.no_reuse, say)
    docs = Path(args.docs)
    figure(found.curves, docs / "flexure" / "side_by_side.png")
    page = docs / "flexure.md"
    lines = section(found, time.perf_counter() - t0)
    write_text_atomic(page, splice(page.read_text() if page.exists() else "", lines))
    say(f"wrote {page}")
    return 0


if __name__ == "__main__":
    import sys

    from superelement.command import run_command

    sys.exit(run_command("python -m cases.flexure.side_by_side", main))
