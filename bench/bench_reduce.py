"""Benchmark of `reduce`: stage timings, peak memory, (whole reduction) / (one factorisation).

The model is the steel block of solver-notes.md (0.25 x 0.04 x 0.02 m, P2 tetrahedra from
meshes/block.py), both interfaces with warping, and ``--normal`` fixed-interface modes.
Each case runs in a fresh process (serial or ``mpiexec -n 2``), so peak memory is per run.

    .venv/bin/python bench/bench_reduce.py --sizes 0.008 0.005 --ranks 1 2
    .venv/bin/python bench/bench_reduce.py --sizes 0.0025 --ranks 1 2 --normal 20   # ~200k DOFs

Not a test. Keep runs at or below 200k DOFs on the shared 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

SPEC = """
[mesh]
script = "block"
parameters = {{ l = 0.25, h = 0.04, t = 0.02, element_size = {size} }}

[[material]]
group = "solid"
E = 2.1e11
nu = 0.3
rho = 7850.0

[interface.p]
group = "p"
warping = true

[interface.q]
group = "q"
warping = true

[modes]
normal = {normal}

[solver]
blr = {blr}

[output]
file = "se.h5"
"""


def worker(spec_path: str) -> None:
    """Run one reduction in this process and print a JSON line (rank 0)."""
    import resource

    from mpi4py import MPI

    from reduce.reductor import reduce_component
    from reduce.spec import load_spec

    r = reduce_component(load_spec(spec_path))
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    rss = MPI.COMM_WORLD.gather(rss_mb, root=0)
    if MPI.COMM_WORLD.rank == 0:
        t = r.timings
        reduction = sum(v for k, v in t.items() if k not in ("mesh", "output"))
        print(json.dumps({
            "n_dofs": r.n_dofs, "ranks": MPI.COMM_WORLD.size, "timings_s": t,
            "reduction_s": reduction,
            "reduction_over_factorization": reduction / t["factorization"],
            "peak_rss_mb_per_rank": rss, "peak_rss_mb_total": sum(rss),
            "warping": r.data.provenance["warping"],
            "factorizations": r.checks["factorizations"],
            "frequencies_hz": r.frequencies_hz.tolist()}))


def run_case(size: float, ranks: int, normal: int, blr: bool) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "bench.toml"
        spec.write_text(SPEC.format(size=size, normal=normal, blr=str(blr).lower()))
        cmd = [sys.executable, __file__, "--worker", str(spec)]
        if ranks > 1:
            cmd = [str(Path(sys.executable).parent / "mpiexec"), "-n", str(ranks), *cmd]
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
        if res.returncode:
            raise RuntimeError(res.stderr)
        line = [s for s in res.stdout.splitlines() if s.startswith("{")][-1]
        return {"element_size": size, "normal": normal, "blr": blr, **json.loads(line)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[0.008, 0.005])
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    p.add_argument("--normal", type=int, default=6)
    p.add_argument("--blr", action="store_true")
    p.add_argument("--out", type=Path, default=None, help="write all results as JSON")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        worker(args.worker)
        return
    results = []
    print(f"{'DOFs':>8} {'np':>3} {'factor':>7} {'V':>6} {'W_d':>6} {'W_f':>6} {'total':>7} "
          f"{'ratio':>6} {'CG it':>6} {'RSS MB':>7}")
    for size in args.sizes:
        for ranks in args.ranks:
            r = run_case(size, ranks, args.normal, args.blr)
            results.append(r)
            t = r["timings_s"]
            it = sum(w["cg_iterations"] for w in r["warping"].values())
            print(f"{r['n_dofs']:8d} {ranks:3d} {t['factorization']:7.2f} "
                  f"{t['constraint_modes']:6.2f} {t.get('warping_modes', 0):6.2f} "
                  f"{t.get('normal_modes', 0):6.2f} {r['reduction_s']:7.2f} "
                  f"{r['reduction_over_factorization']:6.1f} {it:6d} "
                  f"{r['peak_rss_mb_total']:7.0f}", flush=True)
    if args.out:
        args.out.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
