"""The page section on SE-CDH, the chain with cubic and quartic energy (docs/cases/flexure.md).

``python -m cases.flexure.higher_order_page`` runs :mod:`cases.flexure.higher_order_study`
(by default reading back what a run left in the work folder) for ν = 0.3 and, with
``--nu0``, ν = 0, and replaces the section between its markers in flexure.md (or puts it
after the cut-study section).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from cases.common import splice_section
from cases.flexure import higher_order as ho
from cases.flexure import higher_order_study as hs
from cases.flexure.cut_study import _worst, study_arguments, study_options
from cases.flexure.parameters import Flexure
from superelement.atomic import save_figure, write_text_atomic

BEGIN, END = "<!-- higher-order:begin -->", "<!-- higher-order:end -->"
#: Rows of the comparison, in order: (label, what it is).
ROWS = (("FE|SE-CD", "FE, cuts held to SE-CD's coordinates (the exact energy on them)"),
        ("SE-CD", "SE-CD, quadratic energy"),
        ("SE-CDH0", "SE-CDH0, cubic + quartic energy, unstructured fit (earlier)"),
        ("SE-CDH", "SE-CDH, energy in the second-order elongation ε1*"))
#: Targets of issue 17 item 2: modes 1-4 within 2 %, ϕ(M) within 1 %.
F_TARGET, PHI_TARGET = 0.02, 0.01


def _p(v: float, d: int = 1) -> str:
    return f"{100 * v:+.{d}f} %"


def comparison(study: hs.Study) -> tuple[list[str], dict[str, tuple[np.ndarray, float]]]:
    """Table lines of one study and the worst differences to FE per row label."""
    rows, fe = study.rows, study.rows["FE"]
    nu = f"{study.flexure.poisson:g}"
    lines = [f"| {nu} | free FE model | {np.degrees(fe.phi[0]):.2f} / "
             f"{np.degrees(fe.phi[-1]):.2f} | "
             + " | ".join(f"{f:.4g} Hz" for f in fe.frequencies[len(fe.phi) // 2]) + " | |"]
    worst = {}
    for label, what in ROWS:
        r = rows[label]
        worst[label] = _worst(r, fe)
        rel, phi = worst[label]
        lines.append(f"| {nu} | {what} | {np.degrees(r.phi[0]):.2f} / "
                     f"{np.degrees(r.phi[-1]):.2f} | " + " | ".join(_p(x) for x in rel)
                     + f" | {_p(phi)} |")
    return lines, worst


def fit_table(study: hs.Study) -> list[str]:
    """One line per section: coordinates, solves, checks of the identification."""
    out = []
    for k, (i, i0) in enumerate(zip(study.identifications, study.unstructured, strict=True), 1):
        e = i.path_errors
        n = len(e) // 2
        small, large = (e[[0, n]], e[[n - 1, 2 * n - 1]])  # |M| = 0.05 and 0.35 N m
        out.append(
            f"| {k} | {len(i.indices)} | {i.solves} | {i.quadratic_check:.1e} | "
            f"{100 * i.fit_residual:.1f} % | {e[:, 0].max():.2f} / {e[:, 1].max():.1f} | "
            f"{100 * e[:, 2].max():.0f} % / {100 * e[:, 3].max():.0f} % | "
            f"{_p(small[:, 4].max() - 1, 0)} / {_p(small[:, 5].max() - 1, 0)} | "
            f"{_p(large[:, 4].max() - 1, 0)} / {_p(large[:, 5].max() - 1, 0)} | "
            f"{np.abs(e[:, 6]).max():.2f} / {np.abs(e[:, 7]).max():.1f} / "
            f"{np.abs(i0.path_errors[:, 7]).max():.0f} |")
    return out


def _verdict(worst) -> str:
    rel, phi = worst["SE-CDH"]
    f_ok, p_ok = np.abs(rel).max() <= F_TARGET, abs(phi) <= PHI_TARGET
    return (f"modes 1–4 {'within' if f_ok else 'not within'} 2 % (worst "
            f"{100 * np.abs(rel).max():.1f} %), ϕ(M) {'within' if p_ok else 'not within'} "
            f"1 % (worst {100 * abs(phi):.1f} %)")


def diagnoses(study: hs.Study) -> dict[str, dict[str, np.ndarray]]:
    """:func:`~cases.flexure.higher_order_diagnosis.diagnose` of SE-CDH0 and SE-CDH."""
    from cases.flexure.higher_order_diagnosis import diagnose

    parts = [p for p, _ in study.experiments]
    samples = [s for _, s in study.experiments]
    return {label: diagnose(study.sections, parts, samples, ids, study.rows["FE"],
                            study.flexure)
            for label, ids in (("SE-CDH0", study.unstructured),
                               ("SE-CDH", study.identifications))}


def diagnosis_table(studies, found) -> list[str]:
    """Lines of the diagnosis table: per ν and fit, the worst of modes 1, 3 and of mode 2."""
    from cases.flexure.higher_order_diagnosis import VARIANTS

    out = []
    for st in studies:
        for label, d in found[st.flexure.poisson].items():
            cells = [f"{100 * np.abs(d[v][:, [0, 2]]).max():.1f} / "
                     f"{100 * np.abs(d[v][:, 1]).max():.1f} %" for v in VARIANTS]
            out.append(f"| {st.flexure.poisson:g} | {label} | "
                       f"{100 * d['eps1 offset'].max():.2g} % | {d['sigma1'].max():.1e} | "
                       + " | ".join(cells) + " |")
    return out


def _numbers(studies, worsts, verdicts, found) -> dict:
    """The numbers of the text (ν = 0.3 first; ν = 0 if run)."""
    from cases.flexure.higher_order_text import NU0, NU0_MISSING

    base = studies[0]
    ids = base.identifications
    d0 = found[base.flexure.poisson]
    nums = {"weight": ho.GRADIENT_WEIGHT, "force": ho.AXIAL_FORCE,
            "verdict": verdicts[base.flexure.poisson],
            "cells": "×".join(map(str, base.cells)), "step": base.loads.step,
            "top": base.loads.max_moment, "path_step": hs.PATH_STEP,
            "k_inner": len(ids[1].indices), "k_outer": len(ids[0].indices),
            "solves": sum(i.solves for i in ids),
            "sv": f"{ids[1].singular_values[2]:.3f}" if len(ids[1].singular_values) > 2
            else "n/a",
            "s1_old": f"{np.abs(base.unstructured[1].path_errors[:, 7]).max():.0f} N",
            "s1_new": f"{np.abs(ids[1].path_errors[:, 7]).max():.1f} N",
            "off_old": f"{100 * d0['SE-CDH0']['eps1 offset'].max():.0f} %",
            "off_new": f"{100 * d0['SE-CDH']['eps1 offset'].max():.2f} %"}
    w = worsts[base.flexure.poisson]
    for label, key in (("FE|SE-CD", "bound"), ("SE-CD", "lin"), ("SE-CDH0", "old"),
                       ("SE-CDH", "high")):
        rel, phi = w[label]
        nums[f"{key}_f"] = f"{100 * np.abs(rel).max():.1f} %"
        nums[f"{key}_13"] = f"{100 * np.abs(rel[[0, 2]]).max():.1f} %"
        nums[f"{key}_24"] = f"{100 * np.abs(rel[[1, 3]]).max():.1f} %"
        nums[f"{key}_phi"] = _p(phi)
    nums.update(_inner(base, "high"))
    nums.update(_twist(ids))
    nums["nu0"] = NU0_MISSING
    if 0.0 in worsts:
        st0 = next(st for st in studies if st.flexure.poisson == 0.0)
        nu0 = {"verdict0": verdicts[0.0], **_inner(st0, "high0")}
        for label, key in (("FE|SE-CD", "bound0"), ("SE-CD", "lin0"), ("SE-CDH0", "old0")):
            rel, phi = worsts[0.0][label]
            nu0[f"{key}_f"] = f"{100 * np.abs(rel).max():.1f} %"
            nu0[f"{key}_phi"] = _p(phi)
        nums["nu0"] = NU0.format_map(nu0)
    return nums


def _inner(study: hs.Study, key: str) -> dict[str, str]:
    """SE-CDH's worst difference in modes 1–4 inside the sampled range (|M| < max)."""
    fe, r = study.rows["FE"], study.rows["SE-CDH"]
    rel = r.frequencies / fe.frequencies - 1
    inside = np.abs(fe.moment) < study.loads.max_moment - 1e-9
    return {f"{key}_in": f"{100 * np.abs(rel[inside]).max():.1f} %",
            f"{key}_end": f"{100 * np.abs(rel[~inside]).max():.1f} %"}


def section(studies: list[hs.Study]) -> list[str]:
    """The page section (Markdown lines) from the studies (ν = 0.3 first)."""
    from cases.flexure.higher_order_text import DIAG_HEADER, FIT_HEADER, TEXT

    table, verdicts, worsts, found = [], {}, {}, {}
    for st in studies:
        lines, worst = comparison(st)
        table += lines
        verdicts[st.flexure.poisson] = _verdict(worst)
        worsts[st.flexure.poisson] = worst
        found[st.flexure.poisson] = diagnoses(st)
    nums = _numbers(studies, worsts, verdicts, found)
    nums.update({"rows": "\n".join(table), "fits": "\n".join(fit_table(studies[0])),
                 "fit_header": FIT_HEADER, "diag_header": DIAG_HEADER,
                 "diag": "\n".join(diagnosis_table(studies, found))})
    return TEXT.format_map(nums).splitlines()


def _twist(ids: list[ho.Identification]) -> dict[str, str]:
    """The twist-stiffness numbers of the text: inner section 2 and end section 1."""
    inner, end = ids[1].path_errors, ids[0].path_errors
    n = len(inner) // 2
    small, large = n, 2 * n - 1  # +0.05 and +0.35 N m
    gap = np.abs(end[:, 5] - end[:, 4]).max()
    return {"tw_s05": _p(inner[small, 4] - 1, 0), "tw_s35": _p(inner[large, 4] - 1, 0),
            "tw_p05": _p(inner[small, 5] - 1, 0), "tw_p35": _p(inner[large, 5] - 1, 0),
            "end_s05": _p(end[small, 4] - 1, 0), "end_s35": _p(end[large, 4] - 1, 0),
            "end_gap": f"{100 * gap:.1f} %"}


#: Curves of the figure: row label -> line style.
_STYLE = {"FE|SE-CD": dict(color="tab:gray", ls=":", marker="."),
          "SE-CD": dict(color="tab:blue", ls="--", marker="."),
          "SE-CDH0": dict(color="tab:orange", ls="-.", marker="x", ms=3),
          "SE-CDH": dict(color="tab:red", ls="-", marker="o", ms=3)}


def figure(study: hs.Study, path: Path) -> Path:
    """Differences to FE against ϕ_FE: modes 1–4 and ϕ (the rows of :data:`ROWS`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fe = study.rows["FE"]
    nz = np.abs(fe.phi) > 0
    fig, axes = plt.subplots(1, 5, figsize=(18, 3.8), constrained_layout=True)
    for k, ax in enumerate(axes):
        for label, style in _STYLE.items():
            r = study.rows[label]
            if k < 4:
                d = 100 * (r.frequencies[:, k] / fe.frequencies[:, k] - 1)
            else:
                d = np.where(nz, 100 * (r.phi / np.where(nz, fe.phi, 1.0) - 1), np.nan)
            ax.plot(np.degrees(fe.phi), d, **style, label=label)
        ax.axhspan(-2.0 if k < 4 else -1.0, 2.0 if k < 4 else 1.0, color="tab:green",
                   alpha=0.1)
        ax.set_title(f"mode {k + 1}" if k < 4 else "ϕ at the same M")
        ax.set_ylabel("f / f_FE − 1 [%]" if k < 4 else "ϕ / ϕ_FE − 1 [%]")
        ax.set_xlabel("ϕ of the FE model [°]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    save_figure(fig, path, dpi=130)
    plt.close(fig)
    return path


def splice(page: str, lines: list[str]) -> str:
    """The page with this section replaced, or put after the cut-study section."""
    return splice_section(page, BEGIN, END, lines, after="<!-- cut-study:end -->")


def main(argv: list[str] | None = None) -> int:
    """``python -m cases.flexure.higher_order_page [--out DIR] [--docs DIR] [--no-reuse] [--nu0]``.

    Returns:
        0 (errors are raised).
    """
    from cases import common

    parser = study_arguments("python -m cases.flexure.higher_order_page", __doc__)
    parser.add_argument("--nu0", action="store_true", help="also the ν = 0 study")
    args = study_options(parser, argv)
    say = common.progress_printer(False, sys.stderr, prefix="flexure: ")
    base = Flexure()
    studies = [hs.run(base, Path(args.out), not args.no_reuse, say)]
    if args.nu0:
        studies.append(hs.run(dataclasses.replace(base, poisson=0.0), Path(args.out),
                              not args.no_reuse, say))
    page = Path(args.docs) / "flexure.md"
    figure(studies[0], Path(args.docs) / "flexure" / "higher_order.png")
    write_text_atomic(page, splice(page.read_text() if page.exists() else "", section(studies)))
    say(f"wrote {page}")
    return 0


__all__ = ["ho", "main", "section", "splice"]

if __name__ == "__main__":
    import sys

    from superelement.command import run_command

    sys.exit(run_command("python -m cases.flexure.higher_order_page", main))
