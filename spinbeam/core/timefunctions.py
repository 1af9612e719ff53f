"""Scalar functions of time for loads: a constant, a table, or a Python callable.

A load's time history ``g(t)`` is one of

* a **number**: ``g(t) = value`` for all t ≥ 0;
* a **table** ``{times = [...], values = [...]}``: linear interpolation between the samples,
  the first value before the first time and the last value after the last time (so a step
  held, or a pulse that ends with a zero sample);
* a **Python callable** ``g(t) -> float`` (the API only).

The first two are piecewise polynomials (:meth:`TimeFunction.polynomial`), which the
exponential integrator integrates exactly; a callable is sampled inside the steps.

Examples
--------
>>> from spinbeam.core.timefunctions import time_function
>>> g = time_function("loads.tip_force", {"times": [0.0, 0.1, 0.2], "values": [0.0, 2.0, 0.0]})
>>> [float(v) for v in g([0.05, 0.1, 0.3])]
[1.0, 2.0, 0.0]
>>> time_function("loads.tip_force", 3.0)
Constant(value=3.0)
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.checks import check_finite, check_numbers
from spinbeam.core.errors import ConfigError
from spinbeam.core.piecewise import PiecewisePolynomial

__all__ = ["Constant", "FunctionOfTime", "TimeFunction", "TimeTable", "time_function"]

FloatArray = NDArray[np.float64]

#: What a time-function key accepts (for error messages and the key reference).
EXPECTED = "a number, a table {times = [...], values = [...]} or a Python function of time"


class TimeFunction:
    """A scalar function of time ``g(t)``."""

    def __call__(self, t: ArrayLike) -> FloatArray:
        raise NotImplementedError

    def at(self, t: float) -> float:
        """``g(t)`` at one time."""
        return float(self(np.array([t]))[0])

    def polynomial(self) -> PiecewisePolynomial | None:
        """``g`` as a piecewise polynomial, or ``None`` if it is not one."""
        return None

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where ``g`` has a kink (steps should land on them)."""
        return ()

    def to_config(self) -> Any:
        """The config value that rebuilds this function (a callable stays a callable)."""
        raise NotImplementedError


@dataclass(frozen=True)
class Constant(TimeFunction):
    """``g(t) = value``."""

    value: float

    def __call__(self, t: ArrayLike) -> FloatArray:
        return np.full(np.shape(t), self.value, dtype=float)

    def polynomial(self) -> PiecewisePolynomial:
        return PiecewisePolynomial((0.0, 1.0), ((self.value,),), tail=self.value)

    def to_config(self) -> float:
        return self.value


@dataclass(frozen=True)
class TimeTable(TimeFunction):
    """Linear interpolation of ``values`` at increasing ``times``, held beyond both ends."""

    times: tuple[float, ...]
    values: tuple[float, ...]

    def __call__(self, t: ArrayLike) -> FloatArray:
        return np.interp(np.asarray(t, dtype=float), self.times, self.values)

    def polynomial(self) -> PiecewisePolynomial:
        t, v = np.asarray(self.times), np.asarray(self.values)
        if t.size == 1:
            return Constant(float(v[0])).polynomial()
        slopes = np.diff(v) / np.diff(t)
        pieces = tuple((float(a), float(b)) for a, b in zip(v[:-1], slopes, strict=True))
        if t[0] > 0.0:  # held at the first value before the first sample
            return PiecewisePolynomial(
                (0.0, *map(float, t)), ((float(v[0]),), *pieces), tail=float(v[-1])
            )
        return PiecewisePolynomial(tuple(map(float, t)), pieces, tail=float(v[-1]))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(float(x) for x in self.times if x > 0.0)

    def to_config(self) -> dict[str, list[float]]:
        return {"times": list(self.times), "values": list(self.values)}


@dataclass(frozen=True)
class FunctionOfTime(TimeFunction):
    """A Python callable ``g(t) -> float`` (checked for a finite value when it is used)."""

    function: Callable[[float], float]
    key: str = "loads"

    def __call__(self, t: ArrayLike) -> FloatArray:
        return np.array([self.at(float(x)) for x in np.ravel(t)]).reshape(np.shape(t))

    def at(self, t: float) -> float:
        value = float(self.function(t))
        if not np.isfinite(value):
            raise ConfigError(
                self.key, "a function of time that returns finite numbers",
                f"{value} at t = {t:.6g} s",
            )  # fmt: skip
        return value

    def to_config(self) -> Callable[[float], float]:
        return self.function


def time_function(key: str, value: Any, *, unit: str = "") -> TimeFunction:
    """``value`` (a number, a ``{times, values}`` table, a callable or a TimeFunction) as a
    :class:`TimeFunction`, or a ConfigError naming ``key``."""
    if isinstance(value, TimeFunction):
        return value
    if isinstance(value, int | float) and not isinstance(value, bool):
        return Constant(check_finite(key, value, unit=unit))
    if isinstance(value, dict):
        extra = sorted(set(value) - {"times", "values"})
        if extra:
            raise ConfigError(f"{key}.{extra[0]}", "one of the keys times, values")
        if "times" not in value or "values" not in value:
            missing = "times" if "times" not in value else "values"
            raise ConfigError(f"{key}.{missing}", "a list of numbers (the key is missing)")
        times = check_numbers(f"{key}.times", value["times"], unit="s")
        values = check_numbers(f"{key}.values", value["values"], unit=unit)
        if not times or len(times) != len(values):
            raise ConfigError(
                f"{key}.values",
                f"as many values as times ({len(times)}), at least one",
                f"{len(values)} values",
            )
        if times[0] < 0.0 or any(b <= a for a, b in itertools.pairwise(times)):
            raise ConfigError(f"{key}.times", "times from 0 up that increase strictly", times)
        return TimeTable(times, values)
    if callable(value):
        return FunctionOfTime(value, key)
    raise ConfigError(key, EXPECTED + (f" ({unit})" if unit else ""), value)
