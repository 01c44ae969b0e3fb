"""``[[material]]``, ``[frame]``, ``[modes]``, ``[output]`` and ``[solver]`` of a component spec."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from reduce.spec.interface import group_of
from superelement.tomlkit import Table, elastic

#: The eigensolvers of the fixed-interface normal modes (reduce.modes.normal).
EIGEN_METHODS = ("block-lanczos", "krylov-schur")
#: MUMPS's BLR variants by ICNTL(36): factor–update–solve–compress, or compress earlier.
BLR_VARIANTS = {"UFSC": 0, "UCFS": 1}
#: ``solver.blr_factors`` -> ICNTL(35): the BLR factors kept compressed (1), or BLR during
#: the factorisation only and the factors stored full rank (3; out of core they all go
#: to disk, where MUMPS keeps compressed ones in memory).
BLR_FACTORS = {"compressed": 1, "full-rank": 3}
#: Longest out-of-core folder path: MUMPS keeps 255 characters of it, and its file names
#: and the run's own subfolder are added.
OOC_DIR_MAX = 200


@dataclass(frozen=True)
class MaterialSpec:
    """``[[material]]``: isotropic linear elastic material of one volume group (SI).

    Read from ``E_Pa``, ``nu`` (or ``G_Pa``) and ``rho_kg_per_m3``
    (:func:`superelement.tomlkit.elastic`).  In a CAD spec, ``solids`` lists the CAD
    solids (index or name) of this material and ``group`` is the volume group written
    for them (``material<i>``).
    """

    group: str | int
    E: float
    nu: float
    rho: float
    solids: tuple[str | int, ...] = ()


@dataclass(frozen=True)
class FrameSpec:
    """``[frame]``: ``y_axis`` (global components) or None for the SPACAR default rule."""

    y_axis: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class ModesSpec:
    """``[modes]``: number of fixed-interface normal modes W_f (Sect. 2.1.4)."""

    normal: int = 0


@dataclass(frozen=True)
class OutputSpec:
    """``[output]``: superelement file and (optional) ParaView mode-shape file."""

    file: Path = Path("superelement.h5")
    modes_file: Path | None = None


@dataclass(frozen=True)
class SolverSpec:
    """``[solver]``: MUMPS and iteration settings.

    ``blr``/``blr_tolerance``: MUMPS block low-rank factorisation (ICNTL(35), CNTL(7)):
    true, false or "auto" (from :data:`reduce.solvers.BLR_AUTO_DOFS` DOFs); its solves
    are corrected by CG on the exact stiffness (:mod:`reduce.factor`).
    ``eigen_tolerance``: eigensolver tolerance and bound on each pair's relative error;
    ``eigen_method``: "block-lanczos" (default) or "krylov-schur" (SLEPc).
    ``warping_rtol``/``warping_max_it``: CG on the interface-normal Schur complement;
    ``warping_coarse_degree``: degree of its polynomial deflation space (−1: none);
    ``warping_layer``: thickness of the layer whose Schur complement preconditions it, over
    the interface's radius of gyration (0: Jacobi; :mod:`reduce.modes.interface_layer`).

    Memory of the factorisation (very large models; :func:`reduce.solvers.mumps_controls`):
    ``out_of_core``: MUMPS writes the factor to disk, ICNTL(22) = 1, in a subfolder of
    ``out_of_core_dir`` made for the run and removed after it (None: the system's
    temporary folder, ``tempfile.gettempdir()``); ``compress_contribution_blocks``: BLR
    compression of the contribution blocks as well, ICNTL(37) = 1; ``blr_variant``:
    "UFSC" or "UCFS", ICNTL(36); ``blr_factors``: "compressed" (ICNTL(35) = 1) or
    "full-rank" (ICNTL(35) = 3: BLR during the factorisation only, the factors
    decompressed and stored full rank, which out of core puts all of them on disk);
    ``memory_limit_mb``: the working memory MUMPS may allocate per rank, ICNTL(23) (0:
    its own estimate).
    """

    blr: bool | str = "auto"
    blr_tolerance: float = 1e-8
    eigen_tolerance: float = 1e-10
    eigen_method: str = "block-lanczos"
    warping_rtol: float = 1e-11
    warping_max_it: int = 5000
    warping_coarse_degree: int = 4
    warping_layer: float = 1.0
    out_of_core: bool = False
    out_of_core_dir: Path | None = None
    compress_contribution_blocks: bool = False
    blr_variant: str = "UFSC"
    blr_factors: str = "compressed"
    memory_limit_mb: int = 0


def read_materials(top: Table, cad: bool) -> tuple[MaterialSpec, ...]:
    """``[[material]]`` (at least one); with a CAD part several need ``solid`` each."""
    materials = tuple(_material(t, i, cad) for i, t in enumerate(top.tables("material",
                                                                           minimum=1)))
    if cad and len(materials) > 1 and not all(m.solids for m in materials):
        top.fail("with several [[material]] tables in a CAD spec every one needs 'solid' "
                 "(CAD solid index or name, or a list of them)")
    return materials


def _material(t: Table, i: int, cad: bool) -> MaterialSpec:
    m = elastic(t)
    spec = MaterialSpec(group=f"material{i}" if cad else group_of(t), E=m.E, nu=m.nu,
                        rho=m.rho, solids=_solids(t) if cad else ())
    t.done()
    return spec


def _solids(t: Table) -> tuple[str | int, ...]:
    """``solid = 0``, ``solid = "bracket"`` or a list of them (CAD solid index or name)."""
    value = t.get("solid", None)
    if value is None:
        return ()
    items = value if isinstance(value, list) else [value]
    for v in items:
        if isinstance(v, bool) or not isinstance(v, str | int) or v == "":
            t.bad("solid", "be a CAD solid index or name (or a list of them)", value)
    return tuple(items)


def read_frame(t: Table) -> FrameSpec:
    """``[frame]``."""
    spec = FrameSpec(y_axis=t.vector("y_axis", default=None, nonzero=True))
    t.done()
    return spec


def read_modes(t: Table) -> ModesSpec:
    """``[modes]``."""
    spec = ModesSpec(normal=t.integer("normal", 0, minimum=0))
    t.done()
    return spec


def read_output(t: Table, base: Path) -> OutputSpec:
    """``[output]``; relative paths are relative to ``base``."""
    spec = OutputSpec(file=t.file("file", base, "superelement.h5"),
                      modes_file=t.file("modes_file", base, None))
    if spec.modes_file is not None and spec.modes_file.suffix not in (".bp", ".vtu"):
        t.bad("modes_file", "end in .bp (ADIOS2/VTX) or .vtu (VTK XML, every ParaView)",
              t.get("modes_file"))
    t.done()
    return spec


def _blr(t: Table) -> bool | str:
    """``solver.blr``: true, false or "auto" (the default)."""
    value = t.get("blr", "auto")
    if not isinstance(value, bool) and value != "auto":
        t.bad("blr", 'be true, false or "auto"', value)
    return value


def _ooc_dir(t: Table, base: Path) -> Path | None:
    """``solver.out_of_core_dir``: an existing folder this process can write in."""
    path = t.file("out_of_core_dir", base, None)
    if path is None:
        return None
    value = t.get("out_of_core_dir")
    if not path.is_dir():
        t.bad("out_of_core_dir", "be an existing folder (MUMPS writes the factor there)",
              value)
    if not os.access(path, os.W_OK | os.X_OK):
        t.bad("out_of_core_dir", "be a folder this user can write in", value)
    if len(os.fsencode(path)) > OOC_DIR_MAX:
        t.bad("out_of_core_dir", f"be a path of at most {OOC_DIR_MAX} bytes (MUMPS keeps 255 "
              "with its file names)", value)
    return path


def _memory(t: Table, blr) -> dict:
    """The memory keys of ``[solver]``, and the combinations that would be ignored."""
    found = {"out_of_core": t.boolean("out_of_core", False),
             "compress_contribution_blocks": t.boolean("compress_contribution_blocks", False),
             "blr_variant": t.choice("blr_variant", tuple(BLR_VARIANTS), "UFSC"),
             "blr_factors": t.choice("blr_factors", tuple(BLR_FACTORS), "compressed"),
             "memory_limit_mb": t.integer("memory_limit_mb", 0, minimum=0)}
    if "out_of_core_dir" in t and not found["out_of_core"]:
        t.fail("solver.out_of_core_dir needs out_of_core = true (the factor stays in memory "
               "otherwise)")
    for key in ("compress_contribution_blocks", "blr_variant", "blr_factors"):
        if key in t and blr is False:
            t.fail(f'solver.{key} is a block low-rank setting: it needs blr = true or "auto"')
    return found


def read_solver(t: Table, base: Path = Path(".")) -> SolverSpec:
    """``[solver]``; a relative ``out_of_core_dir`` is relative to ``base``."""
    blr = _blr(t)
    memory = _memory(t, blr)
    spec = SolverSpec(
        blr=blr,
        blr_tolerance=t.number("blr_tolerance", 1e-8, positive=True),
        eigen_tolerance=t.number("eigen_tolerance", 1e-10, positive=True),
        eigen_method=t.choice("eigen_method", EIGEN_METHODS, "block-lanczos"),
        warping_rtol=t.number("warping_rtol", 1e-11, positive=True),
        warping_max_it=t.integer("warping_max_it", 5000, minimum=1),
        warping_coarse_degree=t.integer("warping_coarse_degree", 4, minimum=-1, maximum=10),
        warping_layer=t.number("warping_layer", 1.0, check=(lambda v: 0 <= v <= 100,
                                                            "lie in [0, 100]")),
        out_of_core_dir=_ooc_dir(t, base) if memory["out_of_core"] else None, **memory)
    t.done()
    return spec
