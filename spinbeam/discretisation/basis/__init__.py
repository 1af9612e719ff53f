"""Trial-function families for the Rayleigh–Ritz discretisation.

A *family* turns ``(n, problem)`` into a :class:`TrialFunctions` object: ``n`` deflection
functions ``W_k(ξ)`` and, for shear-deformable beams, ``n`` rotation functions ``Ψ_k(ξ)``,
on the dimensionless coordinate ``ξ = x/L``, with all the derivatives the assembly needs.
They satisfy the clamped conditions at the hub: ``W(0) = Ψ(0) = 0`` (and ``W'(0) = 0`` for
the shear-rigid beam, where ``ψ = w'``).

Built-in families (see ``docs/numerics.md`` for how they compare):

``legendre``
    Integrated Legendre polynomials ``∫₀^ξ P_{k−1}(2s−1) ds`` (twice integrated for the
    shear-rigid deflection). Well conditioned up to high ``n``; the default.
``monomial``
    Powers ``ξ^k``: the textbook choice, badly conditioned beyond ``n ≈ 10``; kept for
    comparison.
``modes``
    The closed-form mode shapes of the non-rotating clamped beam with its tip body, computed by
    :mod:`spinbeam.discretisation.closed_form` (the paper's basis; with ``n = 2`` its
    discretisation).

A new family is one module that defines a :class:`TrialFunctions` subclass and registers a
builder with :func:`register` (or ``spinbeam.core.registry.FAMILIES.register``); nothing else needs
to change: configs, the command line and saved results take the name from the registry.
"""

from __future__ import annotations

from spinbeam.discretisation.basis.base import (
    Problem,
    TrialFunctions,
    build,
    family_names,
    register,
)
from spinbeam.discretisation.basis.polynomial import IntegratedLegendre, Monomial

from spinbeam.discretisation.basis.modes import ExactModeFunctions  # isort: skip (registered after the polynomials)

__all__ = [
    "ExactModeFunctions",
    "IntegratedLegendre",
    "Monomial",
    "Problem",
    "TrialFunctions",
    "build",
    "family_names",
    "register",
]
