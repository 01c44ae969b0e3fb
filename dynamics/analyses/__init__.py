"""Analyses: static equilibrium, linearized eigenfrequencies, time integration."""
