"""`MeshInfo`: the small summary every mesh builder returns."""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping
from pathlib import Path


@dataclasses.dataclass(frozen=True)
class MeshInfo:
    """Summary of a written gmsh mesh (all lengths in m, areas in m², volumes in m³).

    Attributes:
        path: The written ``.msh`` file (format 4.1).
        num_nodes: Number of mesh nodes (including the second-order nodes).
        num_cells: Number of 3-D elements.
        cell_type: ``"tetrahedron"`` or ``"hexahedron"``.
        order: Geometric order of the elements (2: 10-node tetrahedra / 27-node hexahedra).
        nodes_per_cell: Nodes of one 3-D element (10 or 27).
        groups: Physical group name → (dimension, tag).
        measures: Physical group name → its volume (dim 3) or area (dim 2), integrated over
            the mesh elements with Gauss quadrature (so it is the mesh's, not the CAD's, value).
        bbox: ``((x_min, y_min, z_min), (x_max, y_max, z_max))`` of the mesh nodes.
        volume: Total volume of the 3-D elements.
    """

    path: Path
    num_nodes: int
    num_cells: int
    cell_type: str
    order: int
    nodes_per_cell: int
    groups: Mapping[str, tuple[int, int]]
    measures: Mapping[str, float]
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    volume: float

    def tag(self, name: str) -> int:
        """Tag of the physical group ``name``.

        Raises:
            KeyError: ``name`` is not a physical group of this mesh (the message lists them).
        """
        try:
            return self.groups[name][1]
        except KeyError:
            raise KeyError(
                f"no physical group {name!r} in {self.path}; groups: {sorted(self.groups)}"
            ) from None


class Cell(enum.StrEnum):
    """Element family of a mesh; both are second order."""

    TET = "tet"
    """10-node tetrahedra (gmsh type 11)."""
    HEX = "hex"
    """27-node hexahedra (gmsh type 12), structured; DOLFINx 0.11 does not read 20-node ones."""
