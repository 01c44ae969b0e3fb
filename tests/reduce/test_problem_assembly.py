"""The clamped matrices of build_problem: a copy with rows, columns cleared = the bc assembly.

:func:`reduce.operators.clamped` replaces the second assembly of K and M with both
interfaces clamped.  The reference here is that assembly itself (DOLFINx, zero Dirichlet
conditions on every interface node, diagonal 1 for K and 0 for M): the nonzero pattern
and every stored value must be the same, bit for bit, serially and on two ranks (where
interface nodes are shared between the ranks and ghosts are cleared by their owner).
"""

import json
import subprocess
import sys
from pathlib import Path

import dolfinx_solver  # noqa: F401
from mpi4py import MPI
from petsc4py import PETSc

import dolfinx
import numpy as np
import pytest
from reduce_fixtures import box_mesh, gmsh_box, spec_dict

from reduce import linalg, operators, quadrature
from reduce.problem import build_problem
from reduce.spec import spec_from_dict

pytestmark = pytest.mark.petsc


def _bc_assembled(problem, form, diagonal: float) -> PETSc.Mat:
    """The interior matrix the way a Dirichlet assembly makes it (the reference)."""
    blocks = np.concatenate([problem.dofs["p"].blocks, problem.dofs["q"].blocks])
    bc = dolfinx.fem.dirichletbc(np.zeros(3, dtype=PETSc.ScalarType), blocks, problem.V)
    return operators.assemble(form, [bc], diagonal)


def _csr_differences(A: PETSc.Mat, B: PETSc.Mat) -> tuple[int, float]:
    """(pattern differences, largest |A - B| over the stored values), over all ranks."""
    (ia, ja, va), (ib, jb, vb) = A.getValuesCSR(), B.getValuesCSR()
    same = np.array_equal(ia, ib) and np.array_equal(ja, jb)
    largest = float(np.abs(va - vb).max(initial=0.0)) if same else np.inf
    comm = A.getComm().tompi4py()
    return comm.allreduce(0 if same else 1), comm.allreduce(largest, op=MPI.MAX)


def check_clamped_equal_bc_assembly(cmesh) -> dict:
    """Compare both clamped matrices with the Dirichlet assemblies; return the numbers."""
    problem = build_problem(cmesh, spec_from_dict(spec_dict()))
    mass, stiffness = problem.clamped_mass(), problem.clamped_stiffness()
    try:
        found = {"M_masked": _masked_product_difference(problem, mass),
                 "K_masked": _masked_stiffness_difference(problem, stiffness)}
        matrices = {"K": stiffness, "M": mass}
        for name, form, diagonal in (
                ("K", operators.stiffness_form(problem.V, problem.coefficients), 1.0),
                ("M", operators.mass_form(problem.V, problem.coefficients), 0.0)):
            form = quadrature.with_degree(form, getattr(problem.quadrature, name))
            ref = _bc_assembled(problem, form, diagonal)
            found[name] = _csr_differences(matrices[name], ref)
            clamped = problem.clamped_dofs + ref.getOwnershipRange()[0]
            diag = ref.getDiagonal().getArray()[problem.clamped_dofs]
            found[f"{name}_diagonal"] = problem.comm.allreduce(
                float(np.abs(diag - diagonal).max(initial=0.0)), op=MPI.MAX)
            found[f"{name}_rows"] = problem.comm.allreduce(len(clamped))
            ref.destroy()
    finally:
        mass.destroy()
        stiffness.destroy()
        problem.destroy()
    return found


def _masked_product_difference(problem, mass) -> float:
    """Largest |M_clamped X − D M D X| (D = diag(free_mask)): the masked product normal
    modes use instead of a stored clamped mass (all ranks)."""
    X = np.random.default_rng(3).standard_normal((problem.n_owned, 5))
    D = problem.free_mask[:, None]
    masked = D * linalg.apply(problem.M, D * X)
    diff = float(np.abs(linalg.apply(mass, X) - masked).max(initial=0.0))
    return problem.comm.allreduce(diff, op=MPI.MAX)


def _masked_stiffness_difference(problem, stiffness) -> float:
    """Largest |K_clamped X − (D K D X + (I − D) X)|: Problem.clamped_stiffness_times, which
    replaces the stored clamped stiffness after the factorisation (all ranks)."""
    X = np.random.default_rng(4).standard_normal((problem.n_owned, 5))
    diff = linalg.apply(stiffness, X) - problem.clamped_stiffness_times(X)
    return problem.comm.allreduce(float(np.abs(diff).max(initial=0.0)), op=MPI.MAX)


def _assert_equal(found: dict) -> None:
    assert found["M_masked"] == 0.0  # bit for bit
    assert found["K_masked"] == 0.0
    for name in ("K", "M"):
        assert tuple(found[name]) == (0, 0.0), name  # same pattern, same values bit for bit
        assert found[f"{name}_diagonal"] == 0.0  # the reference really is clamped
        assert found[f"{name}_rows"] > 0


@pytest.mark.parametrize("cell", ["tetrahedron", "hexahedron"])
def test_clamped_copy_is_the_dirichlet_assembly(cell):
    cmesh = box_mesh(0.1, 0.02, 0.01, [8, 2, 2], cell=dolfinx.mesh.CellType[cell])
    _assert_equal(check_clamped_equal_bc_assembly(cmesh))


@pytest.mark.mpi
def test_clamped_copy_on_two_ranks(tmp_path):
    msh = gmsh_box(tmp_path / "box.msh", L=0.1, h=0.02, b=0.01, size=0.006)
    script = tmp_path / "check.py"
    here = Path(__file__).resolve().parent
    script.write_text(  # this checkout's reduce and tests, whatever the cwd
        f"import sys; sys.path[:0] = [{str(here)!r}, {str(here.parents[1])!r}]\n"
        "import json\n"
        "from mpi4py import MPI\n"
        f"from {Path(__file__).stem} import check_clamped_equal_bc_assembly\n"
        "from reduce.mesh import read_mesh\n"
        f"found = check_clamped_equal_bc_assembly(read_mesh({str(msh)!r}))\n"
        "if MPI.COMM_WORLD.rank == 0: print(json.dumps(found))\n")
    res = subprocess.run([str(Path(sys.executable).parent / "mpiexec"), "-n", "2",
                          sys.executable, str(script)], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    _assert_equal(json.loads(res.stdout.strip().splitlines()[-1]))
