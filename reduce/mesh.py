"""The component mesh: a DOLFINx mesh with its physical groups.

:func:`read_mesh` reads a gmsh ``.msh`` file (physical groups become cell and facet
tags, names are kept); :func:`from_tags` wraps a mesh built in memory (tests,
scripts); :func:`mesh_from_cad` meshes the CAD part of a spec (``[mesh] cad``) with
``meshes.cad``, through its content-hash cache.  Coordinates are in metres after load.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from mpi4py import MPI

import dolfinx
import dolfinx.io.gmsh
import numpy as np

from meshes import dolfinx_io
from reduce.cad_input import cad_materials, cad_options  # noqa: F401  (re-exported)
from reduce.rank0 import on_rank0
from reduce.spec import Spec
from superelement.errors import MeshError, SuperelementError


@dataclass(frozen=True)
class ComponentMesh:
    """A mesh with volume (cell) and facet physical groups.

    Attributes:
        mesh: the DOLFINx mesh (coordinates in metres).
        cell_tags: MeshTags of the volume groups.
        facet_tags: MeshTags of the facet groups (may be None).
        groups: physical group name -> (dim, tag).
        source: provenance (file, sha256, ...).
    """

    mesh: dolfinx.mesh.Mesh
    cell_tags: dolfinx.mesh.MeshTags
    facet_tags: dolfinx.mesh.MeshTags | None
    groups: dict[str, tuple[int, int]] = field(default_factory=dict)
    source: dict = field(default_factory=dict)

    def tag_of(self, group: str | int, dim: int) -> int:
        """Tag of a physical group given by name or tag; MeshError if it does not exist."""
        kind = "volume" if dim == 3 else "facet"
        if isinstance(group, str):
            if group not in self.groups or self.groups[group][0] != dim:
                names = sorted(n for n, (d, _) in self.groups.items() if d == dim)
                raise MeshError(f"no {kind} physical group named {group!r} in the mesh; "
                                f"{kind} groups: {names}")
            return self.groups[group][1]
        tags = self.cell_tags if dim == 3 else self.facet_tags
        present = set() if tags is None else set(np.unique(tags.values).tolist())
        present = set().union(*self.mesh.comm.allgather(present))
        if group not in present:
            raise MeshError(f"no {kind} physical group with tag {group} in the mesh; "
                            f"{kind} tags: {sorted(present)}")
        return int(group)


def read_mesh(path: Path, comm: MPI.Comm = MPI.COMM_WORLD, scale: float = 1.0) -> ComponentMesh:
    """Read a gmsh ``.msh`` file with physical groups (partitioned over ``comm``)."""
    path = Path(path)
    if not path.is_file():
        raise MeshError(f"mesh file {path} does not exist")
    if path.suffix != ".msh":
        raise MeshError(f"mesh file {path} is not a gmsh .msh file")
    data = dolfinx_io.load(path, comm)
    if data.cell_tags is None:
        raise MeshError(f"mesh file {path} has no volume physical groups")
    mesh = data.mesh
    if mesh.topology.dim != 3:
        raise MeshError(f"mesh file {path} is not a 3-D solid mesh")
    mesh.geometry.x[:] *= scale
    sha = hashlib.sha256(path.read_bytes()).hexdigest() if comm.rank == 0 else None
    groups = {name: (int(d), int(t)) for name, (d, t) in data.physical_groups.items()}
    return ComponentMesh(mesh, data.cell_tags, data.facet_tags, groups,
                         {"file": str(path), "sha256": comm.bcast(sha, root=0),
                          "length_scale_m": scale})


def generate_mesh(script: str, parameters: dict, path: Path,
                  comm: MPI.Comm = MPI.COMM_WORLD) -> Path:
    """Run ``meshes.<script>.build(path, **parameters)`` on rank 0 and return ``path``."""
    import importlib

    def run():
        try:
            build = importlib.import_module(f"meshes.{script}").build
        except (ImportError, AttributeError):
            raise MeshError(f"mesh.script {script!r}: no module meshes.{script} with a build() "
                            "function") from None
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            build(path, **parameters)
        except TypeError as exc:
            raise MeshError(f"mesh.script {script!r}: bad mesh.parameters ({exc})") from exc
        except (SuperelementError, ValueError) as exc:
            raise MeshError(f"mesh.script {script!r}: {exc}") from exc

    on_rank0(comm, run, MeshError, MeshError)
    return Path(path)


def is_deck(path: Path | None) -> bool:
    """True for an FE deck (Abaqus/CalculiX ``.inp``, Nastran ``.bdf``/``.nas``/``.fem``)."""
    from meshes.deck import DECK_FORMATS

    return path is not None and Path(path).suffix.lower() in DECK_FORMATS


def deck_to_msh(spec: Spec, out: Path, comm: MPI.Comm = MPI.COMM_WORLD) -> Path:
    """Rewrite ``spec.mesh.file`` (a deck) as ``out`` (gmsh) on rank 0 (``meshes.deck``).

    The volume groups are the materials' ``group`` sets, the facet groups the interfaces'
    ``group`` sets (an interface given by a plane is located on the mesh afterwards).
    """
    from meshes.deck import convert

    path = spec.mesh.file
    if not path.is_file():
        raise MeshError(f"mesh file {path} does not exist")
    facets = [i.group for i in spec.interfaces.values() if i.group is not None]
    on_rank0(comm, lambda: convert(path, out, [m.group for m in spec.materials], facets),
             MeshError, MeshError)
    return Path(out)


def file_sha256(path: Path, comm: MPI.Comm = MPI.COMM_WORLD) -> str:
    """sha256 of a file, read on rank 0 and broadcast."""
    sha = hashlib.sha256(Path(path).read_bytes()).hexdigest() if comm.rank == 0 else None
    return comm.bcast(sha, root=0)


def from_tags(mesh: dolfinx.mesh.Mesh, cell_tags, facet_tags=None, groups=None,
              source=None) -> ComponentMesh:
    """Wrap an in-memory mesh and its tags (coordinates already in metres)."""
    return ComponentMesh(mesh, cell_tags, facet_tags, dict(groups or {}),
                         dict(source or {"file": None}))


def cell_type_name(mesh: dolfinx.mesh.Mesh) -> str:
    """'tetrahedron' or 'hexahedron' (the element family follows the mesh)."""
    return mesh.topology.cell_type.name


# ------------------------------------------------------------------------ CAD input
def mesh_from_cad(spec: Spec, out: Path, cache_dir: Path, comm: MPI.Comm = MPI.COMM_WORLD):
    """Mesh ``spec.mesh.cad`` (or reuse the cached mesh) and read it (collective).

    Returns:
        (ComponentMesh in metres, ``meshes.cad.CadMeshResult``); ``result.cached`` tells
        whether meshing was skipped.

    Raises:
        MeshError: the CAD file does not exist.
        CadError: the file cannot be meshed as asked (unit, interface selection, ...).
    """
    from meshes.cad import CadError, mesh_cad_cached

    path = spec.mesh.cad.file
    if not path.is_file():
        raise MeshError(f"mesh.cad: CAD file {path} does not exist")
    try:
        result = mesh_cad_cached(path, cache_dir=cache_dir, out=out, comm=comm,
                                 **cad_options(spec))
    except CadError as exc:
        unit, text = spec.mesh.length_unit, str(exc)
        shows_lengths = any(f"{name}(" in text for name in (
            "FaceAtPoint", "FacesInPlane", "HoleNear", "CylinderFaces"))
        note = f" (selectors are shown in metres; the spec's lengths are in {unit})" if (
            unit != "m" and shows_lengths) else ""
        raise CadError(f"{path.name}: {text}{note}") from None
    cmesh = read_mesh(Path(result.msh), comm, 1.0)
    sha = hashlib.sha256(path.read_bytes()).hexdigest() if comm.rank == 0 else None
    cmesh.source.update(cad=str(path), cad_sha256=comm.bcast(sha, root=0),
                        cad_report=result.to_dict())
    return cmesh, result
