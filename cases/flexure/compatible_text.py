"""The words of the compatible-modes section of docs/cases/flexure.md, filled with the numbers.

Every number in the section comes from :class:`cases.flexure.compatible_page.Result` and the
curves; the sentences were written for the committed run (1.25 mm quarters, 32 × 2 × 32 FE).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cases.flexure import compatible_page as cp
from cases.flexure.curves import Curves
from cases.flexure.parameters import Resolution

INTRO = """\
## Compatible interface modes for every deformation pattern

SE-C and SE-CW make the three cuts between the quarters rigid (SE-CW except for the warping
shape). That suppresses the anticlastic (Poisson) deformation of the cross-section in
bending, so the chain is too stiff in bending already at ϕ = 0. Here the flexure mesh is cut
into its four quarters and reduced with `reduce.sections` (Sect. 4.2, extended;
`cases/flexure/compatible.py`, docs/sections.md). Each cut gets the fields of:
- **the six end motions** of the whole flexure, clamped at x = 0: torsion, elongation,
  bending about ēY and ēZ, shear along ēY and ēZ (the step 1 of Sect. 4.2 for every
  constraint mode of the end face);
- **the first {n_whole} normal modes of the whole flexure** (both ends clamped;
  {whole_hz} Hz), for the cross-section shapes of vibration modes that no end load makes;
- and each quarter has **{n_section} fixed-interface normal modes** (Sect. 2.1.4).

The two quarters of a cut share its coordinates, and `dynamics` checks that their fields
agree (Sect. 4.1). The quarters are the FE reference mesh ({fe_mesh}, {size} mm bricks) cut
in four, so the comparison below is with the full FE model of the same mesh. Variants keep
subsets of the coordinates, the others held at η̄ = 0:

| label | coordinates kept |
|---|---|
{variant_rows}
"""

ZERO = """\
### At ϕ = 0, against the full FE model of the same mesh

Each FE mode is paired with the chain mode of the largest MAC, computed on the displacements
of all nodes of the three cut planes (`cases/flexure/zero_load.py`). A cell reads "none" if
no chain mode reaches MAC {mac_min}.
"""

ZERO_RESULT = """\
- **The target is met by SE-CD**: modes 1–{n_target} within {cd_worst} (target 0.2 %), each
  paired with MAC ≥ {cd_mac}; mode 7 too ({cd_7}). 67 DOFs against 24 for SE-C.
- **The f1 gap is the rigid cuts.** On the same mesh the rigid-cut chain is {rigid_f1} in
  f1. Torsion modes alone do not change that (T: {t_f1}); the two soft-bending patterns
  (bending_z, shear_y) remove it (T+B: {tb_f1}). The page's SE-C has {sec_f1} because its
  quarters are finer ({quarter} mm) than the FE mesh: the rigid chain on {size} mm quarters
  gives {rigid_hz} Hz, on {quarter} mm quarters {sec_hz} Hz ({mesh_share}).
- **The static patterns fix the statics and modes 1–4, not the plate mode.** SE-CS is
  within {cs_14} in modes 1–4. FE mode 5, a torsion mode with the end almost held by
  the inertia of m, is {cs_5}. FE mode 6 ({f6} Hz) is a plate mode: the free edges
  z = ±h/2 flap against the middle. SE-CS has only a stiff likeness of it ({cs_6}). No end
  load makes that cross-section shape; the first three fields of the whole flexure's
  modes give it (S+N: {sn_6}).
- **The quarters' own modes** matter for the higher modes on this mesh: S+N without them
  is {sn_worst} at worst in modes 1–{n_target}, SE-CD {cd_worst}.
- **Identical quarters (SE-CDQ):** one quarter file, reduced with the union of the fields of
  all three cuts on both faces, serves all four places, as SE-C and SE-CW do. With
  {n_union} fields per cut ({cdq_dofs} DOFs) it is within {cdq_worst} in modes
  1–{n_target} and {cdq_c} in the tip compliance (`cases/flexure/identical.py`; fields
  whose singular value is below 1e-3 of the largest are dropped, which keeps the
  superelement well conditioned).
- **Without the bending patterns** (T+N+W: torsion, elongation, whole-mode fields and
  quarter modes) f1 is {tnw_f1} and the φ_z tip stiffness {tnw_kz}: the fields of the
  whole flexure's vibration modes do not replace the static bending patterns.
"""

STIFFNESS = """\
Static tip stiffness 1/C_ii (a force or moment on the end node (l, 0, 0) in one direction,
the others free, no link): the chain's compliance from `dynamics` (the linearized chain,
through the superelement files), the FE model's from `solidfe` (K(0) x = e on the rigid end
face). Relative difference of the chain:
"""

STIFFNESS_RESULT = """\
- With the six patterns (SE-CS, SE-CD) the chain holds the whole flexure's static response
  to every end load, so the tip stiffness is the FE model's in all six directions
  (largest difference {cd_k}; the target was 0.2 %).
- The rigid cuts stiffen the sheet in all six directions, torsion most (warping held at
  the cuts). The `reduce.sections` whole model's own end stiffness (q rigid, p clamped,
  static condensation) agrees with the `solidfe` one to {whole_vs_fe} (relative).
"""

SWEEP = """\
### Under load

The same chains on the load path of Fig. 10 (stress-stiffened modes at every equilibrium),
against the FE sweep of the same mesh; SE-C and SE-CW as above (0.5 mm quarters).
Largest difference to FE over all load steps, and of the deflection angle:
"""

SWEEP_RESULT = """\
- **At large deflection the compatible chains are no better than SE-CW, and too soft in
  ϕ(M).** SE-CD reaches ϕ = {cd_phi}° at M = {m_max:g} N m, FE {fe_phi}°, SE-CW {cw_phi}°.
  Its largest differences in modes 1–4 are {cd_modes} ({cd_where}). SE-CW's are
  {cw_modes}.
- In ϕ(M) the two kinds of chain err in opposite directions. SE-C and SE-CW are stiff at
  small M (worst {cw_phi_worst}) and right at ±{m_max:g} N m. SE-CS and SE-CD are right at
  small M and soft at large M (worst {cd_phi_worst}). Neither is within 1 % over the
  whole path.
- The cause is the one found for SE-CW in the ν = 0 study above, now without the
  compensating error of the rigid cuts. At ϕ = 0 the free sheet curves anticlastically and
  bends as a beam (E I), which SE-CD reproduces exactly. At large curvature the FE sheet
  suppresses the anticlastic curvature (Searle parameter ≫ 1) and stiffens towards the
  plate value E I/(1 − ν²). A superelement whose energy is quadratic in its co-rotated
  frame keeps the linear behaviour at every curvature. SE-C and SE-CW suppress the
  anticlastic curvature at all loads (rigid cuts), which is wrong at ϕ = 0 (f1
  {sec_f1}) and nearly right at large ϕ, hence their good ϕ(M).
- So the interface modes meet the ϕ = 0 targets. The large-deflection targets need a strain
  energy that is not quadratic in the co-rotated frame (issue 17, item 2). That energy is
  built as SE-CDH (section "SE-CDH" below); the next section measures what any such
  energy could reach on these coordinates.

Cost of this stage for the committed run, on 2 shared cores: the whole flexure (61431
DOFs, its constraint and three normal modes) and the four quarters (four normal modes
each) reduce in about 3 min wall time (1 min CPU, 1.1 GB); the FE model at ϕ = 0 takes
about 1 min, the variants and the two sweeps a few seconds.
"""


def _p(v: float, d: int = 2) -> str:
    return f"{100 * v:+.{d}f} %"


def _zero_numbers(result: cp.Result, curves: dict[str, Curves]) -> dict[str, str]:
    z = result.zero
    pr = z.pairings
    n = cp.N_TARGET
    fe = z.fe.frequencies
    cd, cs, sn = pr["SE-CD"], pr["SE-CS"], pr["S+N"]
    rigid_hz = fe[0] * (1 + pr["rigid"].difference[0])
    num = {
        "mac_min": f"{0.9:g}", "n_target": str(n),
        "cd_worst": f"{100 * np.abs(cd.difference[:n]).max():.3f} %",
        "cd_mac": f"{cd.mac[:n].min():.4f}", "cd_7": _p(cd.difference[6], 3),
        "rigid_f1": _p(pr["rigid"].difference[0]), "t_f1": _p(pr["T"].difference[0]),
        "tb_f1": _p(pr["T+B"].difference[0], 4).replace("+0.0000", "0.0000"),
        "rigid_hz": f"{rigid_hz:.4g}",
        "cs_14": f"{100 * np.abs(cs.difference[:4]).max():.3f} %",
        "cs_5": _p(cs.difference[4]), "f6": f"{fe[5]:.0f}",
        "cs_6": f"{fe[5] * (1 + cs.difference[5]):.0f} Hz, {_p(cs.difference[5], 1)}, "
                f"MAC {cs.mac[5]:.2f} on the cut planes",
        "sn_6": _p(sn.difference[5], 3),
        "sn_worst": f"{100 * np.abs(sn.difference[:n]).max():.3f} %",
        "tnw_f1": _p(pr["T+N+W"].difference[0]),
        "tnw_kz": _p(-pr["T+N+W"].compliance[5] / (1 + pr["T+N+W"].compliance[5])),
        "cd_k": f"{100 * np.abs(cd.compliance).max():.1e} %",
        "n_union": str(result.union_fields), "cdq_dofs": str(pr["SE-CDQ"].n_dof),
        "cdq_worst": f"{100 * np.abs(pr['SE-CDQ'].difference[:n]).max():.3f} %",
        "cdq_c": f"{100 * np.abs(pr['SE-CDQ'].compliance).max():.1e} %",
        "rigid_k": ", ".join(_p(-c / (1 + c), 1) for c in pr["rigid"].compliance),
    }
    k_whole = np.diag(z.sections.end_stiffness)
    k_fe = np.diag(np.linalg.inv(z.fe.compliance))
    num["whole_vs_fe"] = f"{np.abs(k_whole / k_fe - 1).max():.1e}"
    if "SE-C" in curves:
        sec = curves["SE-C"].at(0.0)[0]
        num.update(sec_f1=_p(sec / fe[0] - 1), sec_hz=f"{sec:.4g}",
                   mesh_share=f"{_p(sec / rigid_hz - 1)} from the quarter mesh")
    else:
        num.update(sec_f1="n/a", sec_hz="n/a", mesh_share="not run")
    return num


def _sweep_numbers(curves: dict[str, Curves]) -> dict[str, str]:
    fe = curves["FE"]
    top = int(np.argmax(fe.moment))
    cd_rel, _, _ = cp.worst(curves["SE-CD"], fe)
    out = {"m_max": fe.moment[top], "fe_phi": f"{np.degrees(fe.phi[top]):.2f}",
           "cd_phi": f"{np.degrees(curves['SE-CD'].phi[top]):.2f}",
           "cd_modes": ", ".join(_p(r, 1) for r in cd_rel)}
    rel = curves["SE-CD"].frequencies[:, :4] / fe.frequencies[:, :4] - 1
    k = int(np.abs(rel).max(axis=0).argmax())
    i = int(np.abs(rel[:, k]).argmax())
    out["cd_where"] = f"worst in mode {k + 1} at ϕ = {np.degrees(fe.phi[i]):+.1f}°"
    phi_fe = np.degrees(fe.phi[np.abs(fe.phi) > 0])
    _, i, phi = cp.worst(curves["SE-CD"], fe)
    out["cd_phi_worst"] = f"{_p(phi, 1)} at ϕ_FE = {phi_fe[i]:+.1f}°"
    if "SE-CW" in curves:
        cw_rel, i, phi = cp.worst(curves["SE-CW"], fe)
        out["cw_phi_worst"] = f"{_p(phi, 1)} at ϕ_FE = {phi_fe[i]:+.1f}°"
        out.update(cw_phi=f"{np.degrees(curves['SE-CW'].phi[top]):.2f}",
                   cw_modes=", ".join(_p(r, 1) for r in cw_rel))
    else:
        out.update(cw_phi="n/a", cw_modes="n/a", cw_phi_worst="n/a")
    return out


def section(result: cp.Result, curves: dict[str, Curves], folder: Path,
            resolution: Resolution) -> list[str]:
    """The Markdown lines of the section; writes its figure into ``folder``."""
    z = result.zero
    s = z.sections
    rows = "\n".join(f"| {v.label} | {v.description} |" for v in z.variants
                     if v.label in cp.SHOWN)
    rows += (f"\n| SE-CDQ | one quarter file in all four places: the {result.union_fields} "
             "orthonormalised union fields of all three cuts on both faces + quarter modes |")
    nums = _zero_numbers(result, curves)
    nums.update(n_whole=str(len(s.whole_hz)), whole_hz=", ".join(f"{f:.0f}" for f in s.whole_hz),
                n_section=str(sum(k == "normal" for k in s.datas[0].eta_kinds)),
                fe_mesh=f"{z.fe.n_dof} DOFs", size=f"{s.element_size * 1e3:g}",
                quarter=f"{resolution.quarter_size * 1e3:g}", variant_rows=rows)
    lines = [INTRO.format_map(nums), ZERO.format_map(nums), *cp.zero_table(result), "",
             ZERO_RESULT.format_map(nums), STIFFNESS, *cp.stiffness_table(result), "",
             STIFFNESS_RESULT.format_map(nums)]
    if "FE" in curves:
        cp.figure(curves, result, folder / "compatible_difference.png")
        nums.update(_sweep_numbers(curves))
        lines += [SWEEP, *cp.sweep_table(curves), "",
                  "![compatible chains against FE](flexure/compatible_difference.png)", "",
                  SWEEP_RESULT.format_map(nums)]
    return lines
