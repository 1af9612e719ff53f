"""Layer 4: the physics — the equations of motion of the small-deflection variants
(Rayleigh–Ritz) and of the geometrically exact beam, the residual vibration after a
maneuver, and the variant registry's entries.

The package holds no logic: import from its modules.
"""
