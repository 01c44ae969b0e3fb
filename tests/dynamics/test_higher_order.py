"""A superelement whose strain energy is not quadratic (schema 1.1, issue 17 item 2).

U(e) = ½ eᵀ S e + (1/6) C e e e + (1/24) Q e e e e with e = (ε, η̄): σ = ∂U/∂e in the
residual and D_eᵀ ∂²U/∂e² D_e + Σ σ_i ∂²g_i in the tangent, in both evaluators.
Checked by finite differences (residual = gradient of the energy, tangent = Jacobian
of the residual), against closed forms (an axial spring F(ε) = U'(ε), its vibration
about a pre-stretched state ω² = U''(ε0)/m, a planar cantilever bent by a tip moment
solved by hand), by energy conservation of a free transient and by rigid-motion
invariance.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from beam_superelement import bar_mechanism, beam_superelement, craig_bampton_bar
from element_checks import random_unit_lambda, rigid_motion
from flexure_data_helpers import ALU

from dynamics.analyses.eigen import solve_eigen
from dynamics.analyses.static import NewtonSettings, solve_static
from dynamics.analyses.transient import GeneralizedAlpha, TransientSettings, solve_transient
from dynamics.api import Mechanism
from dynamics.assembly import Assembly, LoadState
from dynamics.elements.cross_section import circle
from superelement.file import SuperelementData
from superelement.higher_order import HigherOrderTerms, symmetrize

L = 0.2
SEC = circle(0.01)
TIGHT = NewtonSettings(rtol=1e-13, atol=1e-14, xtol=1e-15)


def with_terms(data: SuperelementData, coordinates, cubic, quartic, amplitude=1.0):
    k = len(coordinates)
    terms = HigherOrderTerms(np.array(coordinates, np.int64), np.asarray(cubic, float),
                             np.asarray(quartic, float), "test",
                             np.broadcast_to(np.asarray(amplitude, float), (k,)))
    return SuperelementData(**{**data.__dict__, "higher_order": terms})


def scaled_random_terms(data, coordinates, amplitudes, rng, cubic=1.0, quartic=1.0):
    """Random symmetric C, Q whose energies at |e_a| ~ amplitudes are ~ those of S there.

    In z_a = e_a / a_a every coordinate has the energy E_a = ½ S_aa a_a² at z_a = 1; the
    terms are C_abc = 6 cubic (E_a E_b E_c)^⅓ R_abc / (a_a a_b a_c) and likewise Q (a
    positive |z|⁴ part plus a random one), R random symmetric of entries ~ 1/k^1.5.
    """
    a = np.asarray(amplitudes, float)
    idx = np.asarray(coordinates)
    k = len(idx)
    energy = 0.5 * np.diag(data.S)[idx] * a**2
    w3 = np.einsum("a,b,c->abc", *[np.cbrt(energy) / a] * 3) / k**1.5
    w4 = np.einsum("a,b,c,d->abcd", *[energy**0.25 / a] * 4)
    C = cubic * 6 * symmetrize(rng.normal(size=(k,) * 3)) * w3
    Q = quartic * 24 * (symmetrize(np.einsum("ab,cd->abcd", np.eye(k), np.eye(k)))
                        + 0.3 * symmetrize(rng.normal(size=(k,) * 4)) / k**2) * w4
    return with_terms(data, idx, C, Q, amplitude=a)


def cb_bar():
    return craig_bampton_bar(L, ALU.E, ALU.G, ALU.rho, SEC.A, SEC.I_y, SEC.I_z, SEC.J,
                             n_elements=4, n_modes=2)


def _two_bars(rng):
    """Two superelements from one file (a batched group) and one with its own terms."""
    data = scaled_random_terms(cb_bar(), [0, 2, 3, 5, 6, 7], [2e-4, 1e-3, 1e-3, 1e-3, 1e-3,
                                                              1e-3], rng)
    other = scaled_random_terms(cb_bar(), [1, 4, 7], [1e-3, 1e-3, 1e-3], rng)
    mech = Mechanism("higher-order bars")
    mech.node("a", [0, 0, 0])
    mech.node("b", [L, 0, 0])
    mech.node("c", [2 * L, 0, 0])
    mech.node("d", [2 * L, L, 0])
    mech.fix("a")
    mech.superelement("a", "b", data)
    mech.superelement("b", "c", data)
    mech.superelement("c", "d", other)
    return mech.build()


def _deformed_state(asm, rng, size=1e-3):
    q = asm.q0.copy()
    q[asm.free] += size * rng.normal(size=len(asm.free))
    return q


def _fd(fun, q, free, h):
    cols = []
    for j in free:
        d = np.zeros_like(q)
        d[j] = h
        cols.append((fun(q + d) - fun(q - d)) / (2 * h))
    return np.array(cols).T


@pytest.mark.parametrize("vectorized", [True, False])
def test_residual_is_the_energy_gradient_and_tangent_its_jacobian(vectorized):
    """∇U by central differences of the reported energy; K by differences of ∇U."""
    rng = np.random.default_rng(11)
    asm = Assembly(_two_bars(rng), vectorized=vectorized)
    q = _deformed_state(asm, rng, 5e-4)
    mu, loads = np.zeros(asm.n_c), LoadState.static(asm.model, 0.0)
    f = asm.free
    sys = asm.static_system(q, mu, loads)
    quad = sum(0.5 * (g - g0) @ s @ (g - g0) for g, g0, s in
               zip(asm.strains(q), asm.g0, asm.stiff, strict=True))
    assert abs(asm.elastic_energy(q) - quad) > 0.05 * quad    # the terms are not small
    grad = _fd(lambda y: np.array([asm.elastic_energy(y)]), q, f, 1e-7)[0]
    assert np.abs(sys.residual[f] - grad).max() < 1e-6 * np.abs(grad).max()
    jac = _fd(lambda y: asm.residual(y, mu, loads)[0][f], q, f, 1e-7)
    K = sys.tangent[np.ix_(f, f)]
    assert np.abs(K - jac).max() < 1e-6 * np.abs(K).max()


def test_evaluators_agree_to_rounding():
    rng = np.random.default_rng(12)
    model = _two_bars(rng)
    fast, ref = Assembly(model), Assembly(model, vectorized=False)
    assert len(fast.evaluator.strains.higher.groups) == 2     # the shared file: one group
    q = _deformed_state(fast, rng, 3e-3)
    mu = rng.normal(size=fast.n_c)
    loads = LoadState.static(model, 0.0)
    a, b = fast.static_system(q, mu, loads), ref.static_system(q, mu, loads)
    for name in ("residual", "tangent"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.abs(x - y).max() <= 1e-12 * np.abs(y).max()
    assert fast.elastic_energy(q) == pytest.approx(ref.elastic_energy(q), rel=1e-13)


def test_terms_on_constrained_strains_are_dropped():
    """A rigid strain counts as e = 0 (as S_EE does): only the elastic rows remain."""
    rng = np.random.default_rng(13)
    data = scaled_random_terms(cb_bar(), [0, 1, 6], [2e-4, 1e-3, 1e-3], rng)
    mech = Mechanism("rigid torsion")
    mech.node("a", [0, 0, 0])
    mech.node("b", [L, 0, 0])
    mech.fix("a")
    kinds = ["elastic"] * 8
    kinds[1] = "rigid"
    from dynamics.elements.superelement import Superelement

    mech.node("c", [2 * L, 0, 0])
    for nodes in ((0, 1), (1, 2)):
        el = Superelement(nodes, data, [L * nodes[0], 0, 0], [L * nodes[1], 0, 0])
        mech.element(el, kinds=kinds)
    asm = Assembly(mech.build())
    assert asm.higher[0].strains.tolist() == [0, 6]
    assert asm.higher[1].terms is asm.higher[0].terms            # one batched group
    assert len(asm.evaluator.strains.higher.groups) == 1
    terms = data.higher_order
    np.testing.assert_array_equal(asm.higher[0].terms.quartic,
                                  terms.quartic[np.ix_([0, 2], [0, 2], [0, 2], [0, 2])])


def test_rigid_motion_gives_zero_strain_and_zero_force():
    rng = np.random.default_rng(14)
    model = _two_bars(rng)
    mech_free = Assembly(model)
    q = mech_free.q0.copy()
    t, lam = rng.normal(size=3), random_unit_lambda(rng)
    for i in range(model.n_nodes):
        q[7 * i:7 * i + 7] = rigid_motion(q[7 * i:7 * i + 7], 1, t, lam)
    for vectorized in (True, False):
        asm = Assembly(model, vectorized=vectorized)
        g = np.concatenate(asm.strains(q)) - np.concatenate(asm.g0)
        assert np.abs(g).max() < 1e-15
        r = asm.evaluator.strain_terms(q, np.zeros(asm.n_c), LoadState.static(model, 0.0),
                                       asm.angle_ref, tangent=False).residual
        assert np.abs(r).max() < 1e-14 * np.abs(asm.stiff[0]).max() * L
        assert asm.elastic_energy(q) < 1e-20


# ------------------------------------------------------------------ closed forms
def _axial(c_over, q_over, a=2e-4):
    """Clamped bar with U = ½kε1² + cε1³/6 + qε1⁴/24 on the elongation (k = EA/L)."""
    data = beam_superelement(L, ALU.E, ALU.G, ALU.rho, SEC.A, SEC.I_y, SEC.I_z, SEC.J)
    k = data.S[0, 0]
    c, q = c_over * k / a, q_over * k / a**2
    return with_terms(data, [0], [[[c]]], [[[[q]]]], a), k, c, q


def _pulled(data, force):
    mech = Mechanism("axial spring")
    mech.node("a", [0, 0, 0])
    mech.node("b", [L, 0, 0])
    mech.fix("a")
    mech.superelement("a", "b", data)
    mech.force("b", [force, 0.0, 0.0])
    return Assembly(mech.build())


def test_axial_force_and_prestretched_frequency_follow_u():
    """F = kε + cε²/2 + qε³/6 and ω²_axial = U''(ε0)/m (m = ρAL/3 at q) to 1e-9."""
    data, k, c, q = _axial(-1.5, 3.0)         # U'' > 0: one equilibrium per load
    ratios = []
    m = data.M_bar[6, 6]
    assert m == pytest.approx(ALU.rho * SEC.A * L / 3, rel=1e-12)
    for force in (-0.2 * k * 2e-4, 0.375 * k * 2e-4, k * 2e-4, 2.5 * k * 2e-4):
        asm = _pulled(data, force)
        st = solve_static(asm, 4, TIGHT)
        assert st.success, st.message
        eps = st.final_q[7] - L
        assert eps == pytest.approx(asm.strains(st.final_q)[0][0], abs=1e-15)
        assert k * eps + c * eps**2 / 2 + q * eps**3 / 6 == pytest.approx(force, rel=1e-9)
        res = solve_eigen(asm, st.final_q, st.final_mu, 1.0)
        axial = int(np.argmax(np.abs(res.modes[7])))
        stiffness = k + c * eps + q * eps**2 / 2
        assert res.eigenvalues[axial] == pytest.approx(stiffness / m, rel=1e-9)
        ratios.append(stiffness / k)
    assert min(ratios) < 0.7 and max(ratios) > 1.5      # far from the quadratic energy's k/m


def test_stress_stiffening_uses_the_higher_order_stress():
    """Lateral modes of the pre-stretched clamped element: K = Dᵀ S D + (σ1 / l) e_v e_vᵀ with
    σ1 = U'(ε0) = F (not k ε0), D = ∂(ε5, ε6)/∂(v, θ) = [[l0/l, 0], [−l0/l, l0]] at l = l0 + ε0,
    M the (u_Y^q, φ_Z^q) block of M̄: the in-plane eigenvalues by hand, to 1e-9."""
    data, k, _, _ = _axial(-1.5, 3.0)
    force = 2.5 * k * 2e-4
    asm = _pulled(data, force)
    st = solve_static(asm, 4, TIGHT)
    eps = st.final_q[7] - L
    res = solve_eigen(asm, st.final_q, st.final_mu, 1.0)
    length = L + eps
    D = np.array([[L / length, 0.0], [-L / length, L]])
    M = data.M_bar[np.ix_([7, 11], [7, 11])]
    expected = []
    for sigma1 in (force, k * eps):
        K = D.T @ data.S[np.ix_([4, 5], [4, 5])] @ D + np.diag([sigma1 / length, 0.0])
        expected.append(scipy.linalg.eigh(K, M, eigvals_only=True))
    for lam in expected[0]:
        assert np.min(np.abs(res.eigenvalues / lam - 1)) < 1e-9
    assert np.min(np.abs(res.eigenvalues / expected[1][0] - 1)) > 0.1   # σ1 = k ε0: 24 % off


def _planar_tip_rotation(S, q6, moment, l0):
    """Hand equilibrium of a clamped element bent by a tip moment about ēZ.

    Planar kinematics of Eq. (14b): ε5 = l0 sin α, ε6 = l0 sin(θ − α) (α the chord
    angle, θ the tip rotation, ε1 = 0 since σ1 = 0); stationarity of U − Mθ.
    """
    Sb = S[np.ix_([4, 5], [4, 5])]

    def equations(v):
        alpha, theta = v
        e = l0 * np.array([np.sin(alpha), np.sin(theta - alpha)])
        s = Sb @ e + np.array([0.0, q6 * e[1] ** 3 / 6])
        return [s[0] * np.cos(alpha) - s[1] * np.cos(theta - alpha),
                l0 * s[1] * np.cos(theta - alpha) - moment]

    guess = moment * l0 / (S[5, 5] * l0**2) * np.array([0.5, 1.0])
    sol = scipy.optimize.fsolve(equations, guess, xtol=1e-13)
    assert np.abs(equations(sol)).max() < 1e-12 * moment
    return sol


def test_quartic_bending_term_stiffens_as_the_hand_solution():
    data = beam_superelement(L, ALU.E, ALU.G, ALU.rho, SEC.A, SEC.I_y, SEC.I_z, SEC.J)
    EI = ALU.E * SEC.I_z
    moment = 0.15 * EI / L                 # θ ≈ 0.15 rad for the quadratic energy
    q6 = 6 * data.S[5, 5] / (0.01) ** 2    # σ6 doubles at ε6 = 1 cm (θ ≈ 0.1 rad)
    thetas = []
    for quartic in (0.0, q6):
        d = with_terms(data, [5], [[[0.0]]], [[[[quartic]]]], 0.02)
        mech = Mechanism("bent")
        mech.node("a", [0, 0, 0])
        mech.node("b", [L, 0, 0])
        mech.fix("a")
        mech.superelement("a", "b", d)
        mech.moment("b", [0.0, 0.0, moment])
        st = solve_static(Assembly(mech.build()), 5, TIGHT)
        assert st.success, st.message
        lam, r = st.final_q[10:14], st.final_q[7:10]
        theta, alpha = 2 * np.arctan2(lam[3], lam[0]), np.arctan2(r[1], r[0])
        expected = _planar_tip_rotation(data.S, quartic, moment, L)
        assert alpha == pytest.approx(expected[0], rel=1e-9)
        assert theta == pytest.approx(expected[1], rel=1e-9)
        thetas.append(theta)
    assert thetas[0] == pytest.approx(moment * L / EI, rel=0.02)   # beam theory, small θ
    assert thetas[1] < 0.85 * thetas[0]                            # the quartic stiffens


# ------------------------------------------------------------------- transient
def _released_bar(data, h, t_end=5e-4):
    """The bar bent by a static tip load, released free with a spin; fixed steps h, ρ∞ = 1."""
    from dynamics.analyses.invariants import rigid_motion_generators

    models = [bar_mechanism(data, L, clamped).build() for clamped in (True, False)]
    q0 = solve_static(Assembly(models[0]), 4).final_q
    asm = Assembly(models[1])
    xi = rigid_motion_generators(asm, q0)
    v0 = 20.0 * (xi[3] + 0.5 * xi[4] + xi[5]) + 0.3 * xi[0]
    settings = TransientSettings(h0=h, rtol=1e-6, atol=1e-7, adaptive=False,
                                 scheme=GeneralizedAlpha(1.0))
    r = solve_transient(asm, t_end, q0=q0, v0=v0, settings=settings)
    assert r.success, r.message
    return asm, r


def test_free_transient_conserves_the_higher_order_energy():
    """ρ∞ = 1: E = T + U drifts by the integration error only, second order in the step
    (measured 7.3e-5 -> 1.9e-5 for h = 10 -> 5 µs; the trapezoidal rule is exact for a
    quadratic energy, not for a quartic one), while T + ½eᵀSe (the energy without the
    terms) changes by the terms' share of U."""
    data = scaled_random_terms(cb_bar(), [2, 3, 4, 5, 6, 7],
                               [4e-4, 4e-4, 2e-4, 2e-4, 4e-6, 4e-6],
                               np.random.default_rng(15), cubic=0.3, quartic=1.0)
    drifts = []
    for h in (1e-5, 5e-6):
        asm, r = _released_bar(data, h)
        assert r.invariants.energy_broken_by == ""
        assert r.invariants.linear_drift < 1e-12
        drifts.append(r.invariants.energy_drift)
    assert drifts[1] < 0.3 * drifts[0] and drifts[1] < 3e-5
    u = np.array([asm.elastic_energy(q) for q in r.q])
    quad = np.array([sum(0.5 * (g - g0) @ s @ (g - g0) for g, g0, s in
                         zip(asm.strains(q), asm.g0, asm.stiff, strict=True)) for q in r.q])
    kinetic = np.array([0.5 * v @ asm.momentum(q, v) for q, v in zip(r.q, r.v, strict=True)])
    assert np.ptp(u - quad) > 0.1 * np.abs(u).max()         # the terms carry energy
    without = kinetic + quad
    assert np.ptp(without) > 20 * drifts[1] * np.abs(without).max()     # measured 50x


# ------------------------------------------------------------- validity range
MODEL = """
[superelements.bar]
file = "se.h5"

[[nodes]]
name = "root"
position_m = [0, 0, 0]
fix = "all"

[[nodes]]
name = "tip"
position_m = [{L}, 0, 0]

[[elements]]
type = "superelement"
name = "bar"
nodes = ["root", "tip"]
superelement = "bar"

[[loads]]
type = "force"
node = "tip"
force_N = [{force}, 0, 0]
{analysis}
"""
STATIC = '[analysis]\ntype = "static"\nload_steps = 2\n'
TRANSIENT = ('[analysis]\ntype = "transient"\nt_end_s = 8e-5\nh0_s = 5e-6\nrtol = 1e-3\n'
             'atol = 1e-6\n')


@pytest.mark.parametrize(("strain", "analysis", "warned"), [
    (1.4, STATIC, False), (2.0, STATIC, True), (1.0, TRANSIENT, False),
    (4.0, TRANSIENT, True)])
def test_leaving_the_identification_range_is_flagged_once(tmp_path, capsys, strain, analysis,
                                                         warned):
    """ε1 = strain × range; beyond 1.5 × range one warning line names element, coordinate,
    amplitude and range (a transient from rest under a step force overshoots to ~2 ε_static)."""
    from dynamics.cli import main
    from superelement.file import write

    data, k, c, q = _axial(-1.5, 3.0)
    write(tmp_path / "se.h5", data)
    eps = strain * 2e-4 / (2.0 if analysis is TRANSIENT else 1.0)
    force = k * eps + c * eps**2 / 2 + q * eps**3 / 6
    path = tmp_path / "model.toml"
    path.write_text(MODEL.format(L=L, force=force, analysis=analysis))
    assert main([str(path), "-q"]) == 0
    err = capsys.readouterr().err
    if not warned:
        assert err == ""
        return
    assert err.count("\n") == 1 and err.startswith("dynamics: warning: element 'bar': ")
    assert "'elongation' reaches |e| = " in err and "times the range 0.0002" in err
    assert "extrapolated" in err
