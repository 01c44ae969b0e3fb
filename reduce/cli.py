"""Command line: ``python -m reduce component.toml [--json] [--output FILE]``.

A thin wrapper over :func:`reduce.load_spec` and :func:`reduce.reduce_component`.
Bad input gives one line on stderr and exit status 2; progress goes to stderr on
rank 0; ``--json`` prints a machine-readable summary on stdout.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from dynamics.exceptions import SuperelementError
from reduce.spec import SPEC_HELP, load_spec

EXIT_BAD_INPUT = 2


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m reduce",
        description="Reduce a solid FE component with two interface surfaces to a two-node "
                    "superelement file (Boer et al., Sects. 2-3). Run under "
                    "`mpiexec -n N python -m reduce ...` for a parallel reduction.",
        epilog=SPEC_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", type=Path, help="component spec (TOML); see the keys below")
    p.add_argument("--output", type=Path, metavar="FILE",
                   help="superelement file to write (overrides [output] file; "
                        "default: the spec's output.file, or superelement.h5 next to it)")
    p.add_argument("--json", action="store_true",
                   help="print a JSON summary (output file, DOFs, timings, frequencies, checks)")
    p.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    from mpi4py import MPI

    rank = MPI.COMM_WORLD.rank
    try:
        spec = load_spec(args.spec)
        if args.output is not None:
            out = dataclasses.replace(spec.output, file=args.output.resolve())
            spec = dataclasses.replace(spec, output=out)
        from reduce.reductor import reduce_component

        result = reduce_component(spec, progress=None if args.quiet or rank else _progress)
    except SuperelementError as exc:
        if rank == 0:
            print(f"reduce: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.json and rank == 0:
        print(json.dumps(summary(result), indent=2, sort_keys=True))
    return 0


def _progress(stage: str, seconds: float) -> None:
    print(f"reduce: {stage:<17s} {seconds:8.2f} s", file=sys.stderr, flush=True)


def summary(result) -> dict:
    """The machine-readable summary printed by ``--json``."""
    d = result.data
    return {"output": str(result.output), "modes_file": str(result.modes_file or ""),
            "n_dofs": result.n_dofs, "l0": d.l0, "eta_names": list(d.eta_names),
            "timings_s": result.timings,
            "normal_frequencies_hz": [float(f) for f in d.normal_frequencies_hz],
            "checks": result.checks}
