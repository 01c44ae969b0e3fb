"""Before/after of the transient's speed (issue 16 item 4), for ``bench_dynamics.py --before``.

Two scenarios, each run in a fresh interpreter with the packages ``dynamics`` and
``superelement`` of either this checkout ("after") or a *before* commit (``git archive``
into a temporary folder, first on ``PYTHONPATH``), one BLAS thread, alternately
before / after ``--repeat`` times in the same invocation:

* ``mechanism``: the 0.4 s Eq. (40) response of the 60-DOF Sect. 5.3 mechanism
  (tests/dynamics/mechanism_model.py, gravity, from the undeformed state), rtol 1e-4,
  atol 1e-6, ρ∞ 0.8;
* ``free``: the demo superelement (``python -m cases demo`` writes out/demo/
  superelement.h5) bent by a static tip load, released free with a spin of 20 rad/s about
  (1, ½, 1) and a drift of 0.3 m/s, 1 s, rtol 1e-4, atol 1e-6, ρ∞ 0.8.

Each run reports its wall time and its process CPU time (the machine is shared: CPU time
is the better measure of the work, wall time is what a user waits).  The trajectories are
compared at the output times of the first "before" run: node positions (max over nodes of
|Δr|) and η̄, interpolated with cubic Hermite polynomials through (q, q̇) of every accepted
step (error O(h⁴), far below the differences shown); with ``accuracy`` also against a run
of the after code with 10× tighter tolerances.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from dynamics_before_after import MODEL_SETUP, before_tree

ROOT = Path(__file__).resolve().parents[1]

SCENARIO = r'''
import json, sys, time
import numpy as np
sys.path.insert(0, "{root}/tests/dynamics")
from dynamics.analyses.transient import GeneralizedAlpha, TransientSettings, solve_transient
name, t_end, rtol, atol = "{name}", {t_end}, {rtol}, {atol}
''' + MODEL_SETUP + r'''
settings = TransientSettings(h0=1e-4, rtol=rtol, atol=atol, scheme=GeneralizedAlpha(0.8))
c0, t0 = time.process_time(), time.perf_counter()
r = solve_transient(asm, t_end, q0=q0, v0=v0, settings=settings)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print("RESULT " + json.dumps(dict(
    wall=wall, cpu=cpu, ok=bool(r.success), message=r.message, counters=r.counters,
    n_nodes=asm.model.n_nodes, t=r.t.tolist(), q=r.q.tolist(), v=r.v.tolist())))
'''

#: name -> (t_end, rtol, atol)
SCENARIOS = {"mechanism": (0.4, 1e-4, 1e-6), "free": (1.0, 1e-4, 1e-6)}


def run(tree: Path, name: str, superelement: Path, tighten: float = 1.0) -> dict:
    """One scenario in a fresh interpreter with ``tree`` first on the path."""
    t_end, rtol, atol = SCENARIOS[name]
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
               MKL_NUM_THREADS="1", PYTHONPATH=str(tree))
    code = SCENARIO.format(root=ROOT, name=name, t_end=t_end, rtol=rtol / tighten,
                           atol=atol / tighten, superelement=superelement)
    proc = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env,
                          capture_output=True, text=True, check=False)
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    if proc.returncode or not lines:
        raise RuntimeError(f"scenario {name} in {tree} failed:\n{proc.stderr[-2000:]}")
    out = json.loads(lines[-1][len("RESULT "):])
    for key in ("t", "q", "v"):
        out[key] = np.array(out[key])
    return out


def hermite(res: dict, t: np.ndarray) -> np.ndarray:
    """q of a result at the times t: cubic Hermite through (q, q̇) of its steps."""
    T, Q, V = res["t"], res["q"], res["v"]
    k = np.clip(np.searchsorted(T, t, side="right") - 1, 0, len(T) - 2)
    h = (T[k + 1] - T[k])[:, None]
    s = ((t - T[k])[:, None] / h).clip(0.0, 1.0)
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * Q[k] + h10 * h * V[k] + h01 * Q[k + 1] + h11 * h * V[k + 1]


def differences(a: dict, b: dict, t: np.ndarray) -> tuple[float, float]:
    """(max over t and nodes of |Δr| [m], max |Δη̄|) of two results at the times t."""
    n = a["n_nodes"]
    d = hermite(a, t) - hermite(b, t)
    pos = d[:, :7 * n].reshape(len(t), n, 7)[:, :, :3]
    eta = d[:, 7 * n:]
    return float(np.linalg.norm(pos, axis=2).max()), float(np.abs(eta).max(initial=0.0))


def motion_range(a: dict) -> tuple[float, float]:
    """(max |r(t) − r(0)| over nodes [m], max |η̄|) of a result: the scale of the differences."""
    n = a["n_nodes"]
    q = a["q"]
    pos = (q[:, :7 * n] - q[0, :7 * n]).reshape(len(q), n, 7)[:, :, :3]
    return float(np.linalg.norm(pos, axis=2).max()), float(np.abs(q[:, 7 * n:]).max(initial=0.0))


def _row(label: str, r: dict) -> str:
    c = r["counters"]
    return (f"  {label:18s} {r['wall']:7.2f} s wall {r['cpu']:7.2f} s CPU  "
            f"{len(r['t']) - 1:5d} steps {c.get('n_rejected', 0):4d} rejected "
            f"{c.get('n_residual', 0):5d} residuals {c.get('n_jacobian', 0):4d} matrices "
            f"{c.get('n_factor', 0):4d} LUs {c.get('n_fd_tangent', 0):3d} difference tangents")


def scenario(name: str, old: Path, superelement: Path, repeat: int, accuracy: bool) -> dict:
    """Before / after alternately ``repeat`` times; prints rows and the differences."""
    runs = {"before": [], "after": []}
    for _ in range(repeat):
        runs["before"].append(run(old, name, superelement))
        runs["after"].append(run(ROOT, name, superelement))
    for label, rs in runs.items():
        for k, r in enumerate(rs):
            print(_row(f"{label} #{k + 1}", r))
    b, a = runs["before"][0], runs["after"][0]
    t = b["t"]
    dr, de = differences(a, b, t)
    sr, se = motion_range(b)
    print(f"  after − before at the before's {len(t)} output times: max |Δr| = {dr:.2e} m "
          f"(motion {sr:.2e} m), max |Δη̄| = {de:.2e} (max |η̄| {se:.2e})")
    out = {"runs": runs, "diff": (dr, de), "range": (sr, se)}
    if accuracy:
        tight = run(ROOT, name, superelement, 10.0)
        print(_row("after, tol/10", tight))
        out["tight"] = tight
        for label, r in (("before", b), ("after", a)):
            dr, de = differences(r, tight, t)
            out[f"err_{label}"] = (dr, de)
            print(f"  {label} − tol/10 run: max |Δr| = {dr:.2e} m, max |Δη̄| = {de:.2e}")
    cpu = {k: min(r["cpu"] for r in v) for k, v in runs.items()}
    wall = {k: min(r["wall"] for r in v) for k, v in runs.items()}
    print(f"  best of {repeat}: before {wall['before']:.2f} s wall / {cpu['before']:.2f} s CPU, "
          f"after {wall['after']:.2f} s wall / {cpu['after']:.2f} s CPU; ratio (CPU) "
          f"{cpu['before'] / cpu['after']:.2f}x")
    return out


def before_after(rev: str, superelement: Path, repeat: int, accuracy: bool,
                 only: str | None = None) -> dict:
    """Both scenarios (or ``only`` one) before / after; returns the results."""
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        old = before_tree(rev, Path(tmp))
        for name in SCENARIOS:
            if only not in (None, name):
                continue
            t_end, rtol, atol = SCENARIOS[name]
            print(f"\n{name}: {t_end:g} s, rtol {rtol:g}, atol {atol:g}, before = {rev}, "
                  f"after = this checkout (load average {os.getloadavg()[0]:.1f})")
            if name == "free" and not superelement.exists():
                print(f"  skipped: {superelement} missing (run `python -m cases demo` first)")
                continue
            results[name] = scenario(name, old, superelement.resolve(), repeat, accuracy)
    return results
