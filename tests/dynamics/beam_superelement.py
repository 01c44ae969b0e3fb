"""A SuperelementData of a prismatic Euler–Bernoulli bar, from textbook beam matrices.

Independent of ``dynamics.elements.beam_matrices``: the closed-form 12×12 stiffness
and consistent mass of a 3-D Euler–Bernoulli beam (Przemieniecki, Theory of Matrix
Structural Analysis, 1968, Ch. 5 and 11; rotary inertia terms of the Rayleigh beam),
written in the μ̄ order of Eq. (3).  Since the constraint modes of a beam are the
Hermite/linear shape functions, S̄ (Eq. 8) is the block of K on μ̄_e (Eq. 6c) and
M̄ (Eq. 11) is the consistent mass.
"""

import numpy as np
import scipy.linalg

from superelement.file import MU_E_INDEX, InterfaceTrace, SuperelementData

# μ̄ indices: u_p 0-2, φ_p 3-5, u_q 6-8, φ_q 9-11
_V = (1, 5, 7, 11)   # (v_p, φZ_p, v_q, φZ_q), φ_Z = v'
_W = (2, 4, 8, 10)   # (w_p, φY_p, w_q, φY_q), φ_Y = −w'
_FLIP = np.diag([1.0, -1.0, 1.0, -1.0])


def _bending_stiffness(EI, L):
    return EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                 [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])


def _bending_mass(rhoA, rhoI, L):
    trans = rhoA * L / 420 * np.array([[156, 22 * L, 54, -13 * L],
                                       [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                       [54, 13 * L, 156, -22 * L],
                                       [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
    rot = rhoI / (30 * L) * np.array([[36, 3 * L, -36, 3 * L], [3 * L, 4 * L**2, -3 * L, -L**2],
                                      [-36, -3 * L, 36, -3 * L], [3 * L, -L**2, -3 * L, 4 * L**2]])
    return trans + rot


def beam_matrices(L, E, G, rho, A, I_y, I_z, J):
    """(K, M), 12×12 in μ̄ order, of a prismatic Euler–Bernoulli beam along ēX."""
    K, M = np.zeros((12, 12)), np.zeros((12, 12))
    bar = np.array([[1.0, -1.0], [-1.0, 1.0]])
    lumped2 = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    for idx, k, m in (((0, 6), E * A / L, rho * A * L), ((3, 9), G * J / L, rho * (I_y + I_z) * L)):
        K[np.ix_(idx, idx)] = k * bar
        M[np.ix_(idx, idx)] = m * lumped2
    K[np.ix_(_V, _V)] = _bending_stiffness(E * I_z, L)
    M[np.ix_(_V, _V)] = _bending_mass(rho * A, rho * I_z, L)
    K[np.ix_(_W, _W)] = _FLIP @ _bending_stiffness(E * I_y, L) @ _FLIP
    M[np.ix_(_W, _W)] = _FLIP @ _bending_mass(rho * A, rho * I_y, L) @ _FLIP
    return K, M


def dummy_trace(side, seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(5, 3))
    return InterfaceTrace(side=side, identifier=f"dummy-{side}-{seed}", points=pts,
                          displacements=rng.normal(size=(5, 3)))


def beam_superelement(L, E, G, rho, A, I_y, I_z, J, r_p=(0.0, 0.0, 0.0), R0=None,
                      extra=()):
    """SuperelementData of the beam; ``extra`` = [(name, kind, stiffness, mass), …] adds
    uncoupled η̄ with diagonal stiffness and mass (deformable ones get a dummy trace)."""
    R0 = np.eye(3) if R0 is None else np.asarray(R0, float)
    K, M = beam_matrices(L, E, G, rho, A, I_y, I_z, J)
    m = len(extra)
    S_bar = np.zeros((6 + m, 6 + m))
    S_bar[:6, :6] = K[np.ix_(MU_E_INDEX, MU_E_INDEX)]
    M_bar = np.zeros((12 + m, 12 + m))
    M_bar[:12, :12] = M
    traces = {}
    for i, (name, kind, k, mass) in enumerate(extra):
        S_bar[6 + i, 6 + i] = k
        M_bar[12 + i, 12 + i] = mass
        if kind != "normal":
            traces[name] = dummy_trace(kind[-1], i)
    n_normal = sum(1 for e in extra if e[1] == "normal")
    r_p = np.asarray(r_p, float)
    return SuperelementData(
        l0=L, r_p=r_p, r_q=r_p + L * R0[:, 0], R0=R0, S_bar=S_bar, M_bar=M_bar,
        eta_names=tuple(e[0] for e in extra), eta_kinds=tuple(e[1] for e in extra),
        traces=traces, normal_frequencies_hz=np.full(n_normal, 100.0),
        provenance={"source": "tests/dynamics/beam_superelement.py"})


def craig_bampton_bar(L, E, G, rho, A, I_y, I_z, J, n_elements=4, n_modes=2, R0=None):
    """Craig–Bampton superelement of a bar of ``n_elements`` beam elements (Eqs. 1-11).

    Boundary: the end nodes (μ̄); η̄: the first ``n_modes`` fixed-interface modes, which
    couple to μ̄ through M̄.  The constraint modes contain the rigid-body modes exactly.
    """
    R0 = np.eye(3) if R0 is None else np.asarray(R0, float)
    n = 6 * (n_elements + 1)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    Ke, Me = beam_matrices(L / n_elements, E, G, rho, A, I_y, I_z, J)
    for e in range(n_elements):
        idx = np.arange(6 * e, 6 * e + 12)
        K[np.ix_(idx, idx)] += Ke
        M[np.ix_(idx, idx)] += Me
    b = np.r_[0:6, n - 6:n]
    i = np.r_[6:n - 6]
    V = np.zeros((n, 12))
    V[b, :] = np.eye(12)
    V[i, :] = -np.linalg.solve(K[np.ix_(i, i)], K[np.ix_(i, b)])
    w2, modes = scipy.linalg.eigh(K[np.ix_(i, i)], M[np.ix_(i, i)])
    W = np.zeros((n, n_modes))
    W[i, :] = modes[:, :n_modes]
    basis_e = np.column_stack([V[:, MU_E_INDEX], W])
    basis = np.column_stack([V, W])
    S_bar = basis_e.T @ K @ basis_e
    M_bar = basis.T @ M @ basis
    return SuperelementData(
        l0=L, r_p=np.zeros(3), r_q=L * R0[:, 0], R0=R0, S_bar=0.5 * (S_bar + S_bar.T),
        M_bar=0.5 * (M_bar + M_bar.T),
        eta_names=tuple(f"normal_{k + 1}" for k in range(n_modes)),
        eta_kinds=("normal",) * n_modes,
        normal_frequencies_hz=np.sqrt(w2[:n_modes]) / (2 * np.pi),
        provenance={"source": "tests/dynamics/beam_superelement.py (Craig-Bampton)"})


def bar_mechanism(data, length, clamped=False, name="bar"):
    """One superelement from node a at the origin to node b at (length, 0, 0): free, or
    with a clamped and a tip load (0, 2, 5) N at b — the bent-and-released bar of the
    conservation tests."""
    from dynamics.api import Mechanism

    mech = Mechanism(name)
    mech.node("a", [0, 0, 0])
    mech.node("b", [length, 0, 0])
    mech.superelement("a", "b", data)
    if clamped:
        mech.fix("a")
        mech.force("b", [0.0, 2.0, 5.0])
    return mech
