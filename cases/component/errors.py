"""Typed errors of the component and demo cases."""


class CaseError(ValueError):
    """Bad case data or option; the message names the offending item."""
