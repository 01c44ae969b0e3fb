"""Cut the conforming mesh of the whole component into one mesh file per section.

Each section file holds the section's volume group and the facet groups of its two
interfaces, written from the mesh of the whole component (gmsh, rank 0), so the nodes
on an interior interface are the same nodes in both neighbouring files.
"""

from __future__ import annotations

from pathlib import Path

from mpi4py import MPI

import gmsh

from meshes import _gmsh
from reduce.rank0 import on_rank0
from reduce.sections.spec import SectionSpec
from superelement.errors import MeshError


def section_mesh_path(folder: Path, section: SectionSpec) -> Path:
    """Where the mesh of one section is written."""
    return Path(folder) / f"{section.name}.msh"


def write_section_meshes(whole: Path, sections: tuple[SectionSpec, ...], folder: Path,
                         comm: MPI.Comm = MPI.COMM_WORLD) -> dict[str, Path]:
    """One ``.msh`` per section from the whole mesh (collective; gmsh runs on rank 0).

    Raises:
        MeshError: a volume or facet group of a section is not in the whole mesh.
    """
    paths = {s.name: section_mesh_path(folder, s) for s in sections}
    def write():
        for s in sections:
            try:
                _write_one(Path(whole), s, paths[s.name])
            except MeshError as exc:
                raise MeshError(f"section {s.name!r}: {exc}") from exc

    on_rank0(comm, write, MeshError, MeshError)
    return paths


def _write_one(whole: Path, section: SectionSpec, path: Path) -> None:
    with _gmsh.session(f"section_{section.name}"):
        gmsh.merge(str(whole))
        _gmsh.keep_groups([section.group, section.p, section.q])
        _gmsh.write(path)
