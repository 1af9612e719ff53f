"""Polynomial trial functions: integrated Legendre (default) and monomials.

Each family is a coefficient matrix (one column per function) in its polynomial basis; all
``n`` functions and their derivatives of any order are evaluated at once by the basis's own
recurrence (Clenshaw for Legendre series, Horner for powers), which is more accurate than a
Vandermonde product. Derivatives beyond the degree are exactly zero.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as leg
from numpy.typing import ArrayLike

from spinbeam.core.registry import FAMILIES
from spinbeam.discretisation.basis.base import FloatArray, Problem, TrialFunctions

__all__ = ["IntegratedLegendre", "Monomial"]


class _Polynomial(TrialFunctions):
    """Each function is a polynomial; subclasses give the coefficient matrix of the values."""

    universal = True

    def __init__(self, n: int, shear: bool) -> None:
        super().__init__(n, shear)
        self._tables = {
            "w": [self._coefficients(self.n, clamp=1 if shear else 2)],
            "psi": [self._coefficients(self.n, clamp=1)],
        }

    def _coefficients(self, n: int, clamp: int) -> FloatArray:
        """Matrix ``(degree+1, n)``: column k holds the coefficients of function k."""
        raise NotImplementedError

    def _derivative(self, c: FloatArray) -> FloatArray:
        raise NotImplementedError

    def _evaluate(self, xi: FloatArray, c: FloatArray) -> FloatArray:
        """Every column of ``c`` at ``xi``: array (n, len(xi))."""
        raise NotImplementedError

    def _values(self, which: str, xi: ArrayLike, order: int) -> FloatArray:
        x = np.atleast_1d(np.asarray(xi, dtype=float))
        table = self._tables[which]
        while len(table) <= order:
            table.append(self._derivative(table[-1]))
        out = np.empty((order + 1, self.n, x.size))
        for j in range(order + 1):
            out[j] = self._evaluate(x, table[j])
        return out

    def w(self, xi: ArrayLike, order: int) -> FloatArray:
        return self._values("w", xi, order)

    def psi(self, xi: ArrayLike, order: int) -> FloatArray:
        return self._values("psi", xi, order)


class IntegratedLegendre(_Polynomial):
    """``W_k(ξ) = ∫₀^ξ P_{k−1}(2s − 1) ds`` (``clamp``-fold integral), ``k = 1..n``.

    Examples
    --------
    >>> import numpy as np
    >>> f = IntegratedLegendre(3, shear=True)
    >>> np.abs(np.round(f.w([0.0, 1.0], 0)[0], 12)).tolist()   # W_k(0) = 0; W_k(1) = δ_k1
    [[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
    >>> float(np.abs(f.w([0.3], 6)[5:]).max())   # derivatives beyond the degree vanish
    0.0
    """

    name = "legendre"

    def _coefficients(self, n: int, clamp: int) -> FloatArray:
        out = np.zeros((n + clamp, n))  # Legendre-series coefficients in u = 2ξ − 1
        for k in range(n):
            c = np.zeros(k + 1)
            c[-1] = 1.0
            for _ in range(clamp):
                c = np.asarray(leg.legint(c, lbnd=-1, scl=0.5), dtype=float)  # ∫dξ = ∫du/2
            out[: c.size, k] = c
        return out

    def _derivative(self, c: FloatArray) -> FloatArray:
        if c.shape[0] <= 1:
            return np.zeros_like(c)
        return np.asarray(leg.legder(c, scl=2.0, axis=0), dtype=float)

    def _evaluate(self, xi: FloatArray, c: FloatArray) -> FloatArray:
        return np.asarray(leg.legval(2.0 * xi - 1.0, c, tensor=True))


class Monomial(_Polynomial):
    """``W_k(ξ) = ξ^(k + clamp − 1)``, ``k = 1..n``: simple, but ill-conditioned."""

    name = "monomial"

    def _coefficients(self, n: int, clamp: int) -> FloatArray:
        out = np.zeros((n + clamp, n))
        for k in range(n):
            out[k + clamp, k] = 1.0
        return out

    def _derivative(self, c: FloatArray) -> FloatArray:
        powers = np.arange(1, c.shape[0])[:, None]
        return np.vstack([c[1:] * powers, np.zeros((1, c.shape[1]))])

    def _evaluate(self, xi: FloatArray, c: FloatArray) -> FloatArray:
        return np.asarray(np.polynomial.polynomial.polyval(xi, c, tensor=True))


@lru_cache(maxsize=256)
def _legendre(n: int, shear: bool) -> IntegratedLegendre:
    return IntegratedLegendre(n, shear)


@lru_cache(maxsize=256)
def _monomial(n: int, shear: bool) -> Monomial:
    return Monomial(n, shear)


def _build_legendre(n: int, problem: Problem) -> TrialFunctions:
    return _legendre(n, problem.shear)


def _build_monomial(n: int, problem: Problem) -> TrialFunctions:
    return _monomial(n, problem.shear)


FAMILIES.register("legendre", _build_legendre)
FAMILIES.register("monomial", _build_monomial)
