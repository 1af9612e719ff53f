"""Matplotlib plots. Every function takes ``ax=`` (a new figure if omitted) and returns it.

matplotlib is imported only when a plot is drawn.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spinbeam.core.errors import ConfigError
from spinbeam.core.signals import SIGNALS
from spinbeam.core.version import __version__
from spinbeam.outputs.io import atomic_write

if TYPE_CHECKING:
    import matplotlib.axes
    import matplotlib.figure

    from spinbeam.analyses.modal import CampbellResult
    from spinbeam.inputs.maneuvers import Maneuver
    from spinbeam.outputs.results import SimulationResult

__all__ = [
    "Trace",
    "figure",
    "mark_maneuver_end",
    "new_axes",
    "plot_campbell",
    "plot_comparison",
    "plot_comparison_panels",
    "plot_profile",
    "plot_shapes",
    "plot_signal",
    "save_figure",
    "thin",
]

#: Pixel columns per inch of figure width that :func:`thin` keeps a minimum and a maximum
#: for (a 300 dpi image; the default figures are saved at 130-150 dpi).
THIN_PER_INCH = 300


def thin(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` reduced to what ``columns`` pixel columns can show: in each of
    ``columns`` equal runs of samples, the first sample, the smallest and the largest, in time
    order (every peak and trough is kept, so the drawn envelope is the data's). Arrays of up
    to ``4 columns`` samples, and any with a non-finite value, are returned as they are.

    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 100_001)
    >>> ts, ys = thin(t, np.sin(40.0 * t), 500)
    >>> ts.size <= 1500, float(ys.max()) == float(np.sin(40.0 * t).max())
    (True, True)
    """
    n = y.size
    if n <= 4 * columns or t.size != n or not np.all(np.isfinite(y)):
        return t, y
    edges = np.linspace(0, n, columns + 1).astype(np.intp)
    starts = edges[:-1]
    lows = np.minimum.reduceat(y, starts)
    highs = np.maximum.reduceat(y, starts)
    keep = np.zeros(n, dtype=bool)
    keep[starts] = True
    keep[-1] = True
    # the index of each run's minimum and maximum: the first sample equal to it in the run
    run = np.repeat(np.arange(columns), np.diff(edges))
    for extreme in (lows, highs):
        hit = np.flatnonzero(y == extreme[run])
        first = np.unique(run[hit], return_index=True)[1]
        keep[hit[first]] = True
    return t[keep], y[keep]


def _columns(ax: Any) -> int:
    """The pixel columns of ``ax``'s figure at :data:`THIN_PER_INCH`."""
    return max(int(ax.figure.get_figwidth() * THIN_PER_INCH), 100)


def _line(ax: Any, t: np.ndarray, y: np.ndarray, **kwargs: Any) -> Any:
    """``ax.plot(t, y)`` with the data thinned to the figure's resolution."""
    return ax.plot(*thin(np.asarray(t), np.asarray(y), _columns(ax)), **kwargs)


def _scale(signal: str) -> tuple[float, str]:
    s = SIGNALS[signal]
    return s.display if s.display is not None else (1.0, s.unit)


def new_axes(ax: matplotlib.axes.Axes | None) -> matplotlib.axes.Axes:
    """``ax``, or the axes of a new pyplot figure when ``ax`` is None."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt  # optional (matplotlib is imported only to draw)

    return plt.subplots(figsize=(6.4, 3.6), layout="constrained")[1]


def figure(
    width: float = 6.4, height: float = 3.6
) -> tuple[matplotlib.figure.Figure, matplotlib.axes.Axes]:
    """A stand-alone figure (no pyplot state; for scripts that save files)."""
    from matplotlib.figure import Figure  # optional

    fig = Figure(figsize=(width, height), layout="constrained")
    return fig, fig.subplots()


def image_metadata(fmt: str, provenance: Mapping[str, Any] | None) -> dict[str, str]:
    """Matplotlib ``savefig`` metadata carrying the spinbeam version and ``provenance``
    (JSON): PNG ``Software``/``Description``, PDF ``Creator``/``Subject``, SVG
    ``Creator``/``Description``."""
    software = f"spinbeam {__version__}"
    text = json.dumps(dict(provenance), sort_keys=True, default=str) if provenance else ""
    if fmt == "png":
        return {"Software": software, **({"Description": text} if text else {})}
    if fmt == "pdf":
        return {"Creator": software, **({"Subject": text} if text else {})}
    if fmt == "svg":
        return {"Creator": software, **({"Description": text} if text else {})}
    return {}


def save_figure(
    fig: matplotlib.figure.Figure,
    path: str | Path,
    dpi: int = 130,
    provenance: Mapping[str, Any] | None = None,
) -> Path:
    """Save ``fig`` atomically; the format follows the file's suffix (png, pdf, svg). The
    image's metadata records the spinbeam version and ``provenance``
    (:func:`spinbeam.outputs.provenance.record`)."""
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower() or "png"
    meta = image_metadata(fmt, provenance)
    return atomic_write(
        target, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, metadata=meta or None)
    )


def _ylabel(signal: str) -> str:
    _factor, unit = _scale(signal)
    return f"{SIGNALS[signal].label} ({unit})"


def plot_signal(
    result: SimulationResult,
    signal: str = "tip_deflection",
    ax: matplotlib.axes.Axes | None = None,
    **kwargs: Any,
) -> matplotlib.axes.Axes:
    """One named signal of a result against time."""
    if signal not in result.signals:
        raise ConfigError("signal", "one of " + ", ".join(result.signals), signal)
    ax = new_axes(ax)
    factor = _scale(signal)[0]
    _line(ax, result.t, np.asarray(result.signals[signal]) * factor, **kwargs)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(_ylabel(signal))
    end = result.maneuver_end
    if end is not None and result.t.size and end < result.t[-1]:
        ax.axvline(end, color="0.6", lw=0.8, ls=":")
    ax.grid(True, lw=0.3)
    return ax


def plot_comparison(
    results: Mapping[str, SimulationResult],
    signal: str = "tip_deflection",
    ax: matplotlib.axes.Axes | None = None,
) -> matplotlib.axes.Axes:
    """The same signal from several results, labelled by the mapping's keys."""
    ax = new_axes(ax)
    styles = [
        {"color": "C0", "lw": 1.6},
        {"color": "C3", "lw": 1.0},
        {"color": "C2", "lw": 1.0, "ls": "--"},
        {"color": "C1", "lw": 1.0, "ls": "-."},
    ]
    for k, (label, result) in enumerate(results.items()):
        plot_signal(result, signal, ax=ax, label=label, **styles[k % len(styles)])
    ax.legend(loc="best", fontsize="small")
    return ax


def mark_maneuver_end(ax: matplotlib.axes.Axes, end: float | None, label: bool = True) -> None:
    """A dotted line at the maneuver's end t_c, labelled ``t_c`` at the top."""
    if end is None:
        return
    ax.axvline(end, color="0.45", lw=0.8, ls=":")
    if label:
        ax.annotate(
            "t_c", (end, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -11),
            textcoords="offset points", fontsize="small", color="0.35",
        )  # fmt: skip


@dataclass(frozen=True)
class Trace:
    """One signal of one run, as a plot needs it (plain arrays: it pickles cheaply, so that
    figures can be drawn in other processes): times, values (SI), the maneuver's end, and
    the frequency of the mode that rings most after it (rad/s; NaN if none)."""

    t: np.ndarray
    values: np.ndarray
    maneuver_end: float | None = None
    ringing: float = float("nan")

    @classmethod
    def of(cls, result: SimulationResult, signal: str) -> Trace:
        """The trace of ``signal`` in ``result``."""
        modes = result.residual(1)
        return cls(
            np.asarray(result.t),
            np.asarray(result.signals[signal]),
            result.maneuver_end,
            modes[0].frequency_rad_s if modes else float("nan"),
        )


def plot_comparison_panels(
    results: Mapping[str, SimulationResult | Trace],
    signal: str = "tip_deflection",
    fig: matplotlib.figure.Figure | None = None,
    *,
    t_max: float | None = None,
) -> list[matplotlib.axes.Axes]:
    """Two results compared so that their difference shows: the signal (top), the
    difference second − first (middle), and the residual after the maneuver zoomed to its
    own scale (bottom). The maneuver's end t_c is marked and labelled; the legend sits
    above the panels, off the data. ``results`` are results or their :class:`Trace` of
    ``signal``. Returns the three axes."""
    from matplotlib.figure import Figure  # optional

    if fig is None:
        fig = Figure(figsize=(6.4, 6.4), layout="constrained")
    traces = {k: v if isinstance(v, Trace) else Trace.of(v, signal) for k, v in results.items()}
    top, middle, bottom = fig.subplots(3, 1, gridspec_kw={"height_ratios": [2.0, 1.2, 1.2]})
    factor, unit = _scale(signal)
    labels = list(traces)
    first = traces[labels[0]]
    end = first.maneuver_end
    styles = [{"color": "C0", "lw": 1.6}, {"color": "C3", "lw": 1.0, "ls": "--"}]
    span = t_max if t_max is not None else (float(first.t[-1]) if first.t.size else 1.0)
    for k, label in enumerate(labels):
        r = traces[label]
        _line(top, r.t, r.values * factor, label=label, **styles[k % 2])
    top.set_ylabel(_ylabel(signal))
    if len(labels) > 1:
        other = traces[labels[1]]
        n = min(first.t.size, other.t.size)
        diff = other.values[:n] - first.values[:n]
        _line(middle, first.t[:n], diff * factor, color="k", lw=0.9)
        middle.set_ylabel(f"{labels[1]} − {labels[0]}\n({unit})", fontsize="small")
    after = first.t > (end if end is not None else 0.0)
    for k, label in enumerate(labels):
        r = traces[label]
        mask = r.t > (end if end is not None else 0.0)
        _line(bottom, r.t[mask], r.values[mask] * factor, **styles[k % 2])
    bottom.set_xlabel("time (s)")
    for ax in (top, middle, bottom):
        ax.set_xlim(0.0, span)
        ax.grid(True, lw=0.3)
        mark_maneuver_end(ax, end, label=ax is top)
    if np.any(after):  # eight periods of the mode that rings most
        start = float(first.t[after][0])
        ringing = first.ringing
        window = 16.0 * np.pi / ringing if np.isfinite(ringing) else span - start
        stop = min(span, start + window)
        bottom.set_xlim(start, stop)
        shown = (first.t >= start) & (first.t <= stop)
        values = [np.abs(r.values[(r.t >= start) & (r.t <= stop)]) for r in traces.values()]
        peak = max((float(v.max()) for v in values if v.size), default=0.0) * factor
        if peak > 0.0 and np.any(shown):
            bottom.set_ylim(-1.15 * peak, 1.15 * peak)
        bottom.set_ylabel(f"after t_c, zoom ({unit})", fontsize="small")
    fig.legend(*top.get_legend_handles_labels(), loc="outside lower center", ncols=len(labels),
               fontsize="small", frameon=False)  # fmt: skip
    return [top, middle, bottom]


def plot_profile(
    maneuver: Maneuver,
    t: np.ndarray,
    quantity: str = "theta_dot",
    ax: matplotlib.axes.Axes | None = None,
    **kwargs: Any,
) -> matplotlib.axes.Axes:
    """A maneuver's prescribed ``theta``, ``theta_dot`` or ``theta_ddot`` against time."""
    ax = new_axes(ax)
    index = {"theta": 0, "theta_dot": 1, "theta_ddot": 2}[quantity]
    _line(ax, t, maneuver.kinematics(t)[index], **kwargs)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(_ylabel(quantity))
    ax.grid(True, lw=0.3)
    return ax


#: Units of the Campbell diagram's axes: name → factor from rad/s.
RATE_UNITS = {"rad/s": 1.0, "Hz": 1.0 / (2.0 * np.pi), "rpm": 60.0 / (2.0 * np.pi)}


def plot_campbell(
    result: CampbellResult,
    ax: matplotlib.axes.Axes | None = None,
    *,
    hz: bool = False,
    units: str | None = None,
    rigid: bool = False,
    orders: int = 4,
    **kwargs: Any,
) -> matplotlib.axes.Axes:
    """Campbell (fan) diagram: tracked branches against spin rate, the lines ``ω = kΩ``
    (k = 1 … ``orders``) labelled ``1×``, ``2×``, …, and their crossings with the branches
    marked (:meth:`CampbellResult.crossings` lists them). Both axes in ``units`` (``rad/s``,
    ``Hz`` or ``rpm``; ``hz=True`` is ``units="Hz"``). Unstable stretches are left blank."""
    unit = units or ("Hz" if hz else "rad/s")
    if unit not in RATE_UNITS:
        raise ConfigError("units", "one of " + ", ".join(RATE_UNITS), unit)
    scale = RATE_UNITS[unit]
    ax = new_axes(ax)
    number = 0
    rates = result.spin_rates * scale
    for k, kind in enumerate(result.kinds):
        if kind == "rigid" and not rigid:
            continue
        number += kind == "elastic"
        label = f"mode {number}" if kind == "elastic" else "rigid"
        ax.plot(rates, result.frequencies[:, k] * scale, label=label, **kwargs)
    top = float(np.nanmax(result.frequencies)) * scale
    for mult in range(1, orders + 1):
        line = mult * rates
        inside = line <= top
        ax.plot(rates, np.where(inside, line, np.nan), color="0.6", lw=0.6, ls=":")
        if np.any(inside) and rates[-1] > rates[0]:
            j = int(np.flatnonzero(inside)[-1])
            ax.annotate(f"{mult}×", (rates[j], line[j]), fontsize="x-small", color="0.4",
                        xytext=(2, 2), textcoords="offset points")  # fmt: skip
    for c in result.crossings(orders):
        ax.plot(c["spin_rate"] * scale, c["frequency"] * scale, "o", ms=4, mfc="none",
                color="k")  # fmt: skip
    ax.set_xlabel(f"spin rate Ω ({unit})")
    ax.set_ylabel(f"natural frequency ({unit})")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_shapes(
    x: np.ndarray,
    w: np.ndarray,
    labels: list[str],
    ax: matplotlib.axes.Axes | None = None,
) -> matplotlib.axes.Axes:
    """Mode shapes ``w`` (one row per mode, scaled to max ``|w|`` = 1) along ``x`` (m)."""
    ax = new_axes(ax)
    for row, label in zip(w, labels, strict=True):
        ax.plot(x, row, label=label)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("x along the beam (m)")
    ax.set_ylabel("deflection w / max |w|")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize="small")
    return ax
