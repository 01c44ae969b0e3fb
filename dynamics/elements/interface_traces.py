"""Compatibility of deformable-interface modes of two superelements (Sect. 4.1).

Two superelements may share a deformable-interface coordinate η̄_d only if the mode
imposes exactly the same displacement field on their common interface.  The traces
are compared in model components (:meth:`Superelement.trace_in_model`): the interface
points, relative to the shared boundary node, are matched one to one by nearest
neighbour, and the displacements of matched points must agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from dynamics.superelement_file import InterfaceTrace


@dataclass(frozen=True)
class TraceComparison:
    """Result of :func:`compare_traces`.

    Attributes:
        compatible: the traces describe the same field on the same points.
        point_error: largest point mismatch relative to the interface size.
        displacement_error: largest displacement mismatch relative to the largest
            displacement.
        message: a one-line explanation.
    """

    compatible: bool
    point_error: float
    displacement_error: float
    message: str


def compare_traces(a: InterfaceTrace, b: InterfaceTrace, rtol: float = 1e-6) -> TraceComparison:
    """Compare two interface traces given in the same (model) components.

    Args:
        a: one trace; points relative to the shared boundary node.
        b: the other trace, in the same components and relative to the same node.
        rtol: tolerance on points (relative to the interface size) and on
            displacements (relative to their largest magnitude).
    """
    pa, pb = np.asarray(a.points, float), np.asarray(b.points, float)
    if pa.shape != pb.shape:
        return TraceComparison(False, np.inf, np.inf,
                               f"{len(pa)} interface points against {len(pb)}")
    size = max(float(np.ptp(pa, axis=0).max()), 1e-300)
    dist, idx = cKDTree(pb).query(pa)
    point_error = float(dist.max()) / size
    if point_error > rtol or len(np.unique(idx)) != len(idx):
        return TraceComparison(False, point_error, np.inf,
                               f"interface points differ (relative {point_error:.2e})")
    da, db = np.asarray(a.displacements, float), np.asarray(b.displacements, float)[idx]
    scale = max(float(np.abs(da).max()), float(np.abs(db).max()), 1e-300)
    disp_error = float(np.abs(da - db).max()) / scale
    ok = disp_error <= rtol
    msg = "compatible" if ok else f"interface displacements differ (relative {disp_error:.2e})"
    return TraceComparison(ok, point_error, disp_error, msg)
