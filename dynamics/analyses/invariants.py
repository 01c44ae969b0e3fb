"""Energy and momenta of a model, which of them the model conserves, and their drift.

By Noether's theorem the momenta conjugate to a rigid translation and rotation of the
whole model,

    L_lin·e = ξ_t(e)ᵀ M(q) q̇,     L_ang·e = ξ_r(e, q)ᵀ M(q) q̇,

(ξ the rigid-motion generators of :func:`rigid_motion_generators`) are constant when
the kinetic energy and the potential are invariant under the motion (every element of
this library: Eqs. 14, 26-31) and nothing external acts: no support of a position
(linear) or of a position or an orientation (angular), no nodal force, moment or
gravity.  The energy

    E = T + Σ ½ (g − g0)ᵀ S (g − g0) + V_loads + V_gravity

is constant when the loads are conservative and do not change with time: constant
nodal forces, strain loads and gravity (with a potential), no nodal moments (2ΛᵀM is
not a gradient), no prescribed strains that move.  :func:`conserved_quantities` states
which of the three a model conserves and why not; :func:`history_invariants` evaluates
them along a time history and the largest deviation from the initial value relative to
the largest value along the history.
"""

from __future__ import annotations

import numpy as np

from dynamics.assembly import Assembly, LoadState
from dynamics.elements.base import NODE_SIZE, Element
from dynamics.model import StrainKind, TimeFunction
from dynamics.results import Invariants


def rigid_motion_generators(asm: Assembly, q: np.ndarray) -> np.ndarray:
    """(6, n_q): ∂q/∂(translation, rotation) of a rigid motion of the whole model.

    Translations move every position; a rotation about axis e turns positions by e × r
    and Euler parameters by λ̇ = ½ Λ(λ)ᵀ e (ω = 2Λλ̇, Eqs. 24, 25).  η̄ are invariant.
    """
    n = asm.model.n_nodes
    nodes = q[:NODE_SIZE * n].reshape(n, NODE_SIZE)
    x, y, z = nodes[:, 0], nodes[:, 1], nodes[:, 2]
    l0, l1, l2, l3 = nodes[:, 3:].T
    xi = np.zeros((6, asm.n_q))
    block = xi[:, :NODE_SIZE * n].reshape(6, n, NODE_SIZE)
    block[0, :, 0] = block[1, :, 1] = block[2, :, 2] = 1.0
    block[3, :, 1], block[3, :, 2] = -z, y          # e_x × r
    block[4, :, 0], block[4, :, 2] = z, -x          # e_y × r
    block[5, :, 0], block[5, :, 1] = -y, x          # e_z × r
    # ½ Λ(λ)ᵀ e (Eq. 25): the rows of Λ as columns
    block[3, :, 3:] = 0.5 * np.stack([-l1, l0, -l3, l2], 1)
    block[4, :, 3:] = 0.5 * np.stack([-l2, l3, l0, -l1], 1)
    block[5, :, 3:] = 0.5 * np.stack([-l3, -l2, l1, l0], 1)
    xi[:, asm.unreferenced] = 0.0
    return xi


def momenta(asm: Assembly, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Linear and angular momentum (about the origin), p = M q̇ projected on rigid motions.

    By Noether's theorem these are the momenta conjugate to a rigid translation and
    rotation of the whole model, valid for any element whose T is invariant.
    """
    out = rigid_motion_generators(asm, q) @ asm.momentum(q, v)
    return out[:3], out[3:]


def mechanical_energy(asm: Assembly, q: np.ndarray, v: np.ndarray, t: float = 0.0) -> float:
    """T + elastic energy + potential of the conservative point loads (gravity excluded)."""
    kinetic = 0.5 * v @ asm.momentum(q, v)
    return kinetic + asm.elastic_energy(q) + asm.load_potential(q, LoadState.at_time(asm.model,
                                                                                       t))


def potential_energy(asm: Assembly, q: np.ndarray, t: float = 0.0) -> float:
    """Elastic energy + potential of the point loads and of gravity at time t [J]."""
    loads = LoadState.at_time(asm.model, t)
    return asm.elastic_energy(q) + asm.load_potential(q, loads) + asm.gravity_potential(q, loads)


def total_energy(asm: Assembly, q: np.ndarray, v: np.ndarray, t: float = 0.0) -> float:
    """T + elastic energy + potential of the point loads and of gravity at time t [J]."""
    return 0.5 * v @ asm.momentum(q, v) + potential_energy(asm, q, t)


def _constant(fun: TimeFunction) -> bool:
    return type(fun) is TimeFunction


def _fixed_nodes(asm: Assembly) -> tuple[list[str], list[str]]:
    """Names of the nodes with a supported (fixed, referenced) position / orientation."""
    pos, rot = [], []
    fixed = np.zeros(asm.n_q, bool)
    fixed[list(asm.model.fixed)] = True
    fixed &= ~asm.unreferenced
    for i, node in enumerate(asm.model.nodes):
        base = NODE_SIZE * i
        if fixed[base:base + 3].any():
            pos.append(node.name)
        if fixed[base + 3:base + 7].any():
            rot.append(node.name)
    return pos, rot


def _energy_breakers(asm: Assembly) -> list[str]:
    m = asm.model
    why = []
    if m.moments:
        why.append("nodal moments (2ΛᵀM is not conservative)")
    if any(not _constant(f.time_function) for f in m.forces) or \
            any(not _constant(s.time_function) for s in m.strain_loads):
        why.append("loads that change with time")
    if any(k is StrainKind.PRESCRIBED for e in m.elements for k in e.kinds):
        why.append("prescribed strains")
    if np.any(m.gravity):
        if not _constant(m.gravity_function):
            why.append("gravity that changes with time")
        for entry in m.elements:
            cls = type(entry.element)
            if cls.gravity_force is not Element.gravity_force and \
                    cls.gravity_potential is Element.gravity_potential:
                why.append(f"gravity on element {entry.name!r} without a potential")
                break
    return why


def conserved_quantities(asm: Assembly) -> dict[str, str]:
    """{"energy" | "linear" | "angular": "" if the model conserves it, else why not}."""
    m = asm.model
    pos, rot = _fixed_nodes(asm)
    external = []
    if m.forces:
        external.append("nodal forces")
    if np.any(m.gravity):
        external.append("gravity")
    linear = external + ([f"supported position of node {pos[0]!r}"] if pos else [])
    angular = external + (["nodal moments"] if m.moments else []) + \
        ([f"supported node {(pos + rot)[0]!r}"] if pos or rot else [])
    return {"energy": "; ".join(_energy_breakers(asm)), "linear": "; ".join(linear),
            "angular": "; ".join(angular)}


def _drift(values: np.ndarray) -> float:
    """max_t |x(t) − x(0)| / max_t |x(t)| (absolute if the history is all zero)."""
    values = np.asarray(values, float).reshape(len(values), -1)
    if len(values) == 0:
        return 0.0
    dev = np.linalg.norm(values - values[0], axis=1).max()
    scale = np.linalg.norm(values, axis=1).max()
    return float(dev / scale) if scale > 0.0 else float(dev)


def history_invariants(asm: Assembly, t: np.ndarray, q: np.ndarray, v: np.ndarray,
                       angles: np.ndarray | None = None) -> Invariants:
    """Energy and momenta at every state of a history, and their drifts.

    ``angles`` are the angle branches of the states (``TransientResult.angles``), so
    that a spring wound by turns has the energy of its wound angle.
    """
    branches = [asm if angles is None or not len(asm.angle_map) else asm.on_branch(a)
                for a in (angles if angles is not None else [None] * len(t))]
    energy, mom = np.zeros(len(t)), np.zeros((len(t), 6))
    for k, (b, ti, qi, vi) in enumerate(zip(branches, t, q, v, strict=True)):
        p = asm.momentum(qi, vi)
        energy[k] = 0.5 * vi @ p + potential_energy(b, qi, ti)
        mom[k] = rigid_motion_generators(asm, qi) @ p
    why = conserved_quantities(asm)
    return Invariants(energy, mom[:, :3], mom[:, 3:], _drift(energy), _drift(mom[:, :3]),
                      _drift(mom[:, 3:]), why["energy"], why["linear"], why["angular"])
