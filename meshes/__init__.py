"""gmsh geometry of the components used by the cases (see docs/meshes.md).

Conventions shared by every geometry module ``meshes.<name>``:

- ``build(path, *, <parameters>) -> MeshInfo`` writes a gmsh ``.msh`` (format 4.1) and returns
  a frozen `MeshInfo` summary; ``python -m meshes <name> --out FILE [--param value ...]`` is
  the same from the shell.
- SI units throughout (m, and m², m³ in the summary). The local frame has x along the
  component, from interface "p" (the plane x = 0) to interface "q" (a plane x = const).
- Physical groups by name with stable tags (`meshes.groups`): volume groups 1, 2, ...
  (``"solid"``; or sections ``"sec_k"``, ``"seg_k"``, ``"A"``/``"B"``), facet groups ``"p"`` = 101,
  ``"q"`` = 102, interior cuts ``"cut_k"`` = 200 + k (the tube's ``"AB"`` = 201). Each cell lies
  in one volume group, each tagged facet in one facet group.
- Second-order elements: 10-node tetrahedra, or structured 27-node hexahedra (DOLFINx 0.11
  reads gmsh types 11 and 12, not the 20-node type 17).
- `meshes.dolfinx_io.load` reads a file into DOLFINx on any number of ranks.
"""

from meshes.info import Cell, MeshInfo

GEOMETRIES = ("block", "sheet_flexure", "component", "open_tube")
"""Names of the geometry modules (``python -m meshes <name>``)."""

__all__ = ["GEOMETRIES", "Cell", "MeshInfo"]
