"""Typed errors of the component and demo cases."""

from mpi4py import MPI


class CaseError(ValueError):
    """Bad case data or option; the message names the offending item."""


def serial_only(name: str) -> None:
    """Refuse to run on more than one MPI process.

    Raises:
        CaseError: ``MPI.COMM_WORLD`` has more than one process.
    """
    size = MPI.COMM_WORLD.size
    if size > 1:
        raise CaseError(f"{name} runs serially (MPI.COMM_SELF); started on {size} processes, "
                        "run it without mpiexec")
