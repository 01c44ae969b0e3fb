"""Shared pytest configuration.

Tests that need DOLFINx/PETSc are marked ``petsc`` and skipped (with a reason) when
the reduce extra is not installed, so ``tests/dynamics`` runs with the light
dependency set alone.
"""

import importlib.util

import pytest

HAVE_DOLFINX = importlib.util.find_spec("dolfinx") is not None


def pytest_collection_modifyitems(config, items):
    if HAVE_DOLFINX:
        return
    skip = pytest.mark.skip(reason="needs DOLFINx (pip install '.[reduce]')")
    for item in items:
        if "petsc" in item.keywords or "mpi" in item.keywords:
            item.add_marker(skip)
