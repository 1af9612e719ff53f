"""Polynomial trial functions: integrated Legendre (default) and monomials."""

from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre as leg
from numpy.typing import ArrayLike

from spinbeam.basis.base import FloatArray, TrialFunctions, register

__all__ = ["IntegratedLegendre", "Monomial"]


class _Polynomial(TrialFunctions):
    """Common code: each function is a polynomial with known coefficients."""

    def __init__(self, n: int, shear: bool) -> None:
        super().__init__(n, shear)
        self._w = self._coefficients(self.n, clamp=1 if shear else 2)
        self._psi = self._coefficients(self.n, clamp=1)

    def _coefficients(self, n: int, clamp: int) -> list[list[FloatArray]]:
        raise NotImplementedError

    def _values(self, table: list[list[FloatArray]], xi: ArrayLike, order: int) -> FloatArray:
        raise NotImplementedError

    def w(self, xi: ArrayLike, order: int) -> FloatArray:
        return self._values(self._w, xi, order)

    def psi(self, xi: ArrayLike, order: int) -> FloatArray:
        return self._values(self._psi, xi, order)


class IntegratedLegendre(_Polynomial):
    """``W_k(ξ) = ∫₀^ξ P_{k−1}(2s − 1) ds`` (``clamp``-fold integral), ``k = 1..n``.

    Examples
    --------
    >>> import numpy as np
    >>> f = IntegratedLegendre(3, shear=True)
    >>> np.abs(np.round(f.w([0.0, 1.0], 0)[0], 12)).tolist()   # W_k(0) = 0; W_k(1) = δ_k1
    [[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
    """

    name = "legendre"
    _DERIVATIVES = 4

    def _coefficients(self, n: int, clamp: int) -> list[list[FloatArray]]:
        table = []
        for k in range(n):
            c = np.zeros(k + 1)
            c[-1] = 1.0  # P_k in u = 2ξ − 1
            for _ in range(clamp):
                c = np.asarray(leg.legint(c, lbnd=-1, scl=0.5), dtype=float)  # ∫dξ = ∫du/2
            derivs = [c]
            for _ in range(self._DERIVATIVES):
                last = derivs[-1]
                derivs.append(
                    np.asarray(leg.legder(last, scl=2.0), dtype=float)
                    if last.size > 1
                    else np.zeros(1)
                )
            table.append(derivs)
        return table

    def _values(self, table: list[list[FloatArray]], xi: ArrayLike, order: int) -> FloatArray:
        u = 2.0 * np.atleast_1d(np.asarray(xi, dtype=float)) - 1.0
        out = np.empty((order + 1, len(table), u.size))
        for k, derivs in enumerate(table):
            for j in range(order + 1):
                out[j, k] = leg.legval(u, derivs[j]) if j < len(derivs) else 0.0
        return out


class Monomial(_Polynomial):
    """``W_k(ξ) = ξ^(k + clamp − 1)``, ``k = 1..n``: simple, but ill-conditioned."""

    name = "monomial"

    def _coefficients(self, n: int, clamp: int) -> list[list[FloatArray]]:
        return [[np.array([float(k + clamp)])] for k in range(n)]  # the exponent

    def _values(self, table: list[list[FloatArray]], xi: ArrayLike, order: int) -> FloatArray:
        x = np.atleast_1d(np.asarray(xi, dtype=float))
        out = np.zeros((order + 1, len(table), x.size))
        for k, (power,) in enumerate(table):
            p = int(power[0])
            coef = 1.0
            for j in range(order + 1):
                if p - j < 0:
                    break
                out[j, k] = coef * x ** (p - j)
                coef *= p - j
        return out


register("legendre", lambda n, problem: IntegratedLegendre(n, problem.shear))
register("monomial", lambda n, problem: Monomial(n, problem.shear))
