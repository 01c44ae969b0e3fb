"""The optional higher-order strain energy of a superelement (schema 1.1, issue 17 item 2).

With e = (ε, η̄) the deformation coordinates of Eq. (14b) and the generalized
coordinates of Eq. (15), in the file's order (0..5 are ε, 6.. are η̄), the strain
energy of a superelement with this item is

    U(e) = ½ eᵀ S e + (1/6) C_abc e_a e_b e_c + (1/24) Q_abcd e_a e_b e_c e_d,

S of Eq. (20) and the sums running over a subset of k coordinates (``coordinates``).
C = ∂³U/∂e³ and Q = ∂⁴U/∂e⁴ at e = 0 are fully symmetric.  Without the item the
energy is the paper's ½ eᵀ S e (Eqs. 16, 19).

This module is the executable form of that definition: :class:`HigherOrderTerms`
validates the item on construction and evaluates the cubic and quartic part of U, its
gradient and its Hessian (the quadratic part stays with S), for one e or a batch.
The file layout is in ``docs/superelement-file.md``; :mod:`superelement.file` reads
and writes it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import h5py
import numpy as np

from superelement.errors import SuperelementFileError

#: Relative tolerance of the full-symmetry check of C and Q (of their largest entry).
SYMMETRY_TOL = 1e-10
#: HDF5 group of the item.
GROUP = "higher_order"


def symmetrize(tensor: np.ndarray) -> np.ndarray:
    """The fully symmetric part of a tensor with equal axes: the mean over all axis orders."""
    t = np.asarray(tensor, float)
    perms = list(itertools.permutations(range(t.ndim)))
    return sum(np.transpose(t, p) for p in perms) / len(perms)


def _asymmetry(t: np.ndarray) -> float:
    """Largest |T − T permuted| over every axis order (adjacent swaps generate them all)."""
    worst = 0.0
    for i in range(t.ndim - 1):
        worst = max(worst, float(np.abs(t - np.swapaxes(t, i, i + 1)).max(initial=0.0)))
    return worst


@dataclass(frozen=True)
class HigherOrderTerms:
    """The cubic and quartic terms of U(e) on a subset of the coordinates e = (ε, η̄).

    Attributes:
        coordinates: (k,) strictly increasing indices into e (0..5 ε of Eq. 14b,
            6.. η̄), 1 ≤ k.
        cubic: (k, k, k) fully symmetric C_abc = ∂³U/∂e_a∂e_b∂e_c at e = 0 [SI].
        quartic: (k, k, k, k) fully symmetric Q_abcd = ∂⁴U/∂e_a…∂e_d at e = 0 [SI].
        method: how they were identified (free text, e.g. "enforced deformations").
        range: (k,) amplitudes |e_a| > 0 over which they were identified: the
            polynomial is extrapolated beyond them.
    """

    coordinates: np.ndarray
    cubic: np.ndarray
    quartic: np.ndarray
    method: str
    range: np.ndarray

    def __post_init__(self):
        for name in ("coordinates", "cubic", "quartic", "range"):
            object.__setattr__(self, name, np.asarray(getattr(self, name)))
        _check(self)

    @property
    def k(self) -> int:
        """Number of coordinates the terms act on."""
        return len(self.coordinates)

    def check_size(self, n: int) -> None:
        """Refuse indices that are not coordinates of a superelement with n = 6 + m of them."""
        if self.coordinates[-1] >= n:
            raise SuperelementFileError(
                f"/{GROUP}/coordinates: index {int(self.coordinates[-1])} is not a coordinate "
                f"of e = (ε, η̄), which has {n} (0..5 ε, 6..{n - 1} η̄)")

    # -------------------------------------------------------- the cubic + quartic part
    def energy(self, e: np.ndarray) -> np.ndarray:
        """(1/6) C e e e + (1/24) Q e e e e of e[..., k] (the subset, in ``coordinates`` order)."""
        e, ce, qee = self._contract(e)
        return np.einsum("...ab,...a,...b->...", ce / 6.0 + qee / 24.0, e, e)

    def gradient(self, e: np.ndarray) -> np.ndarray:
        """∂/∂e of :meth:`energy`: ½ C_abc e_b e_c + (1/6) Q_abcd e_b e_c e_d, shape (..., k)."""
        e, ce, qee = self._contract(e)
        return np.einsum("...ab,...b->...a", ce / 2.0 + qee / 6.0, e)

    def hessian(self, e: np.ndarray) -> np.ndarray:
        """∂²/∂e² of :meth:`energy`: C_abc e_c + ½ Q_abcd e_c e_d, shape (..., k, k)."""
        _, ce, qee = self._contract(e)
        return ce + qee / 2.0

    def _contract(self, e):
        """(e, C_abc e_c, Q_abcd e_c e_d)."""
        e = np.asarray(e, float)
        ce = np.einsum("abc,...c->...ab", self.cubic, e)
        qe = np.einsum("abcd,...d->...abc", self.quartic, e)
        return e, ce, np.einsum("...abc,...c->...ab", qe, e)


def _check(t: HigherOrderTerms) -> None:
    where = f"/{GROUP}"
    idx = t.coordinates
    if idx.ndim != 1 or len(idx) < 1 or not np.issubdtype(idx.dtype, np.integer):
        raise SuperelementFileError(f"{where}/coordinates must be a non-empty list of integer "
                                    f"indices into e = (ε, η̄), got {idx.dtype} of shape "
                                    f"{idx.shape}")
    if idx[0] < 0 or np.any(np.diff(idx) <= 0):
        raise SuperelementFileError(f"{where}/coordinates must be strictly increasing indices "
                                    f">= 0, got {idx.tolist()}")
    k = len(idx)
    for name, order in (("cubic", 3), ("quartic", 4)):
        a = getattr(t, name)
        if a.shape != (k,) * order:
            raise SuperelementFileError(f"{where}/{name} has shape {a.shape}, expected "
                                        f"{(k,) * order} (k = {k} coordinates)")
        if not np.issubdtype(a.dtype, np.number) or not np.all(np.isfinite(a)):
            raise SuperelementFileError(f"{where}/{name} must hold finite numbers")
        gap = _asymmetry(a.astype(float))
        if gap > SYMMETRY_TOL * float(np.abs(a).max(initial=0.0)):
            raise SuperelementFileError(
                f"{where}/{name} is not fully symmetric (largest difference under a swap of "
                f"two indices {gap:.3e}, allowed {SYMMETRY_TOL:g} of its largest entry); "
                "superelement.higher_order.symmetrize gives its symmetric part")
    r = t.range
    if r.shape != (k,) or not np.issubdtype(r.dtype, np.number) or \
            not np.all(np.isfinite(r)) or np.any(r <= 0):
        raise SuperelementFileError(f"{where} attribute 'range' must be {k} finite amplitudes "
                                    f"> 0 (one per coordinate), got {_short(r)}")
    if not isinstance(t.method, str):
        raise SuperelementFileError(f"{where} attribute 'method' must be a string")


def _short(value) -> str:
    text = np.array2string(np.asarray(value), threshold=6) if np.ndim(value) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# ------------------------------------------------------------------------ HDF5 item
def write_group(f, terms: HigherOrderTerms | None) -> None:
    """Write ``terms`` as the group /higher_order of the open h5py file ``f`` (None: nothing)."""
    if terms is None:
        return
    g = f.create_group(GROUP)
    g["coordinates"] = np.asarray(terms.coordinates, np.int64)
    g["cubic"] = np.asarray(terms.cubic, float)
    g["quartic"] = np.asarray(terms.quartic, float)
    g.attrs["method"] = terms.method
    g.attrs["range"] = np.asarray(terms.range, float)


def read_group(f) -> HigherOrderTerms | None:
    """The /higher_order item of the open h5py file ``f``, validated; None if absent.

    Raises:
        SuperelementFileError: an item is missing, of the wrong type or fails a check
            of :class:`HigherOrderTerms` (the message names it).
    """
    if GROUP not in f:
        return None
    g = f[GROUP]
    if not isinstance(g, h5py.Group):
        raise SuperelementFileError(f"/{GROUP} must be a group (coordinates, cubic, quartic)")
    values = {}
    for name in ("coordinates", "cubic", "quartic"):
        if name not in g or not isinstance(g[name], h5py.Dataset):
            raise SuperelementFileError(f"/{GROUP}/{name} is missing or not a dataset")
        values[name] = np.asarray(g[name][()])
        if not np.issubdtype(values[name].dtype, np.number):
            raise SuperelementFileError(f"/{GROUP}/{name} must hold numbers, it holds "
                                        f"{values[name].dtype}")
    for name in ("method", "range"):
        if name not in g.attrs:
            raise SuperelementFileError(f"/{GROUP} has no attribute {name!r}")
    method = g.attrs["method"]
    if isinstance(method, bytes):
        method = method.decode("utf-8", "replace")
    return HigherOrderTerms(values["coordinates"], values["cubic"], values["quartic"],
                            method, np.atleast_1d(np.asarray(g.attrs["range"])))
