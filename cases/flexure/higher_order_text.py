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
  value is {sv} of the first.
- *The experiment.* On each section's own nonlinear solid (the same mesh, Saint
  Venant–Kirchhoff) e is enforced: the p face held to its fields, the q face at the pose
  whose Eq. (14b) ε is the target, turned with its fields (`cases/flexure/held_quarter.py`,
  `section_coordinates.py`). The interior is solved (implicit condensation), and the
  reactions σ = ∂U/∂e and the condensed Hessian ∂²U/∂e² (the Schur complement of the
  solid's tangent) are recorded.
- *The fit.* The samples are the path points at |M| = 0.1, 0.2, 0.3, 0.4 N m and each of them
  moved by ±10 % off the path in the plane, plus e = 0: 33 solves per section, {solves} in
  all. Each entry of ∂²U/∂e² − S is fitted by least squares in the monomials of the two
  plane coordinates (linear and quadratic: the Hessian of a quartic), which gives C and Q
  on the plane; their entries that no point of the plane sees are zero
  (`cases/flexure/higher_order_fit.py`).
- *Checks.* At e = 0 the measured Hessian is the file's S (to the digits below). At the
  path points not used in the fit (|M| = 0.05, 0.15, 0.25, 0.35 N m) the polynomial's
  Hessian and σ are compared with the solid's, and the same for the quadratic energy.
  With C = Q = 0 the chain is today's SE-CD to the last bit (CI test).

Per section (energy-scaled errors: ‖L⁻¹ ΔH L⁻ᵀ‖₂ with S = L Lᵀ, σ in the dual norm; the
twist stiffness is the stiffness of ε2 with all other coordinates of the section free):

{fit_header}
{fits}

Against the free FE model on the same mesh ({cells}, M = 0, ±{step:g}, …, ±{top:g} N m),
largest difference over the path:

| ν | model | ϕ at −{top:g} / +{top:g} N m [°] | mode 1 | mode 2 | mode 3 | mode 4 | ϕ(M) |
|---|---|---|---|---|---|---|---|
{rows}

- **ν = 0.3:** SE-CDH has {verdict}. The quadratic SE-CD has {lin_f} in modes 1–4 and
  {lin_phi} in ϕ(M); the exact energy on the same coordinates {bound_f} and {bound_phi}.
- **ν = 0:** SE-CDH has {verdict0}.
"""
