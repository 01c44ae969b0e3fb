"""Command line: ``python -m reduce component.toml [more.toml ...] [--json] [--output FILE]``.

``python -m reduce verify SPEC.toml`` (and the other :data:`SUBCOMMANDS`) go to their own
modules.

A thin wrapper over :func:`reduce.pipeline.reduce` (one spec) and
:func:`reduce.pipeline.run_batch` (several specs, or ``--batch list.txt``), run under the
project's error policy (:mod:`superelement.command`, ``docs/errors.md``): bad input gives
one line ``reduce: error: …`` on stderr and exit status 2, a numerical failure exit
status 3, Ctrl-C 130; no traceback unless ``--debug``.  Progress and the chosen CAD
interfaces go to stderr on rank 0; ``--json`` prints a machine-readable summary on
stdout.  A batch prints a summary table and exits with 0 (all succeeded), 2 (some specs
had bad input), 3 (some failed numerically) or 1 (some failed otherwise).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import sys
from pathlib import Path

from reduce.spec import SPEC_HELP
from superelement.command import run_command

#: ``python -m reduce NAME ...`` runs ``<module>.main(rest)`` (each command in its own module).
SUBCOMMANDS = {"verify": "reduce.verify.cli", "faces": "reduce.faces"}


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m reduce",
        description="Reduce a solid FE component with two interface surfaces to a two-node "
                    "superelement file (Boer et al., Sects. 2-3). The mesh comes from a .msh "
                    "file, a meshes/ script or a CAD file (STEP, IGES, BREP). Several specs "
                    "are reduced one after another, with a summary table. Run under "
                    "`mpiexec -n N python -m reduce ...` for a parallel reduction.",
        epilog=SPEC_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", type=Path, nargs="*", help="component spec(s) (TOML); see the keys "
                                                      "below")
    p.add_argument("--batch", type=Path, metavar="LIST",
                   help="file with one spec path per line (# comments; relative to the file)")
    p.add_argument("--output", type=Path, metavar="FILE",
                   help="superelement file to write (overrides [output] file; one spec only; "
                        "default: the spec's output.file, or superelement.h5 next to it); "
                        "the mode shapes, if asked for, go to FILE's name + .modes.bp (or "
                        ".vtu), and the CAD mesh to FILE's name + .msh")
    p.add_argument("--cache", type=Path, metavar="DIR",
                   help="CAD mesh cache folder (default: [mesh] cache, or .reduce-cache next "
                        "to the output file)")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary (output file, DOFs, timings, frequencies, "
                        "checks, solver settings read back from the factor, chosen CAD "
                        "faces); a list for a batch")
    p.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    p.add_argument("--dry-run", action="store_true",
                   help="CAD spec: list the faces, pick p and q, mesh (cached), print the mesh "
                        "size and quality, and stop before the reduction (one spec only; "
                        "python -m reduce faces PART lists a part's faces without a spec)")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in SUBCOMMANDS:
        return importlib.import_module(SUBCOMMANDS[argv[0]]).main(argv[1:])
    return run_command("reduce", _body, argv)


def _body(argv: list[str]) -> int:
    args = _parser().parse_args(argv)
    from mpi4py import MPI

    rank = MPI.COMM_WORLD.rank
    specs = _specs(args)
    if args.batch is None and len(specs) == 1:
        return _single(args, specs[0], rank)
    return _batch(args, specs, rank)


def _specs(args) -> list[Path]:
    from superelement.errors import SpecError

    specs = list(args.spec)
    if args.batch is not None:
        from reduce.pipeline import read_batch_list

        try:
            specs += read_batch_list(args.batch)
        except OSError as exc:
            raise SpecError(f"{args.batch}: cannot read the batch list ({exc.strerror})") \
                from None
    if not specs:
        raise SpecError("no spec given (python -m reduce SPEC.toml [...] or --batch LIST)")
    if args.output is not None and len(specs) > 1:
        raise SpecError("--output needs a single spec; set [output] file in each spec")
    if args.dry_run and (len(specs) > 1 or args.batch is not None):
        raise SpecError("--dry-run needs a single spec")
    return specs


def _single(args, spec: Path, rank: int) -> int:
    quiet = args.quiet or rank
    if args.dry_run:
        from reduce.faces import dry_run

        return dry_run(spec, args.cache, quiet=args.quiet)
    _early_checks(spec, args.output)
    from reduce.pipeline import reduce

    result = reduce(spec, output_file=args.output, cache_dir=args.cache,
                    progress=None if quiet else _progress, notes=None if quiet else _note)
    if args.json and rank == 0:
        print(json.dumps(summary(result), indent=2, sort_keys=True))
    return 0


def _early_checks(spec: Path, output: Path | None) -> None:
    """The spec and its output paths, before DOLFINx is imported (bad input fails fast).

    With ``--output`` the paths are checked by :func:`reduce.pipeline.reduce` itself (it
    renames the other outputs along).
    """
    from reduce.paths import check_outputs
    from reduce.spec import load_spec

    found = load_spec(spec)
    if output is None:
        check_outputs(found)


def _batch(args, specs: list[Path], rank: int) -> int:
    from reduce.pipeline import exit_status, run_batch, summary_table

    quiet = args.quiet or rank
    items = run_batch(specs, cache_dir=args.cache,
                      progress=None if quiet else _named_progress,
                      notes=None if quiet else _named_note)
    if rank == 0:
        for item in items:
            if item.status != "ok":
                print(f"reduce: error: {item.spec}: {item.message}", file=sys.stderr)
        table = summary_table(items)
        if args.json:
            print(json.dumps([_item_summary(i) for i in items], indent=2, sort_keys=True))
            print(table, file=sys.stderr)
        else:
            print(table)
    return exit_status(items)


def _progress(stage: str, seconds: float) -> None:
    print(f"reduce: {stage:<17s} {seconds:8.2f} s", file=sys.stderr, flush=True)


def _note(text: str) -> None:
    print(f"reduce: {text}", file=sys.stderr, flush=True)


def _named_progress(name: str, stage: str, seconds: float) -> None:
    print(f"reduce: [{name}] {stage:<17s} {seconds:8.2f} s", file=sys.stderr, flush=True)


def _named_note(name: str, text: str) -> None:
    print(f"reduce: [{name}] {text}", file=sys.stderr, flush=True)


def summary(result) -> dict:
    """The machine-readable summary printed by ``--json``."""
    d = result.data
    found = {"output": str(result.output), "modes_file": str(result.modes_file or ""),
             "n_dofs": result.n_dofs, "l0": d.l0, "eta_names": list(d.eta_names),
             "timings_s": result.timings,
             "normal_frequencies_hz": [float(f) for f in d.normal_frequencies_hz],
             "checks": result.checks, "solver": d.provenance.get("solver", {}),
             "warping": d.provenance.get("warping", {}),
             "quadrature": d.provenance.get("quadrature", {})}
    faces = getattr(result, "faces", None)
    if faces:
        found["interfaces"] = {side: dataclasses.asdict(r) for side, r in faces.items()}
        found["mesh"] = {"file": result.cad.msh, "cached": result.mesh_cached,
                         "element_size_m": result.cad.size, "cad": result.cad.source,
                         "quality": dataclasses.asdict(result.cad.quality),
                         "warnings": list(result.cad.warnings)}
    return found


def _item_summary(item) -> dict:
    found = {"name": item.name, "spec": item.spec, "status": item.status,
             "message": item.message, "seconds": item.seconds}
    if item.result is not None:
        found |= summary(item.result)
    return found
