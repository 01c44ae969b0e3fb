"""Where the SE-CDH chain's frequency error comes from: its tangent, parts swapped for the solid's.

At the chain's own equilibria at the check points of the exact path (|M| = 0.05, 0.15,
0.25, 0.35 N m, not fitted), the eigenfrequencies are computed with the tangent as it is
and with one part of every section's contribution D_eᵀ (∂²U/∂e²) D_e + Σ σ_i ∂²g_i
replaced:

- ``sigma``: σ in the stress stiffening Σ σ_i ∂²g_i by the solid's σ at the path point
  (the first-order ε1 of Eq. 14b puts σ₁ there as a transverse stiffness σ₁/l);
- ``H on path``: the polynomial's ∂²U/∂e² at the chain's e by the polynomial's at the
  exact path's e (what the chain's own offset from the path costs);
- ``H solid``: ∂²U/∂e² by the solid's condensed Hessian at the path point.

The differences are to the free FE model, interpolated in M (cubic spline through its
sweep points M = 0, ±0.1, …; about 0.1 % except for mode 4 next to its veering at
M ≈ +0.05 N m, where all variants show the same +2 %).
"""

from __future__ import annotations

import numpy as np

from cases.flexure import compatible as cm
from cases.flexure import higher_order as ho
from cases.flexure import higher_order_fit as hf
from cases.flexure import higher_order_study as hs

#: The tangent variants (module docstring).
VARIANTS = ("as is", "sigma", "H on path", "H solid")
#: Increments of the static path per check-point step of 0.05 N m.
SUBSTEPS = 2


def _section_terms(idn: ho.Identification, S: np.ndarray, e: np.ndarray):
    return hf.gradient(S, idn.cubic, idn.quartic, e), hf.hessian(S, idn.cubic, idn.quartic, e)


def _swapped(asm, fm, q, parts, ids, targets, j):
    """Per variant, the change of the full tangent at q (module docstring)."""
    gs = asm.strains(q)
    out = {v: np.zeros((asm.n_q, asm.n_q)) for v in VARIANTS}
    offsets = []
    for k, (ei, sec) in enumerate(zip(fm.twist_elements, parts, strict=True)):
        el, idn, d = fm.model.elements[ei].element, ids[k], asm.dofs[ei]
        idx = idn.indices
        e = (gs[ei] - asm.g0[ei])[idx]
        te, tg, th = targets[k][j]
        g, h = _section_terms(idn, sec.S, e)
        offsets.append((abs(e[0] / te[0] - 1), abs(g[0])))
        x = q[d]
        D = el.strain_jacobian(x)[idx]
        ds = np.zeros(el.n_strain)
        ds[idx] = tg - g
        changes = {"sigma": el.strain_hessian(x, ds),
                   "H on path": D.T @ (_section_terms(idn, sec.S, te)[1] - h) @ D,
                   "H solid": D.T @ (th - h) @ D}
        for v, dk in changes.items():
            out[v][np.ix_(d, d)] += dk
    return out, np.max(offsets, axis=0)


def _frequencies(asm, q, mu, load, change) -> np.ndarray:
    import scipy.linalg

    from dynamics.analyses.nullspace import null_space_basis
    from dynamics.assembly import LoadState

    base = asm.static_system(q, mu, LoadState.static(asm.model, load))
    f = asm.free
    N = null_space_basis(base.jacobian[:, f])
    K = N.T @ (base.tangent + change)[np.ix_(f, f)] @ N
    M = N.T @ asm.mass(q)[np.ix_(f, f)] @ N
    lam = scipy.linalg.eigh(0.5 * (K + K.T), 0.5 * (M + M.T), eigvals_only=True)[:4]
    return np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)


def diagnose(sections: cm.Sections, parts: list[ho.Section], samples: list[ho.Samples],
             ids: list[ho.Identification], fe, flexure) -> dict[str, np.ndarray]:
    """Per variant, f / f_FE − 1 at the check points ((8, 4), ascending M); and ε1 offsets.

    ``parts`` and ``samples`` are the sections' experiments and stored samples
    (:func:`~cases.flexure.higher_order_study.section_samples`), ``fe`` the free FE row.
    The entries ``"eps1 offset"`` and ``"sigma1"`` are the largest |ε1 / ε1,path − 1| and
    |σ₁| [N] of the chain's sections.
    """
    from scipy.interpolate import CubicSpline

    from dynamics.analyses.static import solve_static
    from dynamics.assembly import Assembly

    full = next(v for v in cm.variants(cm.Setup()) if v.label == "SE-CD")
    fm = cm.variant_model(hs.with_terms(sections, ids), full, flexure)
    asm = Assembly(fm.model)
    spline = CubicSpline(fe.moment, fe.frequencies[:, :4])
    out = {v: [] for v in (*VARIANTS, "eps1 offset", "sigma1")}
    for sign in (-1.0, 1.0):
        n = len(samples[0].check_e) // 2
        part = slice(0, n) if sign < 0 else slice(n, 2 * n)
        targets = [list(zip(s.check_e[part], s.check_gradient[part], s.check_hessian[part],
                            strict=True)) for s in samples]
        step = hs.PATH_STEP / SUBSTEPS
        st = solve_static(asm, sign * step * np.arange(1, SUBSTEPS * (2 * n - 1) + 1), hs.NEWTON)
        if not st.success:
            raise RuntimeError(f"diagnosis: {st.message}")
        for j in range(n):
            i = SUBSTEPS * (2 * j + 1) - 1
            q, mu, load = st.q[i], st.mu[i], st.load_factors[i]
            changes, offset = _swapped(asm, fm, q, parts, ids, targets, j)
            ref = spline(load)
            for v in VARIANTS:
                change = np.zeros_like(changes["sigma"]) if v == "as is" else changes[v]
                out[v].append(_frequencies(asm, q, mu, load, change) / ref - 1)
            out["eps1 offset"].append(offset[0])
            out["sigma1"].append(offset[1])
    order = np.r_[np.arange(n)[::-1], np.arange(n, 2 * n)]
    return {k: np.asarray(v)[order] for k, v in out.items()}
