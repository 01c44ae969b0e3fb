"""Mesh builders: groups, analytic volumes and areas, and DOLFINx reading (serial, 2 ranks)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("gmsh")

from dynamics.exceptions import MeshError
from meshes import block, sheet_flexure
from meshes.__main__ import main as cli_main

REL = 1e-9  # meshes of flat faces are exact; Gauss quadrature leaves round-off only

# ---------------------------------------------------------------- builders and analytic values


def _block_tet(path: Path):
    l, h, t = 0.25, 0.04, 0.02  # noqa: E741 (the paper's symbols)
    info = block.build(path, l=l, h=h, t=t, element_size=0.02)
    expected = {"solid": l * h * t, "p": h * t, "q": h * t}
    return info, expected


def _block_hex_sections(path: Path):
    l, h, t, n = 0.3, 0.05, 0.01, 3  # noqa: E741
    info = block.build(path, l=l, h=h, t=t, cell="hex", divisions=(6, 2, 3), n_sections=n)
    expected = {f"sec_{k}": l * h * t / n for k in (1, 2, 3)}
    expected.update(p=h * t, q=h * t, cut_1=h * t, cut_2=h * t)
    return info, expected


def _flexure_coarse(path: Path):
    l, h, t = 0.04, 0.04, 0.32e-3  # noqa: E741
    info = sheet_flexure.build(path, element_size=5e-3, n_thickness=2)
    expected = {f"seg_{k}": l * h * t / 4 for k in (1, 2, 3, 4)}
    expected.update({"p": h * t, "q": h * t} | {f"cut_{k}": h * t for k in (1, 2, 3)})
    return info, expected


CASES = {
    "block_tet": _block_tet,
    "block_hex_sections": _block_hex_sections,
    "flexure_coarse": _flexure_coarse,
}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    return {name: make(folder / f"{name}.msh") for name, make in CASES.items()}


@pytest.mark.parametrize("name", list(CASES))
def test_groups_and_measures_match_analytic(built, name):
    info, expected = built[name]
    assert set(info.groups) == set(expected)
    for group, value in expected.items():
        assert info.measures[group] == pytest.approx(value, rel=REL), group
    volume = sum(v for g, v in expected.items() if info.groups[g][0] == 3)
    assert info.volume == pytest.approx(volume, rel=REL)
    assert info.order == 2
    assert info.path.is_file()


def test_block_hex_is_structured_with_27_node_cells(built):
    info, _ = built["block_hex_sections"]
    assert (info.cell_type, info.nodes_per_cell, info.num_cells) == ("hexahedron", 27, 6 * 2 * 3)
    # 27-node hexahedra: (2 n + 1) nodes per direction.
    assert info.num_nodes == 13 * 5 * 7
    bbox = [*info.bbox[0], *info.bbox[1]]
    assert bbox == pytest.approx([0.0, -0.005, -0.025, 0.3, 0.005, 0.025], abs=1e-12)


def test_block_stable_tags(built):
    info, _ = built["block_hex_sections"]
    assert info.tag("p") == 101 and info.tag("q") == 102
    assert info.tag("cut_2") == 202 and info.tag("sec_3") == 3
    with pytest.raises(KeyError, match="solid"):
        info.tag("solid")


def test_block_tet_refines_with_element_size(tmp_path):
    coarse = block.build(tmp_path / "c.msh", element_size=0.01)
    fine = block.build(tmp_path / "f.msh", element_size=0.005)
    assert (coarse.cell_type, coarse.nodes_per_cell) == ("tetrahedron", 10)
    # Halving the size multiplies the cell count by about 2³.
    assert 5 < fine.num_cells / coarse.num_cells < 12


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"l": -1.0}, "l must be positive"),
        ({"element_size": 0.0}, "element_size"),
        ({"cell": "hex", "divisions": (5, 1, 1), "n_sections": 2}, "multiple of n_sections"),
    ],
)
def test_block_refuses_bad_parameters(tmp_path, kwargs, match):
    with pytest.raises(MeshError, match=match):
        block.build(tmp_path / "bad.msh", **kwargs)


def test_flexure_segment_is_the_papers_quarter(tmp_path):
    # Sect. 5.1: a quarter of the flexure, 1600 bricks of 1 mm x 1 mm, 4 through the thickness.
    info = sheet_flexure.build(tmp_path / "quarter.msh", segment=True)
    assert info.num_cells == 1600 == 10 * 40 * 4
    assert info.num_nodes == 21 * 81 * 9
    assert set(info.groups) == {"solid", "p", "q"}
    assert info.volume == pytest.approx(0.01 * 0.04 * 0.32e-3, rel=REL)
    assert info.bbox[1][0] == pytest.approx(0.01, abs=1e-12)


def test_flexure_refuses_one_element_through_thickness(tmp_path):
    with pytest.raises(MeshError, match="n_thickness"):
        sheet_flexure.build(tmp_path / "bad.msh", n_thickness=1)


def test_cli_writes_the_mesh(tmp_path, capsys):
    out = tmp_path / "cli.msh"
    argv = ["block", "--out", str(out), "--cell", "hex", "--divisions", "2", "1", "1"]
    assert cli_main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["num_cells"] == 2 and out.is_file()
    assert summary["measures"]["p"] == pytest.approx(0.04 * 0.02, rel=REL)


# ---------------------------------------------------------------- DOLFINx


@pytest.mark.petsc
@pytest.mark.parametrize("name", list(CASES))
def test_dolfinx_reads_groups_serial(built, name):
    from meshes import dolfinx_io

    info, expected = built[name]
    data = dolfinx_io.load(info.path)
    assert data.facet_tags is not None
    assert {"p", "q"} <= set(data.physical_groups)
    measures = dolfinx_io.group_measures(data)
    for group, value in expected.items():
        assert measures[group] == pytest.approx(value, rel=1e-9), group


@pytest.mark.petsc
@pytest.mark.mpi
@pytest.mark.parametrize("name", list(CASES))
def test_dolfinx_reads_groups_on_two_ranks(built, name):
    info, expected = built[name]
    mpiexec = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or "mpiexec"
    command = [mpiexec, "-n", "2", sys.executable, "-m", "meshes.dolfinx_io", str(info.path)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    run = subprocess.run(command, capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["ranks"] == 2 and result["cells"] == info.num_cells
    for group, value in expected.items():
        assert result["groups"][group] == pytest.approx(value, rel=1e-9), group
