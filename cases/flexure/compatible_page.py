"""The page section on the compatible interface modes (docs/cases/flexure.md), and its run.

:func:`run` computes the ϕ = 0 comparison of :mod:`cases.flexure.compatible` and the load
sweeps of the chains SE-CS (six static patterns) and SE-CD (every coordinate);
:func:`section` writes the section from them, beside the curves of the other models.

``python -m cases.flexure.compatible_page`` runs only this stage.  It reads the FE, SE-C,
SE-CW and NLB curves from the committed ``docs/cases/flexure/frequencies.csv`` (the FE
sweep takes about 40 min) and replaces the section in the existing page.  It checks
first that the stored FE frequencies at M = 0 are those it computes itself on the same
mesh, so a stale file is refused.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cases.common import splice_section
from cases.flexure import compatible as cm
from cases.flexure.curves import Curves, multibody_curves
from cases.flexure.parameters import COARSE, FULL, Flexure, Resolution
from cases.flexure.zero_load import DIRECTIONS, MAC_MIN
from superelement.atomic import save_figure, write_text_atomic

BEGIN, END = "<!-- compatible:begin -->", "<!-- compatible:end -->"
#: Chains swept over the load path.
SWEPT = ("SE-CS", "SE-CD", "SE-CDQ")
#: Rows of the ϕ = 0 tables, in order.
SHOWN = ("rigid", "T", "T+B", "SE-CS", "S+W", "S+N", "T+N+W", "SE-CD", "SE-CDQ")
N_TARGET = 6  # issue 17: modes 1-6 within 0.2 %
TARGET = 2e-3


@dataclasses.dataclass(frozen=True)
class Result:
    """The stage's numbers: the ϕ = 0 study, the swept chains, SE-CDQ's field count."""

    zero: cm.ZeroStudy
    curves: dict[str, Curves]
    union_fields: int = 0


def run(flexure: Flexure, resolution: Resolution, work: Path, reuse: bool = True,
        progress: Callable[[str], None] | None = None) -> Result:
    """The ϕ = 0 study and the sweeps of SE-CS, SE-CD and SE-CDQ on ``resolution.loads``."""
    from cases.flexure.identical import identical_model, identical_study

    zero = cm.zero_load_study(flexure, resolution, work, cm.Setup(), reuse, progress)
    same = identical_study(flexure, zero, work, reuse)
    zero.pairings["SE-CDQ"] = dataclasses.replace(same.pairing, label="SE-CDQ")
    chosen = {v.label: v for v in zero.variants}
    models = {k: cm.variant_model(zero.sections, chosen[k], flexure) for k in SWEPT[:2]}
    models["SE-CDQ"] = identical_model(same.data, flexure)
    curves = {k: multibody_curves(m, resolution.loads, progress=progress)
              for k, m in models.items()}
    return Result(zero, curves, same.union.fields.shape[2])


def read_curves(path: Path, labels: tuple[str, ...]) -> dict[str, Curves]:
    """Curves of ``labels`` from a frequencies.csv of the case (n_dof unknown: 0)."""
    with Path(path).open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    for lab in labels:
        if f"{lab}_phi_deg" not in rows[0]:
            continue
        n = sum(1 for k in rows[0] if k.startswith(f"{lab}_f"))
        out[lab] = Curves(lab, np.array([float(r["M_Nm"]) for r in rows]),
                          np.radians([float(r[f"{lab}_phi_deg"]) for r in rows]),
                          np.array([[float(r[f"{lab}_f{k + 1}_Hz"]) for k in range(n)]
                                    for r in rows]), 0)
    return out


def _pct(v: float, digits: int = 3) -> str:
    return f"{100 * v:+.{digits}f} %"


def zero_table(result: Result) -> list[str]:
    """Frequencies at ϕ = 0 against FE, each FE mode paired by MAC."""
    fe = result.zero.fe
    n = len(fe.frequencies)
    head = "| chain | DOFs | " + " | ".join(f"mode {k + 1}" for k in range(n)) + \
        f" | min MAC (1–{N_TARGET}) |"
    rows = [head, "|" + "---|" * (n + 3),
            f"| FE [Hz] | {fe.n_dof} | " + " | ".join(f"{f:.5g}" for f in fe.frequencies) +
            " | |"]
    for lab in SHOWN:
        p = result.zero.pairings[lab]
        cells = [_pct(d) if m >= MAC_MIN else f"none (MAC {m:.2f})"
                 for d, m in zip(p.difference, p.mac, strict=True)]
        rows.append(f"| {lab} | {p.n_dof} | " + " | ".join(cells) +
                    f" | {p.mac[:N_TARGET].min():.3f} |")
    return rows


def stiffness_table(result: Result) -> list[str]:
    """Static tip stiffness (1 / C_ii) of FE and the chains' relative differences."""
    fe = result.zero.fe
    k_fe = 1.0 / np.diag(fe.compliance)
    units = ("N/m",) * 3 + ("N m/rad",) * 3
    labels = ("rigid", "T", "T+N+W", "SE-CS", "SE-CD", "SE-CDQ")
    rows = ["| direction | FE 1/C_ii | " + " | ".join(labels) + " |",
            "|" + "---|" * (len(labels) + 2)]
    for i, d in enumerate(DIRECTIONS):
        rel = [result.zero.pairings[lab].compliance[i] for lab in labels]
        rows.append(f"| {d} | {k_fe[i]:.4g} {units[i]} | " +
                    " | ".join(_pct(-r / (1 + r), 2 if abs(r) > 1e-4 else 6) for r in rel) + " |")
    return rows


def worst(curve: Curves, fe: Curves, n_modes: int = 4) -> tuple[np.ndarray, int, float]:
    """Largest |f / f_FE − 1| per mode (signed), and the largest |ϕ / ϕ_FE − 1| over M ≠ 0."""
    rel = curve.frequencies[:, :n_modes] / fe.frequencies[:, :n_modes] - 1.0
    idx = np.abs(rel).argmax(axis=0)
    nz = np.abs(fe.phi) > 0
    phi = curve.phi[nz] / fe.phi[nz] - 1.0
    return rel[idx, np.arange(n_modes)], int(np.abs(phi).argmax()), float(
        phi[np.abs(phi).argmax()])


def sweep_table(curves: dict[str, Curves]) -> list[str]:
    """Per model: the largest difference to FE per mode and in ϕ(M), over all load steps."""
    fe = curves["FE"]
    rows = ["| model | DOFs | mode 1 | mode 2 | mode 3 | mode 4 | ϕ(M) |",
            "|---|---|---|---|---|---|---|"]
    phi_fe = np.degrees(fe.phi[np.abs(fe.phi) > 0])
    for lab in ("SE-C", "SE-CW", *SWEPT):
        if lab not in curves:
            continue
        rel, i, phi = worst(curves[lab], fe)
        dofs = curves[lab].n_dof or {"SE-C": 24, "SE-CW": 27}.get(lab, "")
        rows.append(f"| {lab} | {dofs} | " + " | ".join(_pct(r, 2) for r in rel) +
                    f" | {_pct(phi, 2)} (ϕ_FE = {phi_fe[i]:+.1f}°) |")
    return rows


_STYLE = {"SE-C": dict(color="tab:blue", ls="--", marker="s", ms=3),
          "SE-CW": dict(color="tab:green", ls="-", marker="o", ms=3),
          "SE-CS": dict(color="tab:purple", ls="-.", marker="v", ms=3),
          "SE-CD": dict(color="tab:red", ls="-", marker="D", ms=3),
          "SE-CDQ": dict(color="tab:brown", ls=":", marker="x", ms=4)}


def _difference(c: Curves, fe: Curves, k: int) -> np.ndarray:
    """f_k / f_k,FE − 1 (k < 4) or ϕ / ϕ_FE − 1 (k = 4; NaN at M = 0), in %."""
    if k < 4:
        return 100 * (c.frequencies[:, k] / fe.frequencies[:, k] - 1)
    nz = np.abs(fe.phi) > 0
    return np.where(nz, 100 * (c.phi / np.where(nz, fe.phi, 1.0) - 1), np.nan)


def figure(curves: dict[str, Curves], result: Result, path: Path) -> Path:
    """Differences to FE against ϕ_FE (modes 1–4, ϕ) and the ϕ = 0 pairs (last panel)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fe = curves["FE"]
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), constrained_layout=True)
    for k, ax in enumerate(axes.flat[:5]):
        for lab, st in _STYLE.items():
            if lab in curves:
                ax.plot(np.degrees(fe.phi), _difference(curves[lab], fe, k), **st, label=lab)
        if k in (1, 3):  # the torsion modes: SE-C is off by up to +160 %
            ax.set_yscale("symlog", linthresh=2.0)
            ticks = (-10, -5, -2, 0, 2, 5, 10, 20, 50, 100, 200)
            ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
        ax.axhspan(-2.0, 2.0, color="tab:green", alpha=0.08)
        ax.set_title(f"mode {k + 1}" if k < 4 else "deflection angle ϕ at the same M")
        ax.set_ylabel("f / f_FE − 1 [%]" if k < 4 else "ϕ / ϕ_FE − 1 [%]")
        ax.set_xlabel("deflection angle ϕ of the FE model [°]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes.flat[5]
    shown = ("rigid", "T", "SE-CS", "SE-CD", "SE-CDQ")
    modes = np.arange(1, N_TARGET + 1)
    for j, lab in enumerate(shown):
        p = result.zero.pairings[lab]
        d = np.where(p.mac[:N_TARGET] >= MAC_MIN, 100 * p.difference[:N_TARGET], np.nan)
        ax.bar(modes + (j - 2) * 0.16, np.clip(d, -5, 5), width=0.16, label=lab)
    ax.axhspan(-0.2, 0.2, color="tab:red", alpha=0.15, label="±0.2 %")
    ax.set_ylim(-1, 3)
    ax.set_xticks(modes)
    ax.set_xlabel("FE mode at ϕ = 0 (paired by MAC; bars clipped at 3 %)")
    ax.set_ylabel("f / f_FE − 1 [%]")
    ax.set_title("ϕ = 0, quarters of the FE mesh")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path, dpi=150)
    plt.close(fig)
    return path


def splice(page: str, lines: list[str]) -> str:
    """The page with its compatible-modes section replaced (or put before Fig. 11)."""
    return splice_section(page, BEGIN, END, lines, before="## Fig. 11")


def check_stored_fe(result: Result, fe: Curves, rtol: float = 1e-4) -> None:
    """Refuse stored FE curves whose M = 0 frequencies differ from this run's FE model."""
    stored = fe.at(0.0)
    own = result.zero.fe.frequencies[:len(stored)]
    if not np.allclose(stored, own, rtol=rtol):
        raise RuntimeError(f"the stored FE curves (M = 0: {stored} Hz) are not those of the FE "
                           f"model on this mesh ({own} Hz); run `python -m cases flexure`")


def main(argv: list[str] | None = None) -> int:
    """``python -m cases.flexure.compatible_page [--coarse] [--reuse] [--out DIR]``."""
    from cases import common
    from cases.flexure import compatible_text

    parser = argparse.ArgumentParser(prog="python -m cases.flexure.compatible_page",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--coarse", action="store_true", help="tiny meshes (a quick look)")
    parser.add_argument("--out", default="out/flexure", help="work folder")
    parser.add_argument("--docs", default=None, help="folder with flexure.md "
                        "(default docs/cases; <out>/docs with --coarse)")
    parser.add_argument("--reuse", action="store_true", help="reuse stored files")
    args = parser.parse_args(argv)
    say = common.progress_printer(False, sys.stderr, prefix="flexure: ")
    resolution = COARSE if args.coarse else FULL
    repo = Path(__file__).resolve().parents[2]
    docs = Path(args.docs) if args.docs else (
        Path(args.out) / "docs" if args.coarse else repo / "docs" / "cases")
    result = run(Flexure(), resolution, Path(args.out), args.reuse, say)
    curves = read_curves(repo / "docs" / "cases" / "flexure" / "frequencies.csv",
                         ("FE", "SE-C", "SE-CW", "NLB"))
    if not args.coarse:
        check_stored_fe(result, curves["FE"])
    else:  # the committed curves are of the full meshes: compare the chains only
        curves = {}
    curves.update(result.curves)
    (docs / "flexure").mkdir(parents=True, exist_ok=True)
    lines = compatible_text.section(result, curves, docs / "flexure", resolution)
    page = docs / "flexure.md"
    write_text_atomic(page, splice(page.read_text() if page.exists() else "", lines))
    say(f"wrote {page}")
    return 0


if __name__ == "__main__":
    import sys

    from superelement.command import run_command

    sys.exit(run_command("python -m cases.flexure.compatible_page", main))
