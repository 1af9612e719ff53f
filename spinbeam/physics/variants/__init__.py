"""Model variants as objects: everything that distinguishes one variant lives in its class.

The built-in variants are ``linear``, ``softening``, ``paper``, ``full`` and ``exact``; each
declares its name, description, spin stiffness and use on its class, and
:func:`~spinbeam.physics.variants.base.variant_table` makes the table of docs/model.md from
those declarations.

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
