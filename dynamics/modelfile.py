"""The TOML model file: node table, element table with property sets, supports, loads, analysis.

In the spirit of SPACAR Light's input (node table, ``[p q]`` element table, property
sets applied to elements), with the unit in every field name.  See
``docs/dynamics.md`` for the full reference; a minimal file::

    [model]
    name = "cantilever"

    [materials.alu]
    E_Pa = 70e9
    G_Pa = 26e9              # or nu = 0.346
    rho_kg_per_m3 = 2700

    [sections.rod]
    shape = "circle"
    diameter_m = 0.01

    [[nodes]]
    name = "root"
    position_m = [0, 0, 0]
    fix = "all"

    [[nodes]]
    name = "tip"
    position_m = [0.5, 0, 0]

    [[elements]]
    type = "beam"
    nodes = ["root", "tip"]
    material = "alu"
    section = "rod"
    count = 4

    [analysis]
    type = "eigen"
    n_modes = 4

Every table is read through the project's TOML kit (:mod:`superelement.tomlkit`):
unknown keys, missing fields and references to undefined nodes, elements or property
sets raise :class:`ModelError` naming the file and the item (``model.toml: elements[2]
(beam): unknown key(s) ['lenght_m']; allowed: [...]``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dynamics.analyses.projection import MODES as PROJECTIONS
from dynamics.api import Mechanism
from dynamics.elements.beam import Material
from dynamics.elements.cross_section import CrossSection, circle, rectangle
from dynamics.model import CosinePulse, Model, Ramp, SmoothStep, TimeFunction
from dynamics.report import default_report_nodes
from superelement.errors import ModelError
from superelement.file import read as read_superelement
from superelement.tomlkit import MISSING, Table, elastic, read_toml

ANALYSES = ("static", "eigen", "sweep", "transient", "campbell")


@dataclass(frozen=True)
class AnalysisSettings:
    """The ``[analysis]`` table.

    Attributes:
        type: "static", "eigen" (about the static equilibrium if loads act, else the
            initial state), "sweep" (eigen at every load step) or "transient".
        load_steps: static load increments from 0 to 1.
        load_factors: explicit load factors in path order instead (e.g. 0.1 … 1 and then
            −0.1 … −1 for a ± sweep: the path passes back through 0).
        n_modes: modes reported.
        sweep_strain: (element name, strain index) whose value is the sweep abscissa
            (e.g. a hinge angle); reported in degrees for hinges.
        t_end_s, h0_s, rtol, atol, natural_atol, rho_inf, projection: transient
            settings (:class:`~dynamics.analyses.transient.TransientSettings`; atol None:
            natural_atol × each coordinate's natural size).
        start_from_equilibrium: transient starts from the static equilibrium of the
            loads at t = 0 (e.g. gravity), else from the initial configuration.
        output: results file stem relative to the model file ("" = none).
        report_nodes: the nodes whose deflection and rotation are printed and written to
            the CSV (None: every node the file names that is not fixed entirely).
        spin_hinge: campbell: the hinge whose axis (through its q node) is the spin axis.
        spin_axis, spin_point_m: campbell: the spin axis and a point of it instead.
        speeds_rad_per_s: campbell: the speeds Ω, in path order.
    """

    type: str = "static"
    load_steps: int = 10
    load_factors: tuple[float, ...] = ()
    n_modes: int = 6
    sweep_strain: tuple[str, int] | None = None
    t_end_s: float = 0.1
    h0_s: float = 1e-4
    rtol: float = 1e-5
    atol: float | None = None
    natural_atol: float = 1e-6
    rho_inf: float = 0.8
    projection: str = "auto"
    start_from_equilibrium: bool = False
    output: str = ""
    report_nodes: tuple[str, ...] | None = None
    spin_hinge: str | None = None
    spin_axis: tuple[float, float, float] | None = None
    spin_point_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    speeds_rad_per_s: tuple[float, ...] = ()

    @property
    def load_path(self) -> int | tuple[float, ...]:
        """What the static solvers take: the explicit factors, or the number of steps."""
        return self.load_factors or self.load_steps


@dataclass(frozen=True)
class ModelFile:
    """A loaded model file: the model, the analysis settings, element names, input files.

    ``report_nodes`` are the nodes whose deflection and rotation the runner reports
    (``[analysis] report_nodes``, default :func:`dynamics.report.default_report_nodes`).
    """

    model: Model
    analysis: AnalysisSettings
    path: Path
    element_names: dict[str, int] = field(default_factory=dict)
    inputs: tuple[Path, ...] = ()
    report_nodes: tuple[str, ...] = ()


# ------------------------------------------------------------------------ loading
def load(path: str | Path) -> ModelFile:
    """Read, validate and build a model file.

    Raises:
        ModelError: the file is missing, not UTF-8 TOML or describes an invalid model.
        SuperelementFileError / SchemaVersionError: a referenced superelement file.
    """
    path = Path(path)
    raw, _ = read_toml(path, error=ModelError, what="model file")
    return build(raw, path)


def _vec(t: Table, key: str, n: int = 3, default=None) -> np.ndarray | None:
    value = t.vector(key, n, default)
    return None if value is None else np.asarray(value, float)


def build(raw: dict, path: Path) -> ModelFile:
    """Build a ModelFile from parsed TOML (``path`` resolves relative file names)."""
    top = Table(raw, origin=str(path), error=ModelError)
    head = top.table("model")
    mech = Mechanism(str(head.get("name", path.stem)))
    gravity = _vec(head, "gravity_m_per_s2", default=(0.0, 0.0, 0.0))
    head.done()
    files = {k: _superelement_path(t, path.parent)
             for k, t in top.named_tables("superelements").items()}
    props = {"materials": {k: _material(t) for k, t in top.named_tables("materials").items()},
             "sections": {k: _section(t) for k, t in top.named_tables("sections").items()},
             "superelements": {k: read_superelement(f) for k, f in files.items()}}
    named: list[str] = []
    for t in top.tables("nodes"):
        named.append(_node(mech, t, props["superelements"]))
    names: dict[str, int] = {}
    for t in top.tables("elements"):
        named += _named_nodes(t.data)
        t.note = str(t.data.get("type", "?"))
        names.update(_element(mech, t, props, names))
    for t in top.tables("loads"):
        t.note = str(t.data.get("type", "?"))
        _load(mech, t, names)
    for t in top.tables("prescribed"):
        mech.prescribe(_element_ref(t, names), t.integer("strain", 0, minimum=0),
                       t.number("amplitude"), _time_function(t))
        t.done()
    if np.any(gravity):
        mech.gravity(gravity)
    analysis = _analysis(top.table("analysis"), names)
    top.done()
    model = mech.build()
    _check_sweep_strain(model, analysis, names, top)
    report = _report_nodes(model, analysis, named, top)
    return ModelFile(model, analysis, path, names, (path, *files.values()), report)


def _named_nodes(element: dict) -> list[str]:
    """The node names an ``[[elements]]`` entry gives (``nodes`` or ``node``)."""
    nodes = element.get("nodes", [element.get("node")])
    return [str(n) for n in nodes if isinstance(n, str)] if isinstance(nodes, list) else []


def _report_nodes(model: Model, analysis: AnalysisSettings, named: list[str],
                  top: Table) -> tuple[str, ...]:
    """``[analysis] report_nodes`` checked against the model's nodes, or the default."""
    if analysis.report_nodes is None:
        return default_report_nodes(model, named)
    have = [n.name for n in model.nodes]
    unknown = [n for n in analysis.report_nodes if n not in have]
    if unknown:
        top.fail(f"[analysis].report_nodes: no node(s) named {unknown} (have {sorted(have)})")
    return analysis.report_nodes


def _material(t: Table) -> Material:
    """``E_Pa``, one of ``G_Pa`` and ``nu``, ``rho_kg_per_m3`` (default 0)."""
    m = elastic(t, solid=False, rho_default=0.0)
    t.done()
    return Material(E=m.E, G=m.G, rho=m.rho)


def _section(t: Table) -> CrossSection:
    shape = t.choice("shape", ("rectangle", "circle", "general"))
    if shape == "rectangle":
        s = rectangle(t.number("width_m"), t.number("thickness_m"), t.number("nu", 0.3))
    elif shape == "circle":
        s = circle(t.number("diameter_m"), t.number("nu", 0.3))
    else:
        s = CrossSection(A=t.number("A_m2"), I_y=t.number("I_y_m4"), I_z=t.number("I_z_m4"),
                         J=t.number("J_m4"), k_y=t.number("k_y", 5 / 6),
                         k_z=t.number("k_z", 5 / 6))
    t.done()
    return s


def _superelement_path(t: Table, base: Path) -> Path:
    file = base / t.string("file")
    t.done()
    return file


_FIX = {"all": ["x", "y", "z", "orientation"], "position": ["x", "y", "z"],
        "orientation": ["orientation"]}


def _stored_node(t: Table, key: str, files: dict) -> np.ndarray:
    """``at = "<superelement>.p"`` / ``".q"``: that boundary node as stored in the file."""
    at = t.get(key)
    name, _, side = at.rpartition(".") if isinstance(at, str) else ("", "", "")
    if side not in ("p", "q") or name not in files:
        t.bad(key, f"be '<superelement>.p' or '<superelement>.q' with a superelement of "
              f"[superelements] ({sorted(files)})", at)
    return np.asarray(files[name].r_p if side == "p" else files[name].r_q, float)


def _node(mech: Mechanism, t: Table, files: dict) -> str:
    name = str(t.get("name"))
    if ("position_m" in t) == ("at" in t):
        t.fail(f"{t.label} needs exactly one of 'position_m' and 'at' (a superelement's "
               "stored boundary node, e.g. at = \"bracket.p\")")
    position = _vec(t, "position_m") if "position_m" in t else _stored_node(t, "at", files)
    mech.node(name, position, _vec(t, "orientation_euler", 4))
    fix = t.get("fix", None)
    if fix is not None:
        items = _FIX.get(fix, fix) if isinstance(fix, str) else fix
        if not isinstance(items, list) or any(i not in ("x", "y", "z", "orientation")
                                              for i in items):
            t.bad("fix", "be 'all', 'position', 'orientation' or a list of 'x', 'y', 'z', "
                  "'orientation'", fix)
        mech.fix(name, position="".join(i for i in items if i in "xyz"),
                 orientation="orientation" in items)
    t.done()
    return name


def _prop(t: Table, key: str, props: dict):
    name = t.get(key.rstrip("s") if key != "superelements" else "superelement")
    if name not in props[key]:
        t.fail(f"{t.label}: no {key[:-1]} named {name!r} (have {sorted(props[key])})")
    return props[key][name]


def _two_nodes(t: Table) -> tuple[str, str]:
    nodes = t.get("nodes")
    if not isinstance(nodes, list) or len(nodes) != 2:
        t.bad("nodes", "be a list of two node names", nodes)
    return str(nodes[0]), str(nodes[1])


def _element(mech: Mechanism, t: Table, props: dict, names: dict) -> dict[str, int]:
    kind = t.choice("type", sorted(_ELEMENTS))
    name = str(t.get("name", f"{kind} {len(mech._entries)}"))
    if name in names:
        t.fail(f"{t.label}: element name {name!r} is used twice")
    ids = _ELEMENTS[kind](mech, t, props, name)
    t.done()
    if len(ids) == 1:
        return {name: ids[0]}
    out = {f"{name}.{k}": i for k, i in enumerate(ids)}
    if kind == "spherical_joint":
        out = {f"{name}.{a}": i for a, i in zip("xyz", ids, strict=True)}
    return out


def _beam(mech, t, props, name):
    p, q = _two_nodes(t)
    return mech.beam(p, q, _prop(t, "materials", props), _prop(t, "sections", props),
                     n=t.integer("count", 1, minimum=1), y_axis=_vec(t, "y_axis"),
                     name=name, shear=t.boolean("shear", False))


def _rigid(mech, t, props, name):
    p, q = _two_nodes(t)
    return [mech.rigid_beam(p, q, _vec(t, "y_axis"), name=name)]


def _hinge(mech, t, props, name):
    p, q = _two_nodes(t)
    k = t.number("stiffness_N_m_per_rad", None)
    return [mech.hinge(p, q, _vec(t, "axis", default=MISSING),
                       None if k is None else [k, 0.0, 0.0], name=name)]


def _joint(mech, t, props, name):
    return mech.spherical_joint(str(t.get("node")), ground=f"{name}.ground")


def _mass(mech, t, props, name):
    return [mech.point_mass(str(t.get("node")), t.number("mass_kg"),
                            _vec(t, "inertia_kg_m2"), name=name)]


def _super(mech, t, props, name):
    p, q = _two_nodes(t)
    data, n = _prop(t, "superelements", props), t.integer("count", 1, minimum=1)
    _create_end_nodes(mech, p, q, data, n)
    ids = mech.superelement(p, q, data, n=n, y_axis=_vec(t, "y_axis"), name=name,
                            share_interfaces=t.boolean("share_interfaces", True))
    if t.boolean("suppress_end_interfaces", False):
        first, last = mech._entries[ids[0]], mech._entries[ids[-1]]
        for entry, side in ((first, "deformable_p"), (last, "deformable_q")):
            for eta, kind in zip(entry["eta"], entry["element"].eta_kinds, strict=True):
                if kind == side:
                    mech.fix_eta(eta)
    return ids


def _create_end_nodes(mech: Mechanism, p: str, q: str, data, n: int) -> None:
    """Nodes of a superelement that no ``[[nodes]]`` entry defines, at the stored positions.

    p goes to the file's r_p and q to r_p + n (r_q − r_p) (``count = n`` copies in
    series); a node defined already is reused as it is (its distance is checked against
    n l0 at placement).
    """
    known = {nd: _has_node(mech, nd) for nd in (p, q)}
    r_p, r_q = np.asarray(data.r_p, float), np.asarray(data.r_q, float)
    if not known[p]:
        base = r_p if known[q] is False else mech.position(q) - n * (r_q - r_p)
        mech.node(p, base)
    if not known[q]:
        mech.node(q, mech.position(p) + n * (r_q - r_p))


def _has_node(mech: Mechanism, name: str) -> bool:
    try:
        mech.index(name)
    except ModelError:
        return False
    return True


_ELEMENTS = {"beam": _beam, "rigid_beam": _rigid, "hinge": _hinge, "spherical_joint": _joint,
             "point_mass": _mass, "superelement": _super}


def _element_ref(t: Table, names: dict) -> int:
    name = str(t.get("element"))
    if name not in names:
        t.fail(f"{t.label}: no element named {name!r} (have {sorted(names)})")
    return names[name]


_TIME_FUNCTIONS = {"constant": None, "cosine_pulse": CosinePulse, "smooth_step": SmoothStep,
                   "ramp": Ramp}


def _time_function(t: Table) -> TimeFunction:
    if "time_function" not in t:
        t.allow("time_function")
        return TimeFunction()
    f = t.table("time_function")
    kind = f.choice("type", sorted(_TIME_FUNCTIONS))
    if kind == "constant":
        out = TimeFunction()
    elif kind == "cosine_pulse":
        out = CosinePulse(f.number("period_s"))
    else:
        out = _TIME_FUNCTIONS[kind](f.number("duration_s"))
    f.done()
    return out


def _load(mech: Mechanism, t: Table, names: dict) -> None:
    kind = t.choice("type", ("force", "moment", "hinge_moment", "strain"))
    if kind == "force":
        mech.force(str(t.get("node")), _vec(t, "force_N", default=MISSING), _time_function(t))
    elif kind == "moment":
        mech.moment(str(t.get("node")), _vec(t, "moment_N_m", default=MISSING),
                    _time_function(t))
    elif kind == "hinge_moment":
        mech.strain_load(_element_ref(t, names), 0, t.number("moment_N_m"), _time_function(t))
    else:
        mech.strain_load(_element_ref(t, names), t.integer("strain", minimum=0),
                         t.number("value"), _time_function(t))
    t.done()


def _analysis(t: Table, names: dict) -> AnalysisSettings:
    kind = t.choice("type", ANALYSES, "static")
    sweep = t.get("sweep_strain", None)
    if sweep is not None:
        if not (isinstance(sweep, list) and len(sweep) == 2 and sweep[0] in names
                and isinstance(sweep[1], int) and not isinstance(sweep[1], bool)):
            t.bad("sweep_strain", "be [element name, strain index] of an existing element",
                  sweep)
        sweep = (str(sweep[0]), int(sweep[1]))
    factors = t.get("load_factors", [])
    if not isinstance(factors, list) or not all(
            isinstance(x, int | float) and not isinstance(x, bool) and np.isfinite(x)
            for x in factors):
        t.bad("load_factors", "be a list of numbers", factors)
    if any(a == b for a, b in itertools.pairwise(factors)):
        t.bad("load_factors", "change from one entry to the next", factors)
    t_end = t.number("t_end_s", 0.1, positive=True)
    if t.get("atol", None) is not None and t.get("natural_atol", None) is not None:
        t.bad("natural_atol", "be left out when atol is given (atol is absolute, in the "
              "coordinates' units; natural_atol is relative to their natural sizes)",
              t.get("natural_atol"))
    out = AnalysisSettings(
        type=kind, load_steps=t.integer("load_steps", 10, minimum=1),
        load_factors=tuple(float(x) for x in factors),
        n_modes=t.integer("n_modes", 6, minimum=1), sweep_strain=sweep, t_end_s=t_end,
        h0_s=t.number("h0_s", min(1e-4, t_end), check=(lambda v: 0 < v <= t_end,
                                                       f"lie in (0, t_end_s = {t_end:g}]")),
        rtol=t.number("rtol", 1e-5, check=(lambda v: 0 < v <= 1, "lie in (0, 1]")),
        atol=t.number("atol", None, positive=True),
        natural_atol=t.number("natural_atol", 1e-6, positive=True),
        rho_inf=t.number("rho_inf", 0.8, check=(lambda v: 0 <= v <= 1, "lie in [0, 1]")),
        projection=t.choice("projection", PROJECTIONS, "auto"),
        start_from_equilibrium=t.boolean("start_from_equilibrium", False),
        output=str(t.get("output", "")), report_nodes=_string_list(t, "report_nodes"),
        **_campbell_keys(t, names, kind))
    t.done()
    return out


def _string_list(t: Table, key: str) -> tuple[str, ...] | None:
    value = t.get(key, None)
    if value is None:
        return None
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        t.bad(key, "be a list of node names", value)
    return tuple(value)


def _check_sweep_strain(model: Model, analysis: AnalysisSettings, names: dict,
                        top: Table) -> None:
    """The strain index of ``sweep_strain`` exists on its element."""
    if analysis.sweep_strain is None:
        return
    name, index = analysis.sweep_strain
    n = model.elements[names[name]].element.n_strain
    if not 0 <= index < n:
        top.fail(f"[analysis].sweep_strain index {index} is out of range for element "
                 f"{name!r}, which has {n} strain(s): allowed 0 … {n - 1}")


def _campbell_keys(t: Table, names: dict, kind: str) -> dict:
    """The campbell keys: the spin and the speeds.

    spin_hinge or spin_axis (+ spin_point_m); speeds_rad_per_s, or speed_max_rad_per_s
    with speed_steps equal steps from 0.
    """
    hinge = t.string("spin_hinge", None)
    axis = t.vector("spin_axis", 3, None, nonzero=True)
    point = t.vector("spin_point_m", 3, (0.0, 0.0, 0.0))
    speeds = t.get("speeds_rad_per_s", [])
    top = t.number("speed_max_rad_per_s", None, positive=True)
    steps = t.integer("speed_steps", 10, minimum=1)
    if not isinstance(speeds, list) or not all(
            isinstance(x, int | float) and not isinstance(x, bool) for x in speeds):
        t.bad("speeds_rad_per_s", "be a list of numbers", speeds)
    if top is not None:
        if speeds:
            t.fail(f"{t.path('speeds_rad_per_s')}: give speeds_rad_per_s or "
                   "speed_max_rad_per_s, not both")
        speeds = list(np.linspace(0.0, top, steps + 1))
    if hinge is not None and hinge not in names:
        t.bad("spin_hinge", f"name an element (have {sorted(names)})", hinge)
    if kind == "campbell":
        if (hinge is None) == (axis is None):
            t.fail(f"{t.path('spin_hinge')}: a campbell analysis needs spin_hinge or "
                   "spin_axis (one of them)")
        if not speeds:
            t.fail(f"{t.path('speeds_rad_per_s')}: a campbell analysis needs "
                   "speeds_rad_per_s or speed_max_rad_per_s")
    return {"spin_hinge": hinge, "spin_axis": axis, "spin_point_m": point,
            "speeds_rad_per_s": tuple(float(x) for x in speeds)}
