"""Sect. 5.2: the complex-shaped component, one superelement against the full FE model.

The component of `meshes.component` is clamped at interface p and carries a point mass on a
massless rigid link at q.  It is reduced once with 12 fixed-interface normal modes (Sect.
2.1.4); the superelement models with the first n of them (SE-C: n = 0, SE-CF1, SE-CF2,
SE-CF6, …) are run in `dynamics` and compared with the full linear FE modal analysis of the
same mesh with the same rigid interface and the same mass (Table 1).
"""
