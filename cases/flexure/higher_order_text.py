"""The text of the SE-CDH section of docs/cases/flexure.md (filled by :mod:`higher_order_page`)."""

#: Header of the per-section table.
FIT_HEADER = ("| section | coordinates | solves | ‖H(0) − S‖ | fit residual | ΔH at check points, "
              "polynomial / quadratic | Δσ, polynomial / quadratic | twist stiffness at "
              "\\|M\\| = 0.05 N m, solid / polynomial | the same at 0.35 N m | "
              "\\|σ₁\\| at check points [N], solid / SE-CDH / SE-CDH0 |\n"
              "|---|---|---|---|---|---|---|---|---|---|")
#: Header of the diagnosis table.
DIAG_HEADER = ("| ν | fit | ε1 of the chain against the path's | \\|σ₁\\| in the chain [N] | "
               "tangent as is | σ of the solid in Σ σ_i ∂²g_i | ∂²U/∂e² at the path's e | "
               "∂²U/∂e² of the solid |\n|---|---|---|---|---|---|---|---|")

TEXT = """\
## SE-CDH: a strain energy with cubic and quartic terms

Issue 17 item 2: the four SE-CD sections keep the two-node formulation (Eqs. 14–38), and
their energy ½ eᵀ S e becomes U(e) = ½ eᵀ S e + (1/6) C e³ + (1/24) Q e⁴ in the coordinates
e = (ε, η̄_d): the six ε of Eq. (14b) as `dynamics` computes them and the deformable-interface
coordinates ({k_outer} for the end sections, {k_inner} for the inner ones; the sections' own
normal modes stay quadratic). C and Q are written into each file as its `/higher_order` item
(schema 1.1) and evaluated by `dynamics`. **SE-CDH** writes the energy through the
second-order elongation ε1* (below); **SE-CDH0** is the earlier, unstructured fit of the same
samples, kept for comparison. How they are identified (`cases/flexure/higher_order.py`,
`elongation.py`, `higher_order_fit.py`; design and references in docs/theory.md):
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
  solid's tangent) are recorded. The samples are the path points at |M| = 0.1, 0.2, 0.3,
  0.4 N m and each of them moved by ±10 % off the path in the plane, plus e = 0 (25
  solves per section), the check points |M| = 0.05, 0.15, 0.25, 0.35 N m (8, not fitted),
  and for SE-CDH a pure stretch e = ±δ u1 (ε1 = ±{force:g} N / S₁₁, all else 0; 2 solves):
  {solves} solves in all.
- *What goes wrong without structure (measured, table below).* The flexure's end carries a
  pure moment, so every section of the chain transmits no force: at the chain's equilibria
  σ₁ = 0 whatever the polynomial, and the stress stiffening Σ σ_i ∂²g_i of the first-order
  ε1 is right (putting the solid's σ there changes nothing). But the unstructured
  polynomial's own σ₁ on the exact path is off (up to {s1_old} in section 2, where the
  solid carries none): to make it zero the chain moves ε1 off the path, by up to
  {off_old} at ν = 0.3, and there the polynomial's Hessian is another one, because C holds
  the geometric stiffness of the section, entries C₁ₐᵦ ≈ S₁₁ Aₐᵦ of size S₁₁ (axial
  stiffness about 2700 times S₅₅): an ε1 offset of 1e-7 m acts as 30 N of axial force, and
  the twist stiffness of a section changes by about 0.3 % per newton (it doubles at
  +330 N). With the polynomial's Hessian taken at the path's e instead of the chain's, the
  torsion-mode error of SE-CDH0 drops from the "as is" column to the next-but-one; the
  remainder (modes 1 and 3) is its Hessian on the path itself, where the S₁₁-sized cubic
  and quartic entries do not cancel when ε1 is condensed out.
- *The fit of SE-CDH: the energy in the second-order elongation* (`elongation.py`). As the
  SPACAR beam does, the energy is that of the stretch ε1* = ε1 + ½ eᵀAe:
  U(e) = Ũ(ẽ), ẽ = e + ½ (eᵀAe) u1, Ũ = ½ ẽᵀSẽ + (1/6) C̃ ẽ³ + (1/24) Q̃ ẽ⁴. A is the
  section's geometric stiffness per unit axial force, measured, not fitted: at e = ±δ u1
  the Hessian is S + δ (S₁₁ A + a s1ᵀ + s1 aᵀ) + O(δ²) (a = A u1, s1 = S u1). Measured,
  section 2: A₁₁ = 1/l0 to 4 digits at ν = 0 (the Green strain of the axis; 1.037/l0 at
  ν = 0.3), twist 163 / 159 m⁻¹ (ν = 0 / 0.3), in-plane bending 14.0–14.1 and 2.7–2.8 m⁻¹
  (ε5², ε5 ε6). The samples go over
  to ẽ exactly (σ̃ = J⁻ᵀσ, H̃ = J⁻ᵀ(H − σ₁A)J⁻¹, J = I + u1 (Ae)ᵀ); without its stretch the
  path is a line in the other coordinates (second singular value 0 at ν = 0, 0.006 at
  ν = 0.3), and C̃, Q̃ on those coordinates follow by least squares from the Hessians and
  the reactions (weight {weight:g}), the symmetric entries of the tensors being the unknowns
  (`higher_order_fit.fit_symmetric`). ½ ẽᵀSẽ is a quartic in e, so the file item holds
  U unchanged (no contract change); the C̃ part is truncated after degree 4. On the path
  the polynomial's σ₁ is then within {s1_new} of the solid's (the "\\|σ₁\\|" column) and the
  chain stays on the path (ε1 within {off_new}, ν = 0.3).
- *The earlier fit (SE-CDH0).* C and Q on the two-direction plane, one least-squares fit
  per row of the Hessian and the reactions (weight {weight:g}), symmetrized afterwards
  (`fit_derivatives`, `complete`). Its worst ϕ(M) error with the reaction weight 0, 1, 10,
  30, 100, 1000 (ν = 0.3, separate runs): −10.8 %, −6.9 %, −1.8 %, −1.3 %, −1.1 %, −1.1 %.
- *Checks.* At e = 0 the measured Hessian is the file's S (the ‖H(0) − S‖ column: the
  section files were reduced again in this run, the samples come from the previous one).
  At the check points the polynomial's Hessian and σ are compared with the solid's, and the
  same for the quadratic energy. With C = Q = 0 the chain is SE-CD to the last bit (CI
  test).

Per section, SE-CDH (energy-scaled errors: ‖L⁻¹ ΔH L⁻ᵀ‖₂ with S = L Lᵀ, σ in the dual norm;
the twist stiffness is the stiffness of ε2 with all other coordinates of the section free):

{fit_header}
{fits}

Against the free FE model on the same mesh ({cells}, M = 0, ±{step:g}, …, ±{top:g} N m),
largest difference over the path:

| ν | model | ϕ at −{top:g} / +{top:g} N m [°] | mode 1 | mode 2 | mode 3 | mode 4 | ϕ(M) |
|---|---|---|---|---|---|---|---|
{rows}

![SE-CDH against FE](flexure/higher_order.png)

The chains' tangents at their own equilibria at the check points, with one part of every
section's contribution replaced (`cases/flexure/higher_order_diagnosis.py`; worst
difference to FE over the 8 check points, modes 1 and 3 / mode 2; FE interpolated in M):

{diag_header}
{diag}

- **ν = 0.3: the target is not met.** SE-CDH has {verdict}: modes 1 and 3 are within
  {high_13}; the torsion modes 2 and 4 are off by up to
  {high_24} ({high_in} inside |M| < {top:g} N m, {high_end} at ±{top:g} N m). The quadratic
  SE-CD has {lin_f} in modes 1–4 and {lin_phi} in ϕ(M), SE-CDH0 {old_f} and {old_phi}, the
  exact energy on the same coordinates {bound_f} and {bound_phi}: on SE-CD's coordinates
  no energy reaches 2 % in modes 2 and 4.
- **Why the torsion modes still miss at ν = 0.3.** The twist stiffness of the inner
  sections (the stiffness of ε2, all other coordinates free) rises in the solid by
  {tw_s05} at |M| = 0.05 N m and by {tw_s35} at 0.35 N m (table above): most of the rise
  happens in the first few degrees, where the Searle parameter passes 1–10, and then it
  saturates. Along the path the Hessian of a quartic energy is a + b M² + c M⁴, which
  cannot follow that: SE-CDH gives {tw_p05} at 0.05 N m and {tw_p35} at 0.35 N m. The end
  sections, whose twist rises smoothly ({end_s05} and {end_s35}), are fitted within
  {end_gap}. No choice of C and Q on these coordinates removes this; it needs an energy in
  which the saturation comes out of the minimisation over a further coordinate (e.g. an
  interior edge-zone field of the section kept with a polynomial energy coupled to the
  bending), or terms of higher degree than the item allows.
- **Run.** `python -m cases.flexure.higher_order_page` writes this section (not
  `python -m cases flexure`); it reuses the quarters, the exact path, the samples, the
  pure-stretch pairs and the FE sweeps stored in the work folder. Measured on 2 shared
  cores: the exact path about 2.5 min CPU, the samples 25 s CPU per section, the pure
  stretch 5 s per section, the fits, the three chain sweeps and the diagnosis a few
  seconds; the FE and FE|SE-CD sweeps are those of the cut study (about 5 and 6 min CPU).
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
  dependent at ν = 0: `higher_order_study.NU0_PATTERNS`): SE-CDH has {verdict0}, within
  {high0_in} inside the sampled range and {high0_end} at its ends, ±0.4 N m (mode 2, the
  twist: at the ±0.4 N m samples the polynomial's twist stiffness is −13 % off the solid's
  in the end sections and −1.3 % in the inner ones, measured once. Not the axial force,
  whose error on the path stays below 2 N: the twist is condensed against the couplings of
  ε3, ε4 with the cut's torsion and bending fields, and these saturate along the path in
  the solid (one of them, scaled by the diagonal of S, end section: −0.17, −0.32, −0.44,
  −0.52 at |M| = 0.1 … 0.4 N m) where a quartic energy's Hessian is linear + quadratic in
  M (fit: −0.14, −0.28, −0.42, −0.56); the condensed twist, a difference of terms 3.6 times
  larger, turns the 8 % miss at the last point into 13 %). SE-CDH0 has
  {old0_f} and {old0_phi}, the quadratic chain on the same coordinates {lin0_f} in modes
  1–4 and {lin0_phi} in ϕ(M), the exact energy on them {bound0_f} and {bound0_phi}. So
  "no worse than today" is met inside the range and not at its ends. The ν = 0 gap of
  SE-CDH0 (table above) was its axial-force error: the chain's ε1 offset and the
  S₁₁-sized entries of C, not the stress stiffening of the first-order ε1."""
