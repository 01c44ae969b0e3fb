"""Typed errors of the `dynamics` package (and of the superelement-file contract).

Every error a user can cause by bad input is one of these, carries a message that
names the offending item, and is turned into a one-line message and a non-zero exit
status by the command-line tools (never a traceback).
"""

from __future__ import annotations


class SuperelementError(Exception):
    """Base class of all errors raised on purpose by this project."""


class SuperelementFileError(SuperelementError, ValueError):
    """A superelement HDF5 file is missing, damaged, or inconsistent."""


class SchemaVersionError(SuperelementFileError):
    """A superelement file has a schema version this reader does not understand."""


class ModelError(SuperelementError, ValueError):
    """A multibody model is ill-posed (unconnected node, unknown property, ...)."""


class InterfaceCompatibilityError(ModelError):
    """Two superelements try to share deformable-interface coordinates that differ (Sect. 4.1)."""


class ConvergenceError(SuperelementError, RuntimeError):
    """A nonlinear or eigenvalue solver did not converge."""


class MeshError(SuperelementError, ValueError):
    """A mesh cannot be built as asked (bad geometry parameter, empty group, inverted element)."""


class MechanismError(ModelError):
    """A model has a free degree of freedom (singular reduced tangent) or redundant constraints."""
