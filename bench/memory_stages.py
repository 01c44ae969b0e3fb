"""Where the memory of one reduction goes: RSS at the boundaries inside the stages.

Runs the case of ``bench/bench_reduce.py`` (steel block, warping on both sides, normal
modes) in this process with marks (``bench/rss.py``) around the steps of the assembly,
the factorisation and the mode stages, and prints, per step, the resident memory after it,
the peak during it and the sizes of the sparse matrices (PETSc's ``MatGetInfo``)::

    PYTHONPATH=$PWD .venv/bin/python bench/memory_stages.py --size 0.003 --out mem.json

Not a test: it patches the reduction's functions to put the marks in.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from bench_reduce import SPEC
from rss import StageMemory


def _wrap(memory: StageMemory, owner, name: str, label: str | None = None) -> None:
    """Mark before and after ``owner.name`` (the call's peak is the mark after it)."""
    original = getattr(owner, name)

    @functools.wraps(original)
    def wrapped(*args, **kwargs):
        memory.mark(f"before {label or name}")
        out = original(*args, **kwargs)
        memory.mark(label or name)
        return out

    setattr(owner, name, wrapped)


def matrix_mb(A) -> dict:
    """Size of a PETSc AIJ matrix: nonzeros and PETSc's own memory figure [MB]."""
    info = A.getInfo()
    return {"rows": A.getSize()[0], "nz": int(info["nz_used"]),
            "memory_mb": round(info["memory"] / 2**20, 1),
            "csr_mb": round((info["nz_allocated"] * 12 + 4 * A.getSize()[0]) / 2**20, 1)}


def instrument(memory: StageMemory, sizes: dict) -> None:
    """Put the marks into the reduction (module attributes the stages look up)."""
    from reduce import operators, problem, quadrature, reductor, solvers
    from reduce.modes import constraint, lanczos, warping

    _wrap(memory, operators, "assemble")
    _wrap(memory, operators, "clamped")
    _wrap(memory, operators, "material_fields")
    _wrap(memory, quadrature, "choose")
    _wrap(memory, reductor, "check_mesh")
    _wrap(memory, solvers, "make_cholesky_ksp", "factorisation (analysis + numeric)")
    _wrap(memory, reductor, "constraint_modes")
    _wrap(memory, reductor, "warping_modes")
    _wrap(memory, reductor, "normal_modes")
    _wrap(memory, reductor, "_project", "projection")
    _wrap(memory, constraint, "InterfaceRows")
    _wrap(memory, warping, "interface_trace")
    _wrap(memory, lanczos, "block_lanczos")
    original = problem.build_problem

    def build(*args, **kwargs):
        p = original(*args, **kwargs)
        for key in ("K", "M", "K_clamped"):
            A = getattr(p, key, None)
            if A is not None:
                sizes[key] = matrix_mb(A)
        return p

    reductor.build_problem = build


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=float, default=0.005)
    p.add_argument("--normal", type=int, default=6)
    p.add_argument("--blr", default="false")
    p.add_argument("--extra", default="", help="more [solver] lines")
    p.add_argument("--petsc", nargs="*", default=[],
                   help="PETSc options KEY=VALUE, e.g. reduce_clamped_mat_mumps_icntl_35=3")
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args()
    memory, sizes = StageMemory(), {}
    from reduce.pipeline import reduce
    from reduce.spec import load_spec

    if args.petsc:
        from petsc4py import PETSc

        for item in args.petsc:
            key, _, value = item.partition("=")
            PETSc.Options()[key] = value

    memory.mark("imports")
    instrument(memory, sizes)
    with tempfile.TemporaryDirectory() as tmp:
        spec_path = Path(tmp) / "bench.toml"
        spec_path.write_text(SPEC.format(size=args.size, normal=args.normal, blr=args.blr,
                                         blr_tolerance=1e-8, degree=4,
                                         method="block-lanczos", layer="",
                                         extra=args.extra))
        spec = load_spec(spec_path)

        def progress(stage: str, _seconds: float) -> None:
            memory.mark(f"stage {stage}")

        r = reduce(spec, progress=progress)
    memory.mark("end")
    f = r.data.provenance["solver"]["factor"]
    result = {"n_dofs": r.n_dofs, "stages": memory.stages, "peak_mb": memory.peak_mb,
              "matrices": sizes, "mumps_mb": f["memory_mb"],
              "factor_entries": f["INFOG(29)_factor_entries"], "factor": f,
              "frequencies_hz": r.frequencies_hz.tolist(), "S_bar": r.S_bar.tolist(),
              "M_bar": r.M_bar.tolist()}
    print(f"{r.n_dofs} DOFs, peak {memory.peak_mb:.0f} MB, INFOG(22) "
          f"{f['memory_mb']['INFOG(22)_used_sum']} MB, ICNTL(35) {f['ICNTL(35)']}, "
          f"(22) {f['ICNTL(22)']}; {f['memory_mb']}")
    for name, e in memory.stages.items():
        print(f"  {name:45s} rss {e['rss_mb']:8.1f}  peak {e['peak_mb']:8.1f}")
    for name, e in sizes.items():
        print(f"  {name}: {e}")
    if args.out:
        args.out.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
