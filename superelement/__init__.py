"""The contract package: the superelement HDF5 file and the project's one error tree.

Dependency-free apart from NumPy and h5py (the TOML kit: standard library only),
imported by `meshes`, `reduce`, `dynamics` and `cases` alike (never the other way round):

* :mod:`superelement.file` -- the versioned HDF5 superelement file (``docs/superelement-file.md``):
  :class:`~superelement.file.SuperelementData`, :func:`~superelement.file.read`,
  :func:`~superelement.file.write`, interface traces and their fingerprints;
* :mod:`superelement.higher_order` -- its optional cubic and quartic strain-energy terms
  (schema 1.1): :class:`~superelement.higher_order.HigherOrderTerms`;
* :mod:`superelement.errors` -- the exception tree (input errors exit 2, numerical
  failures exit 3);
* :mod:`superelement.command` -- the error policy every command-line tool runs under;
* :mod:`superelement.tomlkit` -- the TOML kit of every input file (typed getters, unknown
  keys refused, one spelling of the material constants).
"""
