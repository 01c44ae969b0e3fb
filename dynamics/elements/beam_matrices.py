"""Local matrices of a straight prismatic beam in the boundary coordinates μ̄ (Eq. 3).

μ̄ = (u^p, φ^p, u^q, φ^q) in the element frame (ēX, ēY, ēZ).  Interpolation over
ξ = s/l0 ∈ [0, 1]: linear for the axial displacement and the twist φ_X; cubic Hermite
for the lateral deflections, v(s) with v' = φ_Z and w(s) with w' = −φ_Y.  The
consistent mass matrix is the kinetic energy

    T = ½ ∫ [ρA (u̇² + v̇² + ẇ²) + ρ(I_y + I_z) φ̇_X² + ρ I_y φ̇_Y² + ρ I_z φ̇_Z²] ds

of these fields (translational and rotational inertia), integrated exactly by 4-point
Gauss quadrature.  Rigid motions are interpolated exactly, so the rigid-body kinetic
energy is exact.
"""

from __future__ import annotations

import numpy as np

from dynamics.elements.cross_section import CrossSection

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)


def _fields(xi: float, l0: float) -> np.ndarray:
    """Rows: (u, v, w, φ_X, φ_Y, φ_Z) at ξ as linear functions of μ̄ (6 × 12)."""
    h = np.array([1 - 3 * xi**2 + 2 * xi**3, l0 * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, l0 * (-(xi**2) + xi**3)])
    dh = np.array([-6 * xi + 6 * xi**2, l0 * (1 - 4 * xi + 3 * xi**2),
                   6 * xi - 6 * xi**2, l0 * (-2 * xi + 3 * xi**2)]) / l0
    N = np.zeros((6, 12))
    N[0, [0, 6]] = N[3, [3, 9]] = (1 - xi, xi)
    N[1, [1, 5, 7, 11]] = h                       # v: (v_p, φZ_p, v_q, φZ_q)
    N[2, [2, 4, 8, 10]] = h * [1, -1, 1, -1]      # w: (w_p, φY_p, w_q, φY_q), w' = −φ_Y
    N[5, [1, 5, 7, 11]] = dh                      # φ_Z = v'
    N[4, [2, 4, 8, 10]] = -dh * [1, -1, 1, -1]    # φ_Y = −w'
    return N


def consistent_mass(l0: float, rho: float, section: CrossSection) -> np.ndarray:
    """M̄ (12 × 12) in μ̄ order: the consistent mass of the interpolation above."""
    density = rho * np.array([section.A, section.A, section.A, section.polar,
                              section.I_y, section.I_z])
    M = np.zeros((12, 12))
    for gx, gw in zip(_GAUSS_X, _GAUSS_W, strict=True):
        N = _fields(0.5 * (gx + 1.0), l0)
        M += 0.5 * l0 * gw * N.T @ (density[:, None] * N)
    return M
