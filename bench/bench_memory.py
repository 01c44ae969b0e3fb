"""Memory of the reduction's factorisation: in core, out of core, BLR, compressed blocks.

Each case is a ``bench/bench_reduce.py`` case (the steel block, warping on both sides, six
normal modes, a fresh process) with one of the memory settings of ``[solver]``
(docs/reduce.md, "Memory of very large models"), and every row is what MUMPS reports after
the factorisation: its estimates of the memory an in-core and an out-of-core factorisation
need (full rank INFOG(17)/(27), BLR INFOG(37)/(39), summed over the ranks), what the
factorisation used (INFOG(22)), the out-of-core files, and the process's peak memory::

    .venv/bin/python bench/bench_memory.py --sizes 0.005 0.004 0.003 --ranks 1 \\
        --settings in-core out-of-core blr blr+cb blr+cb+ooc --out memory.json \\
        --docs docs/benchmarks.md

``--ooc-dir`` is ``solver.out_of_core_dir`` (default: the system's temporary folder, which
must not be a RAM disk for the out-of-core rows to mean anything).  Not a test; sizes below
0.003 (> 200k DOFs) need most of the machine: run them alone, on an idle machine.
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

from bench_reduce import _load, _replace, _seconds, run_case

BEGIN, END = "<!-- bench_memory table: begin -->", "<!-- bench_memory table: end -->"
SCALE_BEGIN = "<!-- bench_memory scale: begin -->"
SCALE_END = "<!-- bench_memory scale: end -->"

#: The named settings: (solver.blr, more [solver] lines).
SETTINGS = {
    "in-core": ("false", ""),
    "out-of-core": ("false", "out_of_core = true"),
    "blr": ("true", ""),
    "blr+cb": ("true", "compress_contribution_blocks = true"),
    "blr+ucfs": ("true", 'blr_variant = "UCFS"'),
    "blr+cb+ooc": ("true", "compress_contribution_blocks = true\nout_of_core = true"),
    "blr-fr+cb+ooc": ("true", 'compress_contribution_blocks = true\nout_of_core = true\n'
                              'blr_factors = "full-rank"'),
}

HEADER = ("| DOFs | ranks | settings | factor, read back | estimate in core: full rank / BLR "
          "[MB] | estimate out of core: full rank / BLR [MB] | used by the factorisation [MB] "
          "| out-of-core files | factor [s] | V + W_d + W_f [s] | job [s] | peak RSS | load "
          "| commit, date |\n" + "|---" * 14 + "|")


def _factor(r: dict) -> str:
    f = r["solver"]["factor"]
    parts = [f"ICNTL(22) = {f['ICNTL(22)']}", f"(35) = {f['ICNTL(35)']}"]
    if f["ICNTL(35)"]:
        parts += [f"(36) = {f['ICNTL(36)']}", f"(37) = {f['ICNTL(37)']}",
                  f"{100 * f['blr_compression']:.0f} % of the entries"]
    return ", ".join(parts)


def row(r: dict) -> str:
    """One markdown row."""
    t, f = r["timings_s"], r["solver"]["factor"]
    m = f["memory_mb"]
    files = f.get("out_of_core_files") or {}
    ooc = f"{files['files']} files, {files['mb'] / 1024:.2f} GB" if files else "–"
    modes = sum(t.get(k, 0.0) for k in ("constraint_modes", "warping_modes", "normal_modes"))
    blr = bool(f["ICNTL(35)"])
    cells = [f"{r['n_dofs']:,}".replace(",", " "), r["ranks"], r["settings"], _factor(r),
             f"{m['INFOG(17)_estimate_in_core_sum']} / "
             f"{m['INFOG(37)_estimate_blr_in_core_sum'] if blr else '–'}",
             f"{m['INFOG(27)_estimate_out_of_core_sum']} / "
             f"{m['INFOG(39)_estimate_blr_out_of_core_sum'] if blr else '–'}",
             m["INFOG(22)_used_sum"], ooc, _seconds(t, "factorization"), f"{modes:.1f}",
             f"{r['job_s']:.1f}", f"{r['peak_rss_mb_total'] / 1024:.2f} GB", _load(r),
             f"{r['commit']}, {r['date']}"]
    return "| " + " | ".join(str(c) for c in cells) + " |"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[0.005])
    p.add_argument("--ranks", type=int, nargs="+", default=[1])
    p.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=tuple(SETTINGS))
    p.add_argument("--ooc-dir", type=Path, default=None, help="solver.out_of_core_dir")
    p.add_argument("--out", type=Path, default=None, help="write all results as JSON")
    p.add_argument("--docs", type=Path, default=None, help="rewrite the table of this page")
    p.add_argument("--table", choices=("main", "scale"), default="main",
                   help="which table --docs rewrites (scale: the 1M/2M rows)")
    p.add_argument("--from-json", type=Path, default=None, help="results of an earlier --out")
    args = p.parse_args()
    results = json.loads(args.from_json.read_text()) if args.from_json else []
    if not args.from_json:
        print(HEADER.splitlines()[0])
        for size, ranks, name in itertools.product(args.sizes, args.ranks, args.settings):
            blr, extra = SETTINGS[name]
            if "out_of_core" in extra and args.ooc_dir is not None:
                extra += f'\nout_of_core_dir = "{args.ooc_dir.resolve()}"'
            r = run_case(size, ranks, 6, blr, extra=extra) | {"settings": name}
            results.append(r)
            print(row(r), flush=True)
            if args.out:
                args.out.write_text(json.dumps(results, indent=2))
    if args.docs:
        text = args.docs.read_text()
        begin, end = (SCALE_BEGIN, SCALE_END) if args.table == "scale" else (BEGIN, END)
        if begin not in text or end not in text:
            raise SystemExit(f"{args.docs}: no {begin} ... {end} markers")
        body = "\n".join([HEADER] + [row(r) for r in results])
        args.docs.write_text(_replace(text, begin, end, body))


if __name__ == "__main__":
    main()
