"""Block Lanczos for the fixed-interface normal modes (reduce.modes.lanczos).

References: SLEPc Krylov–Schur on the same factorisation (an independent eigensolver),
Euler–Bernoulli clamped–clamped bending of a square bar (double eigenvalues: bending
in Y and Z), and a mesh so small that the Krylov space exhausts it.
"""

import numpy as np
import pytest
from reduce_fixtures import STEEL, box_mesh, spec_dict

from reduce import linalg, solvers
from reduce.modes.lanczos import block_lanczos
from reduce.modes.normal import normal_modes
from reduce.problem import build_problem
from reduce.spec import spec_from_dict
from superelement.errors import ConvergenceError, SpecError

pytestmark = pytest.mark.petsc

L, H = 0.3, 0.02  # square bar: the two bending directions have equal frequencies


@pytest.fixture(scope="module")
def square_bar():
    problem = build_problem(box_mesh(L, H, H, [24, 2, 2]), spec_from_dict(spec_dict()))
    ksp = solvers.make_cholesky_ksp(problem.clamped_stiffness())
    yield problem, ksp
    ksp.destroy()
    problem.destroy()


def test_block_lanczos_equals_krylov_schur(square_bar):
    problem, ksp = square_bar
    a = normal_modes(problem, ksp, 8, method="block-lanczos")
    b = normal_modes(problem, ksp, 8, method="krylov-schur")
    assert np.allclose(a.frequencies_hz, b.frequencies_hz, rtol=1e-10, atol=0)
    # the same mass-normalised modes, also inside the double eigenvalues (same subspace)
    overlap = a.modes.T @ linalg.apply(problem.M, b.modes)
    assert np.allclose(np.linalg.svd(overlap, compute_uv=False), 1.0, atol=1e-7)


def test_double_eigenvalues_of_a_square_bar_are_both_found(square_bar):
    problem, ksp = square_bar
    r = block_lanczos(problem, ksp, 4, tol=1e-10)
    f = np.sqrt(r.eigenvalues) / (2 * np.pi)
    # bending in Y and in Z: equal by symmetry of the mesh and the section
    assert f[1] == pytest.approx(f[0], rel=1e-9)
    EI, rhoA = STEEL["E_Pa"] * H ** 4 / 12, STEEL["rho_kg_per_m3"] * H * H
    f_eb = 4.7300 ** 2 / (2 * np.pi * L ** 2) * np.sqrt(EI / rhoA)
    # l/h = 15: Timoshenko's shear and rotary inertia lower the clamped-clamped value by
    # about ½ (β l)² (r/l)² (1 + E/(κ G)) ≈ 1.7 %; the coarse FE raises it a little
    assert -0.03 < f[0] / f_eb - 1 < -0.01
    assert r.errors.max() < 1e-8
    # fewer passes over the factor than vectors: several right-hand sides per block solve
    assert r.block_solves < r.columns_solved


def test_a_tiny_model_exhausts_the_krylov_space_and_is_exact():
    problem = build_problem(box_mesh(0.05, 0.01, 0.01, [2, 1, 1]), spec_from_dict(spec_dict()))
    ksp = solvers.make_cholesky_ksp(problem.clamped_stiffness())
    try:
        free = 3 * 3 * 3 * 3  # interior P2 nodes of a 2x1x1 box: the middle layer
        r = block_lanczos(problem, ksp, 6, tol=1e-12, block=6)
        ref = normal_modes(problem, ksp, 6, method="krylov-schur")
        assert np.allclose(r.eigenvalues, ref.eigenvalues, rtol=1e-10)
        with pytest.raises(ConvergenceError, match="free directions"):
            block_lanczos(problem, ksp, free + 1, tol=1e-10, block=free + 1)
    finally:
        ksp.destroy()
        problem.destroy()


def test_an_unknown_method_is_refused():
    with pytest.raises(SpecError, match="eigen_method"):
        spec_from_dict(spec_dict(solver={"eigen_method": "power"}))
