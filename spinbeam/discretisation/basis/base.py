"""The trial-function interface, and the family registry's helpers."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.registry import FAMILIES

if TYPE_CHECKING:
    from spinbeam.inputs.case import Beam, Tip

__all__ = ["Problem", "TrialFunctions", "build", "family_names", "register"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Problem:
    """What a family may need to know to build its functions."""

    beam: Beam
    tip: Tip
    shear: bool = True
    rotary_inertia: bool = True


class TrialFunctions(ABC):
    """``n`` deflection functions ``W_k(ξ)`` and (if ``shear``) ``n`` rotation functions
    ``Ψ_k(ξ)`` on ``ξ = x/L ∈ [0, 1]``.

    ``W`` vanishes at ``ξ = 0`` (and so does ``W'`` when ``shear`` is false); ``Ψ`` vanishes
    at ``ξ = 0``. Families whose functions do not depend on the beam (the polynomials) set
    :attr:`universal`, which lets the assembly reuse their values at the quadrature points.
    """

    #: registered family name
    name: str = ""
    #: the functions are the same for every beam (so their values can be cached)
    universal: bool = False

    def __init__(self, n: int, shear: bool) -> None:
        self.n = int(n)
        self.shear = bool(shear)

    @abstractmethod
    def w(self, xi: ArrayLike, order: int) -> FloatArray:
        """``d^j W_k/dξ^j`` for ``j = 0..order``: array ``(order+1, n, len(xi))``."""

    @abstractmethod
    def psi(self, xi: ArrayLike, order: int) -> FloatArray:
        """``d^j Ψ_k/dξ^j`` for ``j = 0..order``: array ``(order+1, n, len(xi))``.

        Only used when ``shear`` is true.
        """


Builder = Callable[[int, Problem], TrialFunctions]


def register(name: str, builder: Builder) -> None:
    """Make ``builder(n, problem) -> TrialFunctions`` available as family ``name``.

    Shorthand for ``spinbeam.core.registry.FAMILIES.register(name, builder)``. Once registered,
    the name is accepted everywhere a family is chosen: ``ModelOptions``, TOML files, the
    ``--trial-functions`` option and saved results.

    Examples
    --------
    >>> from spinbeam.discretisation.basis import register, family_names, IntegratedLegendre
    >>> register("my-legendre", lambda n, problem: IntegratedLegendre(n, problem.shear))
    >>> "my-legendre" in family_names()
    True
    >>> from spinbeam.core.registry import FAMILIES; FAMILIES.unregister("my-legendre")
    """
    FAMILIES.register(name, builder)


def family_names() -> tuple[str, ...]:
    """Names of the registered families, built-in ones first."""
    return FAMILIES.names()


def build(name: str, n: int, problem: Problem) -> TrialFunctions:
    """Build ``n`` functions of family ``name`` for ``problem``."""
    builder: Builder = FAMILIES.get(name)
    return builder(int(n), problem)
