"""``python -m cases flexure``: the Sect. 5.1 case end to end.

Reduces the quarter of the flexure twice (constraint modes; constraint and warping
modes), builds SE-C, SE-CW and NLB, runs the two load sweeps M = 0 → ±0.4 N m with
the stress-stiffened modes at every equilibrium, runs the same sweeps with the full
nonlinear solid FE reference, repeats the frequencies at a few M on uniformly refined
meshes, and writes the page docs/cases/flexure.md with its CSV and PNG files.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import logging
import sys
import time
from collections.abc import Callable
from pathlib import Path

from cases import common
from cases.flexure import anticlastic, compatible_page, page, plots, tables
from cases.flexure.curves import Curves, multibody_curves
from cases.flexure.multibody import beam_model, superelement_model
from cases.flexure.parameters import COARSE, FULL, Flexure, LoadPath, Resolution
from cases.flexure.reduction import quarter_superelement
from cases.flexure.reference import fe_curves, fe_mode_shapes
from superelement.atomic import write_text_atomic

logger = logging.getLogger(__name__)

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs" / "cases"


@dataclasses.dataclass(frozen=True)
class CaseResult:
    """Everything the case computed.

    Attributes:
        flexure: The physical data.
        resolution: The meshes and the load path.
        curves: Frequency curves of "SE-C", "SE-CW", "NLB" and "FE" (if run).
        refinements: Mesh-refinement comparisons (empty if not run).
        study: The ν = 0 / narrow-sheet study (:mod:`cases.flexure.anticlastic`; empty if
            not run).
        compatible: The compatible-modes stage (:mod:`cases.flexure.compatible_page`; None
            if not run).
        cut_rows: The cut-constrained FE study (:class:`cases.flexure.cut_study.Study`; None
            if not run).
        seconds: Wall time of each part.
        outputs: Files written.
    """

    flexure: Flexure
    resolution: Resolution
    curves: dict[str, Curves]
    refinements: list[tables.Refinement]
    study: list[anticlastic.VariantResult]
    seconds: dict[str, float]
    compatible: compatible_page.Result | None
    cut_rows: dict | None
    outputs: list[Path]


def _superelement_curves(flexure, resolution, work, reuse, progress, loads=None):
    out = {}
    for warping in (False, True):
        data = quarter_superelement(flexure, resolution, warping, work, reuse, progress)
        fm = superelement_model(data, flexure)
        out[fm.label] = multibody_curves(fm, loads or resolution.loads, progress=progress)
    return out


def _refinements(flexure, resolution, curves, work, reuse, progress, fe=True
                 ) -> list[tables.Refinement]:
    """Frequencies at ``resolution.refine_loads`` on the refined quarter and (``fe``) FE meshes."""
    moments = resolution.refine_loads
    if not moments:
        return []
    fine = resolution.refined()
    top = max(abs(m) for m in moments)
    # one load step to ±top (Newton bisects the increment when needed): the equilibrium
    # does not depend on the path, and the refined FE model is the expensive part
    loads = LoadPath(top, top) if top > 0 else resolution.loads
    se = _superelement_curves(flexure, fine, work, reuse, progress, loads)
    quarter = f"quarter {resolution.quarter_size * 1e3:g} mm, {resolution.quarter_thickness} " \
              "through t"
    quarter_fine = f"quarter {fine.quarter_size * 1e3:g} mm, {fine.quarter_thickness} through t"
    rows = [tables.refinement(label, quarter, quarter_fine, curves[label], se[label], moments)
            for label in ("SE-C", "SE-CW")]
    if fe and "FE" in curves:
        fe_fine = fe_curves(flexure, fine.fe_cells, loads, work, reuse=reuse,
                            progress=progress)
        rows.append(tables.refinement("FE", "x".join(map(str, resolution.fe_cells)),
                                      "x".join(map(str, fine.fe_cells)), curves["FE"],
                                      fe_fine, moments))
    return rows


def _timed(seconds: dict[str, float], stage: str, run: Callable[[], object]):
    """``run()``, its wall time stored as ``seconds[stage]``."""
    t0 = time.perf_counter()
    value = run()
    seconds[stage] = time.perf_counter() - t0
    return value


def _multibody_curves(flexure, resolution, work, reuse, progress) -> dict[str, Curves]:
    """SE-C, SE-CW (reduced from the quarter) and the beam model NLB."""
    found = _superelement_curves(flexure, resolution, work, reuse, progress)
    found["NLB"] = multibody_curves(beam_model(flexure), resolution.loads, progress=progress)
    return found


def main(resolution: Resolution = FULL, *, work: str | Path = "out/flexure",
         docs: str | Path | None = DOCS, reuse: bool = True, reference: bool = True,
         refine: bool = True, refine_fe: bool = True, study: bool = True,
         compatible: bool = True, cut_study: bool = True, flexure: Flexure | None = None,
         progress: Callable[[str], None] | None = None) -> CaseResult:
    """Run the case.

    Args:
        resolution: Meshes and load path (:data:`FULL` or :data:`COARSE`).
        work: Folder for meshes, superelement files and the FE sweeps (outside git).
        docs: Where flexure.md and flexure/*.png|csv go (None: write nothing).
        reuse: Reuse superelement files made from the same spec and stored FE sweeps with
            the same loads; otherwise everything is computed again.
        reference: Run the full FE reference.
        refine: Run the mesh-refinement study.
        refine_fe: Include the refined FE model in it (the 64 × 2 × 64 model needs about
            6 GB or more; without it the page quotes the stored result of an earlier run).
        study: Run the ν = 0 / narrow-sheet study (:mod:`cases.flexure.anticlastic`; only
            with ``reference``, since it compares with FE).
        compatible: Run the compatible-modes stage (:mod:`cases.flexure.compatible_page`:
            four quarters with the modes of every pattern, at ϕ = 0 and on the load path).
        cut_study: Run the cut-constrained FE study (:mod:`cases.flexure.cut_study`, what a
            non-quadratic energy could reach; only with ``reference``; about 15 min).
        flexure: Physical data.
        progress: Called with a line of text at every stage.
    """
    flexure = flexure or Flexure()
    work = Path(work)
    seconds: dict[str, float] = {}
    timed = functools.partial(_timed, seconds)
    curves = timed("multibody", lambda: _multibody_curves(flexure, resolution, work, reuse,
                                                          progress))
    if reference:
        curves["FE"] = timed("reference", lambda: fe_curves(
            flexure, resolution.fe_cells, resolution.loads, work, reuse=reuse, progress=progress))
    variants = timed("ν = 0 / narrow study", lambda: anticlastic.study(
        flexure, resolution, work, reuse, progress)) if study and reference else []
    comp = timed("compatible modes", lambda: compatible_page.run(
        flexure, resolution, work, reuse, progress)) if compatible else None
    cut_rows = None
    if cut_study and reference:
        from cases.flexure import cut_study as cs

        cut_rows = timed("cut-constrained FE", lambda: cs.run(
            flexure, work, reuse, progress, resolution.study_fe_cells, resolution.study_loads))
    rows = timed("refinement", lambda: _refinements(
        flexure, resolution, curves, work, reuse, progress, refine_fe)) if refine else []
    outputs = []
    if docs is not None:
        shapes = fe_mode_shapes(resolution.fe_cells, resolution.loads, work) if reference \
            else {}
        outputs = write_outputs(Path(docs), flexure, resolution, curves, rows, shapes, seconds,
                                variants, comp, cut_rows)
    return CaseResult(flexure, resolution, curves, rows, variants, seconds, comp, cut_rows,
                      outputs)


def write_outputs(docs: Path, flexure, resolution, curves, rows, shapes, seconds,
                  variants=(), comp=None, cut_rows=None) -> list[Path]:
    """flexure.md, frequencies.csv, refinement.csv, anticlastic.csv, fig10*.png, fig11.png."""
    folder = docs / "flexure"
    folder.mkdir(parents=True, exist_ok=True)
    ordered = [curves[k] for k in ("FE", "SE-C", "SE-CW", "NLB") if k in curves]
    out = [tables.write_curves_csv(ordered, folder / "frequencies.csv"),
           plots.figure10(ordered, folder / "fig10.png")]
    if "FE" in curves:
        out.append(plots.figure10_error(ordered, curves["FE"], folder / "fig10_difference.png"))
    if rows:
        out.append(tables.write_refinement_csv(rows, folder / "refinement.csv"))
    if shapes:
        out.append(plots.figure11(shapes, flexure.length, folder / "fig11.png"))
    if variants:
        out += [anticlastic.write_csv(variants, folder / "anticlastic.csv"),
                plots.figure_study(variants, folder / "anticlastic.png")]
    lines = None
    if comp is not None:
        from cases.flexure import compatible_text

        lines = compatible_text.section(comp, {**curves, **comp.curves}, folder, resolution)
        if "FE" in curves:
            out.append(folder / "compatible_difference.png")
    cut_lines = None
    if cut_rows is not None:
        from cases.flexure import cut_study as cs

        cut_lines = cs.section(cut_rows)
    text = page.render(flexure, resolution, curves, rows, shapes, seconds, variants, lines,
                       cut_lines)
    old = docs / "flexure.md"
    write_text_atomic(old, kept_sections(old.read_text() if old.exists() else "", text))
    return [docs / "flexure.md", *out]


def kept_sections(old: str, new: str) -> str:
    """``new`` with the sections of ``old`` that their own commands write, and this run not.

    The side-by-side section (:mod:`cases.flexure.side_by_side`) and the SE-CDH section
    (:mod:`cases.flexure.higher_order_page`) are written by their commands from the stored
    studies; a full run keeps them as they are instead of dropping them.
    """
    from cases.flexure import higher_order_page, side_by_side

    for module in (side_by_side, higher_order_page):
        begin, end = module.BEGIN, module.END
        if begin in old and end in old and begin not in new:
            inner = old[old.index(begin) + len(begin):old.index(end)].strip("\n")
            new = module.splice(new, inner.splitlines())
    return new


def cli(argv: list[str] | None = None) -> int:
    """``python -m cases flexure [--coarse] [--out DIR] [--reuse] ...``; 0 on success."""
    parser = argparse.ArgumentParser(prog="python -m cases flexure", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--coarse", action="store_true",
                        help="tiny meshes and five load steps per side (a quick look)")
    parser.add_argument("--out", default="out/flexure",
                        help="work folder for meshes, .h5 files and FE sweeps "
                             "(default %(default)s)")
    parser.add_argument("--docs", default=None,
                        help=f"folder for flexure.md and its files (default {DOCS} for the "
                             "full run, <out>/docs with --coarse)")
    parser.add_argument("--reuse", action="store_true",
                        help="reuse superelement files made from the same spec and stored FE "
                             "sweeps with the same loads (default: compute everything again)")
    parser.add_argument("--no-reference", action="store_true", help="skip the full FE model")
    parser.add_argument("--no-refine", action="store_true", help="skip the refinement study")
    parser.add_argument("--no-refine-fe", action="store_true",
                        help="refine the quarter only, not the FE model (memory)")
    parser.add_argument("--no-compatible", action="store_true",
                        help="skip the compatible-modes stage (four quarters with the modes "
                             "of every pattern)")
    parser.add_argument("--no-cut-study", action="store_true",
                        help="skip the cut-constrained FE study (what a non-quadratic "
                             "superelement energy could reach)")
    parser.add_argument("--no-study", action="store_true",
                        help="skip the ν = 0 / narrow-sheet study of the SE-CW–FE gap "
                             "(also skipped with --no-reference)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr)
    resolution = COARSE if args.coarse else FULL
    docs = Path(args.docs) if args.docs else (Path(args.out) / "docs" if args.coarse else DOCS)
    say = common.progress_printer(False, sys.stderr, prefix="flexure: ")
    result = main(resolution, work=args.out, docs=docs, reuse=args.reuse,
                  reference=not args.no_reference, refine=not args.no_refine,
                  refine_fe=not args.no_refine_fe, study=not args.no_study,
                  compatible=not args.no_compatible, cut_study=not args.no_cut_study,
                  progress=say)
    for path in result.outputs:
        say(f"wrote {path}")
    return 0
