"""Sect. 5.3: the compliant cross-hinge mechanism with the flexible component (Figs. 13–16)."""
