"""CAD front end: STEP/BREP made on the fly with gmsh OCC, meshed and checked against geometry.

Every reference value is analytic (areas, centroids, normals, volumes, the sagitta of an arc)
or a known invariant (unit conversion, cache identity); none comes from a previous run.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import gmsh
import numpy as np
import pytest

from meshes.cad import (
    CadError,
    FaceAtPoint,
    FacesColoured,
    FacesInPlane,
    FacesNamed,
    Interface,
    InterfaceRefinement,
    cad_mesh_key,
    mesh_cad,
    mesh_cad_cached,
)
from meshes.cad_gmsh import gmsh_session
from meshes.cad_select import select_interfaces

MM = 1e-3
TOL = 1e-6 * MM  # selection tolerance, metres

# ---------------------------------------------------------------- CAD files built with gmsh OCC


def _write_cad(path: Path, build) -> Path:
    """Build a model (coordinates in mm) with gmsh OCC and export it (STEP header: mm)."""
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("cad")
        build(gmsh.model.occ)
        gmsh.model.occ.synchronize()
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return path


# bar: 100 × 10 × 10 mm along x
BAR = (100.0, 10.0, 10.0)


def _bar(occ):
    occ.addBox(0, 0, 0, *BAR)


# bracket: leg A along x (0..60 × 0..8 × 0..20), leg B along y (0..8 × 0..50 × 0..20),
# a hole of radius 4 through leg A (along y) at x = 40, z = 10
BRACKET = {"a": 60.0, "b": 50.0, "t": 8.0, "w": 20.0, "r": 4.0, "xc": 40.0}


def _bracket(occ):
    a, b, t, w, r, xc = (BRACKET[k] for k in ("a", "b", "t", "w", "r", "xc"))
    leg_a = occ.addBox(0, 0, 0, a, t, w)
    leg_b = occ.addBox(0, 0, 0, t, b, w)
    fused, _ = occ.fuse([(3, leg_a)], [(3, leg_b)])
    hole = occ.addCylinder(xc, -1, w / 2, 0, t + 2, 0, r)
    occ.cut(fused, [(3, hole)])


def _bracket_volume_m3() -> float:
    a, b, t, w, r = (BRACKET[k] for k in ("a", "b", "t", "w", "r"))
    return (a * t * w + (b - t) * t * w - math.pi * r**2 * t) * MM**3


# curved end: a 80 × 20 × 10 mm bar whose end at x = 80 is a cylindrical arc of radius R
# (axis along z through x = 80 − R, y = 10), i.e. a truly curved interface
ARC = {"length": 80.0, "b": 20.0, "h": 10.0, "R": 30.0}


def _arc_bar(occ):
    L, b, h, R = (ARC[k] for k in ("length", "b", "h", "R"))
    box = occ.addBox(0, 0, 0, L + 5, b, h)
    cyl = occ.addCylinder(L - R, b / 2, -1, 0, 0, h + 2, R)
    lens, _ = occ.intersect([(3, box)], [(3, cyl)])  # x from about L − 2R to L, arc end at L
    occ.fuse(lens, [(3, occ.addBox(0, 0, 0, L - R, b, h))])  # planar end at x = 0


def _arc_geometry():
    """Analytic area, centroid x and planarity of the arc end face (in m)."""
    b, h, R = (ARC[k] * MM for k in ("b", "h", "R"))
    alpha = math.asin(b / 2 / R)
    x_centre = ARC["length"] * MM - R
    x_mean = x_centre + R * math.sin(alpha) / alpha  # centroid of the arc (uniform in θ)
    area = 2 * alpha * R * h
    deviation = max(x_centre + R - x_mean, x_mean - (x_centre + R * math.cos(alpha)))
    return area, x_mean, deviation / math.sqrt(area)


def _fork(occ):
    """A bar whose end x = 100 is split by a slot into two disjoint faces (a clevis)."""
    bar = occ.addBox(0, 0, 0, *BAR)
    slot = occ.addBox(90, 4, -1, 11, 2, 12)
    occ.cut([(3, bar)], [(3, slot)])


def _two_blocks(occ):
    """Two touching 50 × 10 × 10 mm blocks (two solids, one shared face at x = 50)."""
    occ.addBox(0, 0, 0, 50, 10, 10)
    occ.addBox(50, 0, 0, 50, 10, 10)


def _bar_ends():
    """Interfaces p, q on the two end faces of the bar (in m)."""
    L, b, h = (x * MM for x in BAR)
    return {
        "p": FaceAtPoint((0.0, b / 2, h / 2), TOL),
        "q": FacesInPlane((L, 0.0, 0.0), (1.0, 0.0, 0.0), TOL),
    }


@pytest.fixture(scope="module")
def cad_dir(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("cad")
    _write_cad(d / "bar.step", _bar)
    _write_cad(d / "bar.brep", _bar)
    _write_cad(d / "bracket.step", _bracket)
    _write_cad(d / "arc.step", _arc_bar)
    _write_cad(d / "fork.step", _fork)
    _write_cad(d / "blocks.step", _two_blocks)
    _write_cad(d / "bar.igs", _bar)
    return d


# ---------------------------------------------------------------- geometry and unit conversion


def test_bar_in_mm_volume_in_cubic_metres(cad_dir, tmp_path):
    res = mesh_cad(
        cad_dir / "bar.step",
        unit="mm",
        size=4 * MM,
        interfaces=_bar_ends(),
        out=tmp_path / "bar.msh",
    )
    exact = math.prod(BAR) * MM**3  # 1e-5 m³
    assert res.unit == "mm"
    assert res.cad_volume == pytest.approx(exact, rel=1e-9)
    assert res.mesh_volume == pytest.approx(exact, rel=1e-9)  # flat faces: exact up to round-off
    for name, x, n in (("p", 0.0, -1.0), ("q", BAR[0] * MM, 1.0)):
        r = res.interfaces[name]
        assert r.area == pytest.approx(BAR[1] * BAR[2] * MM**2, rel=1e-9)
        assert r.mesh_area == pytest.approx(r.area, rel=1e-9)
        np.testing.assert_allclose(r.centroid, (x, 5 * MM, 5 * MM), atol=1e-12)
        np.testing.assert_allclose(r.normal, (n, 0.0, 0.0), atol=1e-9)
        assert r.planarity < 1e-9
    assert res.quality.min_sj > 0.0 and res.quality.n_elements == res.solids[0].n_elements


def test_brep_needs_a_unit_and_scales_like_step(cad_dir, tmp_path):
    with pytest.raises(CadError, match="BREP file carries no length unit"):
        mesh_cad(cad_dir / "bar.brep", size=4 * MM, interfaces=_bar_ends(), out=tmp_path / "x.msh")
    res = mesh_cad(
        cad_dir / "bar.brep",
        unit="mm",
        size=4 * MM,
        interfaces=_bar_ends(),
        out=tmp_path / "bar.msh",
    )
    assert res.cad_volume == pytest.approx(math.prod(BAR) * MM**3, rel=1e-9)
    # the same numbers read as centimetres are 10³ times the volume
    res_cm = mesh_cad(
        cad_dir / "bar.brep",
        unit="cm",
        size=40 * MM,
        interfaces={
            "p": FaceAtPoint((0.0, 0.05, 0.05), 1e-8),
            "q": FaceAtPoint((1.0, 0.05, 0.05), 1e-8),
        },
        out=tmp_path / "bar_cm.msh",
    )
    assert res_cm.cad_volume == pytest.approx(1e3 * res.cad_volume, rel=1e-9)


def test_iges_faces_are_healed_into_a_solid(cad_dir, tmp_path):
    # gmsh exports the box to IGES as six trimmed surfaces: healing sews them into one solid
    res = mesh_cad(
        cad_dir / "bar.igs", size=4 * MM, interfaces=_bar_ends(), out=tmp_path / "bar.msh"
    )
    assert res.unit == "mm"  # read from the IGES global section (unit flag 2)
    assert res.cad_volume == pytest.approx(math.prod(BAR) * MM**3, rel=1e-9)
    assert res.mesh_volume == pytest.approx(res.cad_volume, rel=1e-9)
    with pytest.raises(CadError, match="no solid found"):
        mesh_cad(
            cad_dir / "bar.igs",
            size=4 * MM,
            interfaces=_bar_ends(),
            out=tmp_path / "x.msh",
            heal=False,
        )
    with pytest.raises(CadError, match=r"unit='in' given but the IGES header declares 'mm'"):
        mesh_cad(
            cad_dir / "bar.igs",
            unit="in",
            size=4 * MM,
            interfaces=_bar_ends(),
            out=tmp_path / "x.msh",
        )


def test_step_unit_must_agree_with_header(cad_dir, tmp_path):
    with pytest.raises(CadError, match=r"unit='m' given but the STEP header declares 'mm'"):
        mesh_cad(
            cad_dir / "bar.step",
            unit="m",
            size=4 * MM,
            interfaces=_bar_ends(),
            out=tmp_path / "x.msh",
        )
    with pytest.raises(CadError, match="unknown unit 'furlong'"):
        mesh_cad(
            cad_dir / "bar.step",
            unit="furlong",
            size=4 * MM,
            interfaces=_bar_ends(),
            out=tmp_path / "x.msh",
        )


def test_bracket_with_hole(cad_dir, tmp_path):
    a, b, t, w = (BRACKET[k] * MM for k in ("a", "b", "t", "w"))
    res = mesh_cad(
        cad_dir / "bracket.step",
        size=4 * MM,
        out=tmp_path / "bracket.msh",
        interfaces={
            "p": FaceAtPoint((a, t / 2, w / 2), TOL),
            "q": FacesInPlane((0.0, b, 0.0), (0.0, 1.0, 0.0), TOL),
        },
    )
    assert res.cad_volume == pytest.approx(_bracket_volume_m3(), rel=1e-9)
    # P2 elements follow the hole closely: the volume error is far below the hole's share (3 %)
    assert res.mesh_volume == pytest.approx(_bracket_volume_m3(), rel=1e-4)
    p, q = res.interfaces["p"], res.interfaces["q"]
    assert p.area == pytest.approx(t * w, rel=1e-9) and q.area == pytest.approx(t * w, rel=1e-9)
    np.testing.assert_allclose(p.centroid, (a, t / 2, w / 2), atol=1e-12)
    np.testing.assert_allclose(q.centroid, (t / 2, b, w / 2), atol=1e-12)
    np.testing.assert_allclose(p.normal, (1, 0, 0), atol=1e-9)
    np.testing.assert_allclose(q.normal, (0, 1, 0), atol=1e-9)
    assert res.quality.n_poor == 0 and 0.0 < res.quality.min_sicn <= res.quality.mean_sicn


def test_curved_interface_is_measured_and_refused_for_warping(cad_dir, tmp_path):
    area, x_mean, planarity = _arc_geometry()
    L, b, h = (ARC[k] * MM for k in ("length", "b", "h"))
    at_tip = FaceAtPoint((L, b / 2, h / 2), TOL)
    p = FaceAtPoint((0.0, b / 2, h / 2), TOL)
    res = mesh_cad(
        cad_dir / "arc.step",
        size=4 * MM,
        out=tmp_path / "arc.msh",
        interfaces={"p": Interface(p, warping=True), "q": at_tip},
    )
    q = res.interfaces["q"]
    assert q.area == pytest.approx(area, rel=1e-9)
    np.testing.assert_allclose(q.centroid, (x_mean, b / 2, h / 2), atol=1e-9)
    np.testing.assert_allclose(q.normal, (1, 0, 0), atol=1e-9)
    # the largest deviation is at the arc ends, which are sampled exactly (boundary curves)
    assert q.planarity == pytest.approx(planarity, rel=1e-6)
    assert res.interfaces["p"].planarity < 1e-9  # the planar end passes the warping check
    with pytest.raises(CadError, match=r"interface 'q' \(faces \[\d+\]\) is curved"):
        mesh_cad(
            cad_dir / "arc.step",
            size=4 * MM,
            out=tmp_path / "x.msh",
            interfaces={"p": p, "q": Interface(at_tip, warping=True)},
        )


# ---------------------------------------------------------------- refusals


@pytest.mark.parametrize(
    ("interfaces", "message"),
    [
        ({"p": FaceAtPoint((0.05, 0.05, 0.05), TOL)}, "exactly 'p' and 'q'"),
        (
            {
                "p": FaceAtPoint((-0.01, 0.005, 0.005), TOL),
                "q": FaceAtPoint((0.1, 0.005, 0.005), TOL),
            },
            r"interface 'p': no face found for FaceAtPoint",
        ),
        (
            {
                "p": FaceAtPoint((0.0, 0.005, 0.005), TOL),
                "q": FaceAtPoint((0.0, 0.004, 0.005), TOL),
            },
            r"'p' and 'q' share face\(s\)",
        ),
        (
            {"p": FaceAtPoint((0.0, 0.005, 0.005), TOL), "q": FaceAtPoint((0.05, 0.0, 0.005), TOL)},
            r"'p' \(faces \[\d+\]\) and 'q' \(faces \[\d+\]\) touch along",
        ),
        (
            {"p": FacesColoured((255, 0, 0)), "q": FaceAtPoint((0.1, 0.005, 0.005), TOL)},
            r"interface 'p': no face found for FacesColoured",
        ),
    ],
)
def test_bad_bar_selections_raise(cad_dir, tmp_path, interfaces, message):
    with pytest.raises(CadError, match=message):
        mesh_cad(cad_dir / "bar.step", size=4 * MM, interfaces=interfaces, out=tmp_path / "x.msh")


def test_disjoint_faces_raise(cad_dir, tmp_path):
    ends = {
        "p": FaceAtPoint((0.0, 0.005, 0.005), TOL),
        "q": FacesInPlane((0.1, 0.0, 0.0), (1.0, 0.0, 0.0), TOL),
    }
    with pytest.raises(CadError, match=r"interface 'q': .* selects 2 disjoint sets of faces"):
        mesh_cad(cad_dir / "fork.step", size=4 * MM, interfaces=ends, out=tmp_path / "x.msh")


def test_face_between_two_solids_raises(cad_dir, tmp_path):
    inner = FacesInPlane((0.05, 0, 0), (1, 0, 0), TOL)  # the shared face of the two blocks
    with pytest.raises(CadError, match=r"interface 'q': face\(s\) \[\d+\] lie between two"):
        mesh_cad(
            cad_dir / "blocks.step",
            size=4 * MM,
            out=tmp_path / "x.msh",
            interfaces={"p": _bar_ends()["p"], "q": inner},
        )


def test_bad_options_raise(cad_dir, tmp_path):
    with pytest.raises(CadError, match="exactly one of size="):
        mesh_cad(cad_dir / "bar.step", interfaces=_bar_ends(), out=tmp_path / "x.msh")
    with pytest.raises(CadError, match="no such CAD file"):
        mesh_cad(tmp_path / "none.step", size=1.0, interfaces=_bar_ends(), out=tmp_path / "x")
    with pytest.raises(CadError, match=r"unknown CAD format '\.stl'"):
        (tmp_path / "part.stl").write_text("solid\n")
        mesh_cad(tmp_path / "part.stl", size=1.0, interfaces=_bar_ends(), out=tmp_path / "x")
    with pytest.raises(CadError, match="cell must be one of"):
        mesh_cad(cad_dir / "bar.step", size=1.0, cell="prism", interfaces={}, out=tmp_path / "x")
    with pytest.raises(CadError, match="refine_near_interfaces needs cell='tet'"):
        mesh_cad(
            cad_dir / "bar.step",
            size=1.0,
            cell="hex",
            refine_near_interfaces=0.5,
            interfaces={},
            out=tmp_path / "x",
        )
    with pytest.raises(CadError, match=r"ratio must lie in \(0, 1\]"):
        InterfaceRefinement(ratio=1.5)


# ---------------------------------------------------------------- selection by colour and name


def _colour_first_face(step: Path, out: Path, rgb=(1.0, 0.0, 0.0)) -> Path:
    """Append an AP214 surface colour to the first ADVANCED_FACE of a STEP file."""
    text = step.read_text()
    face = re.search(r"#(\d+) = ADVANCED_FACE", text).group(1)
    context = re.search(r"#(\d+) = \( GEOMETRIC_REPRESENTATION_CONTEXT\(3\)", text).group(1)
    n = max(int(k) for k in re.findall(r"#(\d+) =", text)) + 1
    i = list(range(n, n + 9))
    block = (
        f"#{i[0]} = MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION('',(#{i[1]}),"
        f"#{context});\n#{i[1]} = STYLED_ITEM('color',(#{i[2]}),#{face});\n"
        f"#{i[2]} = PRESENTATION_STYLE_ASSIGNMENT((#{i[3]}));\n"
        f"#{i[3]} = SURFACE_STYLE_USAGE(.BOTH.,#{i[4]});\n"
        f"#{i[4]} = SURFACE_SIDE_STYLE('',(#{i[5]}));\n"
        f"#{i[5]} = SURFACE_STYLE_FILL_AREA(#{i[6]});\n"
        f"#{i[6]} = FILL_AREA_STYLE('',(#{i[7]}));\n"
        f"#{i[7]} = FILL_AREA_STYLE_COLOUR('',#{i[8]});\n"
        f"#{i[8]} = COLOUR_RGB('',{rgb[0]:.1f},{rgb[1]:.1f},{rgb[2]:.1f});\n"
    )
    end = text.rindex("ENDSEC;")
    out.write_text(text[:end] + block + text[end:])
    return out


def test_select_by_cad_colour(cad_dir, tmp_path):
    step = _colour_first_face(cad_dir / "bar.step", tmp_path / "coloured.step")
    res = mesh_cad(
        step,
        size=4 * MM,
        out=tmp_path / "c.msh",
        interfaces={"p": FacesColoured((255, 0, 0)), "q": FaceAtPoint((0.1, 0.005, 0.005), TOL)},
    )
    # gmsh's first face of a box is x = 0
    np.testing.assert_allclose(res.interfaces["p"].centroid, (0.0, 0.005, 0.005), atol=1e-12)
    np.testing.assert_allclose(res.interfaces["p"].normal, (-1, 0, 0), atol=1e-9)


def test_select_by_entity_name():
    # gmsh reads no face labels from STEP; names set in the gmsh model exercise the same path
    with gmsh_session({}):
        gmsh.model.occ.addBox(0, 0, 0, 0.1, 0.01, 0.01)
        gmsh.model.occ.synchronize()
        x = {t: gmsh.model.occ.getCenterOfMass(2, t)[0] for _, t in gmsh.model.getEntities(2)}
        left, right = min(x, key=x.get), max(x, key=x.get)
        gmsh.model.setEntityName(2, left, "Shapes/Bar/p_face")
        gmsh.model.setEntityName(2, right, "Shapes/Bar/q_face")
        chosen = select_interfaces({"p": FacesNamed("p_face"), "q": FacesNamed("*/q_*")})
        with pytest.raises(CadError, match="no face found for FacesNamed"):
            select_interfaces({"p": FacesNamed("p_face"), "q": FacesNamed("r_face")})
    assert chosen["p"].faces == (left,) and chosen["q"].faces == (right,)
    assert chosen["q"].area == pytest.approx(1e-4, rel=1e-12)


# ---------------------------------------------------------------- sizing, refinement, materials


def test_target_dofs_within_30_percent(cad_dir, tmp_path):
    target = 20_000
    res = mesh_cad(
        cad_dir / "bracket.step",
        target_dofs=target,
        out=tmp_path / "b.msh",
        interfaces={
            "p": FaceAtPoint((0.06, 0.004, 0.01), TOL),
            "q": FaceAtPoint((0.004, 0.05, 0.01), TOL),
        },
    )
    assert abs(res.n_dofs / target - 1.0) < 0.3
    assert res.n_dofs == 3 * res.n_nodes and res.iterations[-1] == (res.size, res.n_dofs)


def test_hexahedra_where_the_geometry_allows(cad_dir, tmp_path):
    # two 50 × 10 × 10 mm blocks at size 4 mm: 13 + 13 divisions along x, 3 along y and z;
    # 27-node hexahedra have (2·26 + 1)(2·3 + 1)(2·3 + 1) nodes on the conforming grid
    res = mesh_cad(
        cad_dir / "blocks.step",
        size=4 * MM,
        cell="hex",
        interfaces=_bar_ends(),
        out=tmp_path / "h.msh",
    )
    assert res.n_nodes == 53 * 7 * 7
    assert res.quality.n_elements == 26 * 3 * 3
    assert res.mesh_volume == pytest.approx(1e-5, rel=1e-9)
    assert res.interfaces["p"].n_facets == 3 * 3  # quadrilaterals on the end face
    assert res.interfaces["q"].mesh_area == pytest.approx(1e-4, rel=1e-9)
    assert res.quality.min_sicn == pytest.approx(1.0, abs=0.2)  # near-cubic bricks
    with pytest.raises(CadError, match=r"solid 0 .* has 9 faces"):
        mesh_cad(
            cad_dir / "bracket.step",
            size=4 * MM,
            cell="hex",
            out=tmp_path / "x.msh",
            interfaces={
                "p": FaceAtPoint((0.06, 0.004, 0.01), TOL),
                "q": FaceAtPoint((0.004, 0.05, 0.01), TOL),
            },
        )


def test_refinement_near_interfaces(cad_dir, tmp_path):
    ratio = 0.5
    plain = mesh_cad(
        cad_dir / "bar.step", size=2.5 * MM, interfaces=_bar_ends(), out=tmp_path / "a.msh"
    )
    fine = mesh_cad(
        cad_dir / "bar.step",
        size=2.5 * MM,
        interfaces=_bar_ends(),
        refine_near_interfaces=InterfaceRefinement(ratio, distance=10 * MM),
        out=tmp_path / "b.msh",
    )
    # triangles on a face scale as size⁻²: 1/ratio² = 4 times as many on p and q
    for name in ("p", "q"):
        gain = fine.interfaces[name].n_facets / plain.interfaces[name].n_facets
        assert 2.5 < gain < 6.0
    # while the refinement stays local (much less than 1/ratio³ = 8 times the nodes)
    assert fine.n_nodes < 3.0 * plain.n_nodes
    assert fine.mesh_volume == pytest.approx(plain.mesh_volume, rel=1e-9)


def test_materials_per_solid(cad_dir, tmp_path):
    ends = _bar_ends()
    res = mesh_cad(
        cad_dir / "blocks.step",
        size=4 * MM,
        interfaces=ends,
        out=tmp_path / "m.msh",
        materials={0: "steel", 1: "aluminium"},
    )
    assert [s.group for s in res.solids] == ["steel", "aluminium"]
    for s in res.solids:
        assert s.cad_volume == pytest.approx(5e-6, rel=1e-9)
        assert s.mesh_volume == pytest.approx(5e-6, rel=1e-9)
    with pytest.raises(CadError, match=r"solid\(s\) \[1\] have no material"):
        mesh_cad(
            cad_dir / "blocks.step",
            size=4 * MM,
            interfaces=ends,
            out=tmp_path / "x.msh",
            materials={0: "steel"},
        )
    with pytest.raises(CadError, match="materials: 7 matches no solid"):
        mesh_cad(
            cad_dir / "blocks.step",
            size=4 * MM,
            interfaces=ends,
            out=tmp_path / "x.msh",
            materials={7: "steel"},
        )


def test_interface_made_of_several_faces(cad_dir, tmp_path):
    # the two blocks' faces y = 0 share the edge x = 50 mm: one connected interface of two faces
    res = mesh_cad(
        cad_dir / "blocks.step",
        size=4 * MM,
        out=tmp_path / "m.msh",
        interfaces={
            "p": FacesInPlane((0, 0, 0), (0, 1, 0), TOL),
            "q": FacesInPlane((0, 0.01, 0), (0, 1, 0), TOL),
        },
    )
    for name, y, n in (("p", 0.0, -1.0), ("q", 0.01, 1.0)):
        r = res.interfaces[name]
        assert len(r.faces) == 2
        assert r.area == pytest.approx(100 * 10 * MM**2, rel=1e-9)
        np.testing.assert_allclose(r.centroid, (0.05, y, 0.005), atol=1e-12)
        np.testing.assert_allclose(r.normal, (0, n, 0), atol=1e-9)


def test_materials_by_cad_name(cad_dir, tmp_path):
    text = (cad_dir / "blocks.step").read_text()
    for k, name in ((1, "Left block"), (2, "Right block")):
        text = re.sub(rf"'Open CASCADE STEP translator [\d.]+ \d+\.{k}'", f"'{name}'", text)
    (tmp_path / "named.step").write_text(text)
    res = mesh_cad(
        tmp_path / "named.step",
        size=4 * MM,
        interfaces=_bar_ends(),
        out=tmp_path / "m.msh",
        materials={"Right block": "aluminium", 0: "steel"},
    )
    by_group = {s.group: s for s in res.solids}
    assert by_group["steel"].cad_name.endswith("Left block")
    assert by_group["aluminium"].cad_name.endswith("Right block")


def test_overlapping_solids_raise(tmp_path):
    def overlapping(occ):
        occ.addBox(0, 0, 0, 60, 10, 10)
        occ.addBox(40, 0, 0, 60, 10, 10)

    step = _write_cad(tmp_path / "overlap.step", overlapping)
    with pytest.raises(CadError, match="solids 0 and 1 overlap"):
        mesh_cad(step, size=4 * MM, interfaces=_bar_ends(), out=tmp_path / "x.msh")


def test_caller_gmsh_state_is_restored(cad_dir, tmp_path):
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("mine")
        before = {
            k: gmsh.option.getNumber(k)
            for k in ("Mesh.MeshSizeMax", "Mesh.SaveAll", "Mesh.ElementOrder")
        }
        mesh_cad(
            cad_dir / "bar.step", size=4 * MM, interfaces=_bar_ends(), out=tmp_path / "bar.msh"
        )
        after = {k: gmsh.option.getNumber(k) for k in before}
        assert gmsh.isInitialized() and gmsh.model.getCurrent() == "mine"
    finally:
        gmsh.finalize()
    assert after == before


def test_msh_file_groups(cad_dir, tmp_path):
    res = mesh_cad(
        cad_dir / "blocks.step",
        size=4 * MM,
        interfaces=_bar_ends(),
        out=tmp_path / "m.msh",
        materials={0: "steel", 1: "steel"},
    )
    text = Path(res.msh).read_text()
    assert text.startswith("$MeshFormat\n4.1 0 8")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(res.msh)
        groups = {
            gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()
        }
        types = {int(e) for e in gmsh.model.mesh.getElementTypes(3)}
    finally:
        gmsh.finalize()
    assert groups == {"p": (2, 1), "q": (2, 2), "steel": (3, 1)}
    assert types == {11}  # 10-node (quadratic) tetrahedra only


# ---------------------------------------------------------------- content hash and cache


def test_cache_reuses_unchanged_input(cad_dir, tmp_path):
    options = {"size": 4 * MM, "interfaces": _bar_ends()}
    first = mesh_cad_cached(cad_dir / "bar.step", cache_dir=tmp_path / "cache", **options)
    again = mesh_cad_cached(
        cad_dir / "bar.step", cache_dir=tmp_path / "cache", out=tmp_path / "copy.msh", **options
    )
    assert not first.cached and again.cached
    assert Path(again.msh).read_bytes() == Path(first.msh).read_bytes()
    assert again.interfaces == first.interfaces and again.n_dofs == first.n_dofs
    key = cad_mesh_key(cad_dir / "bar.step", options)
    assert Path(first.msh).name == f"{key}.msh"
    assert cad_mesh_key(cad_dir / "bar.step", {**options, "size": 5 * MM}) != key
    assert cad_mesh_key(cad_dir / "bracket.step", options) != key
    assert json.loads(json.dumps(first.to_dict()))["interfaces"]["q"]["name"] == "q"


# ---------------------------------------------------------------- DOLFINx and MPI


@pytest.mark.petsc
@pytest.mark.parametrize(("part", "cell"), [("bracket.step", "tet"), ("blocks.step", "hex")])
def test_msh_loads_in_dolfinx_with_facet_tags(cad_dir, tmp_path, part, cell):
    import dolfinx_solver  # noqa: F401  (must precede dolfinx)
    from mpi4py import MPI

    import dolfinx
    import ufl

    ends = {
        "bracket.step": {
            "p": FaceAtPoint((0.06, 0.004, 0.01), TOL),
            "q": FaceAtPoint((0.004, 0.05, 0.01), TOL),
        },
        "blocks.step": _bar_ends(),
    }[part]
    res = mesh_cad(
        cad_dir / part,
        size=5 * MM,
        cell=cell,
        out=tmp_path / "b.msh",
        comm=MPI.COMM_SELF,
        interfaces=ends,
    )
    data = dolfinx.io.gmsh.read_from_msh(res.msh, MPI.COMM_SELF, 0, gdim=3)
    assert data.physical_groups["p"] == (2, 1) and data.physical_groups["q"] == (2, 2)
    ds = ufl.Measure("ds", domain=data.mesh, subdomain_data=data.facet_tags)
    for name, tag in (("p", 1), ("q", 2)):
        area = dolfinx.fem.assemble_scalar(dolfinx.fem.form(1.0 * ds(tag)))
        assert area == pytest.approx(res.interfaces[name].area, rel=1e-9)
        assert np.count_nonzero(data.facet_tags.values == tag) == res.interfaces[name].n_facets
    volume = dolfinx.fem.assemble_scalar(dolfinx.fem.form(1.0 * ufl.dx(domain=data.mesh)))
    assert volume == pytest.approx(res.mesh_volume, rel=1e-9)
    assert data.mesh.geometry.x.shape[0] == res.n_nodes  # P2 geometry: every gmsh node


_MPI_SCRIPT = """
import sys
from mpi4py import MPI
from meshes.cad import CadError, FaceAtPoint, mesh_cad
step, out = sys.argv[1], sys.argv[2]
ends = {"p": FaceAtPoint((0.0, 0.005, 0.005), 1e-9), "q": FaceAtPoint((0.1, 0.005, 0.005), 1e-9)}
res = mesh_cad(step, size=0.004, interfaces=ends, out=out)
try:
    mesh_cad(step, size=0.004, out=out, interfaces={**ends, "q": ends["p"]})
    err = "none"
except CadError as exc:
    err = "CadError"
with open(f"{out}.rank{MPI.COMM_WORLD.rank}", "w") as f:
    f.write(f"{res.n_dofs} {err}")
"""


@pytest.mark.mpi
def test_collective_call_under_mpiexec(cad_dir, tmp_path):
    mpiexec = Path(sys.executable).parent / "mpiexec"
    script = tmp_path / "run.py"
    script.write_text(_MPI_SCRIPT)
    run = subprocess.run(
        [
            str(mpiexec),
            "-n",
            "2",
            sys.executable,
            str(script),
            str(cad_dir / "bar.step"),
            str(tmp_path / "bar.msh"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    seen = [(tmp_path / f"bar.msh.rank{r}").read_text().split() for r in (0, 1)]
    assert seen[0] == seen[1] and seen[0][1] == "CadError"  # same report, same error
    assert int(seen[0][0]) > 0 and (tmp_path / "bar.msh").is_file()
