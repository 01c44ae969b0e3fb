"""Cut a one-piece component mesh into sections with planes (a new whole mesh file).

Each ``[[cut]]`` plane (point, normal pointing from p towards q) must run along element
faces: a cell with vertices on both sides is refused, since re-meshing is not done here.
The cells are sorted into the sections (section k lies on the positive side of k cuts),
each section becomes one volume group named after it, and the element faces on each plane
become a facet group named after the cut, with all their (higher-order) nodes.  The end
groups of the input are kept.  The result is an ordinary conforming mesh with one volume
group per section, which the rest of the pipeline takes as it is.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from mpi4py import MPI

import gmsh
import numpy as np

from meshes import _gmsh
from reduce.rank0 import on_rank0
from superelement.errors import MeshError

#: Tag offset of the cut facet groups written here.
CUT_TAG_OFFSET = 300
#: gmsh face element type by number of face nodes (tri3, tri6, quad4, quad9).
_FACE_TYPES = {3: 2, 6: 9, 4: 3, 9: 10}


@dataclass(frozen=True)
class CutSpec:
    """A cutting plane: its facet-group name, a point on it and its unit normal (p -> q)."""

    name: str
    point: tuple[float, float, float]
    normal: tuple[float, float, float]


def cut_mesh(source: Path, cuts: tuple[CutSpec, ...], names: tuple[str, ...], path: Path,
             comm: MPI.Comm = MPI.COMM_WORLD) -> Path:
    """Write ``path``: ``source`` with one volume group per section and one per cut.

    Raises:
        MeshError: a plane passes through cells, or a section gets no cell.
    """
    def write():
        with _gmsh.session("cut"):
            gmsh.merge(str(source))
            _cut(cuts, names)
            _gmsh.write(path)

    on_rank0(comm, write, MeshError, MeshError)
    return Path(path)


def _cells() -> tuple[int, np.ndarray]:
    """(element type, node tags per cell) of every 3-D element in a volume group."""
    etypes, blocks = set(), []
    for _, tag in gmsh.model.getPhysicalGroups(3):
        for entity in gmsh.model.getEntitiesForPhysicalGroup(3, tag):
            types, _, nodes = gmsh.model.mesh.getElements(3, entity)
            etypes.update(int(t) for t in types)
            blocks += [np.asarray(n, dtype=np.int64) for n in nodes]
    if len(etypes) != 1:
        raise MeshError(f"cutting needs one 3-D element type in the volume groups, found "
                        f"{sorted(etypes)}")
    etype = etypes.pop()
    per_cell = gmsh.model.mesh.getElementProperties(etype)[3]
    return etype, np.concatenate(blocks).reshape(-1, per_cell)


def _coordinates(tags: np.ndarray) -> np.ndarray:
    all_tags, xyz, _ = gmsh.model.mesh.getNodes()
    order = np.argsort(all_tags)
    xyz = np.asarray(xyz).reshape(-1, 3)[order]
    return xyz[np.searchsorted(np.asarray(all_tags)[order], tags)]


def _cut(cuts: tuple[CutSpec, ...], names: tuple[str, ...]) -> None:
    etype, cells = _cells()
    n_corner = gmsh.model.mesh.getElementProperties(etype)[5]
    X = _coordinates(cells[:, :n_corner].ravel()).reshape(len(cells), n_corner, 3)
    lo, hi = X.reshape(-1, 3).min(0), X.reshape(-1, 3).max(0)
    tol = 1e-8 * float(np.linalg.norm(hi - lo))
    section = np.zeros(len(cells), dtype=int)
    for c in cuts:
        d = (X - np.asarray(c.point)) @ np.asarray(c.normal)
        through = int(np.sum((d.min(1) < -tol) & (d.max(1) > tol)))
        if through:
            raise MeshError(f"cut {c.name!r} passes through {through} cells; the plane must "
                            f"run along element faces (mesh with a face layer there)")
        section += d.mean(1) > 0
    counts = np.bincount(section, minlength=len(names))
    if np.any(counts == 0):
        empty = [n for n, k in zip(names, counts, strict=True) if k == 0]
        raise MeshError(f"cutting planes leave sections {empty} without cells; list the "
                        f"cuts in chain order with normals from p towards q")
    faces = [_faces_on(etype, cells, section, k, c, tol) for k, c in enumerate(cuts)]
    _replace_volumes(etype, cells, section, names)
    for k, (c, nodes) in enumerate(zip(cuts, faces, strict=True)):
        entity = gmsh.model.addDiscreteEntity(2)
        gmsh.model.mesh.addElementsByType(entity, _FACE_TYPES[nodes.shape[1]], [],
                                          nodes.ravel().tolist())
        gmsh.model.addPhysicalGroup(2, [entity], CUT_TAG_OFFSET + k + 1, name=c.name)


def _faces_on(etype: int, cells: np.ndarray, section: np.ndarray, k: int, cut: CutSpec,
              tol: float) -> np.ndarray:
    """Node tags of the faces on ``cut`` of the cells of section k (its negative side)."""
    family = gmsh.model.mesh.getElementProperties(etype)[0].split()[0].lower()
    n_face_corners = 3 if family.startswith("tetra") else 4
    nodes = []
    for _, tag in gmsh.model.getPhysicalGroups(3):
        for entity in gmsh.model.getEntitiesForPhysicalGroup(3, tag):
            f = gmsh.model.mesh.getElementFaceNodes(etype, n_face_corners, entity, False)
            nodes.append(np.asarray(f, dtype=np.int64))
    per_cell = np.concatenate(nodes).reshape(len(cells), -1)
    n_faces = {3: 4, 4: 6}[n_face_corners]
    faces = per_cell.reshape(len(cells), n_faces, -1)[section == k]
    faces = faces.reshape(-1, faces.shape[2])
    d = (_coordinates(faces[:, :n_face_corners].ravel()) - np.asarray(cut.point)) \
        @ np.asarray(cut.normal)
    on = np.all(np.abs(d.reshape(-1, n_face_corners)) <= tol, axis=1)
    if not on.any():
        raise MeshError(f"cut {cut.name!r}: no element face lies on the plane")
    return faces[on]


def _replace_volumes(etype: int, cells: np.ndarray, section: np.ndarray,
                     names: tuple[str, ...]) -> None:
    """Drop the input volume groups and elements; one discrete volume per section."""
    old = gmsh.model.getPhysicalGroups(3)
    for _, tag in old:
        for entity in gmsh.model.getEntitiesForPhysicalGroup(3, tag):
            gmsh.model.mesh.removeElements(3, entity)
    gmsh.model.removePhysicalGroups(old)
    for k, name in enumerate(names):
        entity = gmsh.model.addDiscreteEntity(3)
        gmsh.model.mesh.addElementsByType(entity, etype, [], cells[section == k].ravel().tolist())
        gmsh.model.addPhysicalGroup(3, [entity], k + 1, name=name)
