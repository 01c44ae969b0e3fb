"""Speed benchmark of `dynamics` (issue 4, "How fast"): element kinds, the 60-DOF mechanism.

Run:  .venv/bin/python bench/bench_dynamics.py [--reference] [--t-end 0.4] [--accuracy]
      .venv/bin/python bench/bench_dynamics.py --before COMMIT [--repeat 2] [--accuracy]
          [--only mechanism|free]
      .venv/bin/python bench/bench_dynamics.py --flexure [--steps 20] [--out bench/out]

One run measures, on one core (BLAS threads are set to 1 before NumPy is imported):

1. the cost of one residual and one tangent evaluation per element kind, per-element
   reference methods vs the vectorized group evaluation (cost per element);
2. the same for the whole Sect. 5.3 mechanism (tests/dynamics/mechanism_model.py:
   Table 2 nodes, two SE-CW flexures of four superelements, the component with six
   normal modes, rigid beams 2-5, 4-5, 6-7, m = 0.01 kg, spherical joint at node 5);
3. the 61-point eigenfrequency sweep M = ±0.6 N·m in 0.02 N·m steps (Newton
   continuation), no gravity (as in the paper);
4. the 0.4 s time response to the Eq. (40) moment (T = 0.1 s, M_max = 0.5 N·m) with
   gravity, from the undeformed configuration.

Targets: sweep < 5 s, time response < 30 s.  ``--reference`` repeats 2-3 and a 0.02 s
slice of 4 with the per-element reference assembly and prints ratios; ``--accuracy``
repeats 4 with 10× tighter tolerances and prints the differences.  The superelement
data are beam theory (tests/dynamics/beam_superelement.py), not reduced FE files.
``--flexure`` runs the older Sect. 5.1 flexure sweeps and transients with plots.
``--before COMMIT`` (issue 16 item 4) runs, instead, the 0.4 s Eq. (40) mechanism response
and the 1 s free vibration of the demo superelement with the code of COMMIT and of this
checkout alternately in fresh interpreters, wall and process CPU time, and the differences
of the trajectories (``bench/dynamics_speed.py``).  The time integration before/after of
issue 16 item 3 (the momentum form, the error control) is ``bench/dynamics_before_after.py``.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "dynamics"))

from flexure_models import flexure_model  # noqa: E402
from mechanism_model import cross_hinge_model  # noqa: E402

from dynamics.analyses.eigen import eigen_sweep  # noqa: E402
from dynamics.analyses.transient import TransientSettings, solve_transient  # noqa: E402
from dynamics.assembly import Assembly, LoadState  # noqa: E402
from dynamics.elements.batched import StrainGroup, batch_kind  # noqa: E402
from dynamics.elements.batched_inertia import (  # noqa: E402
    InertiaGroup,
    has_corotational_inertia,
)
from dynamics.model import CosinePulse  # noqa: E402
from dynamics.plotting import plot_sweep, plot_time_history  # noqa: E402

#: Node 7 (the mass) z coordinate in q: node index 6.
Z7 = 7 * 6 + 2


def timed(fun, min_time: float = 0.2) -> float:
    """Mean wall time of fun() [s], repeated for at least ``min_time``."""
    fun()
    n, t0 = 0, time.perf_counter()
    while True:
        fun()
        n += 1
        wall = time.perf_counter() - t0
        if wall >= min_time:
            return wall / n


def _row(name, ref, fast):
    ratio = f"{ref / fast:7.1f}x" if ref and fast else "      -"
    ref_s = f"{ref * 1e6:10.1f}" if ref else "         -"
    print(f"  {name:34s} {ref_s} {fast * 1e6:10.1f} {ratio}")


def _kind_members(assemblies):
    """{kind label: [(element, x_e)]} over the given assemblies (perturbed initial states)."""
    rng = np.random.default_rng(0)
    out: dict[str, list] = {}
    for asm in assemblies:
        q = asm.q0 + 1e-3 * rng.normal(size=asm.n_q)
        for entry, d in zip(asm.model.elements, asm.dofs, strict=True):
            el = entry.element
            label = type(el).__name__ + (f" n_eta={el.n_eta}" if el.n_eta else "")
            out.setdefault(label, []).append((el, q[d]))
    return out


def _reference_costs(el, x, v, g):
    """(residual, tangent) cost of one element with its own methods [s]."""
    s = np.ones(el.n_strain)

    def residual():
        el.strain_jacobian(x).T @ (el.strains(x) + s)
        el.mass_matrix(x) @ v + el.velocity_forces(x, v) - el.gravity_force(x, g)

    def tangent():
        residual()
        el.strain_hessian(x, s)
        el.mass_matrix(x)

    return timed(residual), timed(tangent)


def _vectorized_costs(members, v, g):
    """(residual, tangent) cost per element of the vectorized groups [s], or None."""
    els = [m[0] for m in members]
    kind = batch_kind(els[0])
    inertial = has_corotational_inertia(els[0])
    if kind is None and not inertial:
        return None
    n = len(els)
    X = np.array([m[1] for m in members])
    grp = StrainGroup(kind, list(range(n)), els) if kind else None
    S = np.ones((n, grp.n_s)) if grp else None
    inert = InertiaGroup(els, X.shape[1]) if inertial else None
    V = np.broadcast_to(v[:X.shape[1]], X.shape)

    def residual(hessian=False):
        if grp is not None:
            ev = grp.evaluate(X)
            np.einsum("eij,ei->ej", ev.J, ev.g + S)
            if hessian:
                ev.hessian(S)
        if inert is not None:
            np.einsum("nij,nj->ni", inert.mass_matrices(X), V)
            inert.velocity_forces(X, V)
            inert.gravity_forces(X, g)

    return timed(residual) / n, timed(lambda: residual(True)) / n


def element_costs(assemblies) -> None:
    """Per element kind: one residual and one tangent evaluation [µs] per element."""
    print("\n1. one evaluation per element [µs] (residual: g, Dᵀs, M a + h, gravity; tangent: "
          "+ Σ s ∂²g, M); reference = the element's methods, vectorized = one group call for "
          "all elements of the kind / their number")
    print(f"  {'element kind (count)':34s} {'reference':>10s} {'vectorized':>10s}   ratio")
    rng = np.random.default_rng(2)
    g = np.array([0.0, 0.0, -9.81])
    for label, members in _kind_members(assemblies).items():
        el, x = members[0]
        v = rng.normal(size=max(len(m[1]) for m in members))
        ref = _reference_costs(el, x, v[:len(x)], g)
        fast = _vectorized_costs(members, v, g)
        for what, k in (("residual", 0), ("tangent", 1)):
            name = f"{label} ({len(members)}): {what}"
            if fast is None:
                print(f"  {name:34s} {ref[k] * 1e6:10.1f} {'(none)':>10s}       -")
            else:
                _row(name, ref[k], fast[k])


def mechanism_costs(fast: Assembly, ref: Assembly | None) -> None:
    """Whole-model evaluations [µs], reference vs vectorized."""
    print(f"\n2. Sect. 5.3 mechanism ({fast.n_q} coordinates, {len(fast.free)} free, "
          f"{fast.n_c} constraints) [µs]")
    print(f"  {'evaluation':34s} {'reference':>10s} {'vectorized':>10s}   ratio")
    rng = np.random.default_rng(1)
    q = fast.q0 + 1e-3 * rng.normal(size=fast.n_q)
    v, mu = rng.normal(size=fast.n_q), rng.normal(size=fast.n_c)
    loads = LoadState.at_time(fast.model, 0.05)
    cases = {
        "residual + tangent (static_system)": lambda a: a.static_system(q, mu, loads, False),
        "residual only": lambda a: a.residual(q, mu, loads),
        "M q̈ + h": lambda a: a.inertia_forces(q, v, v),
        "mass matrix": lambda a: a.mass(q),
        "gravity force": lambda a: a.external_force(q, loads),
        "gravity tangent (differences)": lambda a: a.external_tangent(q, loads),
        "∂h/∂q̇": lambda a: a.velocity_tangent(q, v),
    }
    for name, fun in cases.items():
        _row(name, timed(lambda fun=fun: fun(ref)) if ref is not None else 0.0,
             timed(lambda fun=fun: fun(fast)))


def sweep(asm: Assembly, hinge: int, label: str):
    """61 equilibria M = 0, ±0.02 … ±0.6 N·m and six frequencies at each [s]."""
    t0 = time.perf_counter()
    steps = np.arange(1, 31) / 30.0
    out = {sign: eigen_sweep(asm, sign * steps, n_modes=6,
                             parameter=lambda q: np.rad2deg(asm.strains(q)[hinge][0]),
                             parameter_name="ϕ [deg]") for sign in (1, -1)}
    wall = time.perf_counter() - t0
    iters = sum(out[s].static.iterations for s in out)
    print(f"  {label:10s}: 61 equilibria, {iters} Newton iterations, {wall:6.2f} s wall; "
          f"ϕ(±0.6 N·m) = {out[1].parameter[-1]:+.2f}° / {out[-1].parameter[-1]:+.2f}°")
    for s in (1, -1):
        print(f"              f1..f6 at {out[s].parameter[-1]:+6.1f}°: "
              + " ".join(f"{x:8.3f}" for x in out[s].frequencies(6)[-1]) + " Hz")
    return wall, out


def transient(asm: Assembly, hinge: int, t_end: float, label: str, tighten: float = 1.0):
    """Eq. (40) actuation with gravity from the undeformed state; returns (wall, result)."""
    settings = TransientSettings(h0=1e-4, rtol=1e-4 / tighten, atol=1e-6 / tighten)
    t0 = time.perf_counter()
    r = solve_transient(asm, t_end, settings=settings)
    wall = time.perf_counter() - t0
    phi = np.rad2deg([asm.strains(q)[hinge][0] for q in r.q])
    print(f"  {label:10s}: {r.message}, {wall:6.2f} s wall; ϕ max {phi.max():6.2f}°, "
          f"z7(end) = {r.q[-1, Z7]:+.4e} m, max |c| = {r.constraint_violation.max():.1e}")
    print(f"              counters {r.counters}")
    return wall, r, phi


# ------------------------------------------------ the Sect. 5.1 flexure (--flexure)
def flexure_sweep(kind: str, steps: int, out: Path):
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


def flexure_transient(out: Path):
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


def flexure_actuated(out: Path, t_end: float = 0.15):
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
    p.add_argument("--reference", action="store_true",
                   help="also time the per-element reference assembly")
    p.add_argument("--accuracy", action="store_true",
                   help="repeat the time response with 10x tighter tolerances")
    p.add_argument("--t-end", type=float, default=0.4)
    p.add_argument("--flexure", action="store_true", help="the Sect. 5.1 flexure benchmark")
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--out", type=Path, default=Path("bench/out"))
    p.add_argument("--before", metavar="COMMIT",
                   help="time the transients of COMMIT and of this checkout (issue 16 item 4)")
    p.add_argument("--repeat", type=int, default=2, help="--before: runs of each")
    p.add_argument("--only", choices=("mechanism", "free"), help="--before: one scenario")
    p.add_argument("--superelement", type=Path,
                   default=Path(__file__).resolve().parents[1] / "out/demo/superelement.h5")
    a = p.parse_args(argv)
    if a.before:
        from dynamics_speed import before_after

        before_after(a.before, a.superelement, a.repeat, a.accuracy, a.only)
        return
    if a.flexure:
        a.out.mkdir(parents=True, exist_ok=True)
        for kind in ("beam", "se-c", "se-cw"):
            flexure_sweep(kind, a.steps, a.out)
        flexure_transient(a.out)
        flexure_actuated(a.out)
        return
    model, hinge = cross_hinge_model(0.6)
    fast = Assembly(model)
    ref = Assembly(model, vectorized=False) if a.reference else None
    moving, _ = cross_hinge_model(0.5, 9.81, CosinePulse(0.1))
    beams, _ = flexure_model("beam", moment=0.5)
    element_costs([Assembly(moving), Assembly(beams)])
    mechanism_costs(Assembly(moving), Assembly(moving, vectorized=False))
    print("\n3. eigenfrequency sweep, 61 points (target < 5 s)")
    w_fast, s_fast = sweep(fast, hinge, "vectorized")
    if ref is not None:
        w_ref, s_ref = sweep(ref, hinge, "reference")
        diff = max(np.abs(s_fast[s].frequencies(6) / s_ref[s].frequencies(6) - 1).max()
                   for s in (1, -1))
        print(f"  ratio {w_ref / w_fast:.1f}x; max relative frequency difference {diff:.1e}")
    print(f"\n4. Eq. (40) time response with gravity, {a.t_end} s (target < 30 s)")
    w_t, r_t, phi = transient(Assembly(moving), hinge, a.t_end, "vectorized")
    if ref is not None:
        slice_end = min(0.02, a.t_end)
        w1, _, _ = transient(Assembly(moving), hinge, slice_end, "vect. 0.02")
        w2, _, _ = transient(Assembly(moving, vectorized=False), hinge, slice_end,
                             "ref. 0.02")
        print(f"  ratio on the first {slice_end} s: {w2 / w1:.1f}x")
    if a.accuracy:
        _, r_tight, phi_t = transient(Assembly(moving), hinge, a.t_end, "tight/10", 10.0)
        z = np.interp(r_tight.t, r_t.t, r_t.q[:, Z7])
        ph = np.interp(r_tight.t, r_t.t, phi)
        print(f"  vs tight: max |Δz7| = {np.abs(z - r_tight.q[:, Z7]).max():.2e} m "
              f"(range {np.ptp(r_tight.q[:, Z7]):.2e} m), max |Δϕ| = "
              f"{np.abs(ph - phi_t).max():.2e}°")
    print(f"\nsummary: sweep {w_fast:.2f} s (target 5 s), time response {w_t:.2f} s "
          f"(target 30 s)")


if __name__ == "__main__":
    main()
