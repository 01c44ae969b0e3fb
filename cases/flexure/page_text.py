"""Fixed prose of docs/cases/flexure.md; ``{name}`` fields are filled by :func:`page.summary`.

The prose was written against the committed full run; the numbers in it are always those of
the run that writes the page.
"""

INTRO = """# Sect. 5.1: large deflection of a short sheet flexure

The first example of Boer et al. (Sect. 5.1, Figs. 9–11): a short sheet flexure, clamped at
one end, carries a massless L-shaped link with a point mass at the other end and is bent by
an end moment M up to ±0.4 N m.  The first four eigenfrequencies are computed at every
equilibrium, with stress stiffening, for four models:

- **SE-C**: four superelements reduced from one quarter of the flexure with rigid interfaces
  (12 constraint modes, Sect. 2.1.2);
- **SE-CW**: the same quarter with the two warping modes of Sect. 2.1.3 added; the warping
  coordinate is shared between neighbours (Sect. 4.1) and suppressed at the clamp and at
  the link;
- **NLB**: four SPACAR beams (Saint-Venant torsion, no warping);
- **FE**: the full nonlinear solid model (our stand-in for the paper's FE-ANSYS model).

Everything on this page is written by `python -m cases flexure` (`cases/flexure/run.py`),
except the sections "All variants side by side" and "SE-CDH", which their own commands write
from the stored studies (section "Reproduce") and the full run keeps as they are.
The tables and the numbers inside the text come from those runs; the text around them was
written for the committed runs.
"""

DATA = """The paper's Fig. 9 values are not in its text. h, t and the material are
reconstructed (docs/meshes.md): t is the thickness for which beam theory gives ϕ = M l/(E I)
= 40° at 0.4 N m ({phi_beam}° here). The NLB beams indeed reach ϕ = {phi_NLB}°. The solid
and the superelements reach only {phi_FE}° (FE) and {phi_SE-CW}° (SE-CW), because a 40 mm
wide, 0.32 mm thick sheet bends as a plate, which makes it stiffer than a beam by up to
1/(1 − ν²) = 1.10. In the solid its anticlastic curvature is suppressed, except in edge
zones about √(R t) ≈ 4 mm wide, once the deflection is large. In the superelements the
rigid interfaces, every 10 mm, suppress it already in the linear range. We kept
t = 0.32 mm, as the task prescribes, rather than tune it to 40° in the solid. So our FE
and SE curves span ±{phi_FE}° and NLB spans ±{phi_NLB}°. The paper's "ϕ = ±40°" is the
beam-theory value."""

MODELS = """## Models

- Geometry (all models): clamp at the origin, flexure along x to the end node (l, 0, 0),
  thickness along y, height along z, so M about z bends the sheet in the x–y plane. The link
  runs from the end to (l + 0.25, 0, 0) and then to the mass at (l + 0.25, −0.1, 0).
- Moment: as in the paper, a spherical joint of three hinges in series (axes x, y, z) links
  the fixed world to the flexure end, and M is a generalized force on the z-hinge angle,
  which is ϕ. The hinges have no stiffness or mass, so they add coordinates but no
  constraint. The FE model uses the same x-y-z angles for its rigid end face (R = Rx Ry Rz,
  `solidfe/rotations.py`), so the load is identical.
- Eigenproblem: the linearized, stress-stiffened problem at each equilibrium. For the
  multibody models that is SPACAR's (K0 + G0) z = ω² M0 z on the degrees of freedom
  (`dynamics.analyses.eigen`). For FE it is the tangent and mass of the solid at the
  equilibrium (`solidfe.sweep`).
- Superelements: `reduce` on the quarter mesh (`meshes/sheet_flexure.py`, `segment=True`).
  The quarter is mirror-symmetric about x = l/8, so its p and q warping traces are the same
  field, and `Mechanism.build` checks their fingerprints before η̄_d is shared.
- FE: `solidfe` (total Lagrangian, Saint Venant–Kirchhoff, Q2 hexahedra). The end
  face x = l is rigid over the full height (the paper's MPC elements) and carries the link.
  M goes from 0 to ±0.4 N m in 0.02 N m steps, with Newton from the previous equilibrium.
- Frequencies are numbered in ascending order at each step (the paper's "first four
  eigenfrequencies"), so curve 4 stays continuous where modes 4 and 5 veer near ϕ = 0 for
  negative ϕ."""

DISCUSSION = """## Discussion: ours against the paper

**What matches the paper.**
- *At ϕ = 0, mode 2 (torsion).* SE-CW reproduces the FE frequency: SE-CW {zero_SE-CW_2},
  SE-C {zero_SE-C_2}, NLB {zero_NLB_2} relative to FE. The paper's reasoning holds:
  - SE-C suppresses warping at the clamp, at the link and at the three cuts. Its torsion
    frequency is more than twice the reference.
  - NLB has no warping restraint at all, so it is too soft.
  - SE-CW restrains warping only at the two ends and lets it free at the cuts (three
    shared η̄_d coordinates), as in the continuum.
- *Modes 1 and 3 (in-plane bending of the flexure with the link).* Warping plays no part,
  so SE-C and SE-CW coincide. Their worst differences to FE are {worst_SE-CW_1} (mode 1)
  and {worst_SE-CW_3} (mode 3).
  - NLB is lower: {zero_NLB_1} and {zero_NLB_3} at ϕ = 0, and up to {worst_NLB_1} and
    {worst_NLB_3} at large ϕ. Its beam EI = E h t³/12 lacks the plate stiffening of the wide
    sheet, a factor of up to √(1/(1 − ν²)) = 1.048 in frequency.
  - The paper calls all four models "in good agreement" here; with our reconstructed
    geometry the beam is visibly but not grossly low.
- *Modes 2 and 4.* SE-C and NLB are far off: worst SE-C {worst_SE-C} (mode
  {worst_SE-C_mode}), NLB {worst_NLB} (mode {worst_NLB_mode}).
- *Mode 4 changes character with the sign of ϕ* (Fig. 11). For ϕ > 0 it is a torsion mode,
  which SE-C overestimates and NLB underestimates. For ϕ < 0 it is an in-plane bending
  mode, which SE-C gets right: SE-C and SE-CW give the same mode-4 curve there. NLB finds
  that bending mode only higher up, as the paper notes.

**Where we differ from the paper.**
- The paper says SE-CW is "correct … over the full range of motion". To our 2 % bar we
  reproduce that only in modes 1 and 3.
  - In all four modes, SE-CW is within 2 % only for ϕ_FE between {range_lo} and
    {range_hi}.
  - The worst case is mode 2 at ϕ = {worst_SE-CW_2_phi}: {worst_SE-CW_2}. For mode 4 it is
    {worst_SE-CW_4} at ϕ = {worst_SE-CW_4_phi}.
  - In both torsion modes SE-CW is the softer one (second figure). In mode 2 the gap opens
    within the first few degrees and then stays at 4–9 %. In mode 4, a torsion mode only
    for ϕ > 0, it grows steadily with ϕ and passes 2 % near {mode4_2pct}.
  - On the log scale of Fig. 10 this is a small offset. SE-CW still follows the reference
    far better than SE-C and NLB, which is the paper's qualitative claim.
- What we ruled out as the cause:
  - *The FE mesh.* One in-plane refinement ({refmesh_FE}) changes the FE frequencies by at
    most {ref_FE}, in the torsion modes toward SE-CW (table below). Four instead of two
    elements through the thickness change them by < 0.01 % (16 × 4 × 16 against
    16 × 2 × 16 at +0.4 N m, a separate run).
  - *The quarter mesh.* Its refinement changes SE-CW by at most {ref_SE-CW}.
  - *The number of superelements.* Eight superelements reduced from an eighth of the
    flexure give the same frequencies at ±0.4 N m within 0.8 % (a separate run, 1 mm
    quarter), against a gap of up to {worst_SE-CW}.
  - *The strain definition.* The second-order ε1*, ε2* of the SPACAR beam, switched on in
    the superelements, change them by < 0.4 % (a separate run).
- The cause is the geometrically nonlinear anticlastic (Searle–Ashwell) behaviour of the
  wide sheet. The next section tests it: with ν = 0 the gap closes (worst
  {study_base_max} → {study_nu0_max} on the same FE mesh). The mechanism:
  - A linear plate in pure bending curves anticlastically and is as stiff as a beam.
  - Once the Searle parameter β = h²/(R t) = h² ϕ/(l t) exceeds about 1, the anticlastic
    curvature is pushed into edge zones about √(R t) wide. With our geometry that happens
    at ϕ ≈ 0.5°, and β = 10 is reached at ϕ ≈ 4.6°.
  - The edge zones carry membrane stresses that are even in M. Through the Wagner term
    ∫σ r² dA they stiffen the twist, and they also stiffen the in-plane bending.
  - A superelement's stiffness is linear in its co-rotated frame, with interfaces rigid
    except for the warping shape. It cannot represent this change of the cross-section, so
    adding elements does not help.
- The main sweep shows the same signature:
  - The gap in mode 2 opens where β passes 1–10.
  - Across M = 0, the FE and SE-CW mode-2 curves have almost the same slope:
    {slope_FE} and {slope_SE-CW} Hz/(N m). Their even part (f(+0.02) + f(−0.02))/2 − f(0)
    differs by a factor of several: {even_FE} Hz for FE, {even_SE-CW} Hz for SE-CW.
  - The FE mode 1 rises with |ϕ| on both sides ({rise_FE} at −/+0.4 N m). SE-CW's stays
    flat ({rise_SE-CW}).
  - At ϕ = 0 the SE chain is the stiffer one in mode 1 ({zero_SE-CW_1}), because its rigid
    cuts suppress the anticlastic curvature already in the linear range. At large |ϕ| the
    solid overtakes it.
  - More deformable-interface modes do not close it: the chain with compatible modes of
    every pattern (section "Compatible interface modes for every deformation pattern"
    below) is exact at ϕ = 0 and as far off as SE-CW at large ϕ. Closing it needs a
    strain energy that is not quadratic in the co-rotated frame.
- The paper's figure cannot be read numerically from its text. So all comparisons are
  with our own FE reference, and whether the paper's SE-CW curves carry the same offset is
  unknown."""

STUDY = """The gap of SE-CW in the torsion modes was attributed above to the anticlastic
(Searle–Ashwell) behaviour of the 40 mm wide sheet. Two variants test that
(`cases/flexure/anticlastic.py`, a stage of `python -m cases flexure`; alone:
`python -m cases.flexure.anticlastic`):
- *ν = 0.* A plate with ν = 0 has no anticlastic curvature and no plate stiffening
  1/(1 − ν²). Nothing else changes, in either model (G = E/2 then). If the hypothesis
  holds, the gap must vanish.
- *h = 10 mm, ν = 0.3* (same l and t). At the same ϕ, β = h² ϕ/(l t) is 16 times smaller:
  {study_narrow_beta} instead of {study_base_beta} at the largest ϕ. The moments are scaled
  by h/40 mm (max {study_narrow_mmax} N m), which keeps the beam-theory ϕ. The gap should
  shrink.

For each variant the quarter is reduced again with its data (SE-CW, same quarter mesh as
above), and the FE model is swept on the same steps, M = 0, ±0.1, …, ±0.4 N m. The base
case (ν = 0.3, h = 40 mm) is run again on the same FE mesh, so all three gaps are compared
like for like.
- The study's FE mesh is {study_fe_mesh}. In the base case it is within {study_mesh_check}
  of the main sweep's mesh at the same steps. With ν = 0 it is within {study_nu0_mesh_check}
  of {study_nu0_fine_mesh} at M = 0 and ±0.4 N m.
- Both are small next to the gap."""

STUDY_RESULT = """- **ν = 0 closes the gap.** Over all four modes and all steps, the worst SE-CW/FE
  difference is {study_nu0_max}, against {study_base_max} for ν = 0.3 on the same mesh.
  - Mode 2 (torsion): {study_nu0_2} at ϕ = {study_nu0_2_phi}, against {study_base_2} at
    {study_base_2_phi}.
  - Mode 4 (torsion for ϕ > 0): {study_nu0_4} at ϕ = {study_nu0_4_phi}, against
    {study_base_4} at {study_base_4_phi}.
  - Against the {study_nu0_fine_mesh} FE mesh at M = 0 and ±0.4 N m, SE-CW with ν = 0 is
    within {study_nu0_fine_max}.
  - So the superelement chain, the warping modes, the hinge chain and the moment
    application are not the cause. The gap at ν = 0.3 goes with the Poisson (anticlastic)
    effect, as supposed: the hypothesis is supported by this test.
- **The narrow sheet shrinks the torsion gap, but does not close it.** Mode 2:
  {study_narrow_2} at ϕ = {study_narrow_2_phi}; mode 4: {study_narrow_4} at
  {study_narrow_4_phi}.
  - β still reaches {study_narrow_beta}, past the transition at β ≈ 1, so this sheet too
    leaves the linear anticlastic regime at large ϕ.
  - Its mode 1 differs most at ϕ = 0: {study_narrow_1} at {study_narrow_1_phi}. We read
    this as the linear side of the same effect. The rigid cuts, every 10 mm, are as far apart as
    the sheet is high, so they suppress its free anticlastic curvature. The solid bends
    nearly as a beam (E I); the cut segments tend to E I/(1 − ν²), up to 1.048 in
    frequency. This mismatch is largest in the narrow sheet, whose solid is the most
    beam-like. With ν = 0 the ϕ = 0 mode-1 difference of the wide sheet drops from
    {study_base_zero_1} to {study_nu0_zero_1}.
- What remains in the wide sheet with ν = 0 on the {study_fe_mesh} mesh, up to
  {study_nu0_1} (mode 1) and {study_nu0_3} (mode 3) at the largest |ϕ|, is mostly the
  stiffness of that FE mesh. The ν = 0.3 base case shows the same residual in these modes
  there ({study_base_1} and {study_base_3}), and on {study_nu0_fine_mesh} the ν = 0
  difference is within {study_nu0_fine_max}."""

DISCUSSION_NO_FE = """## Discussion

The FE reference was not run (``--no-reference``): only the multibody models are shown."""

FIG11 = """The fourth FE mode at the last load step of each side. Left: on the deformed
mid-surface (grey: the equilibrium). Right: its displacement normal to the sheet.
- For ϕ > 0 the mode is a twist of the bent sheet: its normal displacement is
  antisymmetric in z, with twist share {twist_pos}. The warping restraint at both ends
  shows in the curved contours there.
- For ϕ < 0 it is the second in-plane bending mode: the normal displacement is uniform over
  the height, with twist share {twist_neg}.
- Both as in the paper's Fig. 11.
- Each side's ParaView series (equilibrium `u` and all modes `mode_k`) is in the work folder:
  `out/flexure/fe_<mesh>_0.02/paraview_pos/` and `paraview_neg/`.
- These files are not committed, because of their size."""

REFINEMENT = """The meshes are refined once, uniformly in-plane (element edge halved), and the
frequencies at M = 0 and ±0.4 N m are recomputed. For the superelements the quarter is
reduced again from the finer mesh; the FE solid is refined the same way.

The largest change of f1…f4 over these loads:

| model | meshes | largest change |
|---|---|---|
| SE-C | {refmesh_SE-C} | {ref_SE-C} |
| SE-CW | {refmesh_SE-CW} | {ref_SE-CW} |
| FE | {refmesh_FE} | {ref_FE} |

Our bar was < 0.5 %. Where a number above exceeds it, the bar is not met on that mesh; the
tables give the refined values, so the remaining uncertainty can be read off.
- Every refinement lowers the frequencies: all meshes are stiff.
- In the torsion modes 2 and 4, refining the FE mesh moves it toward SE-CW, so the SE-CW
  deviation to the refined FE model is the better estimate of the modelling difference.

Through the thickness every mesh has two quadratic elements. They represent the linear
bending strain exactly. Four elements change the FE frequencies by < 0.01 % (16 × 4 × 16
against 16 × 2 × 16 at +0.4 N m, a separate run), and SE-C by < 0.01 % (1 mm quarter,
4 against 2 through t, M = 0, ±0.1, …, ±0.4 N m, a separate run). The quarter's
convergence is in-plane: the 1 mm quarter of the paper changes SE-C by 0.62 % (mode 2 at
+0.4 N m) when halved to 0.5 mm, so the default quarter is 0.5 mm.

The 8 × 2 × 8 FE mesh of the CI test is much too stiff under load (its ϕ at 0.4 N m is 5 %
short), which is why the test checks the SE-CW–FE agreement within 2 % only at ϕ = 0."""

HOW_TO = """## Reproduce

```
.venv/bin/python -m cases flexure            # everything; > 6 GB for the 64 × 2 × 64 FE model
.venv/bin/python -m cases flexure --no-refine-fe  # without it: about 1 h 25 min, 6.1 GB peak
.venv/bin/python -m cases flexure --reuse    # reuse superelements and stored FE sweeps
.venv/bin/python -m cases.flexure.anticlastic  # only the ν = 0 / narrow-sheet study
.venv/bin/python -m cases.flexure.compatible_page  # only the compatible-modes section
.venv/bin/python -m cases.flexure.cut_study  # only the cut-constrained FE section (15 min)
.venv/bin/python -m cases.flexure.side_by_side  # only "All variants side by side" (seconds)
.venv/bin/python -m cases flexure --coarse   # tiny meshes, 5 steps per side, pages to out/
.venv/bin/pytest tests/cases/test_flexure.py # the coarse checks (about 35 s)
.venv/bin/pytest tests/cases/test_flexure_compatible.py # compatible modes, coarse (about 15 s)
.venv/bin/pytest tests/cases/test_flexure_cut_constrained.py # the cut-constrained FE (15 s)
.venv/bin/pytest tests/cases/test_flexure_side_by_side.py # side by side, synthetic (3 s)
```

- The work folder (`--out`, default `out/flexure`) holds the meshes, the superelement files
  with the spec that made them (`*.spec.json`), and the FE sweeps. The sweeps are stored
  step by step as `steps.csv` plus `state.h5`, and resume after the last stored step.
- Progress goes to stderr.
- The FE reference runs serially.
- Time and memory, measured on 2 shared cores for this page: the 0.5 mm quarters reduce
  in about 1.5 min each (1.7 GB), the 32 × 2 × 32 sweep takes about 37 min (1.1 GB), the
  study about 10 min, the compatible-modes stage about 4 min (1.1 GB) and the
  cut-constrained FE study about 15 min (0.6 GB; `--no-compatible`, `--no-cut-study` skip
  them), and the 0.25 mm quarters of the refinement about 6 min each (5.4 GB and 6.1 GB
  peak). The 64 × 2 × 64 FE refinement needs more than 6 GB (it was killed at
  5.1 GB with the machine full); its run time in the earlier run was not recorded."""
