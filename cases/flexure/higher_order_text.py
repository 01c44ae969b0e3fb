"""The text of the SE-CDH section of docs/cases/flexure.md (filled by :mod:`higher_order_page`)."""

#: Header of the per-section table.
FIT_HEADER = ("| section | coordinates | solves | ‖H(0) − S‖ | fit residual | ΔH at check points, "
              "polynomial / quadratic | Δσ, polynomial / quadratic | twist stiffness at "
              "\\|M\\| = 0.05 N m, solid / polynomial | the same at 0.35 N m |\n"
              "|---|---|---|---|---|---|---|---|---|")

TEXT = """\
## SE-CDH: a strain energy with cubic and quartic terms

Issue 17 item 2: the four SE-CD sections keep the two-node formulation (Eqs. 14–38), and
their energy ½ eᵀ S e becomes U(e) = ½ eᵀ S e + (1/6) C e³ + (1/24) Q e⁴ in the coordinates
e = (ε, η̄_d): the six ε of Eq. (14b) as `dynamics` computes them and the deformable-interface
coordinates ({k_outer} for the end sections, {k_inner} for the inner ones; the sections' own
normal modes stay quadratic). C and Q are written into each file as its `/higher_order` item
(schema 1.1) and evaluated by `dynamics`. How they are identified
(`cases/flexure/higher_order.py`, design and references in docs/theory.md):
- *Where to sample.* The FE flexure with its cuts held to SE-CD's coordinates (the exact
  energy on them, the previous section) is swept to ±{top:g} N m in {path_step:g} N m steps; at
  every step each section's e is read off. In the energy norm two directions span each
  section's path: an odd one (the bending, ∝ M) and an even one (∝ M²: the chord shortening
  ε1 of the bent section and the interface fields that go with it); the third singular
  value of the path is {sv} of the first.
- *The experiment.* On each section's own nonlinear solid (the same mesh, Saint
  Venant–Kirchhoff) e is enforced: the p face held to its fields, the q face at the pose
  whose Eq. (14b) ε is the target, turned with its fields (`cases/flexure/held_quarter.py`,
  `section_coordinates.py`). The interior is solved (implicit condensation), and the
  reactions σ = ∂U/∂e and the condensed Hessian ∂²U/∂e² (the Schur complement of the
  solid's tangent) are recorded.
- *The fit.* The samples are the path points at |M| = 0.1, 0.2, 0.3, 0.4 N m and each of them
  moved by ±10 % off the path in the plane, plus e = 0: 25 solves per section, 33 with the
  check points below, {solves} in all. C and Q on the plane follow by least squares from
  both the measured Hessians ∂²U/∂e² − S and the measured reactions σ − S e, in the energy-
  scaled coordinates, the reactions weighted by {weight:g} (`cases/flexure/higher_order_fit.py`);
  their entries that no point of the plane sees are zero. The Hessians alone are not
  enough: integrated along the path they miss the section's axial force by hundreds of
  newtons (the axial stiffness S₁₁ = E A/l0 is about 2700 times the bending stiffness S₅₅;
  with the Hessian-only fit section 2 carries −523 N at M = 0.35 N m on the exact path,
  where the solid carries none), and through the chord shortening the axial force sets the
  bending stiffness of the bent section. Worst ϕ(M) error of SE-CDH against FE with the
  reaction weight 0, 1, 10, 30, 100, 1000 (separate runs of this fit): −10.8 %, −6.9 %,
  −1.8 %, −1.3 %, −1.1 %, −1.1 %.
- *Checks.* At e = 0 the measured Hessian is the file's S (to the digits below). At the
  path points not used in the fit (|M| = 0.05, 0.15, 0.25, 0.35 N m) the polynomial's
  Hessian and σ are compared with the solid's, and the same for the quadratic energy.
  With C = Q = 0 the chain is today's SE-CD to the last bit (CI test). One section placed
  in `dynamics` at a check point's pose has the strains e of the check point and the
  reactions of the polynomial; against the solid's, in the dual energy norm they are
  within the Δσ column below, but as raw nodal forces of the q node they are 13–52 times
  the solid's reaction off (quadratic energy: 120–980 times; sections 1 and 2, all check
  points, a separate run): the error is the axial force, hundreds of newtons that cost
  almost no energy (an ε1 error of about 2e-6 m) but dominate the nodal forces.

Per section (energy-scaled errors: ‖L⁻¹ ΔH L⁻ᵀ‖₂ with S = L Lᵀ, σ in the dual norm; the
twist stiffness is the stiffness of ε2 with all other coordinates of the section free):

{fit_header}
{fits}

Against the free FE model on the same mesh ({cells}, M = 0, ±{step:g}, …, ±{top:g} N m),
largest difference over the path:

| ν | model | ϕ at −{top:g} / +{top:g} N m [°] | mode 1 | mode 2 | mode 3 | mode 4 | ϕ(M) |
|---|---|---|---|---|---|---|---|
{rows}

![SE-CDH against FE](flexure/higher_order.png)

- **ν = 0.3: the target is not met.** SE-CDH has {verdict}. The quadratic SE-CD has
  {lin_f} in modes 1–4 and {lin_phi} in ϕ(M); the exact energy on the same coordinates
  {bound_f} and {bound_phi}. So the cubic and quartic terms bring ϕ(M) from {lin_phi} to
  {high_phi} and move mode 2 from {lin_2} to {high_2}: as far off, on the other side.
- **Why the torsion modes miss.** The twist stiffness of the inner sections (the stiffness
  of ε2, all other coordinates free) rises in the solid by {tw_s05} at |M| = 0.05 N m and
  by {tw_s35} at 0.35 N m (table above): most of the rise happens in the first few degrees, where
  the Searle parameter passes 1–10, and then it saturates. Along the path the Hessian of a
  quartic energy is a + b M² + c M⁴, which cannot follow that: the fit gives {tw_p05} at
  0.05 N m and {tw_p35} at 0.35 N m, too soft at small and too stiff at large M. The end
  sections, whose twist rises smoothly ({end_s05} and {end_s35}), are fitted within
  {end_gap}. No choice
  of C and Q on these coordinates removes this; it needs an energy in which the saturation
  comes out of the minimisation over a further coordinate (e.g. an interior edge-zone field
  of the section kept with a polynomial energy coupled to the bending), or terms of higher
  degree than the item allows.
- **Modes 1 and 3** are within {mid13} except at ±{top:g} N m, the end of the sampled
  range, where the polynomial is least constrained ({high_1} in mode 1).
- **Run.** `python -m cases.flexure.higher_order_page` writes this section (not
  `python -m cases flexure`); it reuses the quarters, the exact path, the samples and the
  FE sweeps stored in the work folder. Measured on 2 shared cores: the exact path about
  2.5 min CPU, the samples 25 s CPU per section, the fit and the two chain sweeps about 2 s;
  the FE and FE|SE-CD sweeps are those of the cut study (about 5 and 6 min CPU).
{nu0}
"""

NU0_MISSING = """\
- **ν = 0: not measured.** At ν = 0 the elongation pattern of SE-CD has no Poisson
  contraction: its field is a rigid motion, and `reduce.sections` refuses it; so it does
  shear_z, whose field is then that of bending_y. The ν = 0 chain keeps torsion, bending_y
  and bending_z (`higher_order_study.NU0_PATTERNS`, shear_y left out with shear_z); run
  with `--nu0`."""

NU0 = """\
- **ν = 0** (the cuts without the elongation and shear patterns, which are rigid or
  dependent at ν = 0: `higher_order_study.NU0_PATTERNS`): SE-CDH has {verdict0}. The
  quadratic chain on the same coordinates has {lin0_f} in modes 1–4 and {lin0_phi} in
  ϕ(M), the exact energy on them {bound0_f} and {bound0_phi}. So "no worse than today"
  is not met at ν = 0 either, although there the sections' twist stiffness hardly changes
  along the path (solid +0 … +2 %) and the section-level checks are as good as at ν = 0.3.
- **Where the chain's error comes from (partly open).** At ±0.4 N m the SE-CDH chain's
  coordinates are those of the exact path (section 2: ε1 within 0.1 %, ε5 within 0.05 %,
  ν = 0.3 and ν = 0, measured once), so the chain does not wander off the sampled plane;
  the errors are the polynomial's own at the end of its range. Presumably the reactions'
  axial-force error (above), which costs little energy but enters the stress stiffening
  Σ σ_i ∂²ε_i of the tangent through the first-order ε1 of Eq. (14b); not measured. An
  energy written in the second-order elongation ε1* (as the SPACAR beam does) would carry
  the chord shortening in the kinematics instead of in C and Q of size S₁₁; that needs the
  file item to name its strain definition (a contract change), not done."""
