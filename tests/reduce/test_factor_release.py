"""The factorised matrix is freed after the factorisation, and nothing changes (issue 15).

The reduction factorises a clamped copy of K and lets go of it at once
(:meth:`reduce.factor.Factor.release_matrix`): MUMPS solves with its own copy, the KSP keeps
its preconditioner and takes K as its operator, and the products with the clamped stiffness
are K with the clamped entries masked (:meth:`reduce.problem.Problem.clamped_stiffness_times`,
bit for bit the clamped matrix's: tests/reduce/test_problem_assembly.py).
"""

import dolfinx_solver  # noqa: F401

import dolfinx
import numpy as np
import pytest
from reduce_fixtures import box_mesh, spec_dict

from reduce import solvers
from reduce.factor import Factor
from reduce.problem import build_problem
from reduce.spec import spec_from_dict

pytestmark = pytest.mark.petsc


@pytest.fixture(scope="module")
def problem():
    mesh = box_mesh(0.1, 0.04, 0.03, [8, 4, 3], cell=dolfinx.mesh.CellType.tetrahedron)
    p = build_problem(mesh, spec_from_dict(spec_dict()))
    yield p
    p.destroy()


def _rhs(problem, k: int, seed: int) -> np.ndarray:
    B = np.random.default_rng(seed).standard_normal((problem.n_owned, k))
    B[problem.clamped_dofs] = 0.0
    return B


def test_solves_after_the_release_are_the_same_and_nothing_is_refactorised(problem):
    K_clamped = problem.clamped_stiffness()
    factor = Factor(solvers.make_cholesky_ksp(K_clamped, prefix="t_release_"),
                    product=problem.clamped_stiffness_times)
    B = _rhs(problem, 4, 1)
    sparse = np.zeros_like(B)
    sparse[problem.dofs["p"].dofs[:7]] = 1.0
    before = factor.solve(B), factor.solve(sparse, sparse=True)
    assert K_clamped.getRefCount() > 1  # the KSP holds it
    count = solvers.factorization_count()
    factor.release_matrix(problem.K)
    assert K_clamped.getRefCount() == 1  # only this handle: destroying it frees the matrix
    K_clamped.destroy()
    after = factor.solve(B), factor.solve(sparse, sparse=True)
    assert solvers.factorization_count() == count
    assert factor.ksp.getOperators()[0].handle == problem.K.handle
    for x, y in zip(before, after, strict=True):
        assert np.array_equal(x, y)
    # and the solves are solves with the clamped stiffness (K_clamped X = B)
    residual = problem.clamped_stiffness_times(after[0]) - B
    assert np.abs(residual).max() < 1e-9 * np.abs(B).max()
    factor.destroy()


def test_release_needs_the_product(problem):
    K_clamped = problem.clamped_stiffness()
    factor = Factor(solvers.make_cholesky_ksp(K_clamped, prefix="t_release_no_"))
    with pytest.raises(ValueError, match="product"):
        factor.release_matrix(problem.K)
    factor.destroy()
    K_clamped.destroy()


def test_corrected_solves_with_the_masked_product_are_those_with_the_matrix(problem):
    """An approximate (BLR) factor: CG on the masked product = CG on the matrix, bit for bit."""
    K_clamped = problem.clamped_stiffness()
    ksp = solvers.make_cholesky_ksp(K_clamped, prefix="t_release_blr_", blr=True,
                                    blr_tolerance=1e-3)
    with_matrix = Factor(ksp, approximate=True)
    B = _rhs(problem, 3, 2)
    X = with_matrix.solve(B)
    masked = Factor(ksp, approximate=True, product=problem.clamped_stiffness_times)
    masked.release_matrix(problem.K)
    assert np.array_equal(masked.solve(B), X)
    assert masked.norm == with_matrix.norm
    masked.destroy()
    K_clamped.destroy()
