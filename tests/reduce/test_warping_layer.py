"""The layer preconditioner of the warping CG (reduce.modes.interface_layer).

References that do not use the CG: the dense interface Schur complement S_N of a small
bar, one column per interface node (k solves with the clamped factor), and the warping
mode from its direct solution.  The layer's S_δ is checked against two facts that hold
whatever the mesh: S_N ≤ S_δ (clamping more stiffens), and S_δ = S_N when the layer is
the whole body.
"""

import dolfinx_solver  # noqa: F401

import numpy as np
import pytest
from reduce_fixtures import box_mesh, spec_dict

from reduce import solvers
from reduce.factor import Factor
from reduce.modes import interface_layer, warping
from reduce.modes.constraint import constraint_modes
from reduce.problem import build_problem
from reduce.spec import spec_from_dict

pytestmark = pytest.mark.petsc

#: Passes over the factor (1 for the deflation space + 1 per CG step) with the layer
#: preconditioner at either mesh (measured: 4 and 4); the Jacobi CG needs 10 and 18.
MAX_PASSES = 5


COARSE, FINE = [8, 6, 2], [16, 12, 4]


@pytest.fixture(scope="module", params=[COARSE, FINE], ids=["coarse", "fine"])
def bar(request):
    """A bar 0.1 x 0.04 x 0.01 m (P2 hexahedra), its clamped factor and constraint modes."""
    problem = build_problem(box_mesh(0.1, 0.04, 0.01, request.param),
                            spec_from_dict(spec_dict(warping=(True, True))))
    factor = Factor(solvers.make_cholesky_ksp(problem.clamped_stiffness(), prefix="t_layer_"))
    V = constraint_modes(problem, factor)
    yield problem, factor, V
    factor.destroy()
    problem.destroy()


def dense_schur(problem, factor, side):
    """S_N of one side (k x k), its right-hand side and the direct warping mode."""
    field = warping._NormalField(problem, side)
    ext = warping._Extension(problem, factor, [field])
    try:
        k = len(field.gather(np.zeros(field.count)))
        S = ext.schur_extend([np.eye(k)])[0][0]
        V = constraint_modes(problem, factor)
        u_rigid = V[:, warping.ROTATION_COLUMNS[side]] @ field.n
        b = -field.normal_part(ext.rows.product_rows(u_rigid[:, None]))[:, 0]
        a = np.linalg.solve(0.5 * (S + S.T), b)
        mode = -ext.extend([a[:, None]])[:, 0]
    finally:
        ext.destroy()
    return S, b, mode


def relative(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


def test_layer_cg_gives_the_direct_warping_modes_in_few_passes(bar):
    problem, factor, V = bar
    passes = factor.passes
    results = warping.warping_modes(problem, factor, V, ["p", "q"])
    used = factor.passes - passes
    assert used == results[0].block_solves <= MAX_PASSES  # exact factor: one pass each
    jacobi = warping.warping_modes(problem, factor, V, ["p", "q"], layer=0.0)
    assert jacobi[0].block_solves > 2 * used
    for r, rj in zip(results, jacobi, strict=True):
        _, _, direct = dense_schur(problem, factor, r.side)
        assert relative(r.mode, direct) < 1e-9
        assert relative(rj.mode, direct) < 1e-9
        assert r.preconditioner["kind"] == "layer" and r.preconditioner["dofs"] > 0


def layer_schur(problem, side, thickness):
    """S_δ (dense) from the preconditioner: the inverse of S_δ⁻¹ applied to the identity."""
    prec = interface_layer.LayerPreconditioner(problem, side, thickness)
    prec.factor()
    try:
        k = prec.k
        inverse = prec.apply(np.eye(k))
    finally:
        prec.destroy()
    return np.linalg.inv(0.5 * (inverse + inverse.T)), prec


@pytest.mark.parametrize("side", ["p", "q"])
def test_layer_schur_complement_bounds_the_interface_one(bar, side):
    problem, factor, _ = bar
    S = dense_schur(problem, factor, side)[0]
    S = 0.5 * (S + S.T)
    S_layer, prec = layer_schur(problem, side, 1.0)
    assert 0 < prec.thickness_m < 0.1
    lam = np.linalg.eigvals(np.linalg.solve(S_layer, S)).real
    assert lam.min() > 0.0 and lam.max() <= 1.0 + 1e-9  # S_N <= S_δ
    assert lam.max() > 0.99  # exact for the rough fields


@pytest.mark.parametrize("bar", [COARSE], indirect=True, ids=["coarse"])
def test_a_layer_over_the_whole_body_is_the_interface_schur_complement(bar, monkeypatch):
    problem, factor, _ = bar
    monkeypatch.setattr(interface_layer, "MAX_LAYER_SHARE", 1.0)
    S = dense_schur(problem, factor, "q")[0]
    S_layer, prec = layer_schur(problem, "q", 100.0)
    assert prec.dofs == problem.n_dofs - 6 * prec.k + prec.k  # the free DOFs + amplitudes
    assert relative(S_layer, 0.5 * (S + S.T)) < 1e-9


def test_the_layer_is_capped(bar):
    problem, _, _ = bar
    _, prec = layer_schur(problem, "p", 100.0)
    assert prec.dofs <= interface_layer.MAX_LAYER_SHARE * problem.n_dofs + 3 * prec.k
    assert prec.thickness_m < 0.1


def fork(path, gap=0.004, arm=0.02, length=0.1, height=0.02, base=0.02, size=0.005):
    """A fork (U) of two arms joined at x = length, interfaces p, q on the arm ends at x = 0.

    The gap between the arms is below the layer thickness, so nodes of arm q lie within δ
    of interface p without being connected to it through the layer.
    """
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        block = occ.addBox(0, 0, 0, length, 2 * arm + gap, height)
        slot = occ.addBox(-1e-3, arm, -1e-3, length - base + 1e-3, gap, height + 2e-3)
        occ.cut([(3, block)], [(3, slot)])
        occ.synchronize()
        eps = 1e-6
        p = gmsh.model.getEntitiesInBoundingBox(-eps, -eps, -eps, eps, arm + eps, height + eps, 2)
        q = gmsh.model.getEntitiesInBoundingBox(-eps, arm + gap - eps, -eps, eps,
                                                2 * arm + gap + eps, height + eps, 2)
        gmsh.model.addPhysicalGroup(3, [t for _, t in gmsh.model.getEntities(3)], 1,
                                    name="solid")
        gmsh.model.addPhysicalGroup(2, [t for _, t in p], 1, name="p")
        gmsh.model.addPhysicalGroup(2, [t for _, t in q], 2, name="q")
        gmsh.option.setNumber("Mesh.CharacteristicLengthMax", size)
        gmsh.option.setNumber("Mesh.ElementOrder", 2)
        gmsh.model.mesh.generate(3)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return path


def test_a_layer_keeps_only_what_is_connected_to_its_interface(tmp_path):
    from reduce.mesh import read_mesh

    problem = build_problem(read_mesh(fork(tmp_path / "fork.msh")),
                            spec_from_dict(spec_dict(warping=(True, False))))
    factor = Factor(solvers.make_cholesky_ksp(problem.clamped_stiffness(), prefix="t_fork_"))
    try:
        _, prec = layer_schur(problem, "p", 1.0)
        assert prec.thickness_m > 0.004  # wider than the gap: arm q is within reach
        x = problem.V.tabulate_dof_coordinates()[: problem.V.dofmap.index_map.size_local]
        points = problem.dofs["p"].points
        dist = np.min(np.linalg.norm(x[:, None, :] - points[None, :, :], axis=2), axis=1)
        near = dist < prec.thickness_m
        near[problem.clamped_dofs[::3] // 3] = False
        on_arm_p = near & (x[:, 0] < 0.01 + 1e-9)  # local ēX = global +y, origin at p
        assert np.count_nonzero(near & ~on_arm_p) > 0  # candidates on arm q ...
        assert prec.n_layer == 3 * np.count_nonzero(on_arm_p)  # ... are not in the layer
        V = constraint_modes(problem, factor)
        mode = warping.warping_modes(problem, factor, V, ["p"])[0]
        _, _, direct = dense_schur(problem, factor, "p")
        assert relative(mode.mode, direct) < 1e-9 and mode.iterations <= 6
    finally:
        factor.destroy()
        problem.destroy()
