"""reduce: a solid FE component (DOLFINx) reduced to a two-node superelement file.

Python API::

    import reduce
    spec = reduce.load_spec("component.toml")      # or reduce.spec_from_dict({...})
    result = reduce.reduce_component(spec)         # -> reduce.Reduction

The DOLFINx stack is imported on first use of :func:`reduce_component`.
"""

from __future__ import annotations

from reduce.spec import Spec, load_spec, spec_from_dict

__all__ = ["Reduction", "Spec", "load_spec", "reduce_component", "spec_from_dict"]


def __getattr__(name):
    if name in ("reduce_component", "Reduction"):
        from reduce import reductor

        return getattr(reductor, name)
    raise AttributeError(f"module 'reduce' has no attribute {name!r}")
