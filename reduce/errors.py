"""Typed errors of `reduce`.

Every error a user can cause with a spec file or a mesh is a :class:`ReduceError`
whose message names the offending item; the command-line tool turns it into one
line on stderr and exit status 2.
"""

from __future__ import annotations

from dynamics import exceptions
from dynamics.exceptions import ConvergenceError, SuperelementError

__all__ = [
    "ConvergenceError",
    "InterfaceError",
    "LinearDependenceError",
    "MeshError",
    "ReduceError",
    "SpecError",
]


class ReduceError(SuperelementError):
    """Base class of the errors raised on purpose by `reduce`."""


class SpecError(ReduceError, ValueError):
    """The component spec (TOML file or dict) is invalid: unknown key, bad value, ..."""


class MeshError(ReduceError, exceptions.MeshError):
    """The mesh cannot be used: missing file, missing physical group, volume without material."""


class InterfaceError(ReduceError, ValueError):
    """An interface surface is empty, touches the other one, or is not planar when it must be."""


class LinearDependenceError(ReduceError, ValueError):
    """The component modes [V_e W] or [V W] are linearly dependent (Sects. 2.2, 2.3)."""
