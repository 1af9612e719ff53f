"""The trial-function interface and the registry of families."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.errors import ConfigError
from spinbeam.inputs import Beam, Tip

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
    at ``ξ = 0``.
    """

    #: registered family name
    name: str = ""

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
_REGISTRY: dict[str, Builder] = {}


def register(name: str, builder: Builder) -> None:
    """Make ``builder(n, problem) -> TrialFunctions`` available as family ``name``.

    Examples
    --------
    >>> from spinbeam.basis import register, family_names, IntegratedLegendre
    >>> register("my-legendre", lambda n, problem: IntegratedLegendre(n, problem.shear))
    >>> "my-legendre" in family_names()
    True
    """
    if not name or not isinstance(name, str):
        raise ValueError("a family needs a non-empty name")
    _REGISTRY[name] = builder


_BUILT_IN = ("legendre", "modes", "monomial")


def family_names() -> tuple[str, ...]:
    """Names of the registered families, built-in ones first."""
    return tuple(
        sorted(
            _REGISTRY, key=lambda n: (_BUILT_IN.index(n) if n in _BUILT_IN else len(_BUILT_IN), n)
        )
    )


def build(name: str, n: int, problem: Problem) -> TrialFunctions:
    """Build ``n`` functions of family ``name`` for ``problem``."""
    try:
        builder = _REGISTRY[name]
    except KeyError:
        raise ConfigError(
            "model.trial_functions", "one of " + ", ".join(repr(f) for f in family_names()), name
        ) from None
    return builder(int(n), problem)
