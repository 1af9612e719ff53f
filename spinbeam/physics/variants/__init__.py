"""Model variants as objects: everything that distinguishes one variant lives in its class.

==============  ===============================================================================
``linear``      no θ̇² terms: the paper's "linear" model
``softening``   spin softening only (``K_c = −M``): unstable above the first bending frequency
``paper``       softening + geometric stiffening: the paper's "nonlinear" model (eqs. 29/30)
``full``        ``paper`` + the deformation-dependent hub inertia; conserves energy exactly
``exact``       geometrically exact (Simo–Reissner) beam: large deflection, no assumed tension
==============  ===============================================================================

A variant is a :class:`Variant` instance registered in :data:`spinbeam.core.registry.VARIANTS`.
It says which centrifugal matrix it uses, whether its hub equation carries the
deformation-dependent inertia, whether it conserves the Jacobi integral, how to explain a
divergence, and which equations of motion it is solved with. Adding a variant is one module
that registers an instance (``docs/architecture.md`` shows how).
"""

from __future__ import annotations

from spinbeam.physics.variants.base import Variant
from spinbeam.physics.variants.exact import Exact
from spinbeam.physics.variants.small import Full, Linear, Paper, Softening

__all__ = ["Exact", "Full", "Linear", "Paper", "Softening", "Variant"]
