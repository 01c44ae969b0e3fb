"""The quadrature degrees of K̄_FEM and M̄_FEM: exact for straight-sided cells, UFL's otherwise.

UFL estimates the degree of an integrand from the element and the coordinate element
(geometry) degrees.  For the 10-node tetrahedra of gmsh (P2 geometry) it gives 5 for the
stiffness and 7 for the mass with P2 displacements, because a curved cell's Jacobian
varies over it; for 27-node hexahedra 10 for both (216 points per cell).  When every cell
is affine (straight edges, flat faces, mid-edge nodes at the midpoints) the Jacobian is
constant on each cell and the integrands are polynomials on the reference cell:

* tetrahedra, P_p displacements: ε(v) : C : ε(u) has degree 2(p − 1) (2 for P2), ρ u·v
  degree 2p (4 for P2);
* hexahedra that are parallelepipeds, Q_p displacements: a physical derivative is a
  constant combination of the reference ones, so every product is of degree ≤ 2p in each
  reference variable, integrated exactly by the tensor Gauss rule of degree 2p (p + 1
  points per direction; 27 points for Q2).

With the material piecewise constant (DG0, constant per cell) these rules are exact, so the
matrices equal those of UFL's degrees up to round-off (Eqs. 7, 10 are unchanged).  A
trilinear or triquadratic hexahedron that is not a parallelepiped, a curved tetrahedron and
any other cell type keep UFL's estimate.

The test is per mesh and collective: every geometry node of every cell is compared with the
position the affine map through the cell's vertices gives it (for a P2 tetrahedron: each
mid-edge node with its edge midpoint), relative to the cell's longest vertex edge; the mesh
is straight when the largest offset over all ranks is at most :data:`STRAIGHT_TOLERANCE`.
A geometry of degree 1 on simplices is affine by construction (offset 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from mpi4py import MPI

import dolfinx
import numpy as np
import ufl

#: Largest offset of a geometry node from its affine position, over the cell's longest
#: vertex edge, for which a cell counts as straight.  Coordinates written and read by gmsh
#: and moved to the local frame are off by ~1e-16 of their size (3.8e-14 of the edge at
#: the 77k-DOF block); an offset δ changes the element matrices by O(δ), so 1e-10 keeps
#: the matrices within 1e-10 of the full-degree ones in the worst case, far below the
#: discretisation error, while a CAD mesh's curved faces give offsets of 1e-4 and more.
STRAIGHT_TOLERANCE = 1e-10

#: Cell types whose affine cells have the exact degrees of :func:`exact_degrees`.
SUPPORTED = ("tetrahedron", "hexahedron")


@dataclass(frozen=True)
class Quadrature:
    """The degrees used for K and M and why.

    Attributes:
        K, M: quadrature degrees of the stiffness and the mass form.
        straight: every cell is affine (within :data:`STRAIGHT_TOLERANCE`).
        offset: the largest geometry-node offset from the affine position over all cells,
            relative to the cell's longest vertex edge (None: a cell type not tested).
        rule: "exact for affine cells" or "UFL estimate".
    """

    K: int
    M: int
    straight: bool
    offset: float | None
    rule: str

    def record(self) -> dict:
        """For the provenance."""
        return {"K": self.K, "M": self.M, "straight_cells": self.straight,
                "max_affine_offset": self.offset, "tolerance": STRAIGHT_TOLERANCE,
                "rule": self.rule}


def affine_offset(mesh: dolfinx.mesh.Mesh) -> float:
    """Largest offset of a geometry node from the affine map through its cell's vertices.

    Relative to the cell's longest edge from vertex 0 along the reference axes; the
    maximum over every rank's cells (collective).  0 for a degree-1 simplex geometry.
    """
    element = mesh.ufl_domain().ufl_coordinate_element()
    basix_element = (element.sub_elements[0] if element.sub_elements else element).basix_element
    X = np.asarray(basix_element.points)
    simplex = mesh.topology.cell_type.name == "tetrahedron"
    if simplex and mesh.geometry.cmaps[0].degree == 1:
        return 0.0
    corners = [int(np.flatnonzero(np.all(np.isclose(X, e), axis=1))[0])
               for e in np.vstack([np.zeros(3), np.eye(3)])]
    x = mesh.geometry.x[mesh.geometry.dofmaps[0]]  # (cells, nodes, 3)
    origin = x[:, corners[0]]
    J = np.stack([x[:, c] - origin for c in corners[1:]], axis=2)  # columns: reference axes
    affine = origin[:, None, :] + np.einsum("cij,nj->cni", J, X)
    size = np.linalg.norm(J, axis=1).max(axis=1)
    local = np.linalg.norm(x - affine, axis=2).max(axis=1) / np.maximum(size, 1e-300)
    return float(mesh.comm.allreduce(float(local.max(initial=0.0)), op=MPI.MAX))


def exact_degrees(cell: str, degree: int) -> tuple[int, int]:
    """(K, M) degrees exact on affine cells for Lagrange degree ``degree`` (module docs)."""
    if cell == "tetrahedron":
        return 2 * (degree - 1), 2 * degree
    return 2 * degree, 2 * degree


def choose(mesh: dolfinx.mesh.Mesh, degree: int, stiffness: ufl.Form,
           mass: ufl.Form) -> Quadrature:
    """The degrees for the forms ``stiffness`` and ``mass`` on ``mesh`` (collective)."""
    cell = mesh.topology.cell_type.name
    offset = affine_offset(mesh) if cell in SUPPORTED else None
    if offset is not None and offset <= STRAIGHT_TOLERANCE:
        k, m = exact_degrees(cell, degree)
        return Quadrature(K=k, M=m, straight=True, offset=offset, rule="exact for affine cells")
    key = (cell, mesh.geometry.cmaps[0].degree, degree)
    return Quadrature(K=estimated_degree(stiffness, ("K", *key)),
                      M=estimated_degree(mass, ("M", *key)), straight=False, offset=offset,
                      rule="UFL estimate")


_ESTIMATES: dict[tuple, int] = {}


def estimated_degree(form: ufl.Form, key: tuple) -> int:
    """UFL's estimated degree of ``form``, computed as FFCx computes it, cached by ``key``.

    ``key`` names the form's structure (the reduction's K or M, the cell type, the
    geometry and the element degree): the estimate depends on nothing else, and computing
    it costs about 0.1 s.
    """
    if key not in _ESTIMATES:
        from ufl.algorithms import compute_form_data

        data = compute_form_data(
            form, do_apply_function_pullbacks=True, do_apply_integral_scaling=True,
            do_apply_geometry_lowering=True, preserve_geometry_types=(ufl.classes.Jacobian,),
            do_apply_restrictions=True, do_append_everywhere_integrals=False)
        _ESTIMATES[key] = max(int(i.metadata()["estimated_polynomial_degree"])
                              for d in data.integral_data for i in d.integrals)
    return _ESTIMATES[key]


def with_degree(form: ufl.Form, degree: int) -> ufl.Form:
    """The form with its quadrature degree fixed (metadata of every integral)."""
    return ufl.Form([i.reconstruct(metadata=i.metadata() | {"quadrature_degree": degree})
                     for i in form.integrals()])
