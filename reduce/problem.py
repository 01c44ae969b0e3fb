"""The linear FE model of the component in the local frame, ready for reduction.

:func:`build_problem` locates the interfaces, fixes the boundary nodes and the
local frame (Sect. 2.1.1), moves the mesh coordinates to the local frame (origin at
p, axes ēX, ēY, ēZ; so every displacement component below is a local one), and
assembles K̄_FEM and M̄_FEM (once each, with the quadrature degrees of
:func:`reduce.quadrature.choose`: exact for straight-sided cells).  The matrices with both
interfaces clamped are not stored (each would be one more matrix as large as K): products
with them are K and M with the clamped entries masked (bit for bit the same numbers), and
:meth:`Problem.clamped_stiffness` / :meth:`Problem.clamped_mass` make them for whoever needs
a matrix (the factorisation; SLEPc's Krylov–Schur).
:meth:`Problem.destroy` gives the caller's mesh its coordinates back (bit for bit), and
so does a failure inside :func:`build_problem`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import dolfinx_solver  # noqa: F401  (must precede dolfinx)
from petsc4py import PETSc

import dolfinx
import numpy as np

from reduce import linalg, operators, quadrature
from reduce.frame import local_frame
from reduce.interfaces import Interface, check_separate, locate_interface
from reduce.mesh import ComponentMesh
from reduce.spec import Spec
from superelement.errors import InterfaceError, SpecError


@dataclass(frozen=True)
class InterfaceDofs:
    """The displacement DOFs of one interface.

    Attributes:
        blocks: local node (DOF-block) indices on the interface, owned and ghost.
        owned: the owned ones among ``blocks``.
        points: local-frame coordinates of the owned nodes [m].
    """

    blocks: np.ndarray
    owned: np.ndarray
    points: np.ndarray

    @property
    def dofs(self) -> np.ndarray:
        """Owned local DOF indices (3 per node, components X, Y, Z)."""
        return (3 * self.owned[:, None] + np.arange(3)).ravel()


@dataclass(frozen=True)
class Problem:
    """Everything the mode computations need; displacements in local components.

    Attributes:
        cmesh: the component mesh (coordinates now in the local frame).
        V: the vector Lagrange space.
        K, M: unconstrained K̄_FEM and M̄_FEM.  The clamped matrices are not stored:
            :meth:`clamped_stiffness_times` and M with the clamped entries masked
            (:attr:`free_mask`) apply them, :meth:`clamped_stiffness` and
            :meth:`clamped_mass` make them.
        interfaces: side -> Interface (local frame).
        dofs: side -> InterfaceDofs.
        l0, R0, r_p, r_q: reference length, initial orientation, boundary nodes (global).
        coefficients: material fields, volume and mass.
        quadrature: the quadrature degrees K and M were assembled with, and why
            (:mod:`reduce.quadrature`).
        global_x: the caller's mesh coordinates, restored by :meth:`destroy`.
    """

    cmesh: ComponentMesh
    V: dolfinx.fem.FunctionSpace
    K: PETSc.Mat
    M: PETSc.Mat
    interfaces: dict[str, Interface]
    dofs: dict[str, InterfaceDofs]
    l0: float
    R0: np.ndarray
    r_p: np.ndarray
    r_q: np.ndarray
    coefficients: operators.Coefficients
    quadrature: quadrature.Quadrature
    global_x: np.ndarray = field(repr=False)

    @property
    def comm(self):
        """The mesh communicator."""
        return self.cmesh.mesh.comm

    @property
    def n_owned(self) -> int:
        """Number of displacement DOFs owned by this rank."""
        return self.V.dofmap.index_map.size_local * 3

    @property
    def n_dofs(self) -> int:
        """Global number of displacement DOFs."""
        return self.V.dofmap.index_map.size_global * 3

    @property
    def clamped_dofs(self) -> np.ndarray:
        """Owned DOFs of both interfaces."""
        return np.concatenate([self.dofs["p"].dofs, self.dofs["q"].dofs])

    @property
    def free_mask(self) -> np.ndarray:
        """1 on the owned DOFs that are not clamped, 0 on the clamped ones (n_owned,)."""
        mask = np.ones(self.n_owned)
        mask[self.clamped_dofs] = 0.0
        return mask

    def clamped_stiffness(self) -> PETSc.Mat:
        """K with both interfaces clamped (rows and columns cleared, 1 on the diagonal).

        A new matrix, the caller's to destroy (the factorisation's input);
        :meth:`clamped_stiffness_times` gives its products without it.
        """
        return operators.clamped(self.K, self.clamped_dofs, 1.0)

    def clamped_stiffness_times(self, X: np.ndarray) -> np.ndarray:
        """K_clamped X as D K D X + (I − D) X, D = diag(:attr:`free_mask`) (collective).

        The same numbers bit for bit as the product with :meth:`clamped_stiffness`: its
        free rows hold the same entries in the same order, the cleared ones as stored
        zeros, which add exactly 0 like the masked entries of D X; its clamped rows give
        1·x exactly.
        """
        free = self.free_mask[:, None]
        out = linalg.apply(self.K, free * X)
        out *= free  # in place: the clamped rows are then replaced by X's (1·x = x)
        out[self.clamped_dofs] = X[self.clamped_dofs]
        return out

    def clamped_mass(self) -> PETSc.Mat:
        """M with both interfaces clamped (rows and columns cleared, 0 on the diagonal).

        A new matrix, the caller's to destroy; ``diag(free_mask) M diag(free_mask)``
        applied to a block gives the same numbers bit for bit.
        """
        return operators.clamped(self.M, self.clamped_dofs, 0.0)

    def destroy(self) -> None:
        """Free the PETSc matrices and move the mesh back to the caller's coordinates."""
        for A in (self.K, self.M):
            A.destroy()
        self.cmesh.mesh.geometry.x[:] = self.global_x


def build_problem(cmesh: ComponentMesh, spec: Spec) -> Problem:
    """Interfaces, frame, local coordinates, function space and K, M (collective).

    The mesh is in the local frame until :meth:`Problem.destroy`; if this function
    raises, it is given its coordinates back first.
    """
    scale = spec.mesh.scale
    ifaces = {s: locate_interface(cmesh, spec.interfaces[s], s, scale) for s in ("p", "q")}
    check_separate(cmesh.mesh, ifaces["p"], ifaces["q"])
    for side, iface in ifaces.items():
        if spec.interfaces[side].warping and not iface.planar:
            raise InterfaceError(
                f"interface {side} is not planar (flatness {iface.flatness:.2e} of its "
                f"diameter) but warping = true: warping modes need a planar interface")
    r_p, r_q = ifaces["p"].node, ifaces["q"].node
    y_axis = None if spec.frame.y_axis is None else np.asarray(spec.frame.y_axis)
    l0, R0 = local_frame(r_p, r_q, y_axis)
    mesh = cmesh.mesh
    global_x = mesh.geometry.x.copy()
    mesh.geometry.x[:] = (global_x - r_p) @ R0
    try:
        local = {s: i.to_local(r_p, R0) for s, i in ifaces.items()}
        coeffs = operators.material_fields(cmesh, spec.materials)
        V = dolfinx.fem.functionspace(mesh, ("Lagrange", spec.mesh.degree, (3,)))
        dofs = {s: _interface_dofs(V, i.facets) for s, i in local.items()}
        _check_mode_count(spec.modes.normal, V, dofs, spec.origin)
        forms = operators.stiffness_form(V, coeffs), operators.mass_form(V, coeffs)
        quad = quadrature.choose(mesh, spec.mesh.degree, *forms)
        K = operators.assemble(quadrature.with_degree(forms[0], quad.K))
        M = operators.assemble(quadrature.with_degree(forms[1], quad.M))
        matrices = {"K": K, "M": M}
    except BaseException:
        mesh.geometry.x[:] = global_x
        raise
    return Problem(cmesh=cmesh, V=V, **matrices, interfaces=local, dofs=dofs, l0=l0, R0=R0,
                   r_p=np.asarray(r_p), r_q=np.asarray(r_q), coefficients=coeffs,
                   quadrature=quad, global_x=global_x)


def _check_mode_count(n: int, V: dolfinx.fem.FunctionSpace, dofs: dict, origin: str) -> None:
    """Refuse more normal modes than the clamped component can have (before any assembly).

    The normal modes live on the free DOFs (both interfaces clamped); block Lanczos needs
    a start block of n + 2 independent vectors among them.
    """
    comm = V.mesh.comm
    clamped = 3 * comm.allreduce(len(dofs["p"].owned) + len(dofs["q"].owned))
    n_free = 3 * V.dofmap.index_map.size_global - clamped
    if n > n_free - 2:
        raise SpecError(f"{origin}: modes.normal = {n} is more than the clamped component can "
                        f"have: it has {n_free} free DOFs (allowed 0 … {max(n_free - 2, 0)}; "
                        f"a few dozen is typical)")


def _interface_dofs(V: dolfinx.fem.FunctionSpace, facets: np.ndarray) -> InterfaceDofs:
    blocks = dolfinx.fem.locate_dofs_topological(V, 2, facets)
    owned = blocks[blocks < V.dofmap.index_map.size_local]
    points = V.tabulate_dof_coordinates()[owned]
    return InterfaceDofs(blocks=blocks, owned=owned, points=points)
