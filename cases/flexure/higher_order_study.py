"""SE-CDH: the SE-CD chain with the identified cubic and quartic energy, against the FE flexure.

The study of issue 17 item 2 on the mesh of the cut study (16 × 2 × 16, quarters of
2.5 mm bricks, M = 0, ±0.1, …, ±0.4 N m):

1. the four SE-CD sections are reduced (:func:`cases.flexure.compatible.reduce_quarters`);
2. the FE flexure with its cuts held to SE-CD's coordinates is swept
   (:func:`~cases.flexure.section_coordinates.exact_path`, M in steps of ``PATH_STEP``):
   each section's coordinates e along the exactly condensed chain's path;
3. each section's C and Q are identified on that path
   (:func:`cases.flexure.higher_order.identify`: fitted at every second path point, checked
   at the others; the energy in the second-order elongation with A from a pure stretch of
   the section, and for comparison the earlier unstructured fit) and written into its file
   (the ``/higher_order`` item, schema 1.1);
4. the chain of the four files (SE-CDH; SE-CDH0 with the unstructured fit) and the same
   chain without the item (SE-CD) are
   swept in `dynamics` and compared with the free FE model and with the exact bound on
   the same coordinates (rows ``FE`` and ``FE|SE-CD`` of :mod:`cases.flexure.cut_study`).

Everything is stored in the work folder and read back with ``reuse``.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cases.flexure import compatible as cm
from cases.flexure import higher_order as ho
from cases.flexure.curves import Curves, join
from cases.flexure.cut_study import Row
from cases.flexure.parameters import Flexure, LoadPath, Resolution
from dynamics.analyses.static import NewtonSettings
from superelement.atomic import write_text_atomic
from superelement.errors import ConvergenceError
from superelement.higher_order import HigherOrderTerms

#: Mesh and load path of the study (those of the cut study).
CELLS = (16, 2, 16)
LOADS = LoadPath(0.4, 0.1)
#: Step of the exact path [N m]: every second point is fitted, the others check the fit.
PATH_STEP = 0.05
#: The step-1 patterns of SE-CD at ν = 0 (:func:`setup`).
NU0_PATTERNS = ("torsion", "bending_y", "bending_z")
#: The rows of a run (FE, FE|SE-CD, SE-CD, SE-CDH, SE-CDH0: ϕ and f1..f4 along M), written
#: by :func:`run` into the study's folder (``higher_order_<cells>_nu<ν>``) as a record.
CHAINS = "chains.json"
#: Principal directions of the path kept as the load plane of each section.
N_DIRECTIONS = 2


def _say(progress, text: str) -> None:
    if progress is not None:
        progress(text)


def _folder(work: Path, flexure: Flexure, cells) -> Path:
    tag = f"higher_order_{'x'.join(map(str, cells))}_nu{flexure.poisson:g}"
    return Path(work) / tag


def exact_paths(flexure: Flexure, cells, sections: cm.Sections, work: Path, loads: LoadPath,
                reuse: bool, progress=None, step: float = PATH_STEP
                ) -> dict[float, tuple[list[np.ndarray], np.ndarray]]:
    """Each section's b along ±M (steps ``step``) of the exactly condensed SE-CD chain, and ϕ.

    Stored as .npz in the work folder.
    """
    from cases.flexure.cut_constrained import CutConstrained
    from cases.flexure.cut_study import cut_fields
    from cases.flexure.section_coordinates import exact_path

    store = _folder(work, flexure, cells) / f"exact_path_{step:g}.npz"
    n = round(loads.max_moment / step)
    if reuse and store.exists():
        z = np.load(store)
        if int(z["n"]) == n:
            return {s: ([z[f"{s:+g}_{k}"] for k in range(cm.N_SECTIONS)], z[f"{s:+g}_phi"])
                    for s in (-1.0, 1.0)}
    full = next(v for v in cm.variants(cm.Setup()) if v.label == "SE-CD")
    model = CutConstrained(flexure, tuple(cells), cut_fields(sections, full))
    out = {}
    for sign in (-1.0, 1.0):
        _say(progress, f"higher order: exact path, sign {sign:+g} ...")
        out[sign] = exact_path(model, sign * step * np.arange(1, n + 1), substeps=1)
    arrays = {f"{s:+g}_{k}": p for s, (ps, _) in out.items() for k, p in enumerate(ps)}
    arrays.update({f"{s:+g}_phi": phi for s, (_, phi) in out.items()})
    store.parent.mkdir(parents=True, exist_ok=True)
    np.savez(store, n=n, **arrays)
    return out


def identify_sections(flexure: Flexure, cells, sections: cm.Sections,
                      paths: dict[float, tuple[list[np.ndarray], np.ndarray]], work: Path,
                      reuse: bool, progress=None, structured: bool = True
                      ) -> list[ho.Identification]:
    """The identification of every section (its samples stored per section as .npz).

    ``structured``: the energy in the second-order elongation (the pure-stretch pair
    stored as ``axial_k.npz``); False: the earlier unstructured fit of the same samples.
    """
    out = []
    for k in range(len(sections.datas)):
        sec, samples = section_samples(flexure, cells, sections, paths, work, k, reuse, progress)
        axial = None
        if structured:
            store = _folder(work, flexure, cells) / f"axial_{k + 1}.npz"
            if reuse and store.exists():
                axial = ho.AxialPair.load(store)
            else:
                _say(progress, f"higher order: section {k + 1}, pure stretch ...")
                axial = ho.measure_axial(sec)
                store.parent.mkdir(parents=True, exist_ok=True)
                axial.save(store)
        out.append(ho.identify(sec, samples, N_DIRECTIONS, axial=axial))
    return out


def section_samples(flexure: Flexure, cells, sections: cm.Sections,
                    paths: dict[float, tuple[list[np.ndarray], np.ndarray]], work: Path, k: int,
                    reuse: bool = True, progress=None) -> tuple[ho.Section, ho.Samples]:
    """Section k's experiment and its samples (read back from the work folder with ``reuse``).

    Every second point of the exact path is fitted, the others are the check points.
    """
    nx, nt, nz = cells
    store = _folder(work, flexure, cells) / f"samples_{k + 1}.npz"
    sec = ho.section(flexure, (nx // cm.N_SECTIONS, nt, nz), sections.datas[k])
    if reuse and store.exists():
        return sec, ho.Samples.load(store)
    _say(progress, f"higher order: section {k + 1} ...")
    fit = np.vstack([ho.path_coordinates(sec, paths[s][0][k][1::2]) for s in (-1.0, 1.0)])
    check = np.vstack([ho.path_coordinates(sec, paths[s][0][k][0::2]) for s in (-1.0, 1.0)])
    samples = ho.sample(sec, fit, check, N_DIRECTIONS)
    store.parent.mkdir(parents=True, exist_ok=True)
    samples.save(store)
    return sec, samples


#: A coordinate the samples hardly excite gets as range the amplitude at which it alone
#: stores RANGE_FLOOR² of the energy of the most excited one (its range is then not ~0).
RANGE_FLOOR = 0.03


def validity_range(idn: ho.Identification, S: np.ndarray) -> np.ndarray:
    """The item's ``range``: the samples' largest |e_a|, at least the floor of RANGE_FLOOR."""
    d = np.sqrt(np.diag(S)[idn.indices])
    return np.maximum(idn.range, RANGE_FLOOR * np.max(idn.range * d) / d)


def with_terms(sections: cm.Sections, ids: list[ho.Identification]) -> cm.Sections:
    """The sections with their identified terms as the files' ``/higher_order`` item."""
    datas = tuple(dataclasses.replace(d, higher_order=HigherOrderTerms(
        i.indices, i.cubic, i.quartic, ho.METHOD, validity_range(i, d.S)))
        for d, i in zip(sections.datas, ids, strict=True))
    return dataclasses.replace(sections, datas=datas)


@dataclasses.dataclass(frozen=True)
class Study:
    """The rows (FE, FE|SE-CD, SE-CD, SE-CDH, SE-CDH0) and the identifications.

    ``SE-CDH`` is the chain with the energy in the second-order elongation
    (``identifications``), ``SE-CDH0`` the same samples fitted without that structure
    (``unstructured``, the earlier fit, for comparison).
    """

    rows: dict[str, Row]
    identifications: list[ho.Identification]
    unstructured: list[ho.Identification]
    flexure: Flexure
    cells: tuple[int, int, int]
    loads: LoadPath
    sections: cm.Sections | None = None
    experiments: tuple[tuple[ho.Section, ho.Samples], ...] = ()


def fe_rows(flexure: Flexure, cells, sections: cm.Sections, work: Path, loads: LoadPath,
            reuse: bool, progress=None) -> dict[str, Row]:
    """The free FE flexure and the exact bound on SE-CD's coordinates (cut-study rows)."""
    from cases.flexure.cut_constrained import CutConstrained
    from cases.flexure.cut_study import _fe_row, cut_fields

    tag = "" if flexure.poisson == Flexure().poisson else f"_nu{flexure.poisson:g}"
    store = Path(work) / f"cut_study_{'x'.join(map(str, cells))}_{loads.step:g}{tag}.json"
    rows = {d["label"]: Row.from_json(d) for d in json.loads(store.read_text())} \
        if reuse and store.exists() else {}
    full = next(v for v in cm.variants(cm.Setup()) if v.label == "SE-CD")
    for label, cuts in (("FE", None), ("FE|SE-CD", full)):
        if label in rows:
            continue
        _say(progress, f"higher order: {label} sweep ...")
        fields = cut_fields(sections, cuts) if cuts is not None else []
        rows[label] = _fe_row(label, CutConstrained(flexure, tuple(cells), fields), loads)
        write_text_atomic(store, json.dumps([r.to_json() for r in rows.values()]))
    return {k: rows[k] for k in ("FE", "FE|SE-CD")}


def run(flexure: Flexure, work: Path, reuse: bool = True,
        progress: Callable[[str], None] | None = None, cells=CELLS,
        loads: LoadPath = LOADS) -> Study:
    """The whole study (module docstring) for one material."""
    cells = tuple(cells)
    sub = Path(work) if flexure.poisson == Flexure().poisson else \
        Path(work) / f"nu{flexure.poisson:g}"
    resolution = Resolution(quarter_size=flexure.length / cells[0], quarter_thickness=cells[1],
                            fe_cells=cells, loads=loads)
    sections = cm.reduce_quarters(flexure, resolution, sub, setup(flexure), reuse, progress)
    paths = exact_paths(flexure, cells, sections, work, loads, reuse, progress)
    ids = identify_sections(flexure, cells, sections, paths, work, reuse, progress)
    old = identify_sections(flexure, cells, sections, paths, work, reuse, progress, False)
    rows = fe_rows(flexure, cells, sections, work, loads, reuse, progress)
    full = next(v for v in cm.variants(cm.Setup()) if v.label == "SE-CD")
    for label, secs in (("SE-CD", sections), ("SE-CDH", with_terms(sections, ids)),
                        ("SE-CDH0", with_terms(sections, old))):
        c = chain_curves(secs, full, loads, flexure)
        rows[label] = Row(label, c.moment, c.phi, c.frequencies[:, :4])
    write_text_atomic(_folder(work, flexure, cells) / CHAINS,
                      json.dumps([r.to_json() for r in rows.values()]))
    experiments = tuple(section_samples(flexure, cells, sections, paths, work, k)
                        for k in range(len(sections.datas)))
    return Study(rows, ids, old, flexure, cells, loads, sections, experiments)


#: Newton of the chain sweeps: the quartic energy's stiff axial–bending coupling leaves a
#: round-off floor of the residual above the default rtol = 1e-10 (measured: |r| ≈ 1e-8 N
#: after the default's 30 iterations), so the tolerances are relaxed by 100.
NEWTON = NewtonSettings(rtol=1e-8, xtol=1e-10)
#: Load increments per step of the load path (plain Newton diverges on 0.1 N m steps).
SUBSTEPS = 4


def setup(flexure: Flexure) -> cm.Setup:
    """SE-CD's setup; at ν = 0 without the patterns whose fields are rigid or dependent there.

    Without Poisson contraction the elongation field is a rigid motion and the field of
    shear_z is that of bending_y (``reduce.sections`` refuses both); shear_y, the in-plane
    counterpart of shear_z, is left out with it.
    """
    if flexure.poisson == 0.0:
        return cm.Setup(patterns=NU0_PATTERNS)
    return cm.Setup()


def chain_curves(sections: cm.Sections, variant: cm.Variant, loads: LoadPath,
                 flexure: Flexure | None = None) -> Curves:
    """ϕ and f1..f4 of the chain of ``sections`` (with or without their terms) on ``loads``.

    As :func:`cases.flexure.curves.multibody_curves`, with :data:`SUBSTEPS` increments per
    step and the tolerances of :data:`NEWTON`.
    """
    from dynamics.analyses.eigen import eigen_sweep, solve_eigen
    from dynamics.assembly import Assembly

    fm = cm.variant_model(sections, variant, flexure)
    asm = Assembly(fm.model)
    zero = solve_eigen(asm, n_modes=4)
    sides = {}
    for sign in (-1.0, 1.0):
        moments = loads.moments(sign)
        fine = sign * loads.step / SUBSTEPS * np.arange(1, loads.n_steps * SUBSTEPS + 1)
        sweep = eigen_sweep(asm, fine, n_modes=4, settings=NEWTON,
                            parameter=lambda q: float(asm.strains(q)[fm.hinge_z][0]))
        if len(sweep.eigen) < len(fine):
            raise ConvergenceError(f"{fm.label}: the static path stops before M = "
                                   f"{fine[-1]:+g} N m")
        pick = slice(SUBSTEPS - 1, None, SUBSTEPS)
        phi = np.concatenate([[0.0], np.asarray(sweep.parameter)[pick]])
        freq = np.vstack([zero.frequencies_hz, *(e.frequencies_hz for e in sweep.eigen[pick])])
        sides[sign] = (moments, phi, freq)
    return join(fm.label, zero.n_dof, sides)
