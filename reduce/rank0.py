"""Work done on rank 0 only (gmsh, file writes), with its error raised on every rank.

gmsh and the file writers run serially on rank 0; the other ranks wait for the outcome.
An error there must stop every rank with the same one-line message (docs/errors.md), not
rank 0 alone while the others wait in the next collective call.  Light: no DOLFINx import.
"""

from __future__ import annotations

from collections.abc import Callable


def on_rank0(comm, action: Callable[[], object], catch: type[Exception] | tuple,
             error: type[Exception], message: Callable[[Exception], str] = str) -> None:
    """Run ``action()`` on rank 0 of ``comm``; every rank returns once it is done.

    Args:
        comm: the communicator (any object with ``rank`` and ``bcast``).
        action: the work, called on rank 0 only.
        catch: the exception type(s) of ``action`` that are reported.
        error: the type raised on every rank for a caught exception.
        message: the one-line message of a caught exception.

    Raises:
        error: on every rank, ``message(exc)``, when ``action`` raised ``catch``.
    """
    text = None
    if comm.rank == 0:
        try:
            action()
        except catch as exc:
            text = message(exc)
    text = comm.bcast(text, root=0)
    if text:
        raise error(text)
