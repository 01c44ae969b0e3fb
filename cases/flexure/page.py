"""The Markdown page docs/cases/flexure.md, written from the computed numbers."""

from __future__ import annotations

import numpy as np

from cases.flexure.curves import Curves
from cases.flexure.parameters import Flexure, Resolution
from cases.flexure.tables import N_COMPARED, Refinement, deviations

#: Load steps shown in the frequency table [N m].
TABLE_MOMENTS = (-0.4, -0.2, -0.02, 0.0, 0.02, 0.2, 0.4)
ORDER = ("FE", "SE-C", "SE-CW", "NLB")


def _fmt(v: float) -> str:
    return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"


def _parameters(f: Flexure, r: Resolution) -> list[str]:
    nx, nt, nz = r.fe_cells
    return [
        "| quantity | value | source |", "|---|---|---|",
        f"| length l | {f.length * 1e3:g} mm | Table 2 (\\|r₂ − r₁\\|) |",
        f"| height h | {f.height * 1e3:g} mm | reconstructed (stacked flexures of Table 2, "
        "1600-brick quarter) |",
        f"| thickness t | {f.thickness * 1e3:g} mm | reconstructed: M l / (E h t³/12) = 40° "
        "at 0.4 N m |",
        f"| E, ν, ρ | {f.young / 1e9:g} GPa, {f.poisson:g}, {f.density:g} kg/m³ | assumed steel |",
        f"| L-link | {f.link_x:g} m along x, {-f.link_y:g} m along −y, massless | Sect. 5.1 |",
        f"| point mass m | {f.mass:g} kg | Sect. 5.3 (\"similar to the previous examples\") |",
        f"| load | M = 0 … ±{r.loads.max_moment:g} N m in {r.loads.step:g} N m steps on the "
        "z-hinge | Sect. 5.1 |",
        f"| quarter mesh (SE-C, SE-CW) | Q2 (27-node) bricks, {r.quarter_size * 1e3:g} mm "
        f"in-plane, {r.quarter_thickness} through t | paper: 1600 SOLID186, 4 through t |",
        f"| FE reference mesh | {nx} × {nt} × {nz} Q2 bricks (l × t × h) | paper: 6400 "
        "SOLID186, 4 through t |",
    ]


def _dofs(curves: dict[str, Curves]) -> list[str]:
    paper = {"SE-C": "24", "SE-CW": "27", "NLB": "24", "FE": "(6400 SOLID186)"}
    rows = ["| model | DOFs (ours) | DOFs (paper) |", "|---|---|---|"]
    rows += [f"| {k} | {curves[k].n_dof} | {paper[k]} |" for k in ORDER if k in curves]
    return rows


def _frequency_table(curves: dict[str, Curves]) -> list[str]:
    labels = [k for k in ORDER if k in curves]
    head = "| M [N m] | " + " | ".join(f"ϕ {k} [°]" for k in labels) + " | mode | " + \
        " | ".join(f"{k} [Hz]" for k in labels) + " |"
    rows = [head, "|" + "---|" * (2 * len(labels) + 2)]
    moments = curves[labels[0]].moment
    for m in TABLE_MOMENTS:
        if np.min(np.abs(moments - m)) > 1e-9:
            continue
        i = int(np.argmin(np.abs(moments - m)))
        phis = " | ".join(f"{np.degrees(curves[k].phi[i]):+.2f}" for k in labels)
        for k in range(N_COMPARED):
            lead = f"| {m:+.2f} | {phis}" if k == 0 else "| | " + " | ".join("" for _ in labels)
            rows.append(f"{lead} | {k + 1} | " +
                        " | ".join(_fmt(curves[c].frequencies[i, k]) for c in labels) + " |")
    return rows


def _deviation_table(curves: dict[str, Curves]) -> list[str]:
    if "FE" not in curves:
        return ["(the FE reference was not run)"]
    rows = ["| model | " + " | ".join(f"mode {k + 1}" for k in range(N_COMPARED)) + " |",
            "|---|" + "---|" * N_COMPARED]
    for label in ("SE-C", "SE-CW", "NLB"):
        devs = deviations(curves[label], curves["FE"])
        rows.append(f"| {label} | " + " | ".join(
            f"{100 * d.value:+.2f} % (M = {d.moment:+.2f}, ϕ = {np.degrees(d.phi):+.1f}°)"
            for d in devs) + " |")
    return rows


def _refinement_table(rows: list[Refinement]) -> list[str]:
    if not rows:
        return ["(the refinement study was not run)"]
    out = ["| model | mesh → refined | M [N m] | " +
           " | ".join(f"f{k + 1} [Hz] → refined" for k in range(N_COMPARED)) +
           " | max change |", "|---|---|---|" + "---|" * N_COMPARED + "---|"]
    for r in rows:
        for i, m in enumerate(r.moments):
            cells = " | ".join(f"{_fmt(a)} → {_fmt(b)}" for a, b in zip(r.base[i], r.refined[i],
                                                                          strict=True))
            out.append(f"| {r.label} | {r.mesh} → {r.refined_mesh} | {m:+.2f} | {cells} | "
                       f"{100 * np.abs(r.change[i]).max():.2f} % |")
    return out


def render(flexure: Flexure, resolution: Resolution, curves: dict[str, Curves],
           refinements: list[Refinement], has_fig11: bool, seconds: dict[str, float]) -> str:
    """The whole page (Markdown)."""
    from cases.flexure import page_text

    parts = [page_text.INTRO, "## Data", "", *_parameters(flexure, resolution), "",
             page_text.MODELS, "", *_dofs(curves), "",
             "## Fig. 10: the first four eigenfrequencies against ϕ", "",
             "![Fig. 10](flexure/fig10.png)", "",
             "Relative difference to the FE reference at the same M (green band: ±2 %):", "",
             "![Fig. 10 differences](flexure/fig10_difference.png)", "",
             "Frequencies at selected load steps (all steps: "
             "[flexure/frequencies.csv](flexure/frequencies.csv)):", "",
             *_frequency_table(curves), "",
             "Largest difference to the FE reference over all load steps, per mode (same M):",
             "", *_deviation_table(curves), "", page_text.DISCUSSION, ""]
    if has_fig11:
        parts += ["## Fig. 11: the fourth mode", "", "![Fig. 11](flexure/fig11.png)", "",
                  page_text.FIG11, ""]
    parts += ["## Mesh refinement", "", page_text.REFINEMENT, "",
              *_refinement_table(refinements), "",
              "## Run time", "",
              ", ".join(f"{k}: {v:.0f} s" for k, v in seconds.items()) + " (2 shared cores).",
              "", page_text.HOW_TO, ""]
    return "\n".join(parts)
