"""Piecewise polynomials of time: how a maneuver tells the integrator its forcing exactly.

A forcing that is a polynomial in time on each piece (the quintic's θ̈ is cubic, a tabulated
torque is piecewise linear, a cubic-spline angle table has a piecewise-linear θ̈) is
integrated *exactly* by the exponential integrator: over a step from ``t₀`` the Duhamel
integral of ``p(t)`` is ``Σ_m s^{m+1} φ_{m+1}(sA) p^{(m)}(t₀)``. This module stores such
functions and gives their derivatives at any time, for one function or a batch of them.

Examples
--------
>>> import numpy as np
>>> from spinbeam.core.piecewise import PiecewisePolynomial
>>> p = PiecewisePolynomial(breaks=(0.0, 1.0), coefficients=((0.0, 2.0),))  # 2t on [0, 1)
>>> p(np.array([0.5, 2.0])).tolist()      # zero after the last break
[1.0, 0.0]
>>> p.derivatives(0.25, 2).tolist()       # p, p', p''
[0.5, 2.0, 0.0]
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["BatchPiecewise", "PiecewisePolynomial", "linear_combination"]

FloatArray = NDArray[np.float64]
_PERM = [[math.perm(d, m) for m in range(d + 1)] for d in range(16)]


@dataclass(frozen=True, eq=False)
class PiecewisePolynomial:
    """``p(t) = Σ_d c[k, d] (t − b_k)^d`` for ``b_k ≤ t < b_{k+1}``.

    ``breaks`` has one more entry than ``coefficients`` has rows; before the first break the
    first piece applies, after the last break ``p = tail`` (a constant, default 0).
    """

    breaks: tuple[float, ...]
    coefficients: tuple[tuple[float, ...], ...]
    tail: float = 0.0

    def __post_init__(self) -> None:
        b = np.asarray(self.breaks, dtype=float)
        if b.ndim != 1 or b.size != len(self.coefficients) + 1 or np.any(np.diff(b) <= 0):
            raise ValueError("breaks must increase and number one more than the pieces")

    @property
    def degree(self) -> int:
        return max((len(c) for c in self.coefficients), default=1) - 1

    def _table(self) -> tuple[FloatArray, FloatArray]:
        width = self.degree + 1
        table = np.zeros((len(self.coefficients) + 1, width))
        for k, c in enumerate(self.coefficients):
            table[k, : len(c)] = c
        table[-1, 0] = self.tail
        return np.asarray(self.breaks, dtype=float), table

    def derivatives(self, t: float, order: int) -> FloatArray:
        """``p(t), p'(t), …, p^{(order)}(t)`` (right-continuous at the breaks)."""
        breaks, table = self._table()
        k = int(np.searchsorted(breaks, t, side="right")) - 1
        k = min(max(k, 0), table.shape[0] - 1)
        origin = breaks[k] if k < breaks.size - 1 else t
        return _taylor(table[k], t - origin, order)

    def __call__(self, t: ArrayLike) -> FloatArray:
        breaks, table = self._table()
        tt = np.asarray(t, dtype=float)
        k = np.clip(np.searchsorted(breaks, tt, side="right") - 1, 0, table.shape[0] - 1)
        origin = np.where(k < breaks.size - 1, breaks[np.minimum(k, breaks.size - 1)], tt)
        x = tt - origin
        out = np.zeros_like(x)
        for d in range(table.shape[1] - 1, -1, -1):
            out = out * x + table[k, d]
        return out

    def scaled(self, factor: float) -> PiecewisePolynomial:
        """``factor · p``."""
        return PiecewisePolynomial(
            self.breaks,
            tuple(tuple(factor * c for c in row) for row in self.coefficients),
            factor * self.tail,
        )

    def on(self, end: float) -> PiecewisePolynomial:
        """The same function on ``[0, end]`` with its tail written as a last piece ending at
        ``end`` (breaks past ``end`` dropped), so that sums and integrals stay exact there."""
        breaks = [b for b in self.breaks if b < end]
        coefficients = [tuple(c) for c in self.coefficients[: max(len(breaks), 1)]]
        if len(breaks) > len(coefficients):  # the tail starts inside the span
            coefficients.append((self.tail,))
        if not breaks:
            breaks = [0.0]
        return PiecewisePolynomial((*breaks, end), tuple(coefficients), tail=float(self(end)))

    def antiderivative(self, end: float, start_value: float = 0.0) -> PiecewisePolynomial:
        """``start_value + ∫_{b₀}^t p`` on ``[b₀, end]`` (:meth:`on` first), held after ``end``."""
        q = self.on(end)
        value = start_value
        pieces = []
        for k, c in enumerate(q.coefficients):
            row = (value, *(ck / (d + 1) for d, ck in enumerate(c)))
            pieces.append(row)
            width = q.breaks[k + 1] - q.breaks[k]
            value = float(sum(r * width**d for d, r in enumerate(row)))
        return PiecewisePolynomial(q.breaks, tuple(pieces), tail=value)


def linear_combination(
    terms: Sequence[tuple[float, PiecewisePolynomial]], end: float
) -> PiecewisePolynomial:
    """``Σ w_k p_k`` on ``[0, end]`` as one piecewise polynomial (on the union of breaks)."""
    parts = [(w, p.on(end)) for w, p in terms]
    breaks = sorted({float(b) for _w, p in parts for b in p.breaks if b < end} | {0.0})
    degree = max(p.degree for _w, p in parts)
    pieces = []
    for b in breaks:
        total = np.zeros(degree + 1)
        for w, p in parts:
            d = p.derivatives(b, degree)
            total += w * d
        pieces.append(tuple(float(v / math.factorial(m)) for m, v in enumerate(total)))
    tail = float(sum(w * float(p(end)) for w, p in parts))
    return PiecewisePolynomial((*breaks, end), tuple(pieces), tail=tail)


def _taylor(coefficients: FloatArray, x: float, order: int) -> FloatArray:
    """Derivatives 0..order at ``x`` of ``Σ_d c_d x^d``."""
    out = np.zeros(order + 1)
    c = np.asarray(coefficients, dtype=float)
    for m in range(order + 1):
        if m < c.size:
            powers = x ** np.arange(c.size - m)
            falling = np.array([math.perm(d, m) for d in range(m, c.size)], dtype=float)
            out[m] = float(np.sum(c[m:] * falling * powers))
    return out


@dataclass(frozen=True, eq=False)
class BatchPiecewise:
    """Several piecewise polynomials, padded to common shape, evaluated per case at once."""

    breaks: FloatArray  # (B, K + 1); padded with +inf
    table: FloatArray  # (B, K + 1, D + 1); row K (or the first padded one) is the tail

    def __post_init__(self) -> None:
        if self.breaks.shape[0] == 1:  # one case: plain Python lists for the scalar fast path
            object.__setattr__(self, "_breaks1", [float(b) for b in self.breaks[0]])
            object.__setattr__(self, "_rows1", [[float(c) for c in row] for row in self.table[0]])

    @classmethod
    def stack(cls, functions: Sequence[PiecewisePolynomial]) -> BatchPiecewise:
        pieces = max(len(f.coefficients) for f in functions)
        width = max(f.degree for f in functions) + 1
        breaks = np.full((len(functions), pieces + 1), np.inf)
        table = np.zeros((len(functions), pieces + 1, width))
        for b, f in enumerate(functions):
            fb, ft = f._table()
            breaks[b, : fb.size] = fb
            table[b, : ft.shape[0] - 1, : ft.shape[1]] = ft[:-1]
            table[b, ft.shape[0] - 1 :, 0] = f.tail
        return cls(breaks=breaks, table=table)

    @classmethod
    def concat(cls, parts: Sequence[BatchPiecewise]) -> BatchPiecewise:
        """One batch of the cases of ``parts``, padded to a common shape."""
        width = max(p.breaks.shape[1] for p in parts)
        degree = max(p.table.shape[2] for p in parts)
        breaks, tables = [], []
        for p in parts:
            b = np.full((p.breaks.shape[0], width), np.inf)
            b[:, : p.breaks.shape[1]] = p.breaks
            tab = np.zeros((p.table.shape[0], width, degree))
            tab[:, : p.table.shape[1], : p.table.shape[2]] = p.table
            tab[:, p.table.shape[1] :, 0] = p.table[:, -1:, 0]
            breaks.append(b)
            tables.append(tab)
        return cls(breaks=np.concatenate(breaks), table=np.concatenate(tables))

    @property
    def degree(self) -> int:
        return int(self.table.shape[2]) - 1

    def _scalar(self, t: float, order: int) -> FloatArray:
        breaks: list[float] = self._breaks1  # type: ignore[attr-defined]
        rows: list[list[float]] = self._rows1  # type: ignore[attr-defined]
        k = bisect.bisect_right(breaks, t) - 1
        k = min(max(k, 0), len(rows) - 1)
        start = breaks[k] if k < len(breaks) - 1 else math.inf
        x = t - start if math.isfinite(start) else 0.0
        c = rows[k]
        out = np.zeros(order + 1)
        for m in range(min(order, len(c) - 1) + 1):
            acc = 0.0
            for d in range(len(c) - 1, m - 1, -1):
                acc = acc * x + c[d] * _PERM[d][m]
            out[m] = acc
        return out

    def derivatives(self, t: FloatArray, cases: NDArray[np.intp] | slice, order: int) -> FloatArray:
        """Derivatives 0..order at per-case times ``t`` (shape (P,)): array (order+1, P)."""
        if self.breaks.shape[0] == 1 and np.size(t) == 1:
            return self._scalar(float(np.asarray(t).ravel()[0]), order)[:, None]
        breaks = self.breaks[cases]
        table = self.table[cases]
        t = np.asarray(t, dtype=float)
        k = np.sum(breaks <= t[:, None], axis=1) - 1
        k = np.clip(k, 0, table.shape[1] - 1)
        rows = np.arange(t.size)
        start = breaks[rows, np.minimum(k, breaks.shape[1] - 1)]
        origin = np.where(np.isfinite(start) & (k < breaks.shape[1] - 1), start, t)
        x = t - origin
        c = table[rows, k]  # (P, D+1)
        width = c.shape[1]
        out = np.zeros((order + 1, t.size))
        for m in range(min(order, width - 1) + 1):
            acc = np.zeros(t.size)
            for d in range(width - 1, m - 1, -1):
                acc = acc * x + c[:, d] * math.perm(d, m)
            out[m] = acc
        return out
