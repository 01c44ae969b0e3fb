"""Sect. 5.1: large deflection of a short sheet flexure (SE-C, SE-CW, NLB and full FE).

``python -m cases flexure`` (see :mod:`cases.flexure.run` and docs/cases/flexure.md).
"""
