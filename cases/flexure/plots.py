"""Figures of the case: Fig. 10 (frequencies against ϕ) and Fig. 11 (the fourth mode)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.tri import Triangulation

from cases.flexure.curves import Curves
from cases.flexure.reference import ModeShape
from superelement.atomic import save_figure

#: Line style of each model in the figures of the page (also :mod:`cases.flexure.side_by_side`).
STYLE = {"SE-C": dict(color="tab:blue", ls="--", marker="s", ms=3),
         "SE-CW": dict(color="tab:green", ls="-", marker="o", ms=3),
         "NLB": dict(color="tab:orange", ls=":", marker="^", ms=3),
         "FE": dict(color="black", ls="-", lw=2.5, alpha=0.45)}


def figure10(curves: list[Curves], path: Path) -> Path:
    """Panel (a): f1, f2; panel (b): f3, f4; against ϕ in degrees, all models."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    for ax, modes, title in ((axes[0], (0, 1), "(a) first and second"),
                             (axes[1], (2, 3), "(b) third and fourth")):
        for c in curves:
            for k in modes:
                ax.plot(np.degrees(c.phi), c.frequencies[:, k], **STYLE.get(c.label, {}),
                        label=c.label if k == modes[0] else None)
        ax.set_yscale("log")
        ax.set_xlabel("deflection angle ϕ [°]")
        ax.set_ylabel("eigenfrequency [Hz]")
        ax.set_title(f"{title} eigenfrequencies")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    save_figure(fig, path, dpi=150)
    plt.close(fig)
    return path


def figure10_error(curves: list[Curves], reference: Curves, path: Path) -> Path:
    """Relative difference f_k / f_k,FE − 1 [%] of each model at the same M, four panels."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, constrained_layout=True)
    for k, ax in enumerate(axes.flat):
        for c in curves:
            if c.label == reference.label:
                continue
            err = 100.0 * (c.frequencies[:, k] / reference.frequencies[:, k] - 1.0)
            ax.plot(np.degrees(reference.phi), err, **STYLE.get(c.label, {}), label=c.label)
        ax.set_yscale("symlog", linthresh=2.0)
        ticks = [t for t in (-100, -50, -20, -10, -5, -2, 0, 2, 5, 10, 20, 50, 100, 200)]
        ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
    return _finish_difference_panels(fig, axes, "f / f_FE − 1 [%]", path)


def _finish_difference_panels(fig, axes, ylabel: str, path: Path) -> Path:
    """The ±2 % band, titles, labels and legends of a 2 × 2 difference figure; save it."""
    for k, ax in enumerate(axes.flat):
        ax.axhspan(-2.0, 2.0, color="tab:green", alpha=0.08)
        ax.set_title(f"mode {k + 1}")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("deflection angle ϕ of the FE model [°]")
    save_figure(fig, path, dpi=150)
    plt.close(fig)
    return path


def _surface(ax, shape: ModeShape, scale: float, title: str) -> None:
    x = shape.points
    tri = Triangulation(x[:, 0], x[:, 2])
    deformed = x + shape.displacement + scale * shape.mode
    ax.plot_trisurf(deformed[:, 0], deformed[:, 1], deformed[:, 2], triangles=tri.triangles,
                    color="tab:green", alpha=0.85, linewidth=0.1, edgecolor="k")
    rest = x + shape.displacement
    ax.plot_trisurf(rest[:, 0], rest[:, 1], rest[:, 2], triangles=tri.triangles,
                    color="0.7", alpha=0.25, linewidth=0)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_box_aspect((1, 1, 1))
    lim = np.ptp(np.vstack([deformed, rest]), axis=0).max() / 2
    mid = np.vstack([deformed, rest]).mean(axis=0)
    ax.set_xlim(mid[0] - lim, mid[0] + lim)
    ax.set_ylim(mid[1] - lim, mid[1] + lim)
    ax.set_zlim(mid[2] - lim, mid[2] + lim)


def normal_component(shape: ModeShape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mode's displacement normal to the deformed mid-surface on the (x, z) node grid.

    The sheet is bent in the x–y plane, so the normal is n = ẑ × t / |ẑ × t| with t the
    tangent ∂(X + u)/∂X along the length.  Returns (X grid, Z grid, δu_n grid).
    """
    x = np.round(shape.points[:, 0], 12)
    z = np.round(shape.points[:, 2], 12)
    xs, zs = np.unique(x), np.unique(z)
    order = np.lexsort((x, z))
    grid = (zs.size, xs.size)
    pos = (shape.points + shape.displacement)[order].reshape(*grid, 3)
    mode = shape.mode[order].reshape(*grid, 3)
    t = np.gradient(pos, xs, axis=1)
    n = np.stack([-t[..., 1], t[..., 0], np.zeros(grid)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    xg, zg = np.meshgrid(xs, zs)
    return xg, zg, np.einsum("ijk,ijk->ij", mode, n)


def twist_share(shape: ModeShape) -> float:
    """Share of the normal displacement that is a twist (δu_n ∝ z at each x), 0 … 1.

    1 for a pure twist about the flexure's axis, 0 for a displacement uniform over the
    height (bending in the plane of deflection).
    """
    _, zg, un = normal_component(shape)
    num = np.sum(np.sum(un * zg, axis=0) ** 2 / np.sum(zg * zg, axis=0))
    return float(num / np.sum(un * un))


def figure11(shapes: dict[str, ModeShape], length: float, path: Path) -> Path:
    """The fourth FE mode for ϕ > 0 and ϕ < 0.

    Left: on the deformed mid-surface (grey: the equilibrium).  Right: the mode's
    displacement normal to the sheet over (x, z), which shows twist (antisymmetric in z)
    or bending (uniform in z) at a glance.
    """
    fig = plt.figure(figsize=(11, 9), constrained_layout=True)
    for i, (tag, label) in enumerate((("pos", "(a) positive"), ("neg", "(b) negative"))):
        if tag not in shapes:
            continue
        s = shapes[tag]
        ax = fig.add_subplot(2, 2, 2 * i + 1, projection="3d")
        scale = 0.15 * length / np.abs(s.mode).max()
        _surface(ax, s, scale, f"{label} deflection: ϕ = {np.degrees(s.phi):+.1f}°, "
                 f"f4 = {s.frequency:.1f} Hz")
        ax.view_init(elev=20, azim=-70)
        xg, zg, un = normal_component(s)
        ax2 = fig.add_subplot(2, 2, 2 * i + 2)
        lim = np.abs(un).max()
        cs = ax2.contourf(1e3 * xg, 1e3 * zg, un / lim, levels=np.linspace(-1, 1, 21),
                          cmap="RdBu_r")
        fig.colorbar(cs, ax=ax2, label="δu_n / max |δu_n|")
        ax2.set_xlabel("X along the length [mm]")
        ax2.set_ylabel("Z along the height [mm]")
        ax2.set_title(f"normal displacement of mode 4 (twist share {twist_share(s):.2f})",
                      fontsize=10)
    save_figure(fig, path, dpi=150)
    plt.close(fig)
    return path


def figure_study(results, path: Path) -> Path:
    """f_SE-CW / f_FE − 1 [%] against ϕ_FE for each variant of the ν = 0 / narrow study.

    Args:
        results: :class:`cases.flexure.anticlastic.VariantResult` list.
        path: The PNG file.
    """
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, constrained_layout=True)
    styles = ({"color": "black", "marker": "o"}, {"color": "tab:red", "marker": "s"},
              {"color": "tab:blue", "marker": "^"})
    for k, ax in enumerate(axes.flat):
        for r, style in zip(results, styles, strict=False):
            ax.plot(np.degrees(r.fe.phi), 100.0 * r.relative[:, k], ms=4, **style,
                    label=f"{r.variant.description} (FE {'×'.join(map(str, r.fe_mesh))})")
    return _finish_difference_panels(fig, axes, "f_SE-CW / f_FE − 1 [%]", path)
