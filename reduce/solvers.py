"""PETSc/SLEPc/MUMPS solver factories whose settings are read back; non-convergence raises.

One MUMPS Cholesky factorisation of the clamped stiffness serves the constraint
modes (one block solve, MatMatSolve), the warping modes and the shift-and-invert of
the normal modes: :func:`make_eps` gives the ST the KSP the caller owns, so the
factor survives the EPS (solver-notes.md, the KSP/EPS trap).
:func:`factorization_count` reads PETSc's ``MatCholFctrNum`` event so this is
checked, not assumed.

The generic layer (the solver types set through the API and checked,
:func:`solidfe.solvers.configure_direct`; the SLEPc shift-and-invert set-up and the
collection of its eigenpairs, :func:`solidfe.solvers.shift_invert` and
:func:`~solidfe.solvers.eigenpairs`) is shared with the solid FE reference and lives in
`solidfe.solvers`; this module adds what the reduction requests of MUMPS.

Settings take effect, and are shown to: the solver types are set through the API, the
MUMPS controls ICNTL/CNTL on the factor matrix itself
(``MatMumpsSetIcntl`` after ``PCFactorSetUpMatSolverType``, before ``KSPSetUp``), so
nothing depends on the lifetime of entries in PETSc's options database.  (Setting
prefixed options, calling ``setFromOptions`` and deleting them before ``setUp`` loses
every ``-mat_mumps_*`` option: MUMPS reads them when the factor is set up.)  After
the factorisation :func:`factor_settings` reads the controls and the ordering MUMPS
used back from the factor, and :func:`make_cholesky_ksp` raises
:class:`~superelement.errors.CheckError` when one of them differs from the request.
``setFromOptions`` is still called, so prefixed command-line options
(``-reduce_clamped_mat_mumps_icntl_14 40``) can add settings; one that contradicts a
request is reported by the same check.
"""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from pathlib import Path

from petsc4py import PETSc
from slepc4py import SLEPc

import numpy as np

from reduce import linalg
from solidfe.solvers import check_settings, configure_direct, eigenpairs, shift_invert
from superelement.errors import CheckError, ConvergenceError, SpecError

#: MUMPS orderings by their ICNTL(7) / INFOG(7) number.
ORDERINGS = {0: "AMD", 1: "user", 2: "AMF", 3: "SCOTCH", 4: "PORD", 5: "METIS", 6: "QAMD",
             7: "automatic"}
#: The ordering asked for: METIS (solver-notes.md: METIS, PORD and SCOTCH are equivalent
#: here, AMD is 3x slower and needs 1.8x the memory).
ORDERING = 5
#: The MUMPS controls recorded with every factorisation, requested or not: ICNTL(7)
#: ordering, (14) workspace increase, (22) out-of-core factor, (23) working-memory limit
#: per rank [MB], (24) null-pivot detection, (35) BLR, (36) BLR variant, (37) compression
#: of the contribution blocks; CNTL(7) the BLR dropping parameter.
RECORDED_ICNTL = (7, 14, 22, 23, 24, 35, 36, 37)
#: MUMPS's memory figures recorded with every factorisation [MB]: INFOG(16)/(17) the
#: analysis' estimate for an in-core full-rank factorisation (largest rank / all ranks),
#: (26)/(27) out of core, (36)/(37) in-core BLR, (38)/(39) out-of-core BLR; (21)/(22) what
#: the factorisation used.
RECORDED_MEMORY = {16: "estimate_in_core_max", 17: "estimate_in_core_sum",
                   26: "estimate_out_of_core_max", 27: "estimate_out_of_core_sum",
                   36: "estimate_blr_in_core_max", 37: "estimate_blr_in_core_sum",
                   38: "estimate_blr_out_of_core_max", 39: "estimate_blr_out_of_core_sum",
                   21: "used_max", 22: "used_sum"}
RECORDED_CNTL = (7,)


#: ``[solver] blr = "auto"`` factorises block low-rank from this many DOFs.  Below it
#: the saving is small (170k DOFs: factor 11.1 s instead of 14.9 s, issue 15) and the
#: CG-corrected solves cost about one extra pass each; at 403k the BLR factor took
#: 44 s instead of 95 s (CNTL(7) = 1e-12, issue 15).
BLR_AUTO_DOFS = 400_000


def choose_blr(setting: bool | str, n_dofs: int) -> bool:
    """Whether to factorise block low-rank: the spec's true/false, or "auto" by size."""
    if setting == "auto":
        return n_dofs >= BLR_AUTO_DOFS
    return bool(setting)


def mumps_controls(*, blr: bool = False, blr_tolerance: float = 1e-8,
                   out_of_core: bool = False, compress_contribution_blocks: bool = False,
                   blr_variant: int = 0, memory_limit_mb: int = 0,
                   blr_factors: int = 1) -> tuple[dict, dict]:
    """The ICNTL and CNTL entries the project requests.

    METIS; BLR with its tolerance, variant and (optionally) compressed contribution
    blocks, its factors compressed (ICNTL(35) = 1) or stored full rank (3); the factor out
    of core; a working-memory limit.  The BLR settings are
    requested only with BLR (MUMPS ignores them otherwise).
    """
    icntl, cntl = {7: ORDERING}, {}
    if blr:
        icntl |= {35: int(blr_factors), 36: int(blr_variant),
                  37: int(compress_contribution_blocks)}
        cntl[7] = float(blr_tolerance)
    if out_of_core:
        icntl[22] = 1
    if memory_limit_mb:
        icntl[23] = int(memory_limit_mb)
    return icntl, cntl


def make_cholesky_ksp(A: PETSc.Mat, *, prefix: str = "reduce_clamped_", blr: bool = False,
                      blr_tolerance: float = 1e-8, icntl: dict | None = None,
                      cntl: dict | None = None, out_of_core_dir: Path | None = None,
                      memory: dict | None = None) -> PETSc.KSP:
    """A KSP applying a MUMPS Cholesky factorisation of the SPD matrix ``A``, computed here.

    The controls of :func:`mumps_controls` (``memory``: its keyword arguments other than
    the BLR switch and tolerance; and ``icntl``/``cntl``, e.g. ``{14: 40}``) are set on
    the factor matrix before the factorisation and read back after it.  With
    ``out_of_core_dir`` the factor goes to disk there (ICNTL(22) = 1 and PETSc's
    ``mat_mumps_ooc_tmpdir``, which MUMPS reads at set-up); that MUMPS wrote its files
    there is checked.

    Raises:
        CheckError: a requested control or ordering is not the one MUMPS used, or the
            out-of-core factor is not in ``out_of_core_dir``.
    """
    A.setOption(PETSc.Mat.Option.SPD, True)
    ksp = PETSc.KSP().create(A.getComm())
    ksp.setOperators(A)
    configure_direct(ksp, prefix)
    want_i, want_c = mumps_controls(blr=blr, blr_tolerance=blr_tolerance,
                                    out_of_core=out_of_core_dir is not None, **(memory or {}))
    want_i |= icntl or {}
    want_c |= cntl or {}
    pc = ksp.getPC()
    pc.setFactorSetUpSolverType()
    F = pc.getFactorMatrix()
    for i, value in want_i.items():
        F.setMumpsIcntl(i, value)
    for i, value in want_c.items():
        F.setMumpsCntl(i, value)
    key = f"{prefix}mat_mumps_ooc_tmpdir"
    if out_of_core_dir is not None:
        PETSc.Options()[key] = str(out_of_core_dir)
    begun = factorization_count()
    try:
        ksp.setUp()
    except PETSc.Error:
        if factorization_count() > begun:  # a failed factorisation leaves its log event
            PETSc.Log.Event("MatCholFctrNum").end()  # open: later ones would not count
        raise
    finally:
        if out_of_core_dir is not None:
            PETSc.Options().delValue(f"-{key}")
    check_controls(ksp, want_i, want_c, prefix)
    if out_of_core_dir is not None and not out_of_core_files(out_of_core_dir, A.getComm())[0]:
        raise CheckError(f"solver {prefix}: ICNTL(22) = 1 but MUMPS wrote no factor file in "
                         f"{out_of_core_dir}; the out-of-core folder did not take effect")
    return ksp


@contextlib.contextmanager
def out_of_core_folder(base: Path | None, comm):
    """A fresh folder for MUMPS's out-of-core files in ``base``, removed afterwards.

    ``base`` None: the system's temporary folder (``tempfile.gettempdir()``, i.e.
    ``TMPDIR``).  Made by rank 0 and shared (every rank writes its files into it); after
    a normal exit the ranks meet before rank 0 removes it with its contents, after an
    error or an interrupt rank 0 removes it at once.  ``comm`` is an mpi4py communicator.

    Raises:
        SpecError: the folder cannot be created in ``base``.
    """
    path = error = None
    if comm.rank == 0:
        try:
            path = tempfile.mkdtemp(prefix="reduce-ooc-", dir=base)
        except OSError as exc:
            error = (f"solver.out_of_core_dir: cannot create a folder in "
                     f"{base or tempfile.gettempdir()}: {exc.strerror or exc}")
    path, error = comm.bcast((path, error), root=0)
    if error:
        raise SpecError(error)
    try:
        yield Path(path)
    except BaseException:
        if comm.rank == 0:
            shutil.rmtree(path, ignore_errors=True)
        raise
    comm.Barrier()
    if comm.rank == 0:
        shutil.rmtree(path, ignore_errors=True)


def out_of_core_files(folder: Path, comm) -> tuple[int, int]:
    """(number of files, bytes) in ``folder``, counted on rank 0 (collective)."""
    found = None
    if comm.getRank() == 0:
        files = [f for f in Path(folder).iterdir() if f.is_file()]
        found = (len(files), sum(f.stat().st_size for f in files))
    return comm.tompi4py().bcast(found, root=0)


def check_controls(ksp: PETSc.KSP, icntl: dict, cntl: dict, prefix: str = "") -> None:
    """Every requested ICNTL/CNTL is the one the factor holds, and the ordering was used.

    Raises:
        CheckError: naming the first control that differs.
    """
    F = ksp.getPC().getFactorMatrix()
    found = {f"ICNTL({i})": F.getMumpsIcntl(i) for i in icntl}
    found |= {f"CNTL({i})": F.getMumpsCntl(i) for i in cntl}
    wanted = {f"ICNTL({i})": v for i, v in icntl.items()} | {f"CNTL({i})": v
                                                            for i, v in cntl.items()}
    if icntl.get(7, 7) != 7:
        found["ordering used, INFOG(7)"] = F.getMumpsInfog(7)
        wanted["ordering used, INFOG(7)"] = icntl[7]
    check_settings(prefix, found, wanted)


def factor_settings(ksp: PETSc.KSP) -> dict:
    """The solver settings in effect, read back from the KSP and its MUMPS factor.

    ICNTL/CNTL as MUMPS holds them, the ordering it used (INFOG(7)), the factor
    entries in full rank and after BLR compression (INFOG(29), INFOG(35)), the
    estimated full-rank flops (RINFOG(3)), the factorisation memory over all ranks
    [MB] (INFOG(22)) and MUMPS's memory estimates (:data:`RECORDED_MEMORY`).  (This
    MUMPS build reports 0 for the BLR flops, RINFOG(14), so they are not recorded.)
    """
    pc = ksp.getPC()
    F = pc.getFactorMatrix()
    found = {"ksp_type": ksp.getType(), "pc_type": pc.getType(),
             "solver": pc.getFactorSolverType(), "ranks": ksp.getComm().getSize()}
    found |= {f"ICNTL({i})": int(F.getMumpsIcntl(i)) for i in RECORDED_ICNTL}
    found |= {f"CNTL({i})": float(F.getMumpsCntl(i)) for i in RECORDED_CNTL}
    used = int(F.getMumpsInfog(7))
    full, blr = int(F.getMumpsInfog(29)), int(F.getMumpsInfog(35))
    found |= {"INFOG(7)": used, "ordering_used": ORDERINGS.get(used, str(used)),
              "INFOG(29)_factor_entries": full, "INFOG(35)_factor_entries_blr": blr,
              "blr_compression": blr / full if full > 0 else 1.0,
              "RINFOG(3)_flops": float(F.getMumpsRinfog(3)),
              "INFOG(22)_factor_memory_mb": int(F.getMumpsInfog(22)),
              "memory_mb": {f"INFOG({i})_{name}": int(F.getMumpsInfog(i))
                            for i, name in RECORDED_MEMORY.items()}}
    return found


def block_solve(ksp: PETSc.KSP, B: PETSc.Mat) -> PETSc.Mat:
    """X = A⁻¹ B for a dense block of right-hand sides (one MatMatSolve)."""
    X = B.duplicate()
    ksp.matSolve(B, X)
    return X


def solve_block(ksp: PETSc.KSP, A: PETSc.Mat, B: np.ndarray) -> np.ndarray:
    """X = A⁻¹ B for a NumPy block B (n_owned, k) of right-hand sides, one pass.

    B goes to MUMPS as a sparse right-hand side (ICNTL(20) = 1, through a transposed
    AIJ matrix), so the forward elimination skips the parts of the elimination tree
    that B does not reach; for the interface lifts of the constraint and warping
    modes that saves about 40 % of a solve.  MUMPS wants a sparse right-hand side
    centralised on the host, and PETSc passes on only the host's diagonal block, so
    the nonzeros are gathered into a Bᵀ that rank 0 owns entirely (rows and columns).
    """
    comm = A.getComm()
    start = A.getOwnershipRange()[0]
    mine = [np.flatnonzero(B[:, j]) for j in range(B.shape[1])]
    local = [(start + r, B[r, j]) for j, r in enumerate(mine)]
    parts = comm.tompi4py().gather(local, root=0)
    n, k = A.getSize()[0], B.shape[1]
    if comm.getRank() == 0:
        cols = [(np.concatenate([q[j][0] for q in parts]), np.concatenate([q[j][1] for q in parts]))
                for j in range(k)]
        indptr = np.concatenate([[0], np.cumsum([len(c[0]) for c in cols])])
        indices = np.concatenate([c[0] for c in cols]) if k else np.zeros(0)
        values = np.concatenate([c[1] for c in cols]) if k else np.zeros(0)
        sizes = ((k, k), (n, n))
    else:
        indptr, indices, values = np.zeros(1), np.zeros(0), np.zeros(0)
        sizes = ((0, k), (0, n))
    Bt = PETSc.Mat().createAIJ(size=sizes, comm=comm, csr=(
        indptr.astype(PETSc.IntType), indices.astype(PETSc.IntType), values))
    Bt.assemble()
    Bs = PETSc.Mat().createTranspose(Bt)
    Xm = linalg.dense(A, None, columns=k)
    ksp.getPC().getFactorMatrix().matSolve(Bs, Xm)
    for m in (Bt, Bs):
        m.destroy()
    X = linalg.to_block(Xm)
    Xm.destroy()
    return X


def make_eps(A: PETSc.Mat, B: PETSc.Mat, ksp: PETSc.KSP, nev: int, *,
             tol: float = 1e-10, prefix: str = "reduce_normal_modes_") -> SLEPc.EPS:
    """GHEP A x = λ B x, the ``nev`` smallest λ by shift-and-invert about 0 with ``ksp``."""
    return shift_invert(A, B, ksp, nev, tol=tol, target=0.0, max_it=1000, prefix=prefix)


def solve_eps(eps: SLEPc.EPS, nev: int, tol: float) -> tuple[np.ndarray, list[PETSc.Vec]]:
    """Solve; return the ``nev`` eigenvalues (ascending) and eigenvectors.

    Raises:
        ConvergenceError: fewer than ``nev`` pairs converged, or a pair's relative
            error exceeds ``tol``.
    """
    lam, vectors, errors = eigenpairs(eps, nev, "fixed-interface normal modes")
    check_eigenpairs(lam, errors, tol)
    return lam, vectors


def check_eigenpairs(eigenvalues, errors, tol: float) -> None:
    """Every pair's relative error ≤ 100 max(tol, 1e-8) and every λ > 0, in ascending order.

    Raises:
        ConvergenceError: naming the first pair that fails.
    """
    bound = 100 * max(tol, 1e-8)
    for lam, err in zip(eigenvalues, errors, strict=True):
        if not err <= bound:
            raise ConvergenceError(f"normal mode with λ = {lam:.6e}: relative error {err:.2e} "
                                   f"exceeds {bound:.1e}")
        if lam <= 0:
            raise ConvergenceError(f"non-positive eigenvalue λ = {lam:.3e} of the clamped "
                                   "component: the interfaces do not fix the rigid motions")


def factorization_count() -> int:
    """Number of numeric Cholesky factorisations PETSc has logged in this process."""
    info = PETSc.Log.Event("MatCholFctrNum").getPerfInfo()
    return int(info["count"])


def start_logging() -> None:
    """Switch on PETSc's event log (needed by :func:`factorization_count`)."""
    PETSc.Log.begin()
