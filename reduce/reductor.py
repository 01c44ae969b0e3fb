"""The reduction: modes → projection → checks, returned as data (no file is written here).

basis [V W_d W_f] (Eqs. 1, 2, 5) → K̂ = [V W]ᵀ K [V W], M̄ = [V W]ᵀ M [V W] (Eq. 11)
→ S̄ = [V_e W]ᵀ K [V_e W] (Eq. 8, V_e = V[:, (6, 9, 4, 10, 5, 11)], Eq. 6b) and
S = [A 0; 0 I]ᵀ S̄ [A 0; 0 I] (Eqs. 18b, 20).  One MUMPS factorisation of the
clamped stiffness serves all stages; the count is checked.

:func:`reduce_component` computes; :func:`reduce.pipeline.reduce`, the one entry point
from a spec, meshes a CAD part if asked, calls it and is the only writer of the
superelement and mode-shape files.
"""

from __future__ import annotations

import contextlib
import logging
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx and petsc4py)
from mpi4py import MPI
from petsc4py import PETSc

import numpy as np

from reduce import checks, linalg, output, solvers
from reduce.factor import Factor
from reduce.mesh import (
    ComponentMesh,
    cell_type_name,
    deck_to_msh,
    file_sha256,
    generate_mesh,
    is_deck,
    read_mesh,
)
from reduce.modes.constraint import constraint_modes
from reduce.modes.deformable import PrescribedTrace, prescribed_modes
from reduce.modes.normal import normal_modes
from reduce.modes.warping import interface_trace, warping_modes
from reduce.output import ModeShapes
from reduce.problem import Problem, build_problem
from reduce.quality import check_mesh
from reduce.spec import Spec, load_spec, spec_from_dict
from reduce.spec.settings import BLR_FACTORS, BLR_VARIANTS
from superelement.errors import CheckError, LinearDependenceError, NumericalError, SpecError
from superelement.file import MU_E_INDEX, MU_NAMES, SuperelementData

logger = logging.getLogger(__name__)

#: Smallest share of the rigid-torsion energy a warping mode must release (see
#: :func:`_warping_energy`).
WARPING_SHARE_MIN = 1e-10

#: progress(stage, seconds) is called on every rank after each stage.
Progress = Callable[[str, float], None]


@dataclass(frozen=True)
class Reduction:
    """The result of a reduction (:func:`reduce_component`, :func:`reduce.pipeline.reduce`).

    Attributes:
        data: what the superelement file holds (S̄, M̄, frame, traces, provenance).
        K_hat: [V W]ᵀ K [V W], order (μ̄, η̄), including the rigid-body null space.
        checks: check name -> number (rigid-body reproduction, independence, ...).
        timings: stage -> wall time [s].
        n_dofs: number of displacement DOFs of the FE model.
        output: path of the superelement file (None until the pipeline wrote it).
        modes_file: path of the mode-shape file (None if not written).
        basis, points: with ``keep_basis``: the owned rows of [V W] and the local-frame
            coordinates of their nodes.
        shapes: what the mode-shape writer needs (only between the reduction and the
            pipeline's writer; None in a finished result).
        name: the spec's name (its file stem, or "spec").
        faces: "p"/"q" -> the chosen CAD faces (``meshes.cad.InterfaceReport``: faces,
            area, centroid, outward normal, planarity, mesh facets); empty without CAD.
        cad: the full ``meshes.cad.CadMeshResult`` (None without CAD).
        mesh_cached: the CAD mesh was reused from the cache (meshing skipped).
    """

    data: SuperelementData
    K_hat: np.ndarray
    checks: dict
    timings: dict
    n_dofs: int
    output: Path | None = None
    modes_file: Path | None = None
    basis: np.ndarray | None = field(default=None, repr=False)
    points: np.ndarray | None = field(default=None, repr=False)
    shapes: ModeShapes | None = field(default=None, repr=False)
    name: str = "spec"
    faces: dict = field(default_factory=dict)
    cad: object | None = None
    mesh_cached: bool = False

    @property
    def S_bar(self) -> np.ndarray:
        """S̄ of Eq. (8)."""
        return self.data.S_bar

    @property
    def M_bar(self) -> np.ndarray:
        """M̄ of Eq. (11)."""
        return self.data.M_bar

    @property
    def S(self) -> np.ndarray:
        """S of Eq. (20)."""
        return self.data.S

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Fixed-interface normal-mode frequencies [Hz]."""
        return self.data.normal_frequencies_hz


class _Stages:
    """Wall-clock timings of the stages, reported through ``progress``."""

    def __init__(self, comm: MPI.Comm, progress: Progress | None):
        self.comm, self.progress, self.timings = comm, progress, {}
        self._t = time.perf_counter()

    def done(self, name: str) -> None:
        now = time.perf_counter()
        seconds = self.comm.bcast(now - self._t, root=0)
        self.timings[name] = seconds
        self._t = now
        logger.info("%s: %.2f s", name, seconds)
        if self.progress is not None:
            self.progress(name, seconds)


def _as_spec(spec: Spec | dict | str | Path) -> Spec:
    if isinstance(spec, Spec):
        return spec
    if isinstance(spec, dict):
        return spec_from_dict(spec)
    return load_spec(spec)


def reduce_component(spec: Spec | dict | str | Path, *, mesh: ComponentMesh | None = None,
                     comm: MPI.Comm = MPI.COMM_WORLD, progress: Progress | None = None,
                     keep_basis: bool = False, mode_shapes: bool = False,
                     prescribed: tuple[PrescribedTrace, ...] = ()) -> Reduction:
    """Reduce a solid component to a two-node superelement (collective); writes no result.

    Args:
        spec: a Spec, a dict with the TOML structure, or a TOML file path.
        mesh: the mesh (its coordinates are given back unchanged); None: read
            ``spec.mesh.file`` (an FE deck converted first) or run ``spec.mesh.script``
            (stage "mesh"; the mesh of a script or deck is written next to the output
            file, as input of the reduction).
        comm: communicator for reading the mesh file.
        progress: called with (stage, seconds) after every stage.
        keep_basis: keep the owned rows of [V W] and the local-frame coordinates of
            their nodes in the result (for post-processing and tests).
        mode_shapes: keep what the mode-shape writer needs (``Reduction.shapes``).
        prescribed: deformable-interface modes from given interface fields (Sect. 4.2,
            steps 4-5; :func:`reduce.modes.deformable.prescribed_modes`), placed after the
            warping mode of the same side.

    Raises:
        CheckError: a computed quantity failed its check (rigid-body reproduction, mass
            orthonormality of the normal modes, the factorisation count).
    """
    spec = _as_spec(spec)
    stages = _Stages(comm if mesh is None else mesh.mesh.comm, progress)
    solvers.start_logging()
    if mesh is None:
        mesh = _load_mesh(spec, comm)
        stages.done("mesh")
    check_mesh(mesh.mesh, spec.mesh.min_quality, where=str(mesh.source.get("file") or "mesh"),
               unit=spec.mesh.length_unit, scale=spec.mesh.scale)
    problem = build_problem(mesh, spec)
    K_clamped = None
    try:
        K_clamped = problem.clamped_stiffness()  # freed once factorised (_factorize)
        stages.done("assembly")
        return _reduce(problem, K_clamped, spec, stages, keep_basis, mode_shapes,
                       tuple(prescribed))
    finally:
        if K_clamped is not None:
            K_clamped.destroy()
        problem.destroy()


def _load_mesh(spec: Spec, comm: MPI.Comm) -> ComponentMesh:
    """Read ``mesh.file`` or run ``mesh.script`` (its mesh goes next to the output file)."""
    path = spec.mesh.file
    if spec.mesh.script is not None:
        path = generate_mesh(spec.mesh.script, spec.mesh.parameters,
                             spec.output.file.with_suffix(".msh"), comm)
    if path is None:
        raise SpecError("spec: [mesh] needs 'file' or 'script' "
                        "(a [mesh] cad spec goes through reduce.reduce)")
    deck = None
    if is_deck(path):
        deck, path = path, deck_to_msh(spec, spec.output.file.with_suffix(".msh"), comm)
    cmesh = read_mesh(path, comm, spec.mesh.scale)
    if deck is not None:
        cmesh.source.update(deck=str(deck), deck_sha256=file_sha256(deck, comm))
    if spec.mesh.script is not None:
        cmesh.source.update(script=spec.mesh.script, parameters=spec.mesh.parameters)
    return cmesh


def _reduce(problem: Problem, K_clamped: PETSc.Mat, spec: Spec, stages: _Stages,
            keep_basis: bool, mode_shapes: bool,
            prescribed: tuple[PrescribedTrace, ...] = ()) -> Reduction:
    count0 = solvers.factorization_count()
    _check_scale(problem, spec)
    with _scratch(spec, problem.comm) as ooc_dir:
        factor, ooc = _factorize(problem, K_clamped, spec, ooc_dir)
        stages.done("factorization")
        try:
            settings = solvers.factor_settings(factor.ksp) | {"out_of_core_files": ooc}
            with _numerical("component modes (solves with the clamped factor)"):
                basis, names, kinds, extra = _modes(problem, spec, factor, stages, prescribed)
            extra["factor"], extra["passes"]["all"] = settings, factor.stats()
        finally:
            factor.destroy()
    factorizations = problem.comm.allreduce(solvers.factorization_count() - count0,
                                            op=MPI.MAX)
    K_hat, M_bar, S_bar, found = _project(problem, basis, names)
    found |= _warping_energy(problem, K_hat, names)
    stages.done("projection")
    found |= {"factorizations": int(factorizations)} | extra["checks"]
    if factorizations != 1:
        raise CheckError(f"expected one factorisation of the clamped stiffness, PETSc "
                         f"counted {factorizations}")
    data = _data(problem, spec, S_bar, M_bar, names[12:], kinds, extra, stages.timings, found)
    return Reduction(data=data, K_hat=K_hat, checks=found, timings=dict(stages.timings),
                     n_dofs=problem.n_dofs, basis=basis if keep_basis else None,
                     points=_owned_points(problem) if keep_basis else None,
                     shapes=ModeShapes(problem.V, basis, tuple(names), problem.R0)
                     if mode_shapes else None)


def _scratch(spec: Spec, comm: MPI.Comm):
    """The out-of-core folder of the run (a fresh one, removed after), or None in core."""
    if not spec.solver.out_of_core:
        return contextlib.nullcontext(None)
    return solvers.out_of_core_folder(spec.solver.out_of_core_dir, comm)


def _factorize(problem: Problem, K_clamped: PETSc.Mat, spec: Spec,
               ooc_dir: Path | None) -> tuple[Factor, dict]:
    """The clamped factor with the spec's MUMPS settings, and its out-of-core files.

    ``K_clamped`` (:meth:`Problem.clamped_stiffness`) is destroyed once factorised: MUMPS
    keeps its own copy, and the factor's products with it are the masked products of K
    (:meth:`Problem.clamped_stiffness_times`), so it is not in memory during the modes.
    """
    sv = spec.solver
    blr = solvers.choose_blr(sv.blr, problem.n_dofs)
    memory = {"compress_contribution_blocks": sv.compress_contribution_blocks,
              "blr_variant": BLR_VARIANTS[sv.blr_variant], "memory_limit_mb": sv.memory_limit_mb,
              "blr_factors": BLR_FACTORS[sv.blr_factors]}
    try:
        with _numerical("factorization of the clamped stiffness"):
            ksp = solvers.make_cholesky_ksp(K_clamped, blr=blr, blr_tolerance=sv.blr_tolerance,
                                            out_of_core_dir=ooc_dir, memory=memory)
        factor = Factor(ksp, approximate=blr, product=problem.clamped_stiffness_times)
        factor.release_matrix(problem.K)
    finally:
        K_clamped.destroy()
    ooc = {}
    if ooc_dir is not None:
        count, size = solvers.out_of_core_files(ooc_dir, problem.K.getComm())
        ooc = {"folder": str(ooc_dir), "files": count, "mb": size / 2**20}
    return factor, ooc


#: Largest admissible entry of the assembled stiffness: the factorisation and the checks
#: square entries, so anything near the overflow limit (1.8e308) fails inside MUMPS.
K_SCALE_MAX = 1e150


def _check_scale(problem: Problem, spec: Spec) -> None:
    """Refuse a stiffness that cannot be factorised in double precision (e.g. E = 1e300)."""
    k_max = problem.K.norm(PETSc.NormType.NORM_INFINITY)
    if not (np.isfinite(k_max) and k_max <= K_SCALE_MAX):
        e_max = max(m.E for m in spec.materials)
        raise SpecError(f"{spec.origin}: the assembled stiffness reaches {k_max:.3g} (row sum; "
                        f"largest E_Pa = {e_max:.3g}): it must stay below {K_SCALE_MAX:g} to "
                        f"be factorised in double precision; are E_Pa in Pa and the mesh "
                        f"lengths in mesh.length_unit?")


@contextlib.contextmanager
def _numerical(stage: str):
    """A PETSc/MUMPS error inside ``stage`` as a NumericalError naming it (exit 3)."""
    try:
        yield
    except PETSc.Error as exc:
        raise NumericalError(f"{stage}: {petsc_reason(exc)}") from None


#: What to change for the MUMPS errors a setting of ``[solver]`` can cause or cure.
MUMPS_HINTS = {
    -9: "the workspace estimate was too small: add -reduce_clamped_mat_mumps_icntl_14 60",
    -13: "an allocation failed (out of memory): try solver.out_of_core = true, solver.blr",
    -19: "solver.memory_limit_mb is below what the factorisation needs (MUMPS's estimate "
         "is INFOG(16) MB per rank; 0: no limit)",
    -90: "an out-of-core file could not be written: is solver.out_of_core_dir full?",
}


def petsc_reason(exc: Exception) -> str:
    """One line for a PETSc error: the MUMPS INFOG(1)/INFO(2) codes when MUMPS failed."""
    text = " ".join(str(exc).split())
    found = re.search(r"MUMPS error in ([\w ]+?): (INFOG\(1\)=(-?\d+), INFO\(2\)=-?\d+)",
                      text)
    if found:
        hint = MUMPS_HINTS.get(int(found.group(3)))
        return (f"MUMPS failed in the {found.group(1)} phase with {found.group(2)} (MUMPS "
                f"users' guide, 'Error and warning diagnostics')" + (f"; {hint}" if hint
                                                                     else ""))
    code = getattr(exc, "ierr", None)
    return f"PETSc error code {code}" if code is not None else text[:200]


def _owned_points(problem: Problem) -> np.ndarray:
    """Local-frame coordinates of the owned nodes (one row per DOF block)."""
    return problem.V.tabulate_dof_coordinates()[: problem.V.dofmap.index_map.size_local]


def _modes(problem: Problem, spec: Spec, ksp: Factor, stages: _Stages,
           prescribed: tuple[PrescribedTrace, ...] = ()):
    """Constraint, warping and normal modes: basis block, names, kinds, extra info."""
    passes = _Passes(ksp)
    V = constraint_modes(problem, ksp)
    passes.done("constraint_modes")
    stages.done("constraint_modes")
    columns, names, kinds = [V], list(MU_NAMES), []
    traces, warping_info = {}, {}
    sides = [s for s in ("p", "q") if spec.interfaces[s].warping]
    results = warping_modes(problem, ksp, V, sides, rtol=spec.solver.warping_rtol,
                            max_it=spec.solver.warping_max_it,
                            coarse_degree=spec.solver.warping_coarse_degree,
                            layer=spec.solver.warping_layer)
    found = []
    for w in results:
        name = f"warping_{w.side}"
        found.append((w.side, name, w.mode, spec.interfaces[w.side].identifier))
        warping_info[name] = {"cg_iterations": w.iterations, "solves_all_sides": w.solves,
                              "block_solves_all_sides": w.block_solves,
                              "relative_residual": w.residual,
                              "preconditioner": w.preconditioner}
    found += [(t.side, t.name, mode, t.identifier)
              for t, mode in prescribed_modes(problem, ksp, prescribed)]
    for side, name, mode, identifier in sorted(found, key=lambda f: f[0]):  # stable: p, q
        columns.append(mode[:, None])
        names.append(name)
        kinds.append(f"deformable_{side}")
        traces[name] = interface_trace(problem, side, mode, identifier)
    if found:
        passes.done("warping_modes")
        stages.done("warping_modes")
    freqs = np.zeros(0)
    mass_error = 0.0
    if spec.modes.normal:
        nm = normal_modes(problem, ksp, spec.modes.normal, tol=spec.solver.eigen_tolerance,
                          method=spec.solver.eigen_method)
        columns.append(nm.modes)
        names += [f"normal_{i + 1}" for i in range(spec.modes.normal)]
        kinds += ["normal"] * spec.modes.normal
        freqs = nm.frequencies_hz
        mass_error = checks.mass_orthonormality(problem, nm.modes)  # raises past its bound
        passes.done("normal_modes")
        stages.done("normal_modes")
    extra = {"traces": traces, "warping": warping_info, "frequencies": freqs,
             "checks": {"normal_mode_mass_orthonormality": mass_error},
             "passes": passes.counts}
    return np.hstack(columns), names, kinds, extra


class _Passes:
    """Passes over the factor and CG steps of the corrected solves, per stage."""

    def __init__(self, factor: Factor):
        self.factor, self.counts = factor, {}
        self._last = factor.stats()

    def done(self, stage: str) -> None:
        now = self.factor.stats()
        self.counts[stage] = {k: now[k] - self._last[k] for k in ("passes", "columns",
                                                                  "cg_steps")}
        self._last = now


def _warping_energy(problem: Problem, K_hat: np.ndarray, names: list[str]) -> dict:
    """Share of the rigid-torsion strain energy that freeing the interface releases.

    With u_free = u_rigid − W_d and u_free K-orthogonal to W_d, W_dᵀKW_d / u_rigidᵀKu_rigid
    = 1 − k_free / k_rigid.  A (numerically) zero share means the interface does not
    warp, and the coordinate would be spurious.
    """
    found = {}
    for side, offset in (("p", 3), ("q", 9)):
        name = f"warping_{side}"
        if name not in names:
            continue
        mu = np.zeros(12)
        mu[offset: offset + 3] = problem.interfaces[side].normal
        share = K_hat[names.index(name), names.index(name)] / (mu @ K_hat[:12, :12] @ mu)
        found[f"{name}_energy_share"] = float(share)
        if share < WARPING_SHARE_MIN:
            raise LinearDependenceError(
                f"{name}: freeing the interface releases only {share:.1e} of the torsional "
                f"strain energy; the interface does not warp (set warping = false)")
    return found


def _project(problem: Problem, basis: np.ndarray, names: list[str]):
    """K̂, M̄ (Eq. 11) and S̄ (Eq. 8), symmetrised, with the checks of Sects. 2.2, 2.3."""
    comm = problem.comm
    K_hat = linalg.gram(comm, basis, linalg.apply(problem.K, basis))
    M_bar = linalg.gram(comm, basis, linalg.apply(problem.M, basis))
    found = {"K_asymmetry": checks.asymmetry(K_hat), "M_asymmetry": checks.asymmetry(M_bar)}
    K_hat, M_bar = 0.5 * (K_hat + K_hat.T), 0.5 * (M_bar + M_bar.T)
    idx = list(MU_E_INDEX) + list(range(12, basis.shape[1]))
    S_bar = K_hat[np.ix_(idx, idx)]
    found["M_bar_min_scaled_eigenvalue"] = checks.check_independent(
        M_bar, names, "mass matrix M̄ of [V W] (Eq. 11)")
    found["S_bar_min_scaled_eigenvalue"] = checks.check_independent(
        S_bar, [names[i] for i in idx], "stiffness matrix S̄ of [V_e W] (Eq. 8)")
    found |= checks.rigid_motion_errors(problem, basis[:, :12], K_hat)
    translation = np.zeros(basis.shape[1])
    translation[[0, 6]] = 1.0
    found["rigid_mass"] = float(translation @ M_bar @ translation)
    found["fe_mass"] = problem.coefficients.mass
    return K_hat, M_bar, S_bar, found


def _data(problem: Problem, spec: Spec, S_bar, M_bar, eta_names, kinds, extra, timings,
          found) -> SuperelementData:
    return SuperelementData(
        l0=problem.l0, r_p=problem.r_p, r_q=problem.r_q, R0=problem.R0, S_bar=S_bar,
        M_bar=M_bar, eta_names=tuple(eta_names), eta_kinds=tuple(kinds),
        traces=extra["traces"], normal_frequencies_hz=extra["frequencies"],
        provenance=_provenance(problem, spec, extra, found), timings=dict(timings))


def _provenance(problem: Problem, spec: Spec, extra: dict, found: dict) -> dict:
    mesh = problem.cmesh.mesh
    ifaces = {}
    for side, i in problem.interfaces.items():
        ifaces[side] = {"area_m2": i.area, "flatness": i.flatness,
                        "n_nodes": int(problem.comm.allreduce(len(problem.dofs[side].owned))),
                        "outward_normal_local": i.normal.tolist(),
                        "node_global": (problem.r_p + problem.R0 @ i.node).tolist()}
    return {
        "spec": spec.text, "mesh": problem.cmesh.source,
        "element": f"{spec.mesh.element} {cell_type_name(mesh)}",
        "n_dofs": problem.n_dofs, "n_cells": mesh.topology.index_map(3).size_global,
        "quadrature": problem.quadrature.record(),
        "materials": [{"group": m.group, "E": m.E, "nu": m.nu, "rho": m.rho}
                      for m in spec.materials],
        "frame_y_axis": "user" if spec.frame.y_axis is not None else
        "SPACAR rule: global axis of the smallest |component| of eX, orthogonalised",
        "interfaces": ifaces, "warping": extra["warping"],
        "warping_sign": "W_d = rigid torsion - free-normal torsion, unit rotation about the "
                        "outward normal (Eq. 4)",
        "solver": _solver_record(spec, extra),
        "software": output.software_versions(), "checks": found,
    }


def _solver_record(spec: Spec, extra: dict) -> dict:
    """The [solver] request, the settings read back from the factor, the passes over it."""
    sv = spec.solver
    return {"blr": sv.blr, "blr_applied": extra["factor"]["ICNTL(35)"] != 0,
            "blr_auto_dofs": solvers.BLR_AUTO_DOFS, "blr_tolerance": sv.blr_tolerance,
            "blr_variant": sv.blr_variant, "blr_factors": sv.blr_factors,
            "compress_contribution_blocks": sv.compress_contribution_blocks,
            "out_of_core": sv.out_of_core, "out_of_core_dir": None if sv.out_of_core_dir is None
            else str(sv.out_of_core_dir), "memory_limit_mb": sv.memory_limit_mb,
            "eigen_tolerance": sv.eigen_tolerance, "eigen_method": sv.eigen_method,
            "warping_rtol": sv.warping_rtol, "warping_coarse_degree": sv.warping_coarse_degree,
            "warping_layer": sv.warping_layer,
            "factor": extra["factor"], "passes": extra["passes"]}
