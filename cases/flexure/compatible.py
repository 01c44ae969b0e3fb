"""Compatible interface modes for every deformation pattern on the Sect. 5.1 flexure.

The chains SE-C and SE-CW make every cut between two quarters rigid, except for the
warping shape of SE-CW.  The rigid cuts suppress the anticlastic (Poisson) deformation
of the cross-section in bending, so at ϕ = 0 the chain is too stiff in bending.  Here the
flexure mesh is cut into its four quarters and reduced with `reduce.sections`
(Sect. 4.2, extended):

- the six step-1 patterns, the whole flexure (clamped at x = 0) with its end face moved
  by each unit rigid motion: torsion, elongation, bending about ēY and ēZ, shear along ēY
  and ēZ.  Their interface fields at the three cuts are shared by the two quarters of a
  cut.  The chain then contains the whole flexure's static response to any end load
  exactly, so its static tip stiffness is that of the full FE model of the same mesh;
- the interface fields of the first fixed-interface normal modes of the whole flexure
  (both ends clamped), for the cross-section shapes of the vibration modes that no static
  end load makes (the plate mode near 2.2 kHz, whose free edges flap against the middle);
- fixed-interface normal modes of each quarter (Sect. 2.1.4), for the inertia inside
  the quarters.

The variants below keep subsets of these coordinates (the others held at η̄ = 0), so the
share of each kind of mode can be measured on the same files.  The quarter mesh is the
FE reference mesh cut in four, so the comparison with the full FE model is like for like.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cases.flexure.multibody import FlexureModel, chain_model
from cases.flexure.parameters import Flexure, Resolution
from cases.flexure.zero_load import (
    Pairing,
    Zero,
    chain_zero,
    fe_zero,
    pair,
    section_compliance,
    section_layout,
)
from superelement.atomic import write_text_atomic
from superelement.file import SuperelementData, read

#: The six step-1 patterns of `reduce.sections` (all end motions of the q face).
STATIC_PATTERNS = ("torsion", "elongation", "bending_y", "bending_z", "shear_y", "shear_z")
#: The patterns of the in-plane bending of the sheet (M about z bends it in x-y).
SOFT_BENDING = ("bending_z", "shear_y")
N_SECTIONS = 4


@dataclasses.dataclass(frozen=True)
class Setup:
    """What the quarters are reduced with.

    Attributes:
        whole_modes: interface fields of this many normal modes of the whole flexure.
        section_modes: fixed-interface normal modes of each quarter.
        patterns: the step-1 patterns at the cuts (all six by default; at ν = 0 the
            elongation pattern is a rigid field and must be left out).
    """

    whole_modes: int = 3
    section_modes: int = 4
    patterns: tuple[str, ...] = STATIC_PATTERNS


@dataclasses.dataclass(frozen=True)
class Variant:
    """A subset of the coordinates of the reduced quarters (the rest fixed at zero).

    Attributes:
        label: short name (the page's model label).
        description: for the page.
        patterns: static patterns kept at the cuts.
        whole_modes: whole-flexure normal-mode fields kept (the first n).
        section_modes: keep the quarters' own normal modes.
    """

    label: str
    description: str
    patterns: tuple[str, ...]
    whole_modes: int = 0
    section_modes: bool = False

    def keeps(self, name: str) -> bool:
        """Is the global coordinate ``name`` (``cut_k_<pattern>``, ``se k.normal_j``) kept?"""
        if name.startswith("se "):
            return self.section_modes
        pattern = name.split("_", 2)[2]
        if pattern.startswith("normal_"):
            return int(pattern.split("_")[1]) <= self.whole_modes
        return pattern in self.patterns


def variants(setup: Setup = Setup()) -> tuple[Variant, ...]:
    """The chains compared at ϕ = 0, from rigid cuts to every coordinate."""
    n = setup.whole_modes
    return (
        Variant("rigid", "rigid cuts (SE-C on this mesh)", ()),
        Variant("T", "compatible torsion (SE-CW on this mesh)", ("torsion",)),
        Variant("T+B", "torsion + soft bending (bending_z, shear_y)", ("torsion", *SOFT_BENDING)),
        Variant("SE-CS", "the six static patterns", STATIC_PATTERNS),
        Variant("S+W", "six static + quarter normal modes", STATIC_PATTERNS,
                section_modes=setup.section_modes > 0),
        Variant("S+N", f"six static + {n} whole-flexure mode fields", STATIC_PATTERNS, n),
        Variant("T+N+W", f"torsion + {n} whole-flexure fields + quarter modes (no bending "
                "patterns)", ("torsion", "elongation"), n, setup.section_modes > 0),
        Variant("SE-CD", f"six static + {n} whole-flexure fields + quarter modes",
                STATIC_PATTERNS, n, setup.section_modes > 0),
    )


@dataclasses.dataclass(frozen=True)
class Sections:
    """The four reduced quarters and what the whole-flexure model gave.

    Attributes:
        datas: the four superelement files (clamp side first).
        end_stiffness: (6, 6) stiffness of the end face x = l (u, φ; p clamped, the end
            face rigid) of the whole FE model: exact static condensation, same mesh.
        whole_hz: frequencies of the whole flexure's normal modes used as patterns [Hz].
        n_dofs: DOFs of the whole FE model.
        element_size: edge of the bricks [m].
    """

    datas: tuple[SuperelementData, ...]
    end_stiffness: np.ndarray
    whole_hz: np.ndarray
    n_dofs: int
    element_size: float


def element_size(flexure: Flexure, resolution: Resolution) -> float:
    """The brick edge that makes the quarters the FE reference mesh cut in four.

    Raises:
        ValueError: the FE mesh has no square bricks or cannot be cut in four.
    """
    nx, _, nz = resolution.fe_cells
    size = flexure.length / nx
    if nx % N_SECTIONS or not np.isclose(flexure.height / nz, size):
        raise ValueError(f"FE mesh {resolution.fe_cells}: need square bricks in-plane and a "
                         f"multiple of {N_SECTIONS} cells along l")
    return size


def sections_spec(flexure: Flexure, resolution: Resolution, setup: Setup,
                  folder: Path) -> dict:
    """The `reduce.sections` spec (TOML structure, docs/sections.md) of the four quarters."""
    faces = ["p", *(f"cut_{k}" for k in range(1, N_SECTIONS)), "q"]
    material = {"E_Pa": flexure.young, "nu": flexure.poisson, "rho_kg_per_m3": flexure.density}
    return {
        "mesh": {"script": "sheet_flexure",
                 "parameters": {"l": flexure.length, "h": flexure.height,
                                "t": flexure.thickness, "n_segments": N_SECTIONS,
                                "element_size": element_size(flexure, resolution),
                                "n_thickness": resolution.fe_cells[1]}},
        "section": [{"name": f"seg_{k + 1}", "p": faces[k], "q": faces[k + 1], **material,
                     "normal_modes": setup.section_modes} for k in range(N_SECTIONS)],
        "interface": {f: {"modes": list(setup.patterns), "whole_modes": setup.whole_modes}
                      for f in faces[1:-1]},
        "output": {"folder": str(folder)},
    }


def reduce_quarters(flexure: Flexure, resolution: Resolution, work: Path,
                    setup: Setup = Setup(), reuse: bool = True,
                    progress: Callable[[str], None] | None = None) -> Sections:
    """Reduce the four quarters (or read the files a run with the same spec left in ``work``)."""
    size = element_size(flexure, resolution)
    folder = Path(work) / f"sections_{size * 1e3:g}mm_{setup.whole_modes}n_{setup.section_modes}f"
    if setup.patterns != STATIC_PATTERNS:
        folder = folder.with_name(folder.name + "_" + "-".join(setup.patterns))
    spec = sections_spec(flexure, resolution, setup, folder)
    stamp, info = folder / "spec.json", folder / "whole.json"
    if not (reuse and stamp.exists() and info.exists() and json.loads(stamp.read_text()) == spec):
        from reduce.sections.pipeline import reduce_sections  # DOLFINx only when needed
        from reduce.sections.spec import sections_spec_from_dict

        _say(progress, f"compatible: reducing the quarters ({size * 1e3:g} mm) ...")
        run = reduce_sections(sections_spec_from_dict(spec), progress=lambda stage, s: _say(
            progress, f"compatible: {stage} {s:.1f} s"))
        write_text_atomic(info, json.dumps({
            "end_stiffness": run.whole.end_stiffness.tolist(),
            "whole_hz": run.whole.normal_frequencies_hz.tolist(), "n_dofs": run.whole.n_dofs}))
        write_text_atomic(stamp, json.dumps(spec, indent=1))
    whole = json.loads(info.read_text())
    datas = tuple(read(folder / f"seg_{k}.h5") for k in range(1, N_SECTIONS + 1))
    return Sections(datas, np.array(whole["end_stiffness"]), np.array(whole["whole_hz"]),
                    int(whole["n_dofs"]), size)


def variant_model(sections: Sections, variant: Variant,
                  flexure: Flexure | None = None) -> FlexureModel:
    """The flexure chain with the coordinates ``variant`` leaves out held at zero."""
    return chain_model(sections.datas, flexure, variant.label,
                       fixed=fixed_names(sections, variant))


def fixed_names(sections: Sections, variant: Variant) -> set[str]:
    """The global coordinates ``variant`` holds at zero."""
    names = {n if k.startswith("deformable") else f"se {i + 1}.{n}"
             for i, d in enumerate(sections.datas)
             for n, k in zip(d.eta_names, d.eta_kinds, strict=True)}
    return {n for n in names if not variant.keeps(n)}


@dataclasses.dataclass(frozen=True)
class ZeroStudy:
    """The variants at ϕ = 0 against the full FE model of the same mesh.

    Attributes:
        sections: the reduced quarters.
        fe: the FE model at ϕ = 0.
        pairings: variant label -> its :class:`~cases.flexure.zero_load.Pairing`.
        variants: the variants, in order.
        points: (n, 3) the cut-plane nodes the MAC is computed on [m].
    """

    sections: Sections
    fe: Zero
    pairings: dict[str, Pairing]
    variants: tuple[Variant, ...]
    points: np.ndarray


def zero_load_study(flexure: Flexure, resolution: Resolution, work: Path,
                    setup: Setup = Setup(), reuse: bool = True,
                    progress: Callable[[str], None] | None = None) -> ZeroStudy:
    """Every variant at ϕ = 0 against the FE model on ``resolution.fe_cells``."""
    sections = reduce_quarters(flexure, resolution, work, setup, reuse, progress)
    cells = resolution.fe_cells
    stored = Path(work) / f"fe_zero_{'x'.join(map(str, cells))}.npz"
    if reuse and stored.exists():
        fe = Zero.load(stored)
        points = np.load(stored.with_suffix(".points.npy"))
    else:
        _say(progress, f"compatible: FE {cells} at ϕ = 0 ...")
        fe, points = fe_zero(flexure, cells)
        fe.save(stored)
        np.save(stored.with_suffix(".points.npy"), points)
    pairings = {}
    chosen = variants(setup)
    for v in chosen:
        fixed = fixed_names(sections, v)
        fm = chain_model(sections.datas, flexure, v.label, fixed=fixed)
        zero = chain_zero(fm, section_layout(sections.datas), points,
                          section_compliance(sections.datas, fixed))
        pairings[v.label] = pair(zero, fe)
        _say(progress, f"compatible: {v.label}: f − f_FE = "
             f"{np.round(100 * pairings[v.label].difference, 3)} %")
    return ZeroStudy(sections, fe, pairings, chosen, points)


def _say(progress, text: str) -> None:
    if progress is not None:
        progress(text)
