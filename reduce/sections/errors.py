"""Typed errors of the sections pipeline (all are :class:`reduce.errors.ReduceError`)."""

from __future__ import annotations

from reduce.errors import InterfaceError, ReduceError, SpecError


class SectionsSpecError(SpecError):
    """The sections spec is invalid: unknown key, bad value, a chain that does not connect."""


class NonConformingError(InterfaceError):
    """An interior interface is not shared node for node by its two sections."""


__all__ = ["NonConformingError", "ReduceError", "SectionsSpecError"]
