"""What a non-quadratic superelement energy could reach: the cut-constrained FE flexure.

For a chain of quarters with given interface coordinates, the best any strain energy
U(ε, η̄) can do is the exact condensed energy of each quarter: the nonlinear FE model with
its cut planes held to the chain's interface kinematics
(:mod:`cases.flexure.cut_constrained`).  This study sweeps that model for three sets of
coordinates, the kinematics of SE-C (rigid cuts), of SE-CW (torsion only) and of SE-CD
(six static patterns and three whole-flexure mode fields), and compares it

- with the free FE model on the same mesh: what the coordinates cost, which no energy on
  them can win back;
- with the chain of linear co-rotated superelements on the same coordinates and mesh:
  what a non-quadratic energy would have to add.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cases.common import splice_section
from cases.flexure import compatible as cm
from cases.flexure.curves import Curves, multibody_curves
from cases.flexure.cut_constrained import CutConstrained, CutFields, sweep
from cases.flexure.parameters import Flexure, LoadPath, Resolution
from superelement.atomic import write_text_atomic

#: The study's FE mesh (quarters of 2.5 mm bricks) and load path by default: those of the
#: ν = 0 study (``Resolution.study_fe_cells``, ``study_loads`` of the full run).
CELLS = (16, 2, 16)
LOADS = LoadPath(0.4, 0.1)
#: Length of the flexure [m] (the bricks of the study's quarters are FLEX_LENGTH / cells[0]).
FLEX_LENGTH = Flexure().length
#: Coordinate sets of the study: chain variant label -> the SE label it stands for.
KINEMATICS = {"rigid": "SE-C", "T": "SE-CW", "SE-CD": "SE-CD"}
#: The richer set: six whole-flexure mode fields instead of three.
RICH = cm.Setup(whole_modes=6, section_modes=4)


def cut_fields(sections: cm.Sections, variant: cm.Variant) -> list[CutFields]:
    """The fields each cut is held to: the q-side traces of the coordinates ``variant`` keeps."""
    out = []
    for k, data in enumerate(sections.datas[:-1], 1):
        R0, origin = np.asarray(data.R0), np.asarray(data.r_q)
        names = [n for n, kind in zip(data.eta_names, data.eta_kinds, strict=True)
                 if kind == "deformable_q" and variant.keeps(n)]
        traces = [data.traces[n] for n in names]
        first = next(iter(data.traces.values()))
        points = first.points @ R0.T + origin
        for t in traces:
            if not np.allclose(t.points, first.points, rtol=0, atol=1e-12):
                raise ValueError(f"cut {k}: traces on different points")
        fields = np.stack([t.displacements @ R0.T for t in traces], axis=2) if traces \
            else np.zeros((len(points), 3, 0))
        out.append(CutFields(float(origin[0]), points, fields))
    return out


@dataclasses.dataclass(frozen=True)
class Row:
    """One model on the study's load path: M, ϕ [rad] and f1..f4 [Hz] per step."""

    label: str
    moment: np.ndarray
    phi: np.ndarray
    frequencies: np.ndarray

    def to_json(self) -> dict:
        """A JSON-able dict."""
        return {"label": self.label, "moment": self.moment.tolist(), "phi": self.phi.tolist(),
                "frequencies": self.frequencies.tolist()}

    @classmethod
    def from_json(cls, d: dict) -> Row:
        """The inverse of :meth:`to_json`."""
        return cls(d["label"], np.array(d["moment"]), np.array(d["phi"]),
                   np.array(d["frequencies"]))


def _fe_row(label: str, model: CutConstrained, loads: LoadPath) -> Row:
    sides = {}
    for sign in (-1.0, 1.0):
        moments = loads.moments(sign)
        phi, freq = sweep(model, moments[1:])
        sides[sign] = (moments[1:], phi, freq)
    w0 = np.zeros(model.n)
    f0 = model.frequencies(w0, 0.0)
    m = np.concatenate([sides[-1.0][0][::-1], [0.0], sides[1.0][0]])
    phi = np.concatenate([sides[-1.0][1][::-1], [0.0], sides[1.0][1]])
    f = np.vstack([sides[-1.0][2][::-1], f0, sides[1.0][2]])
    return Row(label, m, phi, f)


def study_resolution(flexure: Flexure, cells: tuple[int, int, int],
                     loads: LoadPath) -> Resolution:
    """The resolution whose quarters are the ``cells`` FE mesh cut in four (the study's)."""
    return Resolution(quarter_size=flexure.length / cells[0], quarter_thickness=cells[1],
                      fe_cells=tuple(cells), loads=loads)


def linear_chains(sections: cm.Sections, flexure: Flexure, loads: LoadPath
                  ) -> dict[str, Curves]:
    """SE-C, SE-CW and SE-CD on ``sections`` (the :data:`KINEMATICS`), swept on ``loads``.

    The chains of linear co-rotated superelements, f1..f4 at every step (by SE label).
    """
    chosen = {v.label: v for v in cm.variants(cm.Setup())}
    return {se: multibody_curves(cm.variant_model(sections, chosen[v], flexure), loads,
                                 n_modes=4) for v, se in KINEMATICS.items()}


@dataclasses.dataclass(frozen=True)
class Study:
    """The rows of the study (by label) and the mesh and load path they were run on."""

    rows: dict[str, Row]
    cells: tuple[int, int, int]
    loads: LoadPath


def run(flexure: Flexure, work: Path, reuse: bool = True,
        progress: Callable[[str], None] | None = None, cells: tuple[int, int, int] = CELLS,
        loads: LoadPath = LOADS) -> Study:
    """The free FE model, the cut-constrained ones and the linear chains (rows by label).

    Labels: "FE", "FE|<SE label>" (cuts held to that chain's kinematics), "<SE label>".
    """
    cells = tuple(cells)
    resolution = study_resolution(flexure, cells, loads)
    sections = cm.reduce_quarters(flexure, resolution, work, cm.Setup(), reuse, progress)
    chosen = {v.label: v for v in cm.variants(cm.Setup())}
    store = Path(work) / f"cut_study_{'x'.join(map(str, cells))}_{loads.step:g}.json"
    rows = {}
    if reuse and store.exists():
        rows = {d["label"]: Row.from_json(d) for d in json.loads(store.read_text())}
    jobs = [("FE", None)] + [(f"FE|{se}", v) for v, se in KINEMATICS.items()]
    for label, v in jobs:
        if label in rows:
            continue
        cuts = cut_fields(sections, chosen[v]) if v is not None else []
        _say(progress, f"cut study: {label} ...")
        rows[label] = _fe_row(label, CutConstrained(flexure, cells, cuts), loads)
        write_text_atomic(store, json.dumps([r.to_json() for r in rows.values()]))
    rich = cm.reduce_quarters(flexure, resolution, work, RICH, reuse, progress)
    full = next(v for v in cm.variants(RICH) if v.label == "SE-CD")
    if "FE|SE-CD6" not in rows:
        _say(progress, "cut study: FE|SE-CD6 ...")
        model = CutConstrained(flexure, cells, cut_fields(rich, full))
        rows["FE|SE-CD6"] = _fe_row("FE|SE-CD6", model, loads)
        write_text_atomic(store, json.dumps([r.to_json() for r in rows.values()]))
    for se, c in linear_chains(sections, flexure, loads).items():
        rows[se] = Row(se, c.moment, c.phi, c.frequencies[:, :4])
    c = multibody_curves(cm.variant_model(rich, full, flexure), loads, n_modes=4)
    rows["SE-CD6"] = Row("SE-CD6", c.moment, c.phi, c.frequencies[:, :4])
    return Study(rows, cells, loads)


def _say(progress, text: str) -> None:
    if progress is not None:
        progress(text)


BEGIN, END = "<!-- cut-study:begin -->", "<!-- cut-study:end -->"
#: Rows of the page's table, in order: (label, what it is).
TABLE = (("FE|SE-C", "FE, cuts rigid (SE-C's kinematics)"),
         ("SE-C", "SE-C chain, {size} mm quarters"),
         ("FE|SE-CW", "FE, cuts rigid but for the compatible torsion field (SE-CW's)"),
         ("SE-CW", "SE-CW chain (compatible torsion), {size} mm quarters"),
         ("FE|SE-CD", "FE, cuts held to SE-CD's kinematics (6 static + 3 mode fields)"),
         ("SE-CD", "SE-CD chain, {size} mm quarters"),
         ("FE|SE-CD6", "FE, cuts held to 6 static + 6 mode fields"),
         ("SE-CD6", "the linear chain on those coordinates"))

TEXT = """\
## What a non-quadratic strain energy could reach

Issue 17 also asks for a superelement whose strain energy is not quadratic in its co-rotated
frame, U(ε, η̄) with cubic and quartic terms identified from the nonlinear solid
(docs/theory.md, "A strain energy that is not quadratic"); it is built as SE-CDH (next
section). This section measures what it could reach at best. On given interface coordinates,
no energy U(ε, η̄) of a quarter can do better than the exact one: the nonlinear solid of the
quarter with its faces held to those coordinates, condensed without approximation. The chain
of four such quarters is the full nonlinear FE model with each cut plane held to a rigid
motion plus the chain's interface fields, turned with the cut
(`cases/flexure/cut_constrained.py`; `python -m cases.flexure.cut_study`). The study runs it
on the {cells} FE mesh for the coordinates of SE-C, SE-CW and SE-CD, and compares with the
free FE model and with the linear chains on the same mesh ({size} mm quarters, load path M =
0, ±{step:g}, …, ±{top:g} N m). ϕ at ±{top:g} N m and the largest difference to the free FE
model over the path:

| model | ϕ at −{top:g} / +{top:g} N m [°] | mode 1 | mode 2 | mode 3 | mode 4 | ϕ(M) |
|---|---|---|---|---|---|---|
{rows}

- **Rigid cuts: little to gain.** The SE-C chain and the FE model with rigid cuts differ by
  at most {c_gap} in f1–f4 over the path: a quarter with rigid ends is nearly linear in its
  co-rotated frame. The chain's error is the rigid cut itself, which no energy removes.
- **SE-CW's coordinates cannot reach the target.** Even exactly condensed they are
  {cw_bound} off in mode 2 and {cw_bound4} in mode 4: a cut held rigid but for the
  linear warping shape keeps the sheet's edges from curling, and the membrane stresses of
  the curled edges are what stiffens the FE model's twist under load.
- **On SE-CD's coordinates the exact energy comes close.** Exactly condensed, they are
  within {cd_bound} in modes 1–4 and {cd_phi} in ϕ(M); the linear SE-CD chain on the same
  coordinates is off by up to {cd_lin} and {cd_lin_phi}. The higher-order terms would have
  to raise mode 2 by up to {cd_need} and lower ϕ by {cd_phi_need}: nearly all of the
  correction. What is left is the coordinates': the interface fields are linear shapes, and
  at large curvature the cut's shape leaves their span (the free-edge zones narrow to
  about √(R t) ≈ 4 mm). Projected on the fields of SE-CD (with four mode fields), 3–4 % of
  the FE model's cut deformation (L2, rigid part removed in the cut's turned frame) is left
  at ±0.4 N m, against 0.3–1.6 % at ±0.02 N m (measured once on the 16×2×16 mesh, not part
  of the run).
- **Six mode fields instead of three:** exactly condensed, within {cd6_bound} in modes 1–4
  and {cd6_phi} in ϕ(M), so {cd6_verdict}. Their linear chain is as far off as SE-CD's.
- The study's mesh is the one of the ν = 0 study above (within 1.3 % of 32 × 2 × 32); the
  comparisons are all on that one mesh.
- Cost on 2 shared cores: each cut-constrained sweep about 3 min wall ({n_fe} DOFs, Newton
  with MUMPS, SLEPc modes at every step), the whole study about 15 min.
"""


def _worst(row: Row, fe: Row) -> tuple[np.ndarray, float]:
    rel = row.frequencies / fe.frequencies - 1.0
    worst = rel[np.abs(rel).argmax(axis=0), np.arange(rel.shape[1])]
    nz = np.abs(fe.phi) > 0
    phi = row.phi[nz] / fe.phi[nz] - 1.0
    return worst, float(phi[np.abs(phi).argmax()])


def _p(v: float, d: int = 1) -> str:
    return f"{100 * v:+.{d}f} %"


def section(study: Study) -> list[str]:
    """The page section (Markdown lines) from the study."""
    rows = study.rows
    fe = rows["FE"]
    lines = [f"| free FE model ({'×'.join(map(str, study.cells))}) | "
             f"{np.degrees(fe.phi[0]):.2f} / {np.degrees(fe.phi[-1]):.2f} | "
             + " | ".join(f"{f:.4g} Hz (M = 0)" for f in fe.frequencies[len(fe.phi) // 2]) +
             " | |"]
    worst = {}
    for label, what in TABLE:
        if label not in rows:
            continue
        r = rows[label]
        worst[label] = _worst(r, fe)
        rel, phi = worst[label]
        what = what.format(size=f"{1e3 * FLEX_LENGTH / study.cells[0]:g}")
        lines.append(f"| {what} | {np.degrees(r.phi[0]):.2f} / {np.degrees(r.phi[-1]):.2f} | "
                     + " | ".join(_p(x) for x in rel) + f" | {_p(phi)} |")

    def bound(label):
        rel, phi = worst[label]
        return f"{100 * np.abs(rel).max():.1f} %", f"{100 * abs(phi):.1f} %"

    c_gap = np.abs(rows["SE-C"].frequencies / rows["FE|SE-C"].frequencies - 1).max()
    cd_b, cd_phi = bound("FE|SE-CD")
    lin, lin_phi = bound("SE-CD")
    need = (rows["FE|SE-CD"].frequencies[:, 1] / rows["SE-CD"].frequencies[:, 1] - 1).max()
    top = rows["FE|SE-CD"].phi[-1] / rows["SE-CD"].phi[-1] - 1
    nx, nt, nz = study.cells
    nums = {"size": f"{1e3 * FLEX_LENGTH / nx:g}",
            "n_fe": 3 * (2 * nx + 1) * (2 * nt + 1) * (2 * nz + 1),
            "cells": "×".join(map(str, study.cells)), "step": study.loads.step,
            "top": study.loads.max_moment,
            "rows": "\n".join(lines), "c_gap": f"{100 * c_gap:.1f} %",
            "cw_bound": _p(worst["FE|SE-CW"][0][1]), "cw_bound4": _p(worst["FE|SE-CW"][0][3]),
            "cd_bound": cd_b, "cd_phi": cd_phi, "cd_lin": lin,
            "cd_lin_phi": lin_phi, "cd_need": _p(need), "cd_phi_need": f"{100 * abs(top):.1f} %"}
    if "FE|SE-CD6" in worst:
        b6, p6 = bound("FE|SE-CD6")
        rel6, phi6 = worst["FE|SE-CD6"]
        met = np.abs(rel6).max() <= 0.02 and abs(phi6) <= 0.01
        nums.update(cd6_bound=b6, cd6_phi=p6, cd6_verdict=(
            "the exact energy on these coordinates meets the target\n  (2 % in modes 1–4, "
            "1 % in ϕ(M)) on this mesh" if met else "even the exact energy on these "
            "coordinates misses the\n  target (2 % in modes 1–4, 1 % in ϕ(M))"))
    else:
        nums.update(cd6_bound="n/a", cd6_phi="n/a", cd6_verdict="not run")
    return TEXT.format_map(nums).splitlines()


def splice(page: str, lines: list[str]) -> str:
    """The page with this section replaced, or put before "## Fig. 11"."""
    return splice_section(page, BEGIN, END, lines, before="## Fig. 11")


def study_arguments(prog: str, description: str | None):
    """The command line of a study that writes its section of flexure.md.

    ``--out``, ``--docs``, ``--no-reuse``; also :mod:`cases.flexure.higher_order_page`'s.
    """
    import argparse

    parser = argparse.ArgumentParser(prog=prog, description=description,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/flexure", help="work folder")
    parser.add_argument("--docs", default=str(Path(__file__).resolve().parents[2] / "docs"
                                              / "cases"), help="folder with flexure.md")
    parser.add_argument("--no-reuse", action="store_true", help="compute everything again")
    return parser


def study_options(parser, argv: list[str] | None):
    """The parsed options of :func:`study_arguments`' parser, the folders checked first.

    Raises:
        OutputPathError: ``--out`` or ``--docs`` is a file, lies under a file or cannot be
            written — before any work.
    """
    from superelement.atomic import check_output

    args = parser.parse_args(argv)
    check_output(args.out, what="work folder (--out)", folder=True)
    check_output(args.docs, what="docs folder (--docs)", folder=True)
    return args


def main(argv: list[str] | None = None) -> int:
    """``python -m cases.flexure.cut_study [--out DIR] [--docs DIR] [--no-reuse]``.

    Runs (or, by default, reads back) the study and replaces its section in flexure.md.
    """
    import sys

    from cases import common

    args = study_options(study_arguments("python -m cases.flexure.cut_study", __doc__), argv)
    say = common.progress_printer(False, sys.stderr, prefix="flexure: ")
    study = run(Flexure(), Path(args.out), not args.no_reuse, say)
    page = Path(args.docs) / "flexure.md"
    write_text_atomic(page, splice(page.read_text() if page.exists() else "", section(study)))
    say(f"wrote {page}")
    return 0


if __name__ == "__main__":
    import sys

    from superelement.command import run_command

    sys.exit(run_command("python -m cases.flexure.cut_study", main))
