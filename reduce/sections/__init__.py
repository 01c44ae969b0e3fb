"""A component cut into a chain of sections with compatible deformable-interface modes.

``python -m reduce.sections SPEC.toml`` writes one superelement file per section
(Sect. 4.2 of Boer et al.; ``docs/sections.md``).  Import from the submodules:
:func:`reduce.sections.pipeline.reduce_sections`, :mod:`reduce.sections.spec`.
"""
