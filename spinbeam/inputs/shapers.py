"""Input shapers: impulse sequences that cancel the vibration of a linear oscillator.

Convolving a command with a shaper's impulses ``Σ A_i δ(t − t_i)`` (``Σ A_i = 1``, so the
command keeps its total) cancels the residual vibration of an oscillator of natural frequency
``ω`` and damping ratio ``ζ``. With ``K = exp(−ζπ/√(1−ζ²))`` and the damped half period
``T/2 = π/(ω√(1−ζ²))``:

=========  ===============================================  ==========================
shaper     amplitudes                                       times
=========  ===============================================  ==========================
``zv``     ``[1, K] / (1 + K)``                             ``0, T/2``
``zvd``    ``[1, 2K, K²] / (1 + K)²``                       ``0, T/2, T``
``zvdd``   ``[1, 3K, 3K², K³] / (1 + K)³``                  ``0, T/2, T, 3T/2``
``ei``     undamped: ``[(1 + V)/4, (1 − V)/2, (1 + V)/4]``  ``0, T/2, T``
=========  ===============================================  ==========================

ZV and ZVD: Singer & Seering, "Preshaping command inputs to reduce system vibration",
*J. Dyn. Syst. Meas. Control* 112 (1990) 76–82 (ZVDD: the next derivative, same paper's
construction). EI ("extra-insensitive"): Singhose, Seering & Singer, "Residual vibration
reduction using vector diagrams to generate shaped inputs", *J. Mech. Des.* 116 (1994)
654–659: the vibration at the design frequency is the tolerance ``V`` (a hump with zero
slope), and zero at one frequency below and one above, which widens the band it suppresses.
With damping the EI shaper is solved for numerically from those conditions (six equations
in the two later amplitudes, the two later times and the two zero frequencies), starting
from the undamped closed form.

The residual vibration of a shaper (the ratio of the vibration it leaves to that of a single
unit impulse) is, for ``ω_d = ω√(1−ζ²)``::

    V(ω, ζ) = exp(−ζω t_N) |Σ A_i exp(ζω t_i) exp(i ω_d t_i)|

Several modes: :func:`convolve` the shapers of each (the impulses of every pair).

Examples
--------
>>> from spinbeam.inputs.shapers import design_shaper
>>> s = design_shaper("zv", frequency=100.0)
>>> [round(a, 3) for a in s.amplitudes], round(s.duration, 5)
([0.5, 0.5], 0.03142)
>>> float(s.vibration(100.0)) < 1e-12
True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.checks import check_number
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import Registry

__all__ = ["SHAPERS", "Shaper", "convolve", "design_shaper", "vibration"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Shaper:
    """An impulse sequence: ``amplitudes`` (summing to 1) at ``times`` (s, the first 0)."""

    name: str
    times: tuple[float, ...]
    amplitudes: tuple[float, ...]

    @property
    def duration(self) -> float:
        """The time from the first impulse to the last (s): what shaping adds."""
        return float(self.times[-1])

    def vibration(self, frequency: ArrayLike, damping_ratio: float = 0.0) -> FloatArray:
        """:func:`vibration` of this shaper at ``frequency`` (rad/s)."""
        return vibration(self.times, self.amplitudes, frequency, damping_ratio)

    def __repr__(self) -> str:
        impulses = zip(self.amplitudes, self.times, strict=True)
        pairs = ", ".join(f"{a:.4g}@{t:.4g}s" for a, t in impulses)
        return f"<Shaper {self.name}: {pairs}>"


def vibration(
    times: Sequence[float],
    amplitudes: Sequence[float],
    frequency: ArrayLike,
    damping_ratio: float = 0.0,
) -> FloatArray:
    """The residual vibration of impulses ``amplitudes`` at ``times``, relative to a unit
    impulse, for an oscillator of natural frequency ``frequency`` (rad/s) and damping ratio
    ``damping_ratio`` (< 1)."""
    w = np.asarray(frequency, dtype=float)[..., None]
    t = np.asarray(times, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    z = float(damping_ratio)
    wd = w * math.sqrt(1.0 - z * z)
    decay = np.exp(z * w * (t - t[-1]))
    c = np.sum(a * decay * np.cos(wd * t), axis=-1)
    s = np.sum(a * decay * np.sin(wd * t), axis=-1)
    return np.asarray(np.hypot(c, s))


def _half_period(frequency: float, damping_ratio: float) -> float:
    return math.pi / (frequency * math.sqrt(1.0 - damping_ratio**2))


def _binomial(order: int) -> Callable[[float, float, float], Shaper]:
    def make(frequency: float, damping_ratio: float, tolerance: float) -> Shaper:
        k = math.exp(-damping_ratio * math.pi / math.sqrt(1.0 - damping_ratio**2))
        raw = [math.comb(order, j) * k**j for j in range(order + 1)]
        half = _half_period(frequency, damping_ratio)
        total = sum(raw)
        name = "zv" + "d" * (order - 1)
        return Shaper(
            name, tuple(j * half for j in range(order + 1)), tuple(r / total for r in raw)
        )

    return make


def _ei(frequency: float, damping_ratio: float, tolerance: float) -> Shaper:
    half = _half_period(frequency, damping_ratio)
    v = tolerance
    amplitudes = ((1 + v) / 4, (1 - v) / 2, (1 + v) / 4)
    if damping_ratio == 0.0:
        return Shaper("ei", (0.0, half, 2 * half), amplitudes)
    from scipy.optimize import least_squares  # start-up

    z = damping_ratio
    x0 = math.acos(-(1 - v) / (1 + v)) / math.pi  # undamped zeros at ω·x0 and ω·(2 − x0)

    def parts(p: FloatArray, w: float) -> tuple[float, float]:
        a1, a3, t2, t3 = p[:4]
        t = np.array([0.0, t2, t3])
        a = np.array([a1, 1.0 - a1 - a3, a3])
        wd = w * math.sqrt(1 - z * z)
        decay = np.exp(z * w * (t - t3))
        return float(np.sum(a * decay * np.cos(wd * t))), float(np.sum(a * decay * np.sin(wd * t)))

    def equations(p: FloatArray) -> FloatArray:
        w = frequency
        c, s = parts(p, w)
        h = 1e-6 * w
        up = float(np.hypot(*parts(p, w + h)))
        down = float(np.hypot(*parts(p, w - h)))
        lo = parts(p, p[4] * w)
        hi = parts(p, p[5] * w)
        return np.array([math.hypot(c, s) - v, (up - down) / (2 * h) * w, *lo, *hi], dtype=float)

    start = np.array([amplitudes[0], amplitudes[2], half, 2 * half, x0, 2 - x0])
    sol = least_squares(equations, start, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    a1, a3, t2, t3 = (float(x) for x in sol.x[:4])
    if not sol.success or float(np.max(np.abs(sol.fun))) > 1e-9 or not 0 < t2 < t3:
        raise ConfigError(
            "design.damping_ratio", "a damping ratio for which an EI shaper exists", z
        )
    return Shaper("ei", (0.0, t2, t3), (a1, 1.0 - a1 - a3, a3))


#: Shaper families: name → ``make(frequency, damping_ratio, tolerance) -> Shaper``.
SHAPERS: Registry[Callable[[float, float, float], Shaper]] = Registry("design.method", "shaper")
SHAPERS.register("zv", _binomial(1))
SHAPERS.register("zvd", _binomial(2))
SHAPERS.register("zvdd", _binomial(3))
SHAPERS.register("ei", _ei)


def design_shaper(
    name: str, frequency: float, damping_ratio: float = 0.0, tolerance: float = 0.05
) -> Shaper:
    """The shaper ``name`` (a key of :data:`SHAPERS`) for one mode.

    Parameters
    ----------
    name
        ``zv``, ``zvd``, ``zvdd`` or ``ei``.
    frequency
        The mode's natural frequency (rad/s).
    damping_ratio
        Its damping ratio, from 0 to below 1.
    tolerance
        EI only: the vibration allowed at the design frequency (0.05: 5 %).
    """
    make = SHAPERS.get(name)
    frequency = check_number("design.frequency", frequency, unit="rad/s")
    if not 0.0 <= damping_ratio < 1.0:
        raise ConfigError(
            "design.damping_ratio", "a damping ratio from 0 to below 1", damping_ratio
        )
    if not 0.0 < tolerance < 1.0:
        raise ConfigError(
            "design.tolerance", "a vibration tolerance from 0 to 1 (0.05: 5 %)", tolerance
        )
    return make(float(frequency), float(damping_ratio), float(tolerance))


def convolve(shapers: Sequence[Shaper]) -> Shaper:
    """The shaper that applies every one of ``shapers`` in turn (multi-mode shaping)."""
    times: dict[float, float] = {0.0: 1.0}
    for s in shapers:
        out: dict[float, float] = {}
        for t0, a0 in times.items():
            for t1, a1 in zip(s.times, s.amplitudes, strict=True):
                key = round(t0 + t1, 15)
                out[key] = out.get(key, 0.0) + a0 * a1
        times = out
    ordered = sorted(times)
    name = "+".join(s.name for s in shapers)
    return Shaper(name, tuple(ordered), tuple(times[t] for t in ordered))
