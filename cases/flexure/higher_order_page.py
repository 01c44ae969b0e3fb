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

from cases.flexure import higher_order as ho
from cases.flexure import higher_order_study as hs
from cases.flexure.cut_study import _worst, study_arguments
from cases.flexure.parameters import Flexure
from superelement.atomic import save_figure, write_text_atomic

BEGIN, END = "<!-- higher-order:begin -->", "<!-- higher-order:end -->"
#: Rows of the comparison, in order: (label, what it is).
ROWS = (("FE|SE-CD", "FE, cuts held to SE-CD's coordinates (the exact energy on them)"),
        ("SE-CD", "SE-CD, quadratic energy"),
        ("SE-CDH", "SE-CDH, cubic + quartic energy"))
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
    for k, i in enumerate(study.identifications, 1):
        e = i.path_errors
        n = len(e) // 2
        small, large = (e[[0, n]], e[[n - 1, 2 * n - 1]])  # |M| = 0.05 and 0.35 N m
        out.append(
            f"| {k} | {len(i.indices)} | {i.solves} | {i.quadratic_check:.1e} | "
            f"{100 * i.fit_residual:.1f} % | {e[:, 0].max():.2f} / {e[:, 1].max():.1f} | "
            f"{100 * e[:, 2].max():.0f} % / {100 * e[:, 3].max():.0f} % | "
            f"{_p(small[:, 4].max() - 1, 0)} / {_p(small[:, 5].max() - 1, 0)} | "
            f"{_p(large[:, 4].max() - 1, 0)} / {_p(large[:, 5].max() - 1, 0)} |")
    return out


def _verdict(worst) -> str:
    rel, phi = worst["SE-CDH"]
    f_ok, p_ok = np.abs(rel).max() <= F_TARGET, abs(phi) <= PHI_TARGET
    return (f"modes 1–4 {'within' if f_ok else 'not within'} 2 % (worst "
            f"{100 * np.abs(rel).max():.1f} %), ϕ(M) {'within' if p_ok else 'not within'} "
            f"1 % (worst {100 * abs(phi):.1f} %)")


def section(studies: list[hs.Study]) -> list[str]:
    """The page section (Markdown lines) from the studies (ν = 0.3 first)."""
    from cases.flexure.higher_order_text import FIT_HEADER, NU0, NU0_MISSING, TEXT

    table, verdicts, worsts = [], {}, {}
    for st in studies:
        lines, worst = comparison(st)
        table += lines
        verdicts[st.flexure.poisson] = _verdict(worst)
        worsts[st.flexure.poisson] = worst
    base = studies[0]
    ids = base.identifications
    nums = {"rows": "\n".join(table), "fits": "\n".join(fit_table(base)),
            "fit_header": FIT_HEADER, "weight": ho.GRADIENT_WEIGHT,
            "verdict": verdicts[base.flexure.poisson],
            "cells": "×".join(map(str, base.cells)), "step": base.loads.step,
            "top": base.loads.max_moment, "path_step": hs.PATH_STEP,
            "k_inner": len(ids[1].indices), "k_outer": len(ids[0].indices),
            "solves": sum(i.solves for i in ids), "sv": f"{ids[1].singular_values[2]:.3f}"
            if len(ids[1].singular_values) > 2 else "n/a"}
    w = worsts[base.flexure.poisson]
    for label, key in (("FE|SE-CD", "bound"), ("SE-CD", "lin"), ("SE-CDH", "high")):
        rel, phi = w[label]
        nums[f"{key}_f"] = f"{100 * np.abs(rel).max():.1f} %"
        nums[f"{key}_2"] = _p(rel[1])
        nums[f"{key}_1"] = _p(rel[0])
        nums[f"{key}_phi"] = _p(phi)
    nums.update(_twist(ids))
    nums["nu0"] = NU0_MISSING
    if 0.0 in worsts:
        w0 = worsts[0.0]
        nu0 = {"verdict0": verdicts[0.0]}
        for label, key in (("FE|SE-CD", "bound0"), ("SE-CD", "lin0")):
            rel, phi = w0[label]
            nu0[f"{key}_f"] = f"{100 * np.abs(rel).max():.1f} %"
            nu0[f"{key}_phi"] = _p(phi)
        nums["nu0"] = NU0.format_map(nu0)
    high = base.rows["SE-CDH"].frequencies / base.rows["FE"].frequencies - 1
    nums["mid13"] = f"{100 * np.abs(high[1:-1][:, [0, 2]]).max():.1f} %"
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
    block = "\n".join([BEGIN, *lines, END])
    if BEGIN in page and END in page:
        return page[:page.index(BEGIN)] + block + page[page.index(END) + len(END):]
    anchor = "<!-- cut-study:end -->"
    i = page.index(anchor) + len(anchor) if anchor in page else len(page)
    return page[:i] + "\n\n" + block + page[i:]


def main(argv: list[str] | None = None) -> int:
    """``python -m cases.flexure.higher_order_page [--out DIR] [--docs DIR] [--no-reuse] [--nu0]``.

    Returns:
        0 (errors are raised).
    """
    from cases import common

    parser = study_arguments("python -m cases.flexure.higher_order_page", __doc__)
    parser.add_argument("--nu0", action="store_true", help="also the ν = 0 study")
    args = parser.parse_args(argv)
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
    sys.exit(main())
