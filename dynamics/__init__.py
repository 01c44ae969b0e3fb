"""dynamics: a NumPy/SciPy flexible-multibody runner for nonlinear two-node superelements.

Pure NumPy/SciPy/h5py; never imports DOLFINx or PETSc.
"""

__version__ = "0.1.0"
