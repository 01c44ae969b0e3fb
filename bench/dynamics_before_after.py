"""Before/after timings of the time integration (issue 16 items 3, 4), in one run.

Each scenario runs in a fresh interpreter, once with the current tree and once with the
packages ``dynamics`` and ``superelement`` of the *before* commit (extracted with
``git archive`` into a temporary folder and put first on ``PYTHONPATH``), one BLAS
thread, the same machine state.  The scenarios use only API that both versions have.

* ``mechanism``: the 0.4 s Eq. (40) response of the 60-DOF Sect. 5.3 mechanism (as item 4
  of bench_dynamics.py), rtol 1e-4, atol 1e-6; z of node 7 against a tight reference.
* ``free``: the demo superelement (``python -m cases demo`` writes out/demo/
  superelement.h5) bent by a static tip load (2 N z, 1 N y, node p clamped), then
  released free with a spin of 20 rad/s about (1, ½, 1) and a drift of 0.3 m/s along x;
  no damping, ρ∞ = 0.8, rtol 1e-4, atol 1e-6.  Linear and angular momentum and energy
  along the history, from the model's own mass matrix (``momenta``,
  ``mechanical_energy``).

* ``--defaults T``: the same release at the default settings (since issue 16 item 3:
  rtol 1e-5, the natural absolute tolerance 1e-6, the invariants projected after every
  step; ``TransientSettings()``) for T s, ρ∞ = 0.8 and 1, with the drifts at a quarter,
  half, three quarters and the end, and the sums of the projection's corrections;
  ``--defaults-before`` also runs the *before* commit at its defaults (rtol 1e-5,
  atol 1e-9) — slow: ≈ 1e5 steps per simulated second.

Run:  .venv/bin/python bench/dynamics_before_after.py [--tight] [--defaults 0.04]
      [--before REV] [--free-before 0.05] [--free-after 1] [--only free]
      [--defaults-before]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The last commit with the acceleration-form generalized-α (the evaluator refactor
#: of issue 12 on top, which changed no number).
BEFORE = "33e402a"

#: The two scenarios' models, shared with bench/dynamics_speed.py: ``asm``, ``q0``, ``v0``
#: for the scenario ``name`` (format field ``superelement``: the demo superelement file).
MODEL_SETUP = r'''
from dynamics.assembly import Assembly
if name == "mechanism":
    from mechanism_model import cross_hinge_model
    from dynamics.model import CosinePulse
    model, hinge = cross_hinge_model(0.5, 9.81, CosinePulse(0.1))
    asm, q0, v0 = Assembly(model), None, None
else:
    from dynamics.analyses.static import solve_static
    from dynamics.analyses.transient import rigid_motion_generators
    from dynamics.api import Mechanism
    from superelement.file import read
    data = read("{superelement}")
    def build(clamped):
        m = Mechanism()
        m.node("a", [0, 0, 0]); m.node("b", [data.l0, 0, 0])
        m.superelement("a", "b", data)
        if clamped:
            m.fix("a"); m.force("b", [0.0, 1.0, 2.0])
        return Assembly(m.build())
    asm = build(False)
    q0 = solve_static(build(True), 4).final_q
    xi = rigid_motion_generators(asm, q0)
    v0 = 20.0 * (xi[3] + 0.5 * xi[4] + xi[5]) + 0.3 * xi[0]
'''

SCENARIO = r'''
import json, sys, time
import numpy as np
sys.path.insert(0, "{root}/tests/dynamics")
from dynamics.analyses.transient import (GeneralizedAlpha, TransientSettings,
                                         mechanical_energy, momenta, solve_transient)
name, t_end, rtol, atol, rho = "{name}", {t_end}, {rtol}, {atol}, {rho}
''' + MODEL_SETUP + r'''
tol = {{k: x for k, x in (("rtol", rtol), ("atol", atol)) if x is not None}}
settings = TransientSettings(h0=1e-4, scheme=GeneralizedAlpha(rho), **tol)
t0, c0 = time.perf_counter(), time.process_time()
r = solve_transient(asm, t_end, q0=q0, v0=v0, settings=settings)
wall, cpu = time.perf_counter() - t0, time.process_time() - c0
out = dict(wall=wall, cpu=cpu, steps=len(r.t) - 1, message=r.message, counters=r.counters,
           t=r.t.tolist(), projected=getattr(r.invariants, "projected", ""),
           corrections=[getattr(r.invariants, k + "_correction", 0.0)
                        for k in ("linear", "angular", "energy")])
if name == "mechanism":
    out["z7"] = r.q[:, 7 * 6 + 2].tolist()
else:
    mom = np.array([np.concatenate(momenta(asm, q, v)) for q, v in zip(r.q, r.v)])
    E = np.array([mechanical_energy(asm, q, v) for q, v in zip(r.q, r.v)])
    drift = lambda x: float(np.abs(x - x[0]).max() / np.abs(x).max())
    k = len(E)
    ang = np.linalg.norm(mom[:, 3:] - mom[0, 3:], axis=1) / np.linalg.norm(mom[0, 3:])
    out["quarters"] = [[float(ang[i]), float(abs(E[i] - E[0]) / E[0])]
                       for i in (k // 4, k // 2, 3 * k // 4, k - 1)]
    out.update(linear=float(np.linalg.norm(mom[:, :3] - mom[0, :3], axis=1).max()
                            / np.linalg.norm(mom[0, :3])),
               angular=float(np.linalg.norm(mom[:, 3:] - mom[0, 3:], axis=1).max()
                             / np.linalg.norm(mom[0, 3:])),
               energy=drift(E))
print("RESULT " + json.dumps(out))
'''


def run(tree: Path, **kw) -> dict:
    """One scenario in a fresh interpreter with ``tree`` first on the path."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1",
               PYTHONPATH=str(tree))
    code = SCENARIO.format(root=ROOT, **{"rho": 0.8, **kw})
    proc = subprocess.run([sys.executable, "-c", code], cwd=tree, env=env,
                          capture_output=True, text=True, check=False)
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    if proc.returncode or not lines:
        raise RuntimeError(f"scenario {kw['name']} in {tree} failed:\n{proc.stderr[-2000:]}")
    return json.loads(lines[-1][len("RESULT "):])


def before_tree(rev: str, into: Path) -> Path:
    """The packages of commit ``rev`` extracted into ``into``."""
    archive = subprocess.run(["git", "archive", rev, "dynamics", "superelement"], cwd=ROOT,
                             capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into


def _row(label, res, extra=""):
    c = res["counters"]
    print(f"  {label:26s} {res['wall']:7.2f} s  {res['steps']:6d} steps  "
          f"{c.get('n_residual', 0):6d} residuals  {c.get('n_jacobian', 0):5d} matrices  "
          f"{c.get('n_factor', 0):5d} LUs  {extra}")


def mechanism(old: Path, tight: bool) -> None:
    import numpy as np

    kw = dict(name="mechanism", t_end=0.4, superelement="")
    print("\nEq. (40) response of the Sect. 5.3 mechanism, 0.4 s, rtol 1e-4, atol 1e-6 "
          "(target < 5 s)")
    res = {label: run(tree, rtol=1e-4, atol=1e-6, **kw)
           for label, tree in (("before", old), ("after", ROOT))}
    ref = run(ROOT, rtol=1e-6, atol=1e-8, **kw) if tight else None
    for label, r in res.items():
        err = ""
        if ref is not None:
            z = np.interp(ref["t"], r["t"], r["z7"])
            err = (f"max |Δz7| vs rtol 1e-6: {np.abs(z - np.array(ref['z7'])).max():.2e} m "
                   f"(range {np.ptp(ref['z7']):.2e} m)")
        _row(label, r, err)
    print(f"  ratio {res['before']['wall'] / res['after']['wall']:.2f}x")


def free(old: Path, superelement: Path, t_before: float, t_after: float) -> None:
    kw = dict(name="free", superelement=superelement, rtol=1e-4, atol=1e-6)
    print(f"\nfree vibration of the demo superelement ({superelement}), spin 20 rad/s, "
          "ρ∞ 0.8, rtol 1e-4, atol 1e-6 (target 1 s < 30 s)")
    res = {f"before, {t_before:g} s": run(old, t_end=t_before, **kw),
           f"after, {t_after:g} s": run(ROOT, t_end=t_after, **kw)}
    for label, r in res.items():
        _row(label, r, f"drift: linear {r['linear']:.1e}, angular {r['angular']:.1e}, "
                       f"energy {r['energy']:.1e}")
    b, a = res[f"before, {t_before:g} s"], res[f"after, {t_after:g} s"]
    print(f"  simulated seconds per wall second: before {t_before / b['wall']:.2e}, "
          f"after {t_after / a['wall']:.2e} ({t_after / a['wall'] / (t_before / b['wall']):.0f}x)")


def defaults(superelement: Path, t_end: float, old: Path | None = None) -> None:
    """The free release at the default settings, ρ∞ 0.8 and 1 (and the before tree's)."""
    print(f"\nfree release of the demo superelement at the default settings, {t_end:g} s")
    trees = [("after", ROOT, None)] + ([("before", old, 1e-9)] if old is not None else [])
    for label, tree, atol in trees:
        for rho in (0.8, 1.0):
            r = run(tree, name="free", superelement=superelement, rtol=1e-5 if atol else None,
                    atol=atol, t_end=t_end, rho=rho)
            q = ", ".join(f"{a:.1e}/{e:.1e}" for a, e in r["quarters"])
            _row(f"{label}, ρ∞ = {rho:g}", r, f"CPU {r['cpu']:.1f} s; drift: linear "
                 f"{r['linear']:.1e}, angular {r['angular']:.1e}, energy {r['energy']:.1e}")
            print(f"  {'':26s} angular/energy drift at t/4, t/2, 3t/4, t: {q}")
            if r["projected"]:
                print(f"  {'':26s} projected: {r['projected']}; sums of the corrections "
                      "(linear, angular, energy): "
                      + ", ".join(f"{c:.1e}" for c in r["corrections"]))


def main(argv=None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--before", default=BEFORE, help="commit of the 'before' code")
    p.add_argument("--superelement", type=Path, default=ROOT / "out/demo/superelement.h5")
    p.add_argument("--free-before", type=float, default=0.05,
                   help="simulated time of the 'before' free run [s] (it is slow)")
    p.add_argument("--free-after", type=float, default=1.0)
    p.add_argument("--tight", action="store_true", help="mechanism: error against rtol 1e-6")
    p.add_argument("--defaults", type=float, default=0.0, metavar="T",
                   help="also the free release at the default tolerances for T s")
    p.add_argument("--defaults-before", action="store_true",
                   help="--defaults also with the before commit at its defaults")
    p.add_argument("--only", choices=("mechanism", "free", "defaults"))
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        old = before_tree(a.before, Path(tmp))
        if a.only in (None, "mechanism"):
            mechanism(old, a.tight)
        if a.only in (None, "free"):
            if not a.superelement.exists():
                sys.exit(f"{a.superelement} missing: run `python -m cases demo` first")
            free(old, a.superelement.resolve(), a.free_before, a.free_after)
        if a.defaults > 0 and a.only in (None, "defaults"):
            defaults(a.superelement.resolve(), a.defaults, old if a.defaults_before else None)


if __name__ == "__main__":
    main()
