"""Names and stable tags of the physical groups shared by all meshes (see docs/meshes.md).

Volume groups (dim 3) carry tags 1, 2, ...; facet groups (dim 2) carry tags above 100, so a
volume tag and a facet tag never coincide. Every 3-D element is in exactly one volume group and
every tagged facet in exactly one facet group (DOLFINx builds one `MeshTags` per dimension).
"""

from __future__ import annotations

SOLID = "solid"
"""Volume group of a one-region mesh."""
P = "p"
"""Facet group of interface p (the first node of the two-node superelement, at x = 0)."""
Q = "q"
"""Facet group of interface q (the second node, at the far end along x)."""

SOLID_TAG = 1
P_TAG = 101
Q_TAG = 102
CUT_TAG_OFFSET = 200


def section(prefix: str, k: int) -> str:
    """Name of volume section ``k`` (1-based), e.g. ``section("seg", 2) == "seg_2"``."""
    return f"{prefix}_{k}"


def section_tag(k: int) -> int:
    """Tag of volume section ``k`` (1-based): ``k``."""
    return k


def cut(k: int) -> str:
    """Name of interior cut surface ``k`` (1-based) between sections ``k`` and ``k + 1``."""
    return f"cut_{k}"


def cut_tag(k: int) -> int:
    """Tag of interior cut surface ``k`` (1-based): ``200 + k``."""
    return CUT_TAG_OFFSET + k
