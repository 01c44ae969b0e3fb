"""Steps 1-3 of Sect. 4.2 on the FE model of the whole component.

1. The whole component (all sections, one conforming mesh) has its first end p clamped
   and its last end q moved rigidly: a unit rotation about the outward normal n̄_q
   ("torsion", Fig. 7a) or a unit translation along it ("elongation", Sect. 4.2 last
   paragraph); or, the extension of Sect. 4.2 to the bending patterns, a unit rotation
   about (``bending_y``, ``bending_z``) or a unit translation along (``shear_y``,
   ``shear_z``) one of the two in-plane directions t̄_Y, t̄_Z of the q end (ēY and ēZ made
   orthogonal to n̄_q).  Every response is a combination Σ_j d_j V(φ_j^q) or
   Σ_j d_j V(u_j^q) of the constraint modes of the whole model, so one block solve gives
   them all.
2. The displacements ū_interface of every interior interface are read off.
3. Their rigid motion is removed with the orthonormal 3n × 6 basis U_r (Eq. 39).

The fields are returned in the global frame, so each section can take them into its own
local frame.  The same solve gives the end stiffness of the whole model (q rigid, p
clamped), the reference of the chain of superelements.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from mpi4py import MPI

import dolfinx
import numpy as np

from reduce import linalg, solvers
from reduce.mesh import read_mesh
from reduce.modes.constraint import constraint_modes
from reduce.modes.deformable import remove_rigid_motion
from reduce.modes.normal import normal_modes
from reduce.problem import Problem, build_problem
from reduce.sections.spec import NORMAL_PATTERN, SectionsSpec
from reduce.spec import spec_from_dict
from superelement.errors import LinearDependenceError, NonConformingError

#: Below this share ‖ū_d‖/‖ū‖ an interface field is a rigid motion only (no mode).
DEFORMATION_SHARE_MIN = 1e-8
#: Each pattern: the columns of V (Eq. 3, rotations or translations of q) and the axis of
#: the step-1 motion (0: n̄_q, 1: t̄_Y, 2: t̄_Z; :func:`pattern_axes`).
_PATTERN_MOTION = {"torsion": (slice(9, 12), 0), "elongation": (slice(6, 9), 0),
                   "bending_y": (slice(9, 12), 1), "bending_z": (slice(9, 12), 2),
                   "shear_y": (slice(6, 9), 1), "shear_z": (slice(6, 9), 2)}


def pattern_axes(normal: np.ndarray) -> np.ndarray:
    """(3, 3) rows n̄_q, t̄_Y, t̄_Z (local frame): the axes of the step-1 end motions.

    t̄_Y is ēY made orthogonal to n̄_q, t̄_Z = n̄_q × t̄_Y; for an end face normal to ēX they
    are ēX, ēY, ēZ.
    """
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    ty = np.array([0.0, 1.0, 0.0]) - n[1] * n
    if np.linalg.norm(ty) < 1e-6:  # n̄_q along ēY: start from ēZ instead
        ty = np.cross(np.array([0.0, 0.0, 1.0]), n)
    ty /= np.linalg.norm(ty)
    return np.vstack([n, ty, np.cross(n, ty)])


def pattern_motion(V: np.ndarray, normal: np.ndarray, pattern: str) -> np.ndarray:
    """The whole model's response to the unit step-1 end motion of ``pattern``."""
    columns, axis = _PATTERN_MOTION[pattern]
    return V[:, columns] @ pattern_axes(normal)[axis]


@dataclass(frozen=True)
class InterfaceField:
    """The field of one pattern on one interior interface (global frame).

    Attributes:
        interface: the facet group.
        pattern: one of :data:`reduce.sections.spec.PATTERNS`.
        points: (n, 3) interface node positions [m].
        displacements: (n, 3) ū_interface of step 2, per unit end motion.
        deformation: (n, 3) ū_interface^d of Eq. (39).
    """

    interface: str
    pattern: str
    points: np.ndarray
    displacements: np.ndarray
    deformation: np.ndarray

    @property
    def deformation_share(self) -> float:
        """‖ū_d‖ / ‖ū‖: what Eq. (39) leaves of the field."""
        return float(np.linalg.norm(self.deformation) / np.linalg.norm(self.displacements))


@dataclass(frozen=True)
class WholeModel:
    """What the FE model of the whole component gives.

    Attributes:
        fields: (interface, pattern) -> InterfaceField.
        end_stiffness: (6, 6) stiffness of the q end (u^q, φ^q; local frame of the whole
            model) with p clamped and q rigid: the q block of VᵀKV (exact static
            condensation for end loads).
        R0: orientation of that local frame (columns ēX, ēY, ēZ, global).
        r_p, r_q: the two end nodes (global) [m].
        n_dofs: DOFs of the whole FE model.
        normal_frequencies_hz: frequencies of the whole model's fixed-interface normal
            modes used as patterns (``normal_<k>``; empty if none).
    """

    fields: dict
    end_stiffness: np.ndarray
    R0: np.ndarray
    r_p: np.ndarray
    r_q: np.ndarray
    n_dofs: int
    normal_frequencies_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))


def whole_spec(spec: SectionsSpec, mesh_file: Path) -> dict:
    """The `reduce` spec (dict) of the whole component: ends p and q, every material."""
    first, last = spec.ends
    return {"mesh": {"file": str(mesh_file), "element": spec.element},
            "material": [{"group": s.group, "E_Pa": s.E, "nu": s.nu, "rho_kg_per_m3": s.rho}
                         for s in spec.sections],
            "interface": {"p": {"group": first}, "q": {"group": last}}}


def solve_whole(spec: SectionsSpec, mesh_file: Path,
                comm: MPI.Comm = MPI.COMM_WORLD) -> WholeModel:
    """Steps 1-3 of Sect. 4.2 for every interior interface and pattern (collective).

    Raises:
        NonConformingError: an interior interface is on the boundary of the whole mesh.
        LinearDependenceError: a field is a rigid motion only (nothing left by Eq. 39).
    """
    cmesh = read_mesh(mesh_file, comm)
    facets = {name: cmesh.facet_tags.find(cmesh.tag_of(name, 2)) for name in spec.interior}
    problem = build_problem(cmesh, spec_from_dict(whole_spec(spec, mesh_file)))
    try:
        _check_conforming(problem, spec, facets)
        n_normal = max((spec.modes_of(n).whole_modes for n in spec.interior), default=0)
        K_clamped = problem.clamped_stiffness()
        ksp = solvers.make_cholesky_ksp(K_clamped, prefix="sections_whole_")
        try:
            V = constraint_modes(problem, ksp)
            normal, normal_hz = _whole_normal_modes(problem, ksp, n_normal)
        finally:
            ksp.destroy()
            K_clamped.destroy()
        K_hat = linalg.gram(problem.comm, V, linalg.apply(problem.K, V))
        fields = {}
        for name in spec.interior:
            for pattern in spec.modes_of(name).patterns:
                if pattern.startswith(NORMAL_PATTERN):
                    u = normal[:, int(pattern[len(NORMAL_PATTERN):]) - 1]
                else:
                    u = pattern_motion(V, problem.interfaces["q"].normal, pattern)
                fields[name, pattern] = _field(problem, name, pattern, facets[name], u)
        return WholeModel(fields=fields, end_stiffness=0.5 * (K_hat + K_hat.T)[6:, 6:],
                          R0=problem.R0, r_p=problem.r_p, r_q=problem.r_q,
                          n_dofs=problem.n_dofs, normal_frequencies_hz=normal_hz)
    finally:
        problem.destroy()


def _whole_normal_modes(problem: Problem, ksp, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The first ``n`` fixed-interface normal modes of the whole model (both ends clamped).

    Returns the block (n_owned, n) and the frequencies [Hz].  Each mode is scaled to a
    largest nodal displacement of 1 (m per unit η̄), so its interface fields have the size
    of the mode shape rather than of the mass normalisation.
    """
    if n == 0:
        return np.zeros((problem.n_owned, 0)), np.zeros(0)
    result = normal_modes(problem, ksp, n)
    local = np.abs(result.modes).max(axis=0) if result.modes.shape[0] else np.zeros(n)
    scale = np.empty(n)
    problem.comm.Allreduce(np.ascontiguousarray(local, dtype=float), scale, op=MPI.MAX)
    return result.modes / scale, np.asarray(result.frequencies_hz)


def _check_conforming(problem: Problem, spec: SectionsSpec, facets: dict) -> None:
    """Every facet of an interior interface must be shared by two cells of the whole mesh."""
    topology = problem.cmesh.mesh.topology
    topology.create_connectivity(2, 3)
    exterior = dolfinx.mesh.exterior_facet_indices(topology)
    for name, f in facets.items():
        loose = problem.comm.allreduce(int(np.isin(f, exterior).sum()))
        total = problem.comm.allreduce(len(f))
        if loose:
            pair = [s.name for s in spec.sections if name in (s.p, s.q)]
            raise NonConformingError(
                f"interface {name!r}: {loose} of its {total} facets lie on the boundary of the "
                f"whole mesh, so sections {pair} do not share their nodes there (non-conforming "
                f"or duplicated nodes); the sections pipeline needs one conforming mesh and "
                f"does not interpolate")


def _field(problem: Problem, name: str, pattern: str, facets: np.ndarray,
           u: np.ndarray) -> InterfaceField:
    """Step 2 (read ū_interface, to the global frame) and step 3 (Eq. 39)."""
    V = problem.V
    blocks = dolfinx.fem.locate_dofs_topological(V, 2, facets)
    owned = blocks[blocks < V.dofmap.index_map.size_local]
    local_x = V.tabulate_dof_coordinates()[owned]
    local_u = u.reshape(-1, 3)[owned]
    comm = problem.comm
    points = problem.r_p + np.vstack(comm.allgather(local_x)) @ problem.R0.T
    disp = np.vstack(comm.allgather(local_u)) @ problem.R0.T
    order = np.lexsort(np.round(points, 12).T[::-1])
    points, disp = points[order], disp[order]
    result = InterfaceField(name, pattern, points, disp, remove_rigid_motion(points, disp))
    if result.deformation_share < DEFORMATION_SHARE_MIN:
        raise LinearDependenceError(
            f"interface {name!r}, pattern {pattern!r}: the field is a rigid motion (Eq. 39 "
            f"leaves {result.deformation_share:.1e} of it), so it gives no deformable mode")
    return result
