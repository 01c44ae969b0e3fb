"""Benchmark of `dynamics`: the Sect. 5.1 flexure sweep (beams, SE-C, SE-CW) and a transient.

Run:  .venv/bin/python bench/bench_dynamics.py [--steps 20] [--out bench/out]

Reports DOF counts, the first four frequencies at 0° and ±40°, wall times and writes
PNG plots of frequency vs deflection (Fig. 10 style).  Beam-theory superelements stand
in for the reduced ones (tests/dynamics/beam_superelement.py), so SE-C equals the beam
model up to the strain definition; warping coordinates use dummy stiffness.
"""

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "dynamics"))

from flexure_models import flexure_model

from dynamics.analyses.eigen import eigen_sweep
from dynamics.analyses.transient import TransientSettings, solve_transient
from dynamics.assembly import Assembly
from dynamics.model import CosinePulse
from dynamics.plotting import plot_sweep, plot_time_history


def sweep(kind: str, steps: int, out: Path):
    model, hinge = flexure_model(kind, moment=0.4)
    asm = Assembly(model)
    t0 = time.perf_counter()
    result = {}
    for sign in (1, -1):
        factors = sign * np.linspace(0, 1, steps + 1)[1:]
        result[sign] = eigen_sweep(asm, factors, n_modes=4,
                                   parameter=lambda q: np.rad2deg(asm.strains(q)[hinge][0]),
                                   parameter_name="deflection ϕ [deg]")
    wall = time.perf_counter() - t0
    s = result[1]
    plot_sweep(s, out / f"sweep_{kind}.png", 4, f"Sect. 5.1, {kind}, M up to 0.4 N·m")
    print(f"{kind:6s}: {s.eigen[0].n_dof} DOFs, {2 * steps} equilibria in {wall:.1f} s; "
          f"ϕ(+0.4) = {s.parameter[-1]:.2f}°, ϕ(−0.4) = {result[-1].parameter[-1]:.2f}°")
    for sign in (1, -1):
        f = result[sign].frequencies(4)
        print(f"        f1..f4 at {result[sign].parameter[-1]:+6.1f}°: "
              + " ".join(f"{x:8.2f}" for x in f[-1]) + " Hz")


def transient(out: Path):
    """Sect. 5.1 flexure (beams) released from rest under gravity along −z: 0.05 s."""
    model, _ = flexure_model("beam")
    model = dataclasses.replace(model, gravity=np.array([0.0, 0.0, -9.81]))
    asm = Assembly(model)
    t0 = time.perf_counter()
    r = solve_transient(asm, 0.05, settings=TransientSettings(h0=1e-4, rtol=1e-4, atol=1e-8))
    wall = time.perf_counter() - t0
    z = r.q[:, 7 * 3 + 2]
    plot_time_history(r.t, {"z of mass node [m]": z, "max |c| [-]": r.constraint_violation},
                      out / "transient_gravity.png", "flexure + L-link released under gravity")
    print(f"transient: {r.message}, {wall:.1f} s wall, {r.counters}, "
          f"max |c| = {r.constraint_violation.max():.1e}, z range [{z.min():.3e}, {z.max():.3e}] m")


def actuated(out: Path, t_end: float = 0.15):
    """Eq. (40) actuation M(t) = M_max/2 (1 − cos 2πt/T), T = 0.1 s, M_max = 0.5 N·m on the
    z-hinge of the Sect. 5.1 flexure (beams), with gravity along −z (cf. Sect. 5.3)."""
    model, hinge = flexure_model("beam", moment=0.5)
    pulse = CosinePulse(0.1)
    model = dataclasses.replace(
        model, gravity=np.array([0.0, 0.0, -9.81]),
        strain_loads=tuple(dataclasses.replace(s, time_function=pulse)
                           for s in model.strain_loads))
    asm = Assembly(model)
    t0 = time.perf_counter()
    r = solve_transient(asm, t_end, settings=TransientSettings(h0=1e-4, rtol=1e-4, atol=1e-7))
    wall = time.perf_counter() - t0
    phi = np.rad2deg([asm.strains(q)[hinge][0] for q in r.q])
    moment = 0.5 * np.array([pulse.value(t) for t in r.t])
    plot_time_history(r.t, {"M [N m]": moment, "ϕ [deg]": phi,
                            "z of mass node [m]": r.q[:, 7 * 3 + 2]},
                      out / "transient_eq40.png", "Eq. (40) actuation of the flexure")
    print(f"Eq. 40: {r.message}, {wall:.1f} s wall, {r.counters}, ϕ max {phi.max():.1f}°, "
          f"max |c| = {r.constraint_violation.max():.1e}")


def main(argv=None):
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--out", type=Path, default=Path("bench/out"))
    p.add_argument("--skip-transient", action="store_true")
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    for kind in ("beam", "se-c", "se-cw"):
        sweep(kind, a.steps, a.out)
    if not a.skip_transient:
        transient(a.out)
        actuated(a.out)


if __name__ == "__main__":
    main()
