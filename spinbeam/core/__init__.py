"""Layer 0: facts with no physics — errors, input checks and field metadata, the registries,
the output signals, piecewise polynomials of time, time functions, reference values,
progress, the version.

The package holds no logic: import from its modules.
"""
