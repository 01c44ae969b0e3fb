"""Benchmark of `reduce`: stage timings, passes over the factor, peak memory, solver read-back.

The model is the steel block of solver-notes.md (0.25 x 0.04 x 0.02 m, P2 tetrahedra from
meshes/block.py), both interfaces with warping, and ``--normal`` fixed-interface modes.
Each case runs in a fresh process (serial or ``mpiexec -n 2``), so peak memory is per run.
Every row carries the solver settings read back from the MUMPS factor after set-up
(ordering used, ICNTL(35), CNTL(7), entries after BLR compression), not the request.

    .venv/bin/python bench/bench_reduce.py --sizes 0.005 0.003 --ranks 1 --blr false true \\
        --out bench.json --docs docs/benchmarks.md        # 44k, 170k DOFs, exact and BLR

``--docs`` rewrites the tables between the ``bench_reduce`` markers of that page from all
results of this run (``--from-json FILE`` regenerates them from a saved ``--out`` without
running anything).  Three ratios to one factorisation are reported: ``modes`` =
(factorisation + constraint, warping and normal modes) / factorisation, the issue's "whole
reduction"; ``all``, which also counts assembly and projection (everything but meshing
and output); ``job``, the whole job from the mesh to the written file.  Peak memory is
the highest resident set of every rank, summed, and every stage's resident set at its end and
peak during it are in the JSON (``rss_stages_mb_per_rank``, ``bench/rss.py``); the load
average is read before and after each case.

The reference for the assembly is a **plain DOLFINx assembly** of K and M in the same
process, after the reduction: the mesh file the reduction read, the same P2 element, one
form for K and one for M with the material as constants, forms compiled (JIT, cached) before
the clock starts, then ``assemble_matrix`` of each (sparsity pattern, element kernels,
insertion) and nothing else.  The reduction's "assembly" stage is everything between the
mesh and the factorisation (mesh quality, interfaces, local frame, material fields, K, M
and their clamped copies).  The CPU time of every stage (``time.process_time`` of rank 0)
is recorded next to its wall time: on the shared machine the wall times follow the load,
the CPU times much less.

``--before COMMIT`` runs every case first with the code of that commit (``git archive``
into a temporary folder), then with this checkout's (or ``--after COMMIT``'s), back to
back, ``--repeat`` times; the pairs go to the before/after table, and ``--keep DIR`` keeps
each run's superelement file for ``bench/compare_superelements.py``.  The plain assembly
and this script are the same for both.  ``--warping-layer 0 1`` runs each case with the
Jacobi warping CG (the method before issue 15 item 4) and with the layer preconditioner;
``--table warping --docs PAGE`` writes those rows into the warping table (W_d stage, its
passes, and the agreement of S̄, M̄, frequencies and W_d traces with the serial Jacobi row
of the same size).  Not a test; sizes below 0.003 (> 200k DOFs) need most of the machine:
run them alone, on an idle machine.
"""

from __future__ import annotations

import argparse
import io
import itertools
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

SPEC = """
[mesh]
script = "block"
parameters = {{ l = 0.25, h = 0.04, t = 0.02, element_size = {size} }}

[[material]]
group = "solid"
E_Pa = 2.1e11
nu = 0.3
rho_kg_per_m3 = 7850.0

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
blr_tolerance = {blr_tolerance}
warping_coarse_degree = {degree}
{layer}eigen_method = "{method}"
{extra}

[output]
file = "se.h5"
"""

#: The stages of the issue's "whole reduction" (one factorisation and the 12 + 2 + n modes).
MODE_STAGES = ("factorization", "constraint_modes", "warping_modes", "normal_modes")
BEGIN, END = "<!-- bench_reduce table: begin -->", "<!-- bench_reduce table: end -->"
PAIR_BEGIN = "<!-- bench_reduce before-after: begin -->"
PAIR_END = "<!-- bench_reduce before-after: end -->"
WARP_BEGIN = "<!-- bench_reduce warping: begin -->"
WARP_END = "<!-- bench_reduce warping: end -->"
SCALE_BEGIN = "<!-- bench_reduce scale: begin -->"
SCALE_END = "<!-- bench_reduce scale: end -->"


def worker(spec_path: str) -> None:
    """Run one reduction in this process, then the plain assembly; print a JSON line (rank 0)."""
    import resource

    from mpi4py import MPI

    from plain_assembly import plain_assembly  # bench/, next to this script
    from rss import StageMemory

    from reduce.pipeline import reduce
    from reduce.spec import load_spec

    spec = load_spec(spec_path)
    cpu, last = {}, [time.process_time()]
    memory = StageMemory()

    def progress(stage: str, _seconds: float) -> None:
        now = time.process_time()
        cpu[stage], last[0] = now - last[0], now
        memory.mark(stage)

    r = reduce(spec, progress=progress)
    import reduce as package
    memory.mark("end")
    # the stage marks reset ru_maxrss with the peak; without /proc only ru_maxrss is there
    rss_mb = memory.peak_mb or resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    rss = MPI.COMM_WORLD.gather(rss_mb, root=0)
    stages_rss = MPI.COMM_WORLD.gather(memory.stages, root=0)
    m = spec.materials[0]
    plain = plain_assembly(spec.output.file.with_suffix(".msh"), spec.mesh.degree,
                           m.E, m.nu, m.rho)
    if MPI.COMM_WORLD.rank == 0:
        t = r.timings
        reduction = sum(v for k, v in t.items() if k not in ("mesh", "output"))
        modes = sum(t.get(k, 0.0) for k in MODE_STAGES)
        print(json.dumps({
            "code": str(Path(package.__file__).resolve().parents[1]),
            "n_dofs": r.n_dofs, "ranks": MPI.COMM_WORLD.size, "timings_s": t,
            "cpu_timings_s": cpu, "plain_assembly": plain,
            "assembly_over_plain": t["assembly"] / plain["wall_s"],
            "job_s": sum(t.values()), "job_over_factorization": sum(t.values())
            / t["factorization"],
            "reduction_s": reduction, "modes_s": modes,
            "reduction_over_factorization": reduction / t["factorization"],
            "modes_over_factorization": modes / t["factorization"],
            "peak_rss_mb_per_rank": rss, "peak_rss_mb_total": sum(rss),
            "rss_stages_mb_per_rank": stages_rss,
            "warping": r.data.provenance["warping"],
            "solver": r.data.provenance["solver"],
            "quadrature": r.data.provenance.get("quadrature", {}),
            "factorizations": r.checks["factorizations"],
            "frequencies_hz": r.frequencies_hz.tolist(),
            "S_bar": r.S_bar.tolist(), "M_bar": r.M_bar.tolist(),
            "traces": {k: tr.displacements.tolist() for k, tr in r.data.traces.items()}}))


def _commit(rev: str = "HEAD") -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", rev], capture_output=True,
                              text=True, cwd=Path(__file__).parent, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"


def export(rev: str, into: Path) -> Path:
    """The tree of commit ``rev`` of this repository unpacked in ``into`` (``git archive``).

    Run from the repository root: in a subdirectory ``git archive`` packs only that one.
    """
    tar = subprocess.run(["git", "archive", "--format=tar", rev], capture_output=True,
                         cwd=Path(__file__).resolve().parents[1])
    if tar.returncode:
        raise SystemExit(f"--before {rev}: {tar.stderr.decode().strip()}")
    with tarfile.open(fileobj=io.BytesIO(tar.stdout)) as archive:
        archive.extractall(into, filter="data")
    return into


def run_case(size: float, ranks: int, normal: int, blr: str, blr_tolerance: float = 1e-8,
             degree: int = 4, method: str = "block-lanczos", *, layer: float | None = None,
             code: tuple[Path, str] | None = None, keep: Path | None = None,
             extra: str = "") -> dict:
    """One reduction in a fresh process; its JSON line with the load averages around it.

    ``code``: (folder, commit) of the code to run (default: this checkout's);
    ``keep``: copy the superelement file there; ``layer``: solver.warping_layer (None:
    not in the spec, the code's default; older commits do not know the key); ``extra``:
    more ``[solver]`` lines (``bench/bench_memory.py``).
    """
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "bench.toml"
        blr_value = blr if blr in ("true", "false") else f'"{blr}"'
        spec.write_text(SPEC.format(size=size, normal=normal, blr=blr_value,
                                    blr_tolerance=blr_tolerance, degree=degree, method=method,
                                    layer="" if layer is None else
                                    f"warping_layer = {layer}\n", extra=extra))
        cmd = [sys.executable, __file__, "--worker", str(spec)]
        if ranks > 1:
            cmd = [str(Path(sys.executable).parent / "mpiexec"), "-n", str(ranks), *cmd]
        repo = str(code[0] if code else Path(__file__).resolve().parents[1])
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [repo, *filter(None, [os.environ.get("PYTHONPATH")])]))
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=3600, env=env,
                             cwd=tmp)
        if res.returncode:
            raise RuntimeError(res.stderr)
        line = json.loads([s for s in res.stdout.splitlines() if s.startswith("{")][-1])
        ran = line.pop("code")
        if Path(ran) != Path(repo).resolve():  # e.g. an editable install shadowing it
            raise RuntimeError(f"the worker ran the code in {ran}, not the one in {repo}")
        if keep is not None:
            keep.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(Path(tmp) / "se.h5", keep)
        return {"element_size": size, "normal": normal, "blr": blr,
                "blr_tolerance": blr_tolerance, "coarse_degree": degree, "warping_layer": layer,
                "eigen_method": method, "extra": extra,
                "commit": code[1] if code else _commit(),
                "load_before": load_before, "load_after": os.getloadavg(),
                "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                **line}


def factor_cell(r: dict) -> str:
    """The factor as MUMPS reports it after set-up: ordering used, full rank or BLR."""
    f = r["solver"]["factor"]
    if f["ICNTL(35)"]:
        kind = (f"BLR, ICNTL(35) = {f['ICNTL(35)']}, CNTL(7) = {f['CNTL(7)']:g}, "
                f"{100 * f['blr_compression']:.0f} % of the entries")
    else:
        kind = "full rank, ICNTL(35) = 0"
    return f"{f['ordering_used']} (INFOG(7) = {f['INFOG(7)']}), {kind}"


def _passes(r: dict) -> str:
    """Passes over the factor per stage, with the right-hand-side columns in brackets."""
    p = r["solver"]["passes"]
    stages = [p.get(k, {}) for k in ("constraint_modes", "warping_modes", "normal_modes")]
    return " / ".join(f"{q.get('passes', 0)} ({q.get('columns', 0)})" for q in stages)


HEADER = ("| DOFs | ranks | factor, read back | mesh | assembly | plain K+M | factor | V (12) | "
          "W_d (2) | W_f | projection | output | modes | all | job | assembly / plain | "
          "passes (columns) V / W_d / W_f | CG steps p+q | CG-corrected steps | peak RSS | load | "
          "commit, date |\n" + "|---" * 22 + "|")


def _seconds(t: dict, stage: str, digits: int = 1) -> str:
    return f"{t[stage]:.{digits}f}" if stage in t else "–"


def _plain(r: dict, key: str = "wall_s") -> str:
    return f"{r['plain_assembly'][key]:.1f}" if "plain_assembly" in r else "–"


def _load(r: dict) -> str:
    return f"{r['load_before'][0]:.1f} / {r['load_after'][0]:.1f}"


def _assembly_over_plain(r: dict) -> str:
    """'wall (cpu)' of the assembly stage over the plain assembly."""
    if "plain_assembly" not in r:
        return "–"
    cpu = r.get("cpu_timings_s", {}).get("assembly")
    return _both(r["assembly_over_plain"],
                 None if cpu is None else cpu / r["plain_assembly"]["cpu_s"], 2)


def table_row(r: dict) -> str:
    """One markdown row of the reduce table."""
    t = r["timings_s"]
    it = "+".join(str(w["cg_iterations"]) for w in r["warping"].values())
    cg = r["solver"]["passes"]["all"]["cg_steps"]
    dofs = f"{r['n_dofs']:,}".replace(",", " ")
    job = f"{r['job_over_factorization']:.2f}" if "job_over_factorization" in r else "–"
    over = _assembly_over_plain(r)
    cells = [dofs, r["ranks"], factor_cell(r), _seconds(t, "mesh"), _seconds(t, "assembly"),
             _plain(r), _seconds(t, "factorization"), _seconds(t, "constraint_modes", 2),
             _seconds(t, "warping_modes"), _seconds(t, "normal_modes"),
             _seconds(t, "projection", 2), _seconds(t, "output", 2),
             f"**{r['modes_over_factorization']:.2f}**",
             f"{r['reduction_over_factorization']:.2f}", job, over, _passes(r), it, cg,
             f"{r['peak_rss_mb_total'] / 1024:.2f} GB", _load(r), f"{r['commit']}, {r['date']}"]
    return "| " + " | ".join(str(c) for c in cells) + " |"


PAIR_HEADER = ("| DOFs | ranks | code | mesh | assembly | plain K+M | assembly / plain | "
               "factor | V + W_d + W_f | projection + output | job | job / factor | load | "
               "date |\n" + "|---" * 14 + "|")


def _both(wall: float, cpu: float | None, digits: int = 1) -> str:
    """'wall (cpu)' seconds or ratios."""
    return f"{wall:.{digits}f}" + ("" if cpu is None else f" ({cpu:.{digits}f})")


def pair_row(r: dict) -> str:
    """One row of the before/after table: wall time (CPU time of rank 0) of each part."""
    t, c = r["timings_s"], r.get("cpu_timings_s", {})

    def part(*stages):
        cpu = sum(c.get(s, 0.0) for s in stages) if c else None
        return sum(t.get(s, 0.0) for s in stages), cpu

    plain = r["plain_assembly"]
    assembly, factor, job = part("assembly"), part("factorization"), part(*t)
    ratio = (assembly[0] / plain["wall_s"],
             None if assembly[1] is None else assembly[1] / plain["cpu_s"])
    job_ratio = (job[0] / factor[0], None if job[1] is None else job[1] / factor[1])
    dofs = f"{r['n_dofs']:,}".replace(",", " ")
    cells = [dofs, r["ranks"], f"{r['code']} ({r['commit']})", _both(*part("mesh")),
             _both(*assembly), _both(plain["wall_s"], plain["cpu_s"]), _both(*ratio, 2),
             _both(*factor), _both(*part("constraint_modes", "warping_modes", "normal_modes")),
             _both(*part("projection", "output"), 2), _both(*job), _both(*job_ratio, 2),
             _load(r), r["date"]]
    return "| " + " | ".join(str(x) for x in cells) + " |"


WARP_HEADER = ("| DOFs | ranks | factor, read back | W_d preconditioner | factor | W_d (2) | "
               "passes W_d | CG steps p+q | CG-corrected steps (all stages) | "
               "vs. Jacobi row: S̄ / M̄ / f / W_d traces | modes | load | commit, date |\n"
               + "|---" * 13 + "|")


def preconditioner_cell(r: dict) -> str:
    """The warping CG's preconditioner as the provenance records it."""
    precs = [w.get("preconditioner", {}) for w in r["warping"].values()]
    if not precs or precs[0].get("kind", "jacobi") == "jacobi":
        return "Jacobi"
    dofs = "+".join(f"{p['dofs']:,}".replace(",", " ") for p in precs)
    seconds = max(p["seconds"] for p in precs)
    return (f"layer δ = {1e3 * precs[0]['thickness_m']:.1f} mm, {dofs} DOFs, "
            f"{seconds:.2f} s")


def _relative(a, b) -> float:
    import numpy as np

    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)) if b.size else 0.0


def agreement_cell(r: dict, results: list[dict]) -> str:
    """Largest relative differences of S̄, M̄, frequencies, W_d traces from r's Jacobi row.

    The reference is the serial full-rank row with ``warping_layer = 0`` (the warping CG
    before the layer preconditioner) of the same DOF count, if the results have one.
    """
    ref = [q for q in results if q["n_dofs"] == r["n_dofs"] and q["ranks"] == 1
           and q["blr"] == "false" and q.get("warping_layer", 1.0) == 0]
    if not ref or ref[0] is r:
        return "reference" if ref else "–"
    q = ref[0]
    cells = [f"{_relative(r[k], q[k]):.0e}" for k in ("S_bar", "M_bar", "frequencies_hz")]
    if "traces" in r and "traces" in q:
        cells.append(f"{max(_relative(r['traces'][k], v) for k, v in q['traces'].items()):.0e}")
    return " / ".join(cells)


def warping_row(r: dict, results: list[dict]) -> str:
    """One row of the warping table (issue 15 item 4): the W_d stage, before and after."""
    t = r["timings_s"]
    it = "+".join(str(w["cg_iterations"]) for w in r["warping"].values())
    dofs = f"{r['n_dofs']:,}".replace(",", " ")
    passes = r["solver"]["passes"].get("warping_modes", {}).get("passes", 0)
    cells = [dofs, r["ranks"], factor_cell(r), preconditioner_cell(r),
             _seconds(t, "factorization"), _seconds(t, "warping_modes"), passes, it,
             r["solver"]["passes"]["all"]["cg_steps"], agreement_cell(r, results),
             f"**{r['modes_over_factorization']:.2f}**", _load(r),
             f"{r['commit']}, {r['date']}"]
    return "| " + " | ".join(str(c) for c in cells) + " |"


def warping_table(results: list[dict]) -> str:
    """The warping table of the results (header, one row each)."""
    return "\n".join([WARP_HEADER] + [warping_row(r, results) for r in results])


def table(results: list[dict]) -> str:
    """The markdown table of the results of this checkout's code (header, one row each)."""
    return "\n".join([HEADER] + [table_row(r) for r in results if r.get("code") != "before"])


def pair_table(results: list[dict]) -> str:
    """The before/after table (runs of ``--before``), in the order they ran."""
    return "\n".join([PAIR_HEADER] + [pair_row(r) for r in results if "code" in r])


def _replace(text: str, begin: str, end: str, body: str) -> str:
    pattern = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
    return pattern.sub(lambda _: f"{begin}\n{body}\n{end}", text)


def update_docs(path: Path, results: list[dict], which: str = "main") -> None:
    """Replace the tables between the bench_reduce markers of ``path``.

    The before/after table is rewritten only when the results have pairs (``--before``)
    and the page has its markers.  ``which = "warping"`` rewrites the warping table only,
    ``"pairs"`` the before/after table only, ``"scale"`` the table of the large runs (the
    main table's columns, its own markers).
    """
    text = path.read_text()
    markers = {"warping": (WARP_BEGIN, WARP_END, warping_table),
               "pairs": (PAIR_BEGIN, PAIR_END, pair_table),
               "scale": (SCALE_BEGIN, SCALE_END, table)}
    if which in markers:
        begin, end, body = markers[which]
        if begin not in text or end not in text:
            raise SystemExit(f"{path}: no {begin} ... {end} markers")
        path.write_text(_replace(text, begin, end, body(results)))
        return
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{path}: no {BEGIN} ... {END} markers")
    text = _replace(text, BEGIN, END, table(results))
    if any("code" in r for r in results) and PAIR_BEGIN in text and PAIR_END in text:
        text = _replace(text, PAIR_BEGIN, PAIR_END, pair_table(results))
    path.write_text(text)


def _cases(args, before: Path | None = None, after: Path | None = None) -> list[dict]:
    """Run every case (each ``--before`` pair back to back), printing rows as they come."""
    results = []
    codes = [(None, None)]
    if before:
        codes = [("before", (before, _commit(args.before))),
                 ("after", (after, _commit(args.after)) if after else None)]
    print(PAIR_HEADER.splitlines()[0] if before else HEADER.splitlines()[0])
    for rep in range(args.repeat):
        for size, ranks, blr, layer in itertools.product(args.sizes, args.ranks, args.blr,
                                                         args.warping_layer):
            for label, code in codes:
                keep = None if args.keep is None else \
                    args.keep / f"{size:g}_{ranks}_{blr}_{layer}_{label or 'run'}_{rep + 1}.h5"
                r = run_case(size, ranks, args.normal, blr, args.blr_tolerance,
                             args.coarse_degree, args.eigen_method, layer=layer, code=code,
                             keep=keep)
                if label is not None:
                    r["code"] = label
                results.append(r)
                print(pair_row(r) if label else table_row(r), flush=True)
                if args.out:
                    args.out.write_text(json.dumps(results, indent=2))
    return results


def _run(args) -> list[dict]:
    if not args.before:
        return _cases(args)
    with tempfile.TemporaryDirectory() as tmp:
        before = export(args.before, Path(tmp) / "before")
        after = export(args.after, Path(tmp) / "after") if args.after else None
        return _cases(args, before, after)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[0.008, 0.005])
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    p.add_argument("--normal", type=int, default=6)
    p.add_argument("--blr", nargs="+", default=["auto"], choices=("auto", "true", "false"),
                   help="solver.blr of each case (several: one case each)")
    p.add_argument("--blr-tolerance", type=float, default=1e-8, help="solver.blr_tolerance")
    p.add_argument("--coarse-degree", type=int, default=4,
                   help="solver.warping_coarse_degree (polynomial deflation of the warping CG)")
    p.add_argument("--warping-layer", type=float, nargs="+", default=[None],
                   help="solver.warping_layer of each case (0: Jacobi, the warping CG before)")
    p.add_argument("--table", choices=("main", "warping", "pairs", "scale"),
                   default="main",
                   help="which table --docs rewrites (warping: the W_d before/after table; "
                        "pairs: the --before table; scale: the 1M/2M table)")
    p.add_argument("--eigen-method", default="block-lanczos",
                   choices=("block-lanczos", "krylov-schur"), help="solver.eigen_method")
    p.add_argument("--before", default=None, metavar="COMMIT",
                   help="run each case with the code of this commit, then with this checkout's")
    p.add_argument("--after", default=None, metavar="COMMIT",
                   help="with --before: the code of this commit instead of this checkout's")
    p.add_argument("--repeat", type=int, default=1, help="run all cases this many times")
    p.add_argument("--keep", type=Path, default=None,
                   help="copy every run's superelement file into this folder")
    p.add_argument("--out", type=Path, default=None, help="write all results as JSON")
    p.add_argument("--docs", type=Path, default=None,
                   help="rewrite the bench_reduce tables of this markdown page")
    p.add_argument("--from-json", type=Path, default=None,
                   help="results of an earlier --out instead of running")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        worker(args.worker)
        return
    results = json.loads(args.from_json.read_text()) if args.from_json else _run(args)
    if args.docs:
        update_docs(args.docs, results, args.table)


if __name__ == "__main__":
    main()
