"""Warping modes (Sect. 2.1.3, Eq. 4) on a short tall sheet (height/length = 2, Fig. 3).

The reference is an independent DOLFINx solve of the full FE model: one interface
clamped, the other rotated by 1 rad about its outward normal with the tangential
components prescribed and the normal component free (or all components prescribed
for the rigid case); the torsional stiffness is the strain energy 2U = uᵀKu.
"""

import dolfinx_solver  # noqa: F401

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import pytest
import ufl
from reduce_fixtures import STEEL, box_mesh, spec_dict

from reduce.reductor import reduce_component

pytestmark = pytest.mark.petsc

L, T, HEIGHT = 0.02, 0.002, 0.04  # length (X), thickness (Y), height (Z)
N = [8, 2, 16]


def sheet():
    return box_mesh(L, T, HEIGHT, N)


def fe_torsion(side, node, free_normal):
    """2U of the full FE model for a unit rotation of ``side`` about its outward normal ±X."""
    cm = sheet()
    mesh = cm.mesh
    V = dolfinx.fem.functionspace(mesh, ("Lagrange", 2, (3,)))
    E, nu = STEEL["E_Pa"], STEEL["nu"]
    mu, lam = E / (2 * (1 + nu)), E * nu / ((1 + nu) * (1 - 2 * nu))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)

    def eps(w):
        return ufl.sym(ufl.grad(w))

    a = ufl.inner(2 * mu * eps(u) + lam * ufl.tr(eps(u)) * ufl.Identity(3), eps(v)) * ufl.dx
    tag = {"p": 1, "q": 2}
    other = "q" if side == "p" else "p"
    fixed = dolfinx.fem.locate_dofs_topological(V, 2, cm.facet_tags.find(tag[other]))
    bcs = [dolfinx.fem.dirichletbc(np.zeros(3), fixed, V)]
    sign = 1.0 if side == "q" else -1.0  # outward normal = sign * e_X
    facets = cm.facet_tags.find(tag[side])
    components = (1, 2) if free_normal else (0, 1, 2)
    for c in components:
        Vc, _ = V.sub(c).collapse()
        g = dolfinx.fem.Function(Vc)
        # u = n × (x − node), n = sign e_X: (0, −sign (z − z_b), sign (y − y_b))
        if c == 0:
            g.x.array[:] = 0.0
        elif c == 1:
            g.interpolate(lambda x: -sign * (x[2] - node[2]))
        else:
            g.interpolate(lambda x: sign * (x[1] - node[1]))
        dofs = dolfinx.fem.locate_dofs_topological((V.sub(c), Vc), 2, facets)
        bcs.append(dolfinx.fem.dirichletbc(g, dofs, V.sub(c)))
    zero = dolfinx.fem.Constant(mesh, np.zeros(3))
    problem = dolfinx.fem.petsc.LinearProblem(
        a, ufl.inner(zero, v) * ufl.dx, bcs=bcs, petsc_options_prefix=f"test_warp_{side}_",
        petsc_options={"ksp_type": "preonly", "pc_type": "cholesky",
                       "pc_factor_mat_solver_type": "mumps"})
    uh = problem.solve()
    K = dolfinx.fem.petsc.assemble_matrix(dolfinx.fem.form(a))
    K.assemble()
    Ku = K.createVecLeft()
    K.mult(uh.x.petsc_vec, Ku)
    return uh.x.petsc_vec.dot(Ku)


@pytest.fixture(scope="module")
def result():
    return reduce_component(spec_dict(warping=(True, True)), mesh=sheet())


def condensed(K, mu, w):
    """Stiffness of the boundary motion mu with coordinate w free, and the optimal η_w."""
    k = mu @ K[:len(mu), :len(mu)] @ mu
    c = mu @ K[:len(mu), w]
    return k - c * c / K[w, w], -c / K[w, w]


CENTROID = {"p": np.array([0.0, T / 2, HEIGHT / 2]), "q": np.array([L, T / 2, HEIGHT / 2])}
#: unit rotation about the outward normal: +φ_X^q at q, −φ_X^p at p (local frame = global)
UNIT_TWIST = {"p": (3, -1.0), "q": (9, 1.0)}


@pytest.mark.parametrize("side", ["p", "q"])
def test_free_warping_matches_the_fe_solution_with_a_free_interface(result, side):
    names = list(result.data.eta_names)
    w = 12 + names.index(f"warping_{side}")
    mu = np.zeros(12)
    mu[UNIT_TWIST[side][0]] = UNIT_TWIST[side][1]
    k_free, eta = condensed(result.K_hat, mu, w)
    k_rigid = mu @ result.K_hat[:12, :12] @ mu
    assert k_rigid == pytest.approx(fe_torsion(side, CENTROID[side], False), rel=1e-9)
    assert k_free == pytest.approx(fe_torsion(side, CENTROID[side], True), rel=1e-8)
    assert k_free < 0.7 * k_rigid  # warping restraint matters for this short sheet
    share = result.checks[f"warping_{side}_energy_share"]
    assert share == pytest.approx(1 - k_free / k_rigid, rel=1e-8)
    # the sign convention: W_d = (rigid torsion) − (free-normal torsion), so the free
    # interface is reached at η = −1
    assert eta == pytest.approx(-1.0, rel=1e-8)


def test_torsion_entry_of_s_bar_is_the_rigid_one(result):
    assert result.S_bar[1, 1] == pytest.approx(fe_torsion("q", CENTROID["q"], False), rel=1e-9)


@pytest.mark.parametrize("side", ["p", "q"])
def test_trace_is_purely_normal(result, side):
    tr = result.data.traces[f"warping_{side}"]
    normal = tr.displacements[:, 0]
    assert np.abs(tr.displacements[:, 1:]).max() < 1e-9 * np.abs(normal).max()
    assert np.allclose(tr.points[:, 0], 0.0, atol=1e-12)  # on the interface plane
    assert np.abs(normal).max() > 0.01 * T  # a real warping field (1 rad twist)


def test_mirror_symmetric_sides_give_the_same_trace(result):
    """The outward-normal convention makes mirror images compatible (Sect. 4.1).

    Mirroring the sheet about x = L/2 maps its q problem onto its p problem; a twist
    about the outward normal at p is then minus the mirrored twist at q, so the two
    traces (local components, points relative to their nodes) are the same field.
    """
    tp, tq = result.data.traces["warping_p"], result.data.traces["warping_q"]
    assert np.allclose(tp.points, tq.points, atol=1e-12)
    scale = np.abs(tq.displacements).max()
    assert np.abs(tp.displacements - tq.displacements).max() < 1e-8 * scale
    assert tp.identifier == tq.identifier


def test_interface_inclined_to_ex():
    """Boundary node q off the sheet's centre line: n̄_q is not ēX in the local frame."""
    node_q = CENTROID["q"] + np.array([0.0, 0.0, 0.006])
    spec = spec_dict(warping=(False, True))
    spec["interface"]["q"]["node"] = node_q.tolist()
    r = reduce_component(spec, mesh=sheet())
    R0 = r.data.R0
    n_local = R0.T @ np.array([1.0, 0.0, 0.0])
    assert abs(n_local[0]) < 0.99  # genuinely oblique
    mu = np.zeros(12)
    mu[9:12] = n_local
    k_free, eta = condensed(r.K_hat, mu, 12)
    k_rigid = mu @ r.K_hat[:12, :12] @ mu
    assert k_rigid == pytest.approx(fe_torsion("q", node_q, False), rel=1e-9)
    assert k_free == pytest.approx(fe_torsion("q", node_q, True), rel=1e-8)
    assert eta == pytest.approx(-1.0, rel=1e-8)


@pytest.mark.parametrize("m", [0, 1, 5])
def test_lockstep_deflated_pcg_solves_spd_systems(m):
    """Exact solutions, and E x accumulated from the products equals E applied to x."""
    from reduce.modes.warping import LockstepDPCG, _Jacobi

    rng = np.random.default_rng(3)
    systems, lifts = [], []
    for n, spread in ((40, 3), (25, 5)):
        Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
        systems.append(Q @ np.diag(np.logspace(-spread, 0, n)) @ Q.T)
        lifts.append(rng.standard_normal((60, n)))  # a stand-in for the extension E

    class Ext:
        def schur_extend(self, blocks):
            return ([S @ A for S, A in zip(systems, blocks, strict=True)],
                    [E @ A for E, A in zip(lifts, blocks, strict=True)])

    b = [rng.standard_normal(len(S)) for S in systems]
    Z = [np.linalg.qr(rng.standard_normal((len(S), m)))[0] if m else np.zeros((len(S), 0))
         for S in systems]
    solver = LockstepDPCG(Ext(), b, [_Jacobi(1.0 / np.diag(S)) for S in systems], Z)
    x, ex, its, res = solver.solve(1e-12, 1000)
    for S, E, bj, xj, exj, it, r in zip(systems, lifts, b, x, ex, its, res, strict=True):
        assert r <= 1e-12 and it < 1000
        exact = np.linalg.solve(S, bj)
        assert np.abs(xj - exact).max() < 1e-6 * np.abs(exact).max()
        assert np.abs(exj - E @ xj).max() < 1e-10 * np.abs(E @ xj).max()


@pytest.mark.parametrize("node", [None, [0.0, 0.003, -0.01]])
def test_rigid_deflation_fields_come_from_the_constraint_modes(node):
    """E N z for the fields 1, s, t of the deflation space equals their solved extension.

    The rigid combination of V is used instead of a solve (3 columns per side fewer in
    the deflation solve); also with a boundary node off the interface plane, where
    every in-plane rotation brings a tangential translation along.
    """
    from reduce import solvers
    from reduce.modes.constraint import constraint_modes, solve_dirichlet
    from reduce.modes.warping import _NormalField, rigid_extensions
    from reduce.problem import build_problem
    from reduce.spec import spec_from_dict

    spec = spec_dict(warping=(True, True))
    if node is not None:
        spec["interface"]["q"]["node"] = [L + node[0], node[1], node[2]]
    problem = build_problem(sheet(), spec_from_dict(spec))
    ksp = solvers.make_cholesky_ksp(problem.clamped_stiffness(), prefix="t_rigid_")
    try:
        V = constraint_modes(problem, ksp)
        for side in ("p", "q"):
            field = _NormalField(problem, side)
            Z, low = field.coarse_space(4)
            assert (Z.shape[1], low) == (15, 3)
            assert np.abs(Z.T @ Z - np.eye(15)).max() < 1e-12
            known = rigid_extensions(problem, field, V, Z[:, :low])
            solved = solve_dirichlet(problem, ksp, field.scatter(Z[:, :low]))
            assert np.abs(known - solved).max() < 1e-10 * np.abs(solved).max()
    finally:
        ksp.destroy()
        problem.destroy()
