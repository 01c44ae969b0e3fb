"""Sect. 4.2: the open-section tube of Figs. 6 and 7 cut into two sections A and B."""
