"""The component spec: a validated, frozen description of one reduction.

A spec is read from a TOML file (:func:`load_spec`) or built from a dict
(:func:`spec_from_dict`) through the project's TOML kit (:mod:`superelement.tomlkit`).
Every key has a documented default (``docs/reduce.md``, :data:`SPEC_HELP`); unknown
keys (the message lists the allowed ones), missing required keys and nonsense values
raise :class:`SpecError` naming the file and the item.  Lengths in the spec are in
``mesh.length_unit``; the material constants are SI (``E_Pa``, ``nu``,
``rho_kg_per_m3``).

One module per concept: :mod:`reduce.spec.mesh` (``[mesh]``, CAD included),
:mod:`reduce.spec.interface` (``[interface.p/q]``), :mod:`reduce.spec.settings`
(``[[material]]``, ``[frame]``, ``[modes]``, ``[output]``, ``[solver]``) and
:mod:`reduce.spec.reference` (the key reference text).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from reduce.spec.interface import (
    CylinderSpec,
    HoleSpec,
    InterfaceSpec,
    PlaneSpec,
    PointSpec,
    read_interfaces,
)
from reduce.spec.mesh import (
    CAD_SUFFIXES,
    CAD_UNITS,
    ELEMENTS,
    LENGTH_UNITS,
    CadSpec,
    MeshSpec,
    read_mesh,
)
from reduce.spec.reference import SPEC_HELP
from reduce.spec.settings import (
    EIGEN_METHODS,
    FrameSpec,
    MaterialSpec,
    ModesSpec,
    OutputSpec,
    SolverSpec,
    read_frame,
    read_materials,
    read_modes,
    read_output,
    read_solver,
)
from superelement.tomlkit import Table, read_toml

__all__ = ["CAD_SUFFIXES", "CAD_UNITS", "EIGEN_METHODS", "ELEMENTS", "LENGTH_UNITS",
           "SPEC_HELP", "CadSpec", "CylinderSpec", "FrameSpec", "HoleSpec", "InterfaceSpec",
           "MaterialSpec", "MeshSpec", "ModesSpec", "OutputSpec", "PlaneSpec", "PointSpec",
           "SolverSpec", "Spec", "load_spec", "spec_from_dict"]


@dataclass(frozen=True)
class Spec:
    """A validated component spec; paths are absolute (resolved against the spec file)."""

    mesh: MeshSpec
    materials: tuple[MaterialSpec, ...]
    interfaces: dict[str, InterfaceSpec]
    frame: FrameSpec = field(default_factory=FrameSpec)
    modes: ModesSpec = field(default_factory=ModesSpec)
    output: OutputSpec = field(default_factory=OutputSpec)
    solver: SolverSpec = field(default_factory=SolverSpec)
    text: str = ""
    origin: str = "spec"


_SECTIONS = ("mesh", "material", "interface", "frame", "modes", "output", "solver")


def load_spec(path: str | Path) -> Spec:
    """Read and validate a TOML spec file; relative paths are relative to its folder."""
    path = Path(path)
    data, text = read_toml(path)
    return spec_from_dict(data, base_dir=path.resolve().parent, text=text, origin=str(path))


def spec_from_dict(data: dict, base_dir: str | Path = ".", text: str = "",
                   origin: str = "spec") -> Spec:
    """Validate a spec given as nested dicts (the TOML structure).

    Args:
        data: the tables.
        base_dir: folder that relative paths are relative to.
        text: the TOML text (kept in the superelement file's provenance).
        origin: what messages start with (the file name, or "spec").
    """
    base = Path(base_dir)
    top = Table(data, origin=origin)
    top.only(_SECTIONS)
    mesh = read_mesh(top.table("mesh", required=True), base)
    cad = mesh.cad is not None
    interfaces = read_interfaces(top.table("interface", required=True), cad)
    spec = Spec(mesh=mesh, materials=read_materials(top, cad), interfaces=interfaces,
                frame=read_frame(top.table("frame")), modes=read_modes(top.table("modes")),
                output=read_output(top.table("output"), base),
                solver=read_solver(top.table("solver"), base), text=text, origin=str(origin))
    top.done()
    return spec
