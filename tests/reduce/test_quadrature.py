"""Quadrature degrees of K and M: exact degrees on straight-sided cells, UFL's on curved ones.

On affine cells the stiffness and mass integrands are polynomials (tetrahedra: degree
2(p − 1) and 2p; parallelepiped hexahedra: 2p per reference variable), so the low degrees
are exact and the matrices, S̄, M̄ and the frequencies equal UFL's higher-degree ones up to
round-off.  The references: the same reduction with the straight-cell test switched off
(UFL's degrees), a deliberately too low degree (which must be seen), and a curved mesh (a
hole through a plate, P2 geometry), where nothing may change.
"""

import json
import subprocess
import sys
from pathlib import Path

import dolfinx_solver  # noqa: F401
from mpi4py import MPI

import dolfinx
import numpy as np
import pytest
from reduce_fixtures import STEEL, box_mesh

from meshes import block
from reduce import operators, quadrature
from reduce.mesh import read_mesh
from reduce.pipeline import reduce
from reduce.spec import spec_from_dict

pytestmark = pytest.mark.petsc


def _spec(msh: Path) -> dict:
    return {"mesh": {"file": str(msh)}, "material": [{"group": "solid", **STEEL}],
            "interface": {"p": {"group": "p", "warping": True},
                          "q": {"group": "q", "warping": True}},
            "modes": {"normal": 6}}


def _rel(a, b) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())


def _matrices(cmesh, degrees=None):
    """K, M values (CSR) of the mesh with ``degrees`` (None: UFL's), and the choice."""
    spec = spec_from_dict(_spec(Path("unused.msh")))
    V = dolfinx.fem.functionspace(cmesh.mesh, ("Lagrange", 2, (3,)))
    c = operators.material_fields(cmesh, spec.materials)
    forms = operators.stiffness_form(V, c), operators.mass_form(V, c)
    chosen = quadrature.choose(cmesh.mesh, 2, *forms)
    out = []
    for form, d in zip(forms, degrees or (None, None), strict=True):
        A = operators.assemble(form if d is None else quadrature.with_degree(form, d))
        out.append(A.getValuesCSR()[2].copy())
        A.destroy()
    return out, chosen


def _reduce_both(msh: Path, monkeypatch):
    new = reduce(_spec(msh), mesh=read_mesh(msh), write=False)
    monkeypatch.setattr(quadrature, "STRAIGHT_TOLERANCE", -1.0)  # every mesh "curved"
    old = reduce(_spec(msh), mesh=read_mesh(msh), write=False)
    return new, old


def test_straight_tetrahedra_use_degrees_2_and_4(tmp_path, monkeypatch):
    msh = tmp_path / "block.msh"
    block.build(msh, element_size=0.01)  # 10-node tetrahedra: P2 geometry, straight edges
    new, old = _reduce_both(msh, monkeypatch)
    q_new, q_old = new.data.provenance["quadrature"], old.data.provenance["quadrature"]
    assert (q_new["K"], q_new["M"], q_new["straight_cells"]) == (2, 4, True)
    assert q_new["max_affine_offset"] < 1e-13  # gmsh's midpoints, round-off only
    assert (q_old["K"], q_old["M"], q_old["rule"]) == (5, 7, "UFL estimate")
    # exact quadrature: only round-off differs (the shifted-mesh baseline is 2e-13 for M̄)
    assert _rel(new.S_bar, old.S_bar) < 1e-12
    assert _rel(new.M_bar, old.M_bar) < 1e-12
    assert _rel(new.frequencies_hz, old.frequencies_hz) < 1e-12


def test_straight_hexahedra_use_degree_4(tmp_path, monkeypatch):
    msh = tmp_path / "hex.msh"
    block.build(msh, cell="hex", element_size=0.01)  # 27-node hexahedra, boxes
    cmesh = read_mesh(msh)
    (k_new, m_new), chosen = _matrices(cmesh, (4, 4))
    (k_old, m_old), _ = _matrices(cmesh)
    (k_low, m_low), _ = _matrices(cmesh, (2, 2))  # 2 points per direction: not exact for Q4
    assert (chosen.K, chosen.M, chosen.straight) == (4, 4, True)
    assert _rel(k_new, k_old) < 1e-13 and _rel(m_new, m_old) < 1e-13
    assert _rel(k_low, k_old) > 1e-3 and _rel(m_low, m_old) > 1e-3  # a wrong degree shows
    new, old = _reduce_both(msh, monkeypatch)
    assert old.data.provenance["quadrature"]["K"] == 10
    # the bending constraint modes amplify the matrices' 1e-14 round-off: degrees 6, 8 and
    # 12 against UFL's 10 give the same 1e-11 differences of M̄ (measured)
    assert _rel(new.S_bar, old.S_bar) < 1e-11
    assert _rel(new.M_bar, old.M_bar) < 5e-11
    assert _rel(new.frequencies_hz, old.frequencies_hz) < 1e-11


def _plate_with_hole(path: Path) -> Path:
    """A 40 × 10 × 4 mm plate with a r 3 mm hole, P2 geometry (curved mid-edge nodes)."""
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        plate = occ.addBox(0, 0, 0, 0.04, 0.01, 0.004)
        occ.cut([(3, plate)], [(3, occ.addCylinder(0.02, 0.005, -0.001, 0, 0, 0.006, 0.003))])
        occ.synchronize()
        eps = 1e-6
        p = gmsh.model.getEntitiesInBoundingBox(-eps, -eps, -eps, eps, 0.01 + eps, 0.004 + eps, 2)
        q = gmsh.model.getEntitiesInBoundingBox(0.04 - eps, -eps, -eps, 0.04 + eps, 0.01 + eps,
                                                0.004 + eps, 2)
        gmsh.model.addPhysicalGroup(3, [t for _, t in gmsh.model.getEntities(3)], 1,
                                    name="solid")
        gmsh.model.addPhysicalGroup(2, [t for _, t in p], 1, name="p")
        gmsh.model.addPhysicalGroup(2, [t for _, t in q], 2, name="q")
        gmsh.option.setNumber("Mesh.CharacteristicLengthMax", 0.002)
        gmsh.model.mesh.generate(3)
        gmsh.model.mesh.setOrder(2)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return path


def test_curved_mesh_keeps_the_ufl_degrees(tmp_path):
    cmesh = read_mesh(_plate_with_hole(tmp_path / "hole.msh"))
    (k_old, m_old), chosen = _matrices(cmesh)
    assert not chosen.straight and chosen.offset > 1e-4  # the hole's mid-edge nodes
    assert (chosen.K, chosen.M, chosen.rule) == (5, 7, "UFL estimate")
    (k_new, m_new), _ = _matrices(cmesh, (chosen.K, chosen.M))
    assert np.array_equal(k_new, k_old) and np.array_equal(m_new, m_old)  # bit for bit


def test_one_moved_node_makes_the_mesh_curved():
    cmesh = box_mesh(0.1, 0.02, 0.01, [6, 2, 2], cell=dolfinx.mesh.CellType.hexahedron)
    mesh = cmesh.mesh
    assert mesh.geometry.cmaps[0].degree == 1  # trilinear: affine only for parallelepipeds
    assert quadrature.affine_offset(mesh) < 1e-14
    node = mesh.geometry.dofmaps[0][0, 7]  # the vertex opposite the cell's origin
    mesh.geometry.x[node, 2] += 1e-6 * 0.005  # 1e-6 of the smallest edge
    assert 1e-7 < quadrature.affine_offset(mesh) < 1e-5
    tets = box_mesh(0.1, 0.02, 0.01, [6, 2, 2], cell=dolfinx.mesh.CellType.tetrahedron)
    assert quadrature.affine_offset(tets.mesh) == 0.0  # degree-1 simplices: affine


def moved_node_decision() -> list:
    """Every rank's offsets for a block whose one mid-edge node (rank 0's) is moved."""
    comm = MPI.COMM_WORLD
    msh = Path(sys.argv[1])
    cmesh = read_mesh(msh, comm)
    mesh = cmesh.mesh
    straight = quadrature.affine_offset(mesh)
    if comm.rank == 0:
        mesh.geometry.x[mesh.geometry.dofmaps[0][0, 9], 1] += 1e-7  # 1e-5 of the edge
    curved = quadrature.affine_offset(mesh)
    return comm.gather({"rank": comm.rank, "straight": straight, "curved": curved,
                        "cells": mesh.topology.index_map(3).size_local}, root=0)


@pytest.mark.mpi
def test_the_decision_is_collective(tmp_path):
    msh = tmp_path / "block.msh"
    block.build(msh, element_size=0.01)
    script = tmp_path / "check.py"
    here = Path(__file__).resolve().parent
    script.write_text(
        f"import sys; sys.path[:0] = [{str(here)!r}, {str(here.parents[1])!r}]\n"
        "import json\n"
        f"from {Path(__file__).stem} import moved_node_decision\n"
        "found = moved_node_decision()\n"
        "if found: print(json.dumps(found))\n")
    res = subprocess.run([str(Path(sys.executable).parent / "mpiexec"), "-n", "2",
                          sys.executable, str(script), str(msh)], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    found = json.loads(res.stdout.strip().splitlines()[-1])
    assert sorted(f["rank"] for f in found) == [0, 1] and min(f["cells"] for f in found) > 0
    assert all(f["straight"] < 1e-13 for f in found)
    assert all(f["curved"] == found[0]["curved"] > 1e-6 for f in found)  # rank 1 sees it too
