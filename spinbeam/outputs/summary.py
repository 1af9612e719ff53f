"""Summaries of a response: peaks in time windows and the residual vibration in modes.

One function computes the numbers that :meth:`SimulationResult.summary`, the sweeps and the
stiffening map report, so they agree by construction.

**Peaks** are the largest ``|signal|`` in a window, refined between output samples. The tip
deflection, whose rate and acceleration are known at the samples, is interpolated by the
quintic Hermite polynomial through the values, rates and accelerations at both ends of each
interval: the peak's error is at most ``h⁶/46080 · max|y⁽⁶⁾|``, i.e. ``Σ_k a_k (ω_k h)⁶/46080``
for modes of amplitude ``a_k`` (5e-5 of a mode sampled four times per period;
:func:`peak_step` picks the output step from that bound). A signal whose rate alone is known
(every signal linear in the beam's coordinates: the rate is its row times ``ė``) gets the
cubic Hermite interpolant (``h⁴/384 · max|y⁗|``); other signals the parabola through the
largest sample and its neighbours (the sampled maximum understates a peak by up to
``(ω dt)²/8`` relative; for one sinusoid the parabola leaves ``O((ω dt)⁴)``).

**The summary values** of a run (:meth:`SimulationResult.summary`, a sweep's data variables,
the tables of docs/sweeps.md) are the entries of :data:`SUMMARIES`: one
:class:`SummaryValue` each, with its unit, its meaning, the signals it reads and how it is
computed from a result. A plug-in adds one with :func:`register_summary`; every output that
lists summaries reads the registry when it runs.

**The residual vibration** after a maneuver is free vibration of the system's linear part:
its modal amplitudes at the end of the maneuver say what rings and how much, without
spectral estimation (which picks a different mode when two are close in size). The tip
amplitude of mode ``k`` is ``|r_k| √(x_k² + (v_k/ω_k)²)`` with ``r`` the tip-deflection row in
modal coordinates; the *residual frequency* is that of the mode with the largest tip
amplitude.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.registry import Registry
from spinbeam.solvers import kernel

__all__ = [
    "SUMMARIES",
    "SUMMARY_UNITS",
    "ResidualMode",
    "SummaryValue",
    "hermite_peak",
    "peak",
    "peak_error",
    "peak_step",
    "quintic_peak",
    "register_summary",
    "residual_modes",
    "summary_table",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SummaryValue:
    """One scalar of a run's summary.

    ``compute(result)`` gives it from a :class:`~spinbeam.outputs.results.SimulationResult` (NaN
    when
    undefined); ``signals`` are the signals it reads (a batch computes them for every case).
    """

    name: str
    unit: str
    description: str
    compute: Callable[[Any], float]
    signals: tuple[str, ...] = ()


#: Every summary value, in the order of the outputs.
SUMMARIES: Registry[SummaryValue] = Registry("summary", "summary value")


def register_summary(value: SummaryValue) -> SummaryValue:
    """Add ``value`` to :data:`SUMMARIES` (or replace the entry of its name)."""
    return SUMMARIES.register(value.name, value)


class _Units(Mapping[str, str]):
    """``{name: unit}`` of :data:`SUMMARIES`, read when used (plug-ins included)."""

    def __getitem__(self, name: str) -> str:
        if name not in SUMMARIES.names():
            raise KeyError(name)
        return SUMMARIES.get(name).unit

    def __iter__(self) -> Iterator[str]:
        return iter(SUMMARIES.names())

    def __len__(self) -> int:
        return len(SUMMARIES.names())


#: The summary values' units by name (a live view of :data:`SUMMARIES`).
SUMMARY_UNITS: Mapping[str, str] = _Units()


def _core(name: str) -> Callable[[Any], float]:
    return lambda result: float(result.peak_summary()[name])


def _peak_of(signal: str) -> Callable[[Any], float]:
    return lambda result: float(result.peaks((signal,)).get(signal, math.nan))


def _over_length(result: Any) -> float:
    length = result.case.beam.length if result.case is not None else math.nan
    return float(result.peak_summary()["peak_tip_deflection"]) / length


def summary_table() -> str:
    """The Markdown table of :data:`SUMMARIES` (variable, unit, meaning) for the docs."""
    lines = ["| variable | unit | meaning |", "|---|---|---|"]
    for name, entry in SUMMARIES.items():
        meaning = entry.description.replace("|", "\\|")
        lines.append(f"| `{name}` | {entry.unit} | {meaning} |")
    return "\n".join(lines)


_TIP = ("tip_deflection", "tip_acceleration")
for _value in (
    SummaryValue("peak_tip_deflection", "m", "peak |w(L)| over the run",
                 _core("peak_tip_deflection"), _TIP),
    SummaryValue("peak_tip_deflection_during", "m", "peak |w(L)| during the maneuver",
                 _core("peak_tip_deflection_during"), _TIP),
    SummaryValue("peak_tip_deflection_after", "m",
                 "peak |w(L)| after the maneuver (the residual vibration)",
                 _core("peak_tip_deflection_after"), _TIP),
    SummaryValue("peak_theta_dot", "rad/s", "peak |θ̇|", _core("peak_theta_dot"),
                 ("theta_dot",)),
    SummaryValue("residual_frequency_rad_s", "rad/s",
                 "frequency of the beam mode that rings most at the tip after the maneuver",
                 _core("residual_frequency_rad_s"), ("theta", "theta_dot")),
    SummaryValue("residual_frequency_hz", "Hz", "the same frequency in Hz",
                 _core("residual_frequency_hz"), ("theta", "theta_dot")),
    SummaryValue("peak_root_moment", "N m", "peak |EIψ'(0)|, the root bending moment",
                 _peak_of("root_moment"), ("root_moment",)),
    SummaryValue("peak_hub_torque", "N m", "peak |M| (prescribed or needed)",
                 _peak_of("hub_torque"),
                 ("hub_torque",)),
    SummaryValue("max_tip_over_length", "1",
                 "peak |w(L)|/L: above `simulation.small_deflection_limit` the case is beyond "
                 "small-deflection theory", _over_length, _TIP),
):  # fmt: skip
    register_summary(_value)


def peak(
    t: FloatArray,
    y: FloatArray,
    mask: NDArray[np.bool_] | None = None,
    rate: FloatArray | None = None,
    acceleration: FloatArray | None = None,
    *,
    window: tuple[float, float] | None = None,
) -> float:
    """The largest ``|y|`` where ``mask`` holds, refined between samples: by the quintic
    Hermite interpolant when the ``rate`` and ``acceleration`` at the samples are given
    (:func:`quintic_peak`), by the cubic one with the rate alone (:func:`hermite_peak`),
    else by a parabola through the largest sample and its neighbours; NaN if the window is
    empty. ``window = (start, stop)`` instead of ``mask`` takes the interpolant up to the
    window's ends (with a rate given; samples in it otherwise)."""
    if rate is not None and window is not None and kernel.available():
        from spinbeam.outputs import _peak_kernel  # optional (numba): 100x NumPy's speed

        quintic = acceleration is not None
        return float(
            _peak_kernel.window_peak(
                np.ascontiguousarray(t, dtype=float),
                np.ascontiguousarray(y, dtype=float),
                np.ascontiguousarray(rate, dtype=float),
                np.ascontiguousarray(acceleration if quintic else rate, dtype=float),
                quintic,
                float(window[0]),
                float(window[1]),
            )
        )
    if rate is not None and acceleration is not None:
        return quintic_peak(t, y, rate, acceleration, mask, window=window)
    if rate is not None:
        return hermite_peak(t, y, rate, mask, window=window)
    if window is not None:
        mask = (t >= window[0]) & (t <= window[1])
    if mask is not None:
        index = np.flatnonzero(mask)
        if index.size == 0:
            return math.nan
        t, y = t[index], y[index]
    if y.size == 0:
        return math.nan
    a = np.abs(y)
    k = int(np.argmax(a))
    best = float(a[k])
    if 0 < k < y.size - 1 and np.isfinite(best):
        # the extremum of y (not of |y|, whose kink at zero a parabola would misread)
        y0, y1, y2 = float(y[k - 1]), float(y[k]), float(y[k + 1])
        h0, h1 = float(t[k] - t[k - 1]), float(t[k + 1] - t[k])
        if h0 > 0.0 and h1 > 0.0 and abs(h0 - h1) <= 1e-9 * max(h0, h1):
            curvature = y0 - 2.0 * y1 + y2
            if curvature * y1 < 0.0:  # a true local extremum of the same sign
                refined = y1 - (y2 - y0) ** 2 / (8.0 * curvature)
                if abs(refined) >= best and abs(refined) <= best * (1.0 + 0.5):
                    best = abs(refined)
    return best


def hermite_peak(
    t: FloatArray,
    y: FloatArray,
    rate: FloatArray,
    mask: NDArray[np.bool_] | None = None,
    *,
    window: tuple[float, float] | None = None,
) -> float:
    """The largest ``|p(t)|`` of the cubic Hermite interpolant ``p`` of the samples ``y`` and
    their rates over the window: the times ``window = (start, stop)`` (the interpolant between
    samples counts, up to the window's ends), or the samples ``mask`` (intervals with both
    ends in it); NaN if the window is empty.

    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 9)           # 8 points per period of ω = 2π
    >>> y, v = np.cos(2 * np.pi * t + 0.3), -2 * np.pi * np.sin(2 * np.pi * t + 0.3)
    >>> round(float(np.abs(y).max()), 4), round(hermite_peak(t, y, v), 4)
    (0.9553, 0.9991)
    """
    return _interpolated_peak(t, (y, rate), mask, window)


def quintic_peak(
    t: FloatArray,
    y: FloatArray,
    rate: FloatArray,
    acceleration: FloatArray,
    mask: NDArray[np.bool_] | None = None,
    *,
    window: tuple[float, float] | None = None,
) -> float:
    """The largest ``|p(t)|`` of the quintic Hermite interpolant ``p`` of the samples ``y``,
    their rates and their accelerations over the window (``window`` times or ``mask``
    samples, as for :func:`hermite_peak`); NaN if it is empty.

    The intervals whose cubic Hermite maximum comes within 1 % of the largest one are
    searched on 64 points each, and the best point is refined by the parabola through it and
    its neighbours (a 1/64-interval parabola leaves ~1e-9 of the peak).

    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)           # 4 points per period of ω = 2π
    >>> w = 2 * np.pi
    >>> y, v, a = np.cos(w * t + 0.3), -w * np.sin(w * t + 0.3), -w * w * np.cos(w * t + 0.3)
    >>> round(float(np.abs(y).max()), 4), round(quintic_peak(t, y, v, a), 5)
    (0.9553, 0.99993)
    """
    return _interpolated_peak(t, (y, rate, acceleration), mask, window)


def _interpolated_peak(
    t: FloatArray,
    arrays: tuple[FloatArray, ...],
    mask: NDArray[np.bool_] | None,
    window: tuple[float, float] | None,
) -> float:
    """The peak of the Hermite interpolant of ``arrays`` (values and their derivatives)."""
    y = arrays[0]
    if window is not None:  # times are increasing: the window is a slice of the samples
        lo, hi = window
        first = int(np.searchsorted(t, lo, side="left"))
        last = int(np.searchsorted(t, hi, side="right"))
        # the intervals that overlap [lo, hi]: from the one ending at the first sample in it
        # to the one starting at the last
        k0, k1 = max(first - 1, 0), min(last, t.size - 1)
        if k1 > k0 and not t[k0 + 1] > lo:
            k0 += 1
        if k1 > k0 and not t[k1 - 1] < hi:
            k1 -= 1
        best = float(np.max(np.abs(y[first:last]))) if last > first else math.nan
        span = slice(k0, k1)
        if k1 <= k0:
            return best
    else:
        inside = np.ones(t.size, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        best = float(np.max(np.abs(y[inside]))) if np.any(inside) else math.nan
        index = np.flatnonzero(inside[:-1] & inside[1:]) if t.size > 1 else np.zeros(0, np.intp)
        if index.size == 0:
            return best
        span = index  # type: ignore[assignment]
    if not math.isfinite(best):
        return best
    ta, tb = t[span], t[1:][span]
    h = tb - ta
    ends = [(a[span], a[1:][span]) for a in arrays]
    # only intervals whose interpolant can exceed the best sample: on [0, 1] the cubic
    # Hermite basis of the values stays in [0, 1], those of the end slopes within 4/27, of
    # the end accelerations within 1/54 (|p| ≤ max|y| + 4/27 Σ|h y'| + h²/54 Σ|y''|)
    reach = np.maximum(np.abs(ends[0][0]), np.abs(ends[0][1]))
    reach += (4.0 / 27.0) * h * (np.abs(ends[1][0]) + np.abs(ends[1][1]))
    if len(arrays) > 2:
        reach += (h * h / 54.0) * (np.abs(ends[2][0]) + np.abs(ends[2][1]))
    near = np.flatnonzero(reach >= best)
    if near.size == 0:
        return best
    ta, h = ta[near], h[near]
    ends = [(e0[near] * h**order, e1[near] * h**order) for order, (e0, e1) in enumerate(ends)]
    if window is not None:
        s_lo = np.clip((window[0] - ta) / h, 0.0, 1.0)
        s_hi = np.clip((window[1] - ta) / h, 0.0, 1.0)
    else:
        s_lo, s_hi = np.zeros(near.size), np.ones(near.size)
    if not all(np.all(np.isfinite(e)) for pair in ends for e in pair):
        return best
    # every interval that can exceed the best sample, on 65 points, each local maximum of
    # the points refined by the parabola through it and its neighbours
    coefficients = _hermite_coefficients(ends)
    s = s_lo + (s_hi - s_lo) * _UNIT[:, None]
    values = np.zeros_like(s)
    for c in coefficients[::-1]:
        values = values * s + c
    values = np.abs(values)
    found = float(np.max(values))
    v0, v1, v2 = values[:-2], values[1:-1], values[2:]
    local = (v1 >= v0) & (v1 >= v2)
    curvature = v0 - 2.0 * v1 + v2
    use = local & (curvature < 0.0)
    if np.any(use):
        refined = v1[use] - (v2[use] - v0[use]) ** 2 / (8.0 * curvature[use])
        found = max(found, float(np.max(refined)))
    return max(best, found)


#: The points of an interval the candidates are searched on.
_UNIT = np.linspace(0.0, 1.0, 65)


def _cubic_maxima(y0: FloatArray, y1: FloatArray, d0: FloatArray, d1: FloatArray) -> FloatArray:
    """The largest ``|p(s)|`` on [0, 1] of each interval's cubic Hermite interpolant."""
    delta = y1 - y0
    c2 = 3.0 * delta - 2.0 * d0 - d1
    c3 = d0 + d1 - 2.0 * delta
    out = np.maximum(np.abs(y0), np.abs(y1))
    a, b, c = 3.0 * c3, 2.0 * c2, d0
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        root = np.sqrt(np.maximum(disc, 0.0))
        quadratic = np.abs(a) > 1e-12 * (np.abs(b) + np.abs(c) + 1e-300)
        s1 = np.where(quadratic, (-b + root) / (2.0 * a), -c / b)
        s2 = np.where(quadratic, (-b - root) / (2.0 * a), np.nan)
    for s in (s1, s2):
        inside = np.isfinite(s) & (s > 0.0) & (s < 1.0) & (disc >= 0.0)
        s = np.where(inside, s, 0.0)
        value = np.abs(y0 + s * (d0 + s * (c2 + s * c3)))
        out = np.where(inside, np.maximum(out, value), out)
    return out


def _hermite_coefficients(ends: list[tuple[FloatArray, FloatArray]]) -> list[FloatArray]:
    """Monomial coefficients in ``s`` of the cubic (values and rates) or quintic (and
    accelerations) Hermite interpolant on [0, 1]; derivatives scaled to the interval."""
    (y0, y1), (d0, d1) = ends[0], ends[1]
    delta = y1 - y0
    if len(ends) == 2:
        return [y0, d0, 3.0 * delta - 2.0 * d0 - d1, d0 + d1 - 2.0 * delta]
    q0, q1 = ends[2]
    return [
        y0,
        d0,
        0.5 * q0,
        10.0 * delta - 6.0 * d0 - 4.0 * d1 - 1.5 * q0 + 0.5 * q1,
        -15.0 * delta + 8.0 * d0 + 7.0 * d1 + 1.5 * q0 - q1,
        6.0 * delta - 3.0 * d0 - 3.0 * d1 - 0.5 * q0 + 0.5 * q1,
    ]


#: Relative error of a peak that :func:`peak_step` aims at (the stated accuracy of spinbeam's
#: peaks is 1e-4 of the peak; the sampling gets a fifth of it, the integration the rest).
PEAK_TOLERANCE = 2e-5


def peak_error(values: Mapping[str, float], reference: Mapping[str, float], drive: str) -> float:
    """The relative error of a run's peaks against a reference run's: what
    ``simulation.accuracy`` asks for and its measured table was made with.

    The larger of (a) the errors of the peak |w(L)| during and after the maneuver, relative to
    the reference's overall peak (the residual after a torque slew can be a hundredth of the
    peak, and its error counts against the response a user sees), and (b) the error of the
    hub's peak relative to itself: the hub torque under the velocity drive, the hub rate
    under the torque drive. ``values`` and ``reference`` are run summaries; NaN when the
    reference defines none of them.

    Examples
    --------
    >>> ref = {"peak_tip_deflection_during": 1.0, "peak_tip_deflection_after": 0.01,
    ...        "peak_hub_torque": 2.0}
    >>> got = {"peak_tip_deflection_during": 1.001, "peak_tip_deflection_after": 0.011,
    ...        "peak_hub_torque": 2.0}
    >>> round(peak_error(got, ref, "velocity"), 6)
    0.001
    """
    during, after = "peak_tip_deflection_during", "peak_tip_deflection_after"
    hub = "peak_hub_torque" if drive == "velocity" else "peak_theta_dot"
    errors = []
    tips = [abs(reference.get(k, math.nan)) for k in (during, after)]
    scale = max((v for v in tips if math.isfinite(v)), default=math.nan)
    for key in (during, after):
        a, b = values.get(key, math.nan), reference.get(key, math.nan)
        if math.isfinite(a) and math.isfinite(b) and scale > 0.0:
            errors.append(abs(a - b) / scale)
    a, b = values.get(hub, math.nan), reference.get(hub, math.nan)
    if math.isfinite(a) and math.isfinite(b) and b != 0.0:
        errors.append(abs(a - b) / abs(b))
    return max(errors) if errors else math.nan


def peak_step(
    omega: FloatArray, amplitude: FloatArray, peak_value: float, tol: float = PEAK_TOLERANCE
) -> float:
    """The output step at which the quintic Hermite peak (:func:`quintic_peak`) of a
    response whose modes of frequencies ``omega`` (rad/s) ring with tip amplitudes
    ``amplitude`` is within ``tol`` of ``peak_value``. A mode moves the peak by at most twice
    its amplitude whatever the step: the smallest modes, whose doubled amplitudes add up to
    half of ``tol·peak`` at most, need no resolving; each of the ``m`` others keeps its share
    ``a_k (ω_k h)⁶/46080`` below ``tol·peak/(2m)``. ``inf`` if nothing rings."""
    omega = np.asarray(omega, dtype=float)
    amplitude = np.asarray(amplitude, dtype=float)
    budget = 0.5 * tol * peak_value
    ok = (omega > 0.0) & np.isfinite(amplitude) & (amplitude > 0.0)
    if not np.any(ok) or not peak_value > 0.0:
        return math.inf
    omega, amplitude = omega[ok], amplitude[ok]
    order = np.argsort(amplitude)
    negligible = np.cumsum(2.0 * amplitude[order]) <= budget
    keep = order[~negligible]
    if keep.size == 0:
        return math.inf
    share = budget / keep.size
    steps = (46080.0 * share / amplitude[keep]) ** (1.0 / 6.0) / omega[keep]
    return float(np.min(steps))


@dataclass(frozen=True)
class ResidualMode:
    """One mode of the residual vibration: its frequency and its tip amplitude."""

    mode: int  # 1 = first elastic mode of the system after the maneuver
    frequency_rad_s: float
    tip_amplitude: float  # m

    @property
    def frequency_hz(self) -> float:
        return self.frequency_rad_s / (2.0 * math.pi)


def residual_modes(
    omega: FloatArray,
    rigid: NDArray[np.bool_],
    x: FloatArray,
    v: FloatArray,
    tip_row: FloatArray,
    count: int = 3,
) -> list[ResidualMode]:
    """The ``count`` elastic modes with the largest tip amplitude, largest first.

    ``x``, ``v`` are the modal displacements and velocities after the maneuver (mass-normalised
    modes of frequencies ``omega``); ``tip_row`` is the tip deflection in those coordinates.
    """
    elastic = np.flatnonzero(~rigid & (omega > 0.0))
    if elastic.size == 0:
        return []
    w = omega[elastic]
    amplitude = np.abs(tip_row[elastic]) * np.sqrt(x[elastic] ** 2 + (v[elastic] / w) ** 2)
    order = np.argsort(-amplitude, kind="stable")[:count]
    return [
        ResidualMode(
            int(elastic[i] - np.sum(rigid[: elastic[i]]) + 1), float(w[i]), float(amplitude[i])
        )
        for i in order
        if amplitude[i] > 0.0
    ]
