"""The typed error of the CAD front end (`meshes.cad`)."""

from __future__ import annotations

from dynamics.exceptions import SuperelementError


class CadError(SuperelementError, ValueError):
    """A CAD file cannot be meshed as asked: unreadable, wrong unit, or a bad interface choice.

    The message names the offending item (file, interface "p"/"q", face tags, solid).
    """
