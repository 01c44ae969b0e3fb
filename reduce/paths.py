"""Output paths of a reduction, checked before any work (light: no DOLFINx import).

The command lines run these right after reading the spec, so a spec whose outputs would
overwrite an input, or land in a folder that cannot be written, is refused at once and
not after the reduction (``docs/errors.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from reduce.rank0 import on_rank0
from superelement.atomic import check_output
from superelement.errors import OutputPathError

if TYPE_CHECKING:
    from reduce.sections.spec import SectionsSpec
    from reduce.spec import Spec


def check_outputs(spec: Spec) -> None:
    """Refuse, before any work, outputs that would overwrite an input or cannot be written.

    The outputs are ``output.file``, the mesh a script or a CAD part writes next to it
    (``.msh``) and ``output.modes_file`` (a folder); the inputs the spec file, the mesh
    file and the CAD file.  Outputs must also differ from each other.

    Raises:
        OutputPathError: naming the output, the input it equals or the folder.
    """
    origin = Path(spec.origin)
    inputs = [("spec file", origin if origin.is_file() else None), ("mesh file", spec.mesh.file),
              ("CAD file", spec.mesh.cad.file if spec.mesh.cad is not None else None)]
    outputs = [("output.file", spec.output.file, False)]
    if spec.mesh.script is not None or spec.mesh.cad is not None:
        outputs.append(("mesh file written next to output.file",
                        spec.output.file.with_suffix(".msh"), False))
    if spec.output.modes_file is not None:
        outputs.append(("output.modes_file", spec.output.modes_file, True))
    for i, (what, path, folder) in enumerate(outputs):
        earlier = [(name, other) for name, other, _ in outputs[:i]]
        check_output(path, inputs + earlier, what=what, folder=folder)


def check_section_outputs(spec: SectionsSpec, spec_file: Path | None = None) -> None:
    """Refuse, before any work, outputs that would overwrite an input or cannot be written.

    The outputs are the files of ``[output] folder``: ``<section>.h5``, the section meshes,
    ``component.msh`` (script) / ``component_cut.msh`` (cuts) and ``<section>_modes.bp``.

    Raises:
        OutputPathError: naming the output and the input it equals, or the folder.
    """
    inputs = [("spec file", spec_file), ("mesh file", spec.mesh_file)]
    check_output(spec.folder, inputs, what="output folder", folder=True)
    outputs = [spec.folder / "component.msh"] if spec.mesh_file is None else []
    outputs += [spec.folder / "component_cut.msh"] if spec.cuts else []
    for s in spec.sections:
        outputs += [spec.folder / f"{s.name}.h5",  # as sections.split.section_mesh_path:
                    spec.folder / f"{s.name}.msh"]
    for path in outputs:
        check_output(path, inputs, what="output file")


def write_on_rank0(comm, path: str | Path, write: Callable[[], object],
                   message: Callable[[OSError], str]) -> Path:
    """Run ``write()`` on rank 0 of ``comm``; every rank returns once it is done.

    Raises:
        OutputPathError: on every rank, ``message(exc)``, when the write raised an OSError.
    """
    on_rank0(comm, write, OSError, OutputPathError, message)
    return Path(path)
