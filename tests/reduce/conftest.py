"""Without DOLFINx (the light dependency set) the reduce tests are not even collected.

Their modules import DOLFINx at the top (through reduce_fixtures and reduce.*), which
would be a collection error rather than the skip tests/conftest.py gives marked tests.
"""

import importlib.util

if importlib.util.find_spec("dolfinx") is None:
    collect_ignore_glob = ["*.py"]
