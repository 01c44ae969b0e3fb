"""The higher-order strain energy of the flexure's sections, identified by enforced deformations.

Issue 17 item 2: each section of the SE-CD chain (:mod:`cases.flexure.compatible`) gets a
strain energy U(e) = ½ eᵀ S e + (1/6) C e³ + (1/24) Q e⁴ in its coordinates e = (ε, η̄_d)
(ε of Eq. 14b as `dynamics` computes it, η̄_d the deformable-interface coordinates; the
section's own normal modes stay quadratic).  The experiment (a stiffness evaluation with
enforced deformations, after Muravyov and Rizzi 2003 and Perez, Wang and Mignolet 2014, with
the interior condensed implicitly as in Hollkamp and Gordon 2008):

1. the load path of the exactly condensed chain
   (:func:`~cases.flexure.section_coordinates.exact_path`) gives each section's e along
   M = ±0.4 N m; its principal directions in the energy norm span a small load plane
   (:func:`~cases.flexure.higher_order_fit.directions`);
2. along the path and next to it in that plane, e is enforced on the section's nonlinear solid
   (:class:`~cases.flexure.held_quarter.HeldQuarter`: p face clamped with its fields, q face
   at the pose whose ε is the target, plus its fields) and the condensed Hessian ∂²U/∂e²
   is recorded (:func:`measure`);
3. C and Q follow by least squares (:mod:`cases.flexure.higher_order_fit`); at e = 0 the
   measured Hessian is checked against the file's S, and on the exact path (points not
   used in the fit) the polynomial's reactions and Hessian against the solid's.

The energy is written through the second-order elongation ε1* (:mod:`cases.flexure.
elongation`), its A measured at a pure stretch ±δ of the section (:func:`measure_axial`,
two more solves); ``axial=None`` in :func:`identify` gives the earlier unstructured fit.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from cases.flexure import elongation as el
from cases.flexure import higher_order_fit as hf
from cases.flexure.cut_constrained import CutFields
from cases.flexure.held_quarter import HeldQuarter
from cases.flexure.parameters import Flexure
from cases.flexure.section_coordinates import SectionCoordinates
from superelement.file import SuperelementData

#: Method string of the file item.
METHOD = ("enforced deformations on the nonlinear solid of the section (interior condensed "
          "implicitly): energy in the second-order elongation eps1* = eps1 + e'Ae/2 (A from "
          "a pure stretch), the remaining terms fitted by least squares to the condensed "
          "Hessians and reactions on the load path of the exactly condensed chain "
          "(cases.flexure.higher_order, cases.flexure.elongation)")
#: Axial force of the pure stretch that measures A [N] (:func:`measure_axial`).
AXIAL_FORCE = 300.0
#: Directions of the remaining terms' fit (the path without its stretch is a line).
STRETCH_DIRECTIONS = 1


def face_fields(data: SuperelementData, side: str) -> tuple[CutFields, list[str]]:
    """The fields of one face of a section (global frame) and their coordinate names.

    A face without deformable-interface coordinates (the clamp, the link) gets zero fields
    on the points of the other face moved to it (the mesh is the same on both faces).
    """
    R0 = np.asarray(data.R0)
    names = [n for n, k in zip(data.eta_names, data.eta_kinds, strict=True)
             if k == f"deformable_{side}"]
    origin = np.asarray(data.r_p if side == "p" else data.r_q, float)
    if names:
        traces = [data.traces[n] for n in names]
        points = traces[0].points @ R0.T + origin
        fields = np.stack([t.displacements @ R0.T for t in traces], axis=2)
        return CutFields(float(origin[0]), points, fields), names
    other = next(iter(data.traces.values()))
    points = other.points @ R0.T
    points[:, 0] = 0.0
    return CutFields(float(origin[0]), points + origin, np.zeros((len(points), 3, 0))), []


@dataclasses.dataclass
class Section:
    """The enforced-deformation experiment of one section.

    Attributes:
        data: its superelement file.
        coordinates: ε ↔ pose of the q face.
        held: its nonlinear solid with held faces.
        indices: indices of e = (ε, η_p, η_q) in the file's (ε, η̄).
        S: the file's stiffness on those indices.
    """

    data: SuperelementData
    coordinates: SectionCoordinates
    held: HeldQuarter
    indices: np.ndarray
    S: np.ndarray


def section(flexure: Flexure, cells: tuple[int, int, int], data: SuperelementData) -> Section:
    """The experiment of one section; ``cells`` are those of the section's mesh.

    Raises:
        ValueError: the file's η̄ are not ordered p fields, q fields, normal modes.
    """
    p, p_names = face_fields(data, "p")
    q, q_names = face_fields(data, "q")
    names = list(data.eta_names)
    idx = [names.index(n) for n in p_names + q_names]
    if idx != list(range(len(idx))):
        raise ValueError("section file: expected η̄ ordered (p fields, q fields, normal modes)")
    indices = np.concatenate([np.arange(6), 6 + np.asarray(idx, int)]).astype(np.int64)
    S = np.asarray(data.S)[np.ix_(indices, indices)]
    return Section(data, SectionCoordinates(data), HeldQuarter(flexure, cells, p, q), indices, S)


@dataclasses.dataclass(frozen=True)
class Measurement:
    """The condensed energy of a section at enforced e: U, σ = ∂U/∂e, ∂²U/∂e², the interior."""

    e: np.ndarray
    energy: float
    gradient: np.ndarray
    hessian: np.ndarray
    interior: np.ndarray


def measure(sec: Section, e: np.ndarray, start: np.ndarray | None = None,
            substeps: int = 3) -> Measurement:
    """Enforce e on the section's solid; σ and ∂²U/∂e² from the condensed b-derivatives.

    With y = (c / l0, θ) the q pose and G = ∂e/∂(y, η) = diag(∂ε/∂y, I):
    σ = G⁻ᵀ ∂V/∂(y, η) and ∂²U/∂e² = G⁻ᵀ (∂²V/∂(y, η)² − Σ_i σ_i ∂²ε_i/∂y²) G⁻¹.
    """
    e = np.asarray(e, float)
    co = sec.coordinates
    y = co.pose(e[:6])
    c = sec.held.condense(co.b_from_y(y, e[6:]), start=start, substeps=substeps)
    scale = np.ones(len(e))
    scale[:3] = co.l0
    g = scale * c.gradient
    h = scale[:, None] * c.hessian * scale[None, :]
    gi = np.eye(len(e))
    gi[:6, :6] = np.linalg.inv(co.jacobian(y))
    sigma = gi.T @ g
    h[:6, :6] -= np.einsum("i,ijk->jk", sigma[:6], co.hessian(y))
    hess = gi.T @ h @ gi
    return Measurement(e, c.energy, sigma, 0.5 * (hess + hess.T), c.interior)


@dataclasses.dataclass(frozen=True)
class AxialPair:
    """The condensed Hessians of a section at the pure stretch e = ±δ u1 (ε1 = ±δ, rest 0)."""

    delta: float
    plus: np.ndarray
    minus: np.ndarray

    def save(self, path) -> None:
        """Write the fields to an .npz file."""
        np.savez(path, **dataclasses.asdict(self))

    @classmethod
    def load(cls, path) -> AxialPair:
        """Read what :meth:`save` wrote."""
        z = np.load(path)
        return cls(float(z["delta"]), z["plus"], z["minus"])

    def elongation(self, S: np.ndarray) -> np.ndarray:
        """A of ε1* = ε1 + ½ eᵀAe (:func:`cases.flexure.elongation.elongation_matrix`)."""
        return el.elongation_matrix(S, self.delta, self.plus, self.minus)


def measure_axial(sec: Section, force: float = AXIAL_FORCE) -> AxialPair:
    """Enforce ε1 = ±force/S₁₁ (all other coordinates 0) on the section's solid."""
    delta = force / float(sec.S[0, 0])
    unit = np.eye(len(sec.S))[0]
    plus, minus = (measure(sec, sign * delta * unit).hessian for sign in (1.0, -1.0))
    return AxialPair(delta, plus, minus)


def path_coordinates(sec: Section, b_path: np.ndarray) -> np.ndarray:
    """The coordinates e = (ε, η) of the section at each row b = (c, θ, η_p, η_q) of a path."""
    co = sec.coordinates
    return np.array([np.concatenate([co.epsilon(co.y_from_b(b)), b[6:]]) for b in b_path])


def path_samples(s_path: np.ndarray, offset: float = 0.1) -> np.ndarray:
    """Sample points s of the load plane along the path.

    Each path point, and the point moved by ± ``offset`` times the path's extent along each
    further direction (so that the monomials of s are separable although the path is a
    curve in the plane); and e = 0.
    """
    s_path = np.atleast_2d(s_path)
    amp = np.abs(s_path).max(axis=0)
    pts = [np.zeros(s_path.shape[1])]
    for s in s_path:
        pts.append(s)
        for a in range(1, s_path.shape[1]):
            for sign in (-1.0, 1.0):
                pts.append(s + sign * offset * amp[a] * np.eye(s_path.shape[1])[a])
    pts = np.array(pts)
    return pts[np.argsort(np.linalg.norm(pts / amp, axis=1), kind="stable")]


@dataclasses.dataclass(frozen=True)
class Identification:
    """The higher-order terms of one section and how well they fit.

    Attributes:
        indices: the file indices of the coordinates e (the item's ``coordinates``).
        cubic, quartic: C (k, k, k) and Q (k, k, k, k).
        range: (k,) largest |e_a| of the samples.
        singular_values: of the exact path (its check points) in the energy norm.
        fit_residual: of the Hessian fit on the samples (:class:`~higher_order_fit.PlaneFit`).
        quadratic_check: ‖L⁻¹(H(0) − S)L⁻ᵀ‖₂, the measured Hessian at e = 0 against S.
        path_errors: per exact-path point (not used in the fit), ‖L⁻¹(H_model − H)L⁻ᵀ‖₂ and
            the same for the linear model (H = S), the dual-norm error of σ, polynomial and
            linear, and the condensed twist stiffness of the solid and of the polynomial
            relative to S's, and the axial reaction σ₁ [N] of the solid and of the polynomial:
            (n_path, 8), columns :data:`ERROR_COLUMNS`.
        solves: enforced-deformation solves.
    """

    indices: np.ndarray
    cubic: np.ndarray
    quartic: np.ndarray
    range: np.ndarray
    singular_values: np.ndarray
    fit_residual: float
    quadratic_check: float
    path_errors: np.ndarray
    solves: int

    def save(self, path) -> None:
        """Write the fields to an .npz file."""
        from pathlib import Path

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, **dataclasses.asdict(self))

    @classmethod
    def load(cls, path) -> Identification:
        """Read what :meth:`save` wrote."""
        z = np.load(path)
        values = {f.name: z[f.name] for f in dataclasses.fields(cls)}
        for name in ("fit_residual", "quadratic_check"):
            values[name] = float(values[name])
        values["solves"] = int(values["solves"])
        return cls(**values)


#: Weight of the reactions against the Hessians in the fit (`higher_order_fit.fit_derivatives`;
#: 0: Hessians only).  Measured on the 16 × 2 × 16 flexure (SE-CDH's worst ϕ(M) error over
#: the path): 0 → −10.8 %, 1 → −6.9 %, 10 → −1.8 %, 30 → −1.3 %, 100 → −1.1 %, 1000 → −1.1 %.
GRADIENT_WEIGHT = 100.0
#: Columns of :attr:`Identification.path_errors`.
ERROR_COLUMNS = ("H poly", "H linear", "sigma poly", "sigma linear", "twist solid / S",
                 "twist poly / S", "sigma1 solid", "sigma1 poly")
#: Index of the torsion deformation ε2 in e.
TORSION = 1


def condensed(H: np.ndarray, keep: int) -> float:
    """The stiffness of coordinate ``keep`` with all others free (statically condensed)."""
    o = [i for i in range(len(H)) if i != keep]
    return float(H[keep, keep] - H[keep, o] @ np.linalg.solve(H[np.ix_(o, o)], H[o, keep]))


def _errors(S, C, Q, m: Measurement) -> np.ndarray:
    """Hessian and σ errors of the polynomial and of the linear model at a measurement.

    Also the condensed twist stiffness (ε2, every other coordinate free) of the solid and of
    the polynomial, relative to that of S, and both axial reactions σ₁ (:data:`ERROR_COLUMNS`).
    """
    Li = np.linalg.inv(np.linalg.cholesky(S))
    hp = hf.hessian(S, C, Q, m.e)
    h_err = [np.linalg.norm(Li @ (h - m.hessian) @ Li.T, 2) for h in (hp, S)]
    ref = np.linalg.norm(Li @ m.gradient)
    s_err = [np.linalg.norm(Li @ (g - m.gradient)) / ref
             for g in (hf.gradient(S, C, Q, m.e), S @ m.e)]
    k0 = condensed(S, TORSION)
    twist = [condensed(m.hessian, TORSION) / k0, condensed(hp, TORSION) / k0]
    axial = [m.gradient[0], hf.gradient(S, C, Q, m.e)[0]]
    return np.array(h_err + s_err + twist + axial)


@dataclasses.dataclass(frozen=True)
class Samples:
    """The measurements of one section: fit samples and check points (not fitted).

    Attributes:
        e, gradient, hessian: (n, k), (n, k), (n, k, k) of the fit samples.
        check_e, check_gradient, check_hessian: the same at the check points.
    """

    e: np.ndarray
    gradient: np.ndarray
    hessian: np.ndarray
    check_e: np.ndarray
    check_gradient: np.ndarray
    check_hessian: np.ndarray

    def save(self, path) -> None:
        """Write the arrays to an .npz file."""
        np.savez(path, **dataclasses.asdict(self))

    @classmethod
    def load(cls, path) -> Samples:
        """Read what :meth:`save` wrote."""
        z = np.load(path)
        return cls(**{f.name: z[f.name] for f in dataclasses.fields(cls)})


def sample(sec: Section, fit_e: np.ndarray, check_e: np.ndarray, n_directions: int = 2,
           offset: float = 0.1, progress=None) -> Samples:
    """Enforce the fit samples and the check points on the section's solid.

    Args:
        sec: the section's experiment.
        fit_e: (n, k) its coordinates at the exact path's points used in the fit.
        check_e: (n', k) the same at other points of the path (the validation).
        n_directions: principal directions of the path that span the sampled plane.
        offset: the samples off the path (:func:`path_samples`).
        progress: a callable taking a line of progress, or None.
    """
    S = sec.S
    D, _ = hf.directions(S, np.vstack([fit_e, check_e]), n_directions)
    amp = np.abs(fit_e @ S @ D).max(axis=0)
    done: list[tuple[np.ndarray, Measurement]] = []

    def run(s, e):
        near = min(done, key=lambda d: np.linalg.norm((d[0] - s) / amp)) if done else None
        m = measure(sec, e, start=None if near is None else near[1].interior)
        if progress is not None:
            progress(f"higher order: sample {len(done) + 1}, s = {np.round(s / amp, 2)}")
        return m

    for s in path_samples(fit_e @ S @ D, offset):
        done.append((s, run(s, D @ s)))
    fit = [m for _, m in done]
    check = [run(s, e) for s, e in zip(check_e @ S @ D, check_e, strict=True)]
    return Samples(*(np.array([getattr(m, a) for m in ms]) for ms in (fit, check)
                     for a in ("e", "gradient", "hessian")))


def identify(sec: Section, samples: Samples, n_directions: int = 2,
             gradient_weight: float = GRADIENT_WEIGHT,
             axial: AxialPair | None = None) -> Identification:
    """C and Q of one section from its samples (module docstring).

    With ``axial``: the energy in the second-order elongation, its A from the pair, the
    remaining terms by :func:`~cases.flexure.elongation.fit_stretch`.  Without (the earlier,
    unstructured fit): the plane is spanned by the principal directions of the samples;
    the fit is that of :func:`~higher_order_fit.fit_derivatives` (Hessians and reactions),
    or with ``gradient_weight`` = 0 of :func:`~higher_order_fit.fit_hessians` (Hessians only).
    """
    S = sec.S
    D, _ = hf.directions(S, samples.e, n_directions)
    _, sv = hf.directions(S, samples.check_e, n_directions)  # of the path itself
    s = samples.e @ S @ D
    zero = int(np.argmin(np.abs(samples.e).sum(axis=1)))
    Li = np.linalg.inv(np.linalg.cholesky(S))
    quad = float(np.linalg.norm(Li @ (samples.hessian[zero] - S) @ Li.T, 2))
    if axial is not None:
        C, Q, _, residual = el.fit_stretch(S, axial.elongation(S), samples.e, samples.gradient,
                                           samples.hessian, STRETCH_DIRECTIONS, gradient_weight)
    else:
        fit = hf.fit_derivatives(S, D, s, samples.hessian, samples.gradient, gradient_weight) \
            if gradient_weight > 0 else hf.fit_hessians(S, s, samples.hessian)
        C, Q = hf.complete(S, D, fit)
        residual = fit.residual
    errors = [_errors(S, C, Q, Measurement(e, 0.0, g, h, np.zeros(0))) for e, g, h in
              zip(samples.check_e, samples.check_gradient, samples.check_hessian, strict=True)]
    solves = len(samples.e) + len(samples.check_e) + (2 if axial is not None else 0)
    return Identification(sec.indices, C, Q, np.abs(samples.e).max(axis=0), sv, residual,
                          quad, np.array(errors), solves)
