"""The superelement HDF5 file: the one contract between `reduce` and `dynamics`.

Pure NumPy + h5py, imported by both halves: `reduce` writes with :func:`write`,
`dynamics` reads with :func:`read`.  The schema is documented in
``docs/superelement-file.md``; this module is its executable form and the two must
change together (bump :data:`SCHEMA_VERSION`).

Coordinates and their order (paper Eqs. 3, 6c, 15):

* boundary coordinates μ̄ = (ū^p, φ̄^p, ū^q, φ̄^q), 12 entries, in the local frame
  (ēX, ēY, ēZ) of Sect. 2.1.1 -- the order of the rows of M̄;
* deformation coordinates ε = (ε1 … ε6) of Eq. (14b) -- the first six rows of S;
* generalized coordinates η̄ = (η̄_d^p, η̄_d^q, η̄_f) (Eq. 15), m entries, shared
  by S̄, M̄ and S after the boundary / deformation block.

Matrices: S̄ (Eq. 8, order (μ̄_e, η̄)), M̄ (Eq. 11, order (μ̄, η̄)) and S (Eq. 20,
order (ε, η̄)) with A = diag(1, 1/l0, −1/l0, 1/l0, −1/l0, 1/l0) (Eq. 18b).

Optional (schema 1.1): the cubic and quartic terms of a strain energy that is not
quadratic, :class:`~superelement.higher_order.HigherOrderTerms` (group /higher_order).
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import h5py
import numpy as np

from superelement import higher_order as ho
from superelement.atomic import atomic_path
from superelement.errors import SchemaVersionError, SuperelementFileError
from superelement.higher_order import HigherOrderTerms

#: Schema version written by this code, "MAJOR.MINOR".  A reader accepts any file of
#: the same MAJOR (a newer MINOR only adds optional items, which are ignored with a
#: warning) and refuses any other MAJOR.
SCHEMA_VERSION = "1.1"
FORMAT_NAME = "superelement"

#: Names of the 12 boundary coordinates μ̄ (Eq. 3), in order.
MU_NAMES = (
    "u_X^p", "u_Y^p", "u_Z^p", "phi_X^p", "phi_Y^p", "phi_Z^p",
    "u_X^q", "u_Y^q", "u_Z^q", "phi_X^q", "phi_Y^q", "phi_Z^q",
)
#: Names of the 6 deformation coordinates ε (Eq. 14b), in order.
EPSILON_NAMES = ("elongation", "torsion", "bending_Y^p", "bending_Y^q", "bending_Z^p",
                 "bending_Z^q")
#: Columns of V_e (Eq. 6b): the positions of μ̄_e (Eq. 6c) inside μ̄ (0-based).
MU_E_INDEX = (6, 9, 4, 10, 5, 11)
#: Kinds of the generalized coordinates η̄ (Eq. 15), in the order they must appear.
ETA_KINDS = ("deformable_p", "deformable_q", "normal")


def a_matrix(l0: float) -> np.ndarray:
    """A of Eq. (18b): μ̄_e = A ε for small deformations."""
    return np.diag([1.0, 1.0 / l0, -1.0 / l0, 1.0 / l0, -1.0 / l0, 1.0 / l0])


def s_from_s_bar(s_bar: np.ndarray, l0: float) -> np.ndarray:
    """S = [A 0; 0 I]ᵀ S̄ [A 0; 0 I] (Eq. 20)."""
    n = s_bar.shape[0]
    t = np.eye(n)
    t[:6, :6] = a_matrix(l0)
    return t.T @ s_bar @ t


def trace_fingerprint(points: np.ndarray, displacements: np.ndarray, rel: float = 1e-6) -> str:
    """A content fingerprint of an interface trace, used as its default identifier.

    Points are quantized to ``rel`` times the interface size and displacements to
    ``rel`` times their largest magnitude, sorted by point, and hashed.  Two traces
    of the same field on the same nodes get the same fingerprint; values that
    straddle a quantization step can differ, which is why `dynamics` falls back to
    comparing the traces themselves (``docs/superelement-file.md``).
    """
    points = np.asarray(points, float)
    displacements = np.asarray(displacements, float)
    size = max(float(np.ptp(points, axis=0).max()) if len(points) else 0.0, 1e-300)
    scale = max(float(np.abs(displacements).max()) if len(points) else 0.0, 1e-300)
    qp = np.round(points / (rel * size)).astype(np.int64)
    qd = np.round(displacements / (rel * scale)).astype(np.int64)
    order = np.lexsort(qp.T[::-1])
    digest = hashlib.sha256(qp[order].tobytes() + qd[order].tobytes()).hexdigest()
    return "trace:" + digest[:20]


@dataclass(frozen=True)
class InterfaceTrace:
    """The displacement field a deformable-interface mode imposes on its interface.

    Attributes:
        side: "p" or "q".
        identifier: string that is equal for two modes that impose the same field
            (Sect. 4.1); see ``docs/superelement-file.md``.
        points: (k, 3) interface node positions relative to the boundary node of
            ``side``, components in the local frame (ēX, ēY, ēZ) [m].
        displacements: (k, 3) displacement of those nodes for a unit coordinate,
            components in the local frame [m per unit η̄].
    """

    side: str
    identifier: str
    points: np.ndarray
    displacements: np.ndarray


@dataclass(frozen=True)
class SuperelementData:
    """Everything a superelement file holds, validated on construction.

    Attributes:
        l0: reference length |r_q − r_p| [m].
        r_p, r_q: positions of boundary nodes p and q in the global frame [m].
        R0: (3, 3) initial orientation; columns are ēX, ēY, ēZ in the global frame.
        S_bar: (6+m, 6+m) reduced stiffness, Eq. (8), order (μ̄_e, η̄) [SI].
        M_bar: (12+m, 12+m) reduced mass, Eq. (11), order (μ̄, η̄) [SI].
        eta_names: names of the m generalized coordinates η̄.
        eta_kinds: kind of each η̄ ("deformable_p", "deformable_q" or "normal").
        traces: the interface trace of every deformable-interface coordinate, keyed
            by its name.
        normal_frequencies_hz: fixed-interface natural frequencies [Hz] of the
            "normal" coordinates, in order.
        provenance: JSON-serialisable dict (mesh, materials, software, spec, ...).
        timings: stage name -> wall time [s].
        higher_order: the cubic and quartic terms of the strain energy (schema 1.1),
            or None: the energy is ½ eᵀ S e (Eqs. 16, 19).
    """

    l0: float
    r_p: np.ndarray
    r_q: np.ndarray
    R0: np.ndarray
    S_bar: np.ndarray
    M_bar: np.ndarray
    eta_names: tuple[str, ...] = ()
    eta_kinds: tuple[str, ...] = ()
    traces: dict[str, InterfaceTrace] = field(default_factory=dict)
    normal_frequencies_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    provenance: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    higher_order: HigherOrderTerms | None = None

    def __post_init__(self):
        _validate(self)

    @property
    def n_eta(self) -> int:
        """Number m of generalized coordinates η̄."""
        return len(self.eta_names)

    @property
    def S(self) -> np.ndarray:
        """S of Eq. (20), order (ε, η̄)."""
        return s_from_s_bar(self.S_bar, self.l0)

    def eta_index(self, kind: str) -> np.ndarray:
        """Positions (0-based, within η̄) of the coordinates of one kind."""
        return np.array([i for i, k in enumerate(self.eta_kinds) if k == kind], dtype=int)


def _fail(msg: str, path: str | os.PathLike | None = None) -> None:
    where = f"{path}: " if path is not None else ""
    raise SuperelementFileError(where + msg)


def _validate(d: SuperelementData, path=None) -> None:  # noqa: C901 - a flat list of checks
    m = len(d.eta_names)
    if len(d.eta_kinds) != m:
        _fail(f"{m} η̄ names but {len(d.eta_kinds)} kinds", path)
    bad = [k for k in d.eta_kinds if k not in ETA_KINDS]
    if bad:
        _fail(f"unknown η̄ kind(s) {bad}; allowed: {ETA_KINDS}", path)
    order = [ETA_KINDS.index(k) for k in d.eta_kinds]
    if order != sorted(order):
        _fail("η̄ must be ordered (deformable_p…, deformable_q…, normal…) as in Eq. (15)", path)
    if len(set(d.eta_names)) != m:
        _fail("η̄ names are not unique", path)
    if not (np.isfinite(d.l0) and d.l0 > 0):
        _fail(f"l0 must be a positive number, got {d.l0}", path)
    for name, shape in (("r_p", (3,)), ("r_q", (3,)), ("R0", (3, 3)),
                        ("S_bar", (6 + m, 6 + m)), ("M_bar", (12 + m, 12 + m))):
        a = np.asarray(getattr(d, name))
        if a.shape != shape:
            _fail(f"{name} has shape {a.shape}, expected {shape} (m = {m} η̄ coordinates)", path)
        if not np.all(np.isfinite(a)):
            _fail(f"{name} contains NaN or Inf", path)
    if not np.allclose(d.R0.T @ d.R0, np.eye(3), atol=1e-10) or np.linalg.det(d.R0) < 0:
        _fail("R0 is not a proper rotation matrix", path)
    chord = np.asarray(d.r_q) - np.asarray(d.r_p)
    if abs(np.linalg.norm(chord) - d.l0) > 1e-9 * max(1.0, d.l0):
        _fail(f"l0 = {d.l0} differs from |r_q − r_p| = {np.linalg.norm(chord)}", path)
    if not np.allclose(d.R0[:, 0], chord / d.l0, atol=1e-9):
        _fail("the first column of R0 (ēX) does not point from p to q", path)
    for name in ("S_bar", "M_bar"):
        a = getattr(d, name)
        if not np.allclose(a, a.T, rtol=0, atol=1e-9 * np.abs(a).max()):
            _fail(f"{name} is not symmetric", path)
    n_normal = len(d.eta_index("normal"))
    if len(d.normal_frequencies_hz) != n_normal:
        _fail(f"{n_normal} normal coordinates but {len(d.normal_frequencies_hz)} frequencies",
              path)
    for name, kind in zip(d.eta_names, d.eta_kinds, strict=True):
        if kind == "normal":
            continue
        tr = d.traces.get(name)
        if tr is None:
            _fail(f"deformable-interface coordinate {name!r} has no interface trace", path)
        if tr.side != kind[-1]:
            _fail(f"trace of {name!r} is on side {tr.side!r} but the coordinate is {kind}", path)
        if tr.points.shape != tr.displacements.shape or tr.points.ndim != 2 or \
                tr.points.shape[1] != 3:
            _fail(f"trace of {name!r} has inconsistent shapes", path)
    if d.higher_order is not None:
        try:
            d.higher_order.check_size(6 + m)
        except SuperelementFileError as exc:
            _fail(str(exc), path)


# --------------------------------------------------------------------------- writing
def write(path: str | os.PathLike, data: SuperelementData) -> Path:
    """Write ``data`` to ``path`` atomically (a temporary file, then a rename).

    A crash mid-write leaves at most a ``*.partial-*`` file next to ``path``, never a
    truncated file under the final name; Ctrl-C or SIGTERM remove it
    (:func:`superelement.atomic.atomic_path`).  The file gets the umask's permissions.
    Returns the final path.
    """
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        _write_groups(f, data)
    return path


def _strings(values) -> np.ndarray:
    return np.array(list(values), dtype=h5py.string_dtype("utf-8"))


def _write_groups(f: h5py.File, d: SuperelementData) -> None:
    f.attrs["format"] = FORMAT_NAME
    f.attrs["schema_version"] = SCHEMA_VERSION
    f.attrs["units"] = "SI: m, kg, s, N, Pa; rotations in rad"
    g = f.create_group("frame")
    g["l0"] = float(d.l0)
    g["r_p"] = np.asarray(d.r_p, float)
    g["r_q"] = np.asarray(d.r_q, float)
    g["R0"] = np.asarray(d.R0, float)
    g = f.create_group("matrices")
    g["S_bar"] = d.S_bar
    g["M_bar"] = d.M_bar
    g["S"] = d.S
    g["A"] = a_matrix(d.l0)
    g = f.create_group("coordinates")
    g["mu_names"] = _strings(MU_NAMES)
    g["epsilon_names"] = _strings(EPSILON_NAMES)
    g["eta_names"] = _strings(d.eta_names)
    g["eta_kinds"] = _strings(d.eta_kinds)
    g["eta_identifiers"] = _strings(
        d.traces[n].identifier if k != "normal" else ""
        for n, k in zip(d.eta_names, d.eta_kinds, strict=True))
    g = f.create_group("normal_modes")
    g["frequencies_hz"] = np.asarray(d.normal_frequencies_hz, float)
    g = f.create_group("interface_traces")
    for name, tr in d.traces.items():
        h = g.create_group(name)
        h.attrs["side"] = tr.side
        h.attrs["identifier"] = tr.identifier
        h["points"] = np.asarray(tr.points, float)
        h["displacements"] = np.asarray(tr.displacements, float)
    g = f.create_group("provenance")
    g.attrs["json"] = json.dumps(d.provenance, sort_keys=True, default=str)
    g.attrs["timings_json"] = json.dumps(d.timings, sort_keys=True)
    ho.write_group(f, d.higher_order)


def with_higher_order(path: str | os.PathLike, terms: HigherOrderTerms | None,
                      out: str | os.PathLike | None = None) -> Path:
    """Add (or replace, or with None remove) the higher-order terms of a superelement file.

    Reads ``path`` (validated), sets its :class:`HigherOrderTerms` and writes the result
    atomically to ``out`` (default: ``path`` itself).  Returns the path written.
    """
    data = read(path)
    return write(path if out is None else out, replace(data, higher_order=terms))


# --------------------------------------------------------------------------- reading
#: Smallest admissible eigenvalue of S̄ and M̄ after unit-diagonal scaling, relative to
#: the largest one.  Scaling makes the test independent of the units of the rows
#: (N/m, N·m/rad, modal coordinates); the reduction itself refuses 1e-10 (absolute, for
#: a unit diagonal), so every file it writes passes with a wide margin.
DEFINITENESS_TOL = 1e-12


def read(path: str | os.PathLike, *, check_physics: bool = True) -> SuperelementData:
    """Read and validate a superelement file.

    Args:
        path: The file.
        check_physics: Also check physical admissibility (:func:`check_admissible`):
            S̄ and M̄ positive definite.

    Raises:
        SuperelementFileError: the file is missing, not HDF5, not a superelement
            file, incomplete, inconsistent or physically inadmissible (the message
            names the file and the item).
        SchemaVersionError: the file's schema MAJOR version is not ours.
    """
    path = Path(path)
    if not path.is_file():
        _fail("no such file", path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        _fail(f"not a readable HDF5 file ({exc})", path)
    with f:
        _check_version(f, path)
        try:
            data = _read_groups(f)
        except KeyError as exc:
            _fail(f"missing item {exc} (damaged or incomplete file)", path)
        except SuperelementFileError as exc:
            _fail(str(exc), path)
    if check_physics:
        check_admissible(data, path)
    return data


def _check_version(f: h5py.File, path) -> None:
    if f.attrs.get("format") != FORMAT_NAME:
        _fail(f"not a superelement file (format attribute {f.attrs.get('format')!r})", path)
    version = str(f.attrs.get("schema_version", ""))
    try:
        major, minor = (int(x) for x in version.split("."))
    except ValueError:
        raise SchemaVersionError(f"{path}: unreadable schema_version {version!r}") from None
    our_major, our_minor = (int(x) for x in SCHEMA_VERSION.split("."))
    if major != our_major:
        raise SchemaVersionError(
            f"{path}: schema version {version} is not supported by this reader "
            f"(it reads {our_major}.x); re-export the superelement with a matching `reduce`")
    if minor > our_minor:
        warnings.warn(f"{path}: schema {version} is newer than {SCHEMA_VERSION}; "
                      "items this reader does not know are ignored", stacklevel=3)


def _str_list(f: h5py.File, key: str) -> tuple[str, ...]:
    values = _array(f, key, kind="strings")
    return tuple(s.decode() if isinstance(s, bytes) else str(s) for s in values)


def _array(f, key: str, kind: str = "numbers"):
    """Dataset ``key`` as an array; a wrong type is an error naming the item."""
    item = f[key]
    if not isinstance(item, h5py.Dataset):
        raise SuperelementFileError(f"/{key.lstrip('/')} is a group, expected a dataset of "
                                    f"{kind}")
    value = item[()]
    arr = np.asarray(value)
    if kind == "numbers" and not np.issubdtype(arr.dtype, np.number):
        raise SuperelementFileError(f"/{key.lstrip('/')} must hold numbers, it holds "
                                    f"{arr.dtype} ({_short(value)})")
    if kind == "strings" and arr.ndim != 1:
        raise SuperelementFileError(f"/{key.lstrip('/')} must be a list of strings")
    return arr if kind == "numbers" else list(arr)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _scalar(f, key: str) -> float:
    arr = _array(f, key)
    if arr.size != 1:
        raise SuperelementFileError(f"/{key} must be one number, it has shape {arr.shape}")
    return float(arr.reshape(()))


def _text_attr(obj, name: str, where: str) -> str:
    value = obj.attrs[name]
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    if not isinstance(value, str):
        raise SuperelementFileError(f"{where} attribute {name!r} must be a string, got "
                                    f"{_short(value)}")
    return value


def _json_attr(obj, name: str, where: str) -> dict:
    text = _text_attr(obj, name, where)
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SuperelementFileError(f"{where} attribute {name!r} is not valid JSON "
                                    f"({exc.msg} at character {exc.pos})") from None
    if not isinstance(value, dict):
        raise SuperelementFileError(f"{where} attribute {name!r} must be a JSON object")
    return value


def _read_groups(f: h5py.File) -> SuperelementData:
    names = _str_list(f, "coordinates/eta_names")
    kinds = _str_list(f, "coordinates/eta_kinds")
    traces = {}
    for name, kind in zip(names, kinds, strict=False):
        if kind == "normal":
            continue
        if name not in f["interface_traces"]:
            continue  # reported by validation
        h = f["interface_traces"][name]
        where = f"/interface_traces/{name}"
        traces[name] = InterfaceTrace(side=_text_attr(h, "side", where),
                                      identifier=_text_attr(h, "identifier", where),
                                      points=_array(h, "points"),
                                      displacements=_array(h, "displacements"))
    data = SuperelementData(
        l0=_scalar(f, "frame/l0"), r_p=_array(f, "frame/r_p"), r_q=_array(f, "frame/r_q"),
        R0=_array(f, "frame/R0"), S_bar=_array(f, "matrices/S_bar"),
        M_bar=_array(f, "matrices/M_bar"), eta_names=names, eta_kinds=kinds, traces=traces,
        normal_frequencies_hz=_array(f, "normal_modes/frequencies_hz"),
        provenance=_json_attr(f["provenance"], "json", "/provenance"),
        timings=_json_attr(f["provenance"], "timings_json", "/provenance"),
        higher_order=ho.read_group(f),
    )
    s_file = _array(f, "matrices/S")
    if s_file.shape != data.S.shape or not np.allclose(
            s_file, data.S, rtol=1e-10, atol=1e-12 * np.abs(data.S).max()):
        raise SuperelementFileError("stored S differs from [A;I]ᵀ S̄ [A;I] (Eq. 20)")
    return data


# ------------------------------------------------------------ physical admissibility
def _definite(a: np.ndarray, names: list[str], what: str, why: str, path) -> None:
    """Refuse a matrix that is not positive definite (after unit-diagonal scaling)."""
    lam = np.linalg.eigvalsh(a)
    sizes = f"smallest eigenvalue {lam[0]:.3e}, largest {lam[-1]:.3e}"
    d = np.diag(a)
    bad = np.flatnonzero(d <= 0)
    if bad.size:
        i = int(bad[0])
        _fail(f"{what} is not positive definite: its diagonal entry of {names[i]} is "
              f"{d[i]:.3e} ({sizes}); {why}", path)
    scaled = np.linalg.eigvalsh(a / np.sqrt(np.outer(d, d)))
    ratio = scaled[0] / scaled[-1]
    if ratio < DEFINITENESS_TOL:
        kind = "indefinite" if ratio < -DEFINITENESS_TOL else "singular"
        _fail(f"{what} is {kind}, not positive definite: {sizes} ({ratio:.2e} of the largest "
              f"after unit-diagonal scaling, at least {DEFINITENESS_TOL:g} needed); {why}",
              path)


def check_admissible(d: SuperelementData, path: str | os.PathLike | None = None) -> None:
    """Refuse a superelement that cannot be a solid body (run by :func:`read`).

    * S̄ (Eq. 8) positive definite: its coordinates (μ̄_e, η̄) exclude the six
      rigid-body motions of the frame (Eq. 6b), so the full stiffness has exactly
      those six as its null space, and any zero or negative eigenvalue of S̄ is a
      deformation without, or with negative, strain energy;
    * M̄ (Eq. 11) positive definite: every motion, rigid ones included, has kinetic
      energy.

    Eigenvalues are compared after unit-diagonal scaling, relative to the largest
    (:data:`DEFINITENESS_TOL`), so round-off of a valid file is never refused.

    Raises:
        SuperelementFileError: naming the file, the matrix and its smallest eigenvalue.
    """
    mu_e = [MU_NAMES[i] for i in MU_E_INDEX]
    _definite(np.asarray(d.S_bar, float), mu_e + list(d.eta_names), "S̄ (Eq. 8)",
              "the rigid-body motions are not among its coordinates, so every deformation "
              "needs positive strain energy", path)
    _definite(np.asarray(d.M_bar, float), list(MU_NAMES) + list(d.eta_names), "M̄ (Eq. 11)",
              "every motion of a body with mass has positive kinetic energy", path)
