"""Result objects: named signals, tables, plots and files.

:class:`SimulationResult` holds every output signal of :mod:`spinbeam.core.signals` as a numpy
array named as the registry names it (``result.tip_deflection``, not ``y[3]``), the elastic
coordinates for the deformed shape, and how the run ended (``status``, ``message``,
``warnings``).
"""

from __future__ import annotations

import json
import math
import zipfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.errors import ConfigError, SpinbeamError
from spinbeam.core.registry import VARIANTS
from spinbeam.core.signals import SIGNALS
from spinbeam.inputs.config import case_to_dict, load_config, path_keys
from spinbeam.outputs.animation import animate
from spinbeam.outputs.io import atomic_write, write_csv
from spinbeam.outputs.plotting import plot_signal
from spinbeam.outputs.provenance import record, to_json
from spinbeam.outputs.summary import SUMMARIES, peak
from spinbeam.physics.residual import Residual, ResidualMode, residual_vibration

if TYPE_CHECKING:
    import matplotlib.axes
    import pandas

    from spinbeam.discretisation.matrices import RitzMatrices
    from spinbeam.inputs.case import Case

__all__ = ["COLUMNS", "LABELS", "UNITS", "SimulationResult", "load_result"]

FloatArray = NDArray[np.float64]

#: Columns of :meth:`SimulationResult.to_csv` of a plain run, in order (``t`` and the
#: built-in signals; a run may add more, see :meth:`SimulationResult.columns`).
COLUMNS = ("t", *SIGNALS)


class _SignalField(Mapping[str, str]):
    """Column name → one field of its signal, read from the registry when asked (so a
    signal a plug-in registers after import has its unit and label too)."""

    def __init__(self, attribute: str, time: str) -> None:
        self._attribute, self._time = attribute, time

    def __getitem__(self, name: str) -> str:
        if name == "t":
            return self._time
        return str(getattr(SIGNALS[name], self._attribute))

    def __iter__(self) -> Iterator[str]:
        return iter(("t", *SIGNALS))

    def __len__(self) -> int:
        return 1 + len(SIGNALS)


#: SI unit of each column (``t`` and every registered signal).
UNITS: Mapping[str, str] = _SignalField("unit", "s")

#: Axis label of each column.
LABELS: Mapping[str, str] = _SignalField("label", "time")


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The outcome of :func:`spinbeam.run`.

    Every signal is an attribute (``result.tip_deflection``; SI units, see
    :mod:`spinbeam.core.signals`).

    Parameters
    ----------
    t
        The output times (s).
    signals
        Signal name → array over ``t``, in registry order. From :func:`spinbeam.run` a
        :class:`~spinbeam.core.signals.LazySignals`: each signal is computed when first
        read (a script that reads the tip deflection does not pay for the energy), all of
        them when iterated or saved.
    coordinates, coordinate_rates
        Elastic coordinates ``e(t)`` and ``ė(t)``, shape ``(len(t), N)``.
    case
        The case that was run (``None`` only for a result built by hand).
    matrices
        The Ritz matrices it was integrated with.
    status
        ``"ok"``, ``"diverged"`` or ``"failed"``; if not ``"ok"`` the arrays stop where the
        integration stopped and ``message`` says when and why.
    message
        Why the run stopped early (empty when ``"ok"``).
    warnings
        Messages about the validity of the result (e.g. small-deflection range exceeded).
    stats
        Integrator statistics (steps, wall time, …).
    linear_modes
        The modes of the linear model the run was integrated in (reused by
        :meth:`residual`).
    refined
        Summary values and signal peaks from a finer sampling than the outputs (see
        :meth:`refined_at`); ``None``: the outputs resolve the response.
    check_report
        :func:`spinbeam.check`'s report, when the run was asked to check itself.
    vibration
        The residual vibration (:meth:`residual_vibration`), made with the run.
    """

    t: FloatArray
    signals: Mapping[str, FloatArray]
    coordinates: FloatArray
    coordinate_rates: FloatArray
    case: Case | None = None
    matrices: RitzMatrices | None = field(default=None, repr=False)
    status: str = "ok"
    message: str = ""
    warnings: tuple[str, ...] = ()
    stats: dict[str, Any] = field(default_factory=dict)
    linear_modes: Any = field(default=None, repr=False)
    refined: dict[str, Any] | None = field(default=None, repr=False)
    check_report: Any = field(default=None, repr=False)
    vibration: Residual | None = field(default=None, repr=False)

    def __getattr__(self, name: str) -> FloatArray:
        signals = self.__dict__.get("signals")
        if signals is not None and name in signals:
            return signals[name]
        raise AttributeError(f"'SimulationResult' has no attribute or signal {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self.__dict__.get("signals", {})))

    # ------------------------------------------------------------------ access
    @property
    def ok(self) -> bool:
        """True when the integration reached ``t_end``."""
        return self.status == "ok"

    def columns(self) -> dict[str, FloatArray]:
        """``t`` and every signal, in column order."""
        return {"t": self.t, **self.signals}

    def _stations(self, x: ArrayLike | None) -> FloatArray:
        """Points along the beam, checked to lie on it (51 from root to tip by default)."""
        if self.matrices is None:
            raise ConfigError("result", "a result with its Ritz matrices (this one has none)")
        length = self.matrices.beam.length
        if x is None:
            return np.linspace(0.0, length, 51)
        try:
            xs = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError("x", f"points along the beam, 0 to {length:g} m", x) from None
        if xs.ndim > 1 or not np.all(np.isfinite(xs)) or np.any((xs < 0.0) | (xs > length)):
            raise ConfigError(
                "x", f"points along the beam, 0 to {length:g} m (no extrapolation)", x
            )
        return np.atleast_1d(xs)

    def deflection(self, x: ArrayLike | None = None) -> FloatArray:
        """Deformed shape ``w(x, t)``, shape ``(len(t), len(x))``; ``x`` (m, from 0 at the
        root to L at the tip) defaults to 51 points from root to tip.

        Parameters
        ----------
        x
            Stations along the beam (m, 0 at the root, L at the tip); default 51 from root to tip.
        """
        return self.matrices.deflection(self._stations(x), self.coordinates)  # type: ignore[union-attr]

    def section_rotation(self, x: ArrayLike | None = None) -> FloatArray:
        """Section rotation ``ψ(x, t)``, shape ``(len(t), len(x))`` (``x`` as for
        :meth:`deflection`).

        Parameters
        ----------
        x
            Stations along the beam (m), as for :meth:`deflection`.
        """
        return self.matrices.rotation(self._stations(x), self.coordinates)  # type: ignore[union-attr]

    # ------------------------------------------------------------------ summaries
    @property
    def maneuver_end(self) -> float | None:
        """End of the forced phase of the maneuver (s), if it has one."""
        if self.case is None or self.case.maneuver is None:
            return None
        return self.case.maneuver.active_until

    def rate(self, name: str) -> FloatArray | None:
        """The rate of change of a signal linear in the beam's coordinates (its row times
        ``ė``), at the outputs; ``None`` for any other signal.

        Parameters
        ----------
        name
            A signal's name.
        """
        if self.matrices is None or name not in self.matrices.rows or name not in self.signals:
            return None
        rates = self.coordinate_rates
        if rates.shape != (self.t.size, self.matrices.rows[name].size):
            return None
        return np.asarray(rates @ self.matrices.rows[name])

    def peaks(self, names: Sequence[str] | None = None) -> dict[str, float]:
        """The peak ``|value|`` of every signal (or of ``names``), refined between samples:
        by the Hermite interpolant for a signal whose rate is known (see :meth:`rate`; the
        tip deflection's with its acceleration too), taken from a finer sampling when the
        outputs are too coarse to resolve the response.

        Parameters
        ----------
        names
            The signals (default: every signal of the result).
        """
        wanted = list(self.signals) if names is None else [n for n in names if n in self.signals]
        if self.refined is not None:
            return {n: self.refined[f"peak:{n}"] for n in wanted if f"peak:{n}" in self.refined}
        span = (float(self.t[0]), float(self.t[-1])) if self.t.size else None
        out = {
            name: peak(self.t, self.signals[name], rate=self.rate(name), window=span)
            for name in wanted
        }
        if "tip_acceleration" in self.signals and "tip_deflection" in out:
            out["tip_deflection"] = peak(
                self.t,
                self.signals["tip_deflection"],
                rate=self.rate("tip_deflection"),
                acceleration=self.signals["tip_acceleration"],
                window=span,
            )
        return out

    def subset(self, index: NDArray[np.intp]) -> SimulationResult:
        """This result at the output times ``index`` only.

        Parameters
        ----------
        index
            Indices of the output times kept.
        """
        index = index[index < self.t.size]
        return replace(
            self,
            t=self.t[index],
            signals={k: v[index] for k, v in self.signals.items()},
            coordinates=self.coordinates[index],
            coordinate_rates=self.coordinate_rates[index],
        )

    def refined_at(self, index: NDArray[np.intp], note: str) -> SimulationResult:
        """This result (computed at more times than the outputs) at the outputs ``index``,
        keeping the summary and peaks of all its times.

        Parameters
        ----------
        index
            Indices of the output times kept.
        note
            A warning to keep with the result (empty: none).
        """
        refined: dict[str, Any] = self.peak_summary()
        refined.update({f"peak:{k}": v for k, v in self.peaks().items()})
        return replace(
            self.subset(index),
            warnings=(*self.warnings, note) if note else self.warnings,
            refined=refined,
        )

    def summary(self) -> dict[str, Any]:
        """Every value of :data:`spinbeam.outputs.summary.SUMMARIES` (peak ``|w_L|`` overall, during
        and after the maneuver, the peak hub rate, the frequency of the mode that rings most
        at the tip after the maneuver (:meth:`residual`), the peak root moment and hub
        torque, ...) and the run's ``status`` (a summary of a diverged run is of the part
        computed). Peaks are refined between samples (:func:`spinbeam.outputs.summary.peak`), or
        taken from a finer sampling when the outputs do not resolve the response.
        """
        out: dict[str, Any] = {name: entry.compute(self) for name, entry in SUMMARIES.items()}
        out["status"] = self.status
        return out

    def peak_summary(self) -> dict[str, float]:
        """The peaks of the tip deflection and hub rate and the residual frequency (the
        values the built-in summaries read; computed once per result)."""
        cached = self.__dict__.get("_peak_summary")
        if cached is None:
            cached = self._peak_summary()
            object.__setattr__(self, "_peak_summary", cached)
        return dict(cached)

    def _peak_summary(self) -> dict[str, float]:
        if self.refined is not None:
            return {k: v for k, v in self.refined.items() if not k.startswith("peak:")}
        end = self.maneuver_end
        w = self.tip_deflection
        wd = self.rate("tip_deflection")
        wdd = self.signals.get("tip_acceleration")
        t = self.t
        last = float(t[-1]) if t.size else 0.0
        during = (0.0, end if end is not None else last)
        # the after window starts at the maneuver's end, where |w| may be largest; it is
        # empty if the run ended before
        after = (end, last) if end is not None and end < last else (math.inf, math.inf)
        modes = self.residual(1)
        freq = modes[0].frequency_rad_s if modes else math.nan
        peak_during = peak(t, w, rate=wd, acceleration=wdd, window=during)
        peak_after = peak(t, w, rate=wd, acceleration=wdd, window=after)
        overall = max(peak_during, peak_after) if math.isfinite(peak_after) else peak_during
        return {
            "peak_tip_deflection": overall,
            "peak_tip_deflection_during": peak_during,
            "peak_tip_deflection_after": peak_after,
            "peak_theta_dot": float(np.max(np.abs(self.theta_dot))) if w.size else math.nan,
            "residual_frequency_rad_s": freq,
            "residual_frequency_hz": freq / (2.0 * math.pi),
        }

    def residual(self, count: int = 3) -> list[ResidualMode]:
        """The beam's modes that ring after the maneuver, largest tip amplitude first (at most
        ``count``): :attr:`Residual.beam <spinbeam.physics.residual.Residual.beam>` of
        :meth:`residual_vibration`. Empty if the maneuver never ends, the run stopped before,
        or the amplitudes are not defined (:attr:`~spinbeam.physics.residual.Residual.note`).

        Parameters
        ----------
        count
            At most this many modes.
        """
        return self.residual_vibration().largest(count)

    def residual_vibration(self) -> Residual:
        """The residual vibration after the maneuver, mode by mode: the beam's modes, the
        hub's closed-loop modes apart, the static tip deflection (see
        :mod:`spinbeam.physics.residual`). Computed with the run; rebuilt from the case for a result
        read back from a file."""
        if self.vibration is not None:
            return self.vibration
        if self.case is None or self.matrices is None:
            return Residual(note="the result keeps no case to rebuild its equations from")
        variant = VARIANTS.get(self.case.model.variant)
        eom = variant.equations(self.case, matrices=self.matrices)
        w = self.signals.get("tip_deflection")
        end = self.maneuver_end
        after = (
            float(np.max(np.abs(w[self.t >= end])))
            if w is not None and end is not None and np.any(self.t >= end)
            else math.nan
        )
        largest = float(np.max(np.abs(w))) if w is not None and w.size else math.nan
        vibration = residual_vibration(
            self.case, eom, self.t, self.theta, self.theta_dot, self.coordinates,
            self.coordinate_rates, peak_after=after, largest=largest,
        )  # fmt: skip
        object.__setattr__(self, "vibration", vibration)
        return vibration

    def residual_lines(self, count: int = 3) -> list[str]:
        """The residual vibration in words (beam modes, hub modes apart, the static
        deflection), for the command line and reports; amplitudes to three digits.

        Parameters
        ----------
        count
            At most this many modes.
        """
        vibration = self.residual_vibration()
        if vibration.note and not vibration.beam:
            return [f"residual vibration after the maneuver: not given ({vibration.note})"]
        if not vibration.beam and not vibration.hub:
            return []
        lines = []
        if vibration.beam:
            lines.append(
                "residual vibration after the maneuver, beam modes (tip amplitude): "
                + "; ".join(_mode_text(r, vibration.uncertainty) for r in vibration.beam[:count])
            )
        if vibration.hub:
            lines.append(
                "the hub's closed-loop mode"
                + ("s" if len(vibration.hub) > 1 else "")
                + ": "
                + "; ".join(_mode_text(r, vibration.uncertainty, hub=True) for r in vibration.hub)
            )
        if vibration.static_tip:
            lines.append(f"about a static tip deflection of {1e3 * vibration.static_tip:.3g} mm")
        return lines

    # ------------------------------------------------------------------ output
    def provenance(self) -> dict[str, Any]:
        """What made this result: version, resolved configuration, status
        (:func:`spinbeam.outputs.provenance.record`)."""
        return record(
            self.case,
            what="spinbeam time histories (SI units)",
            status=self.status,
            message=self.message,
            units={name: UNITS.get(name, "") for name in self.columns()},
        )  # fmt: skip

    def to_csv(self, path: str | Path) -> Path:
        """Write :meth:`columns` with a header row, and the provenance (version, resolved
        configuration, units) to the sidecar ``PATH.json``; the files appear only when
        complete.

        Parameters
        ----------
        path
            The CSV file (its provenance sidecar is written beside it).
        """
        return write_csv(path, self.columns(), provenance=self.provenance())

    def to_dataframe(self) -> pandas.DataFrame:
        """The columns as a :class:`pandas.DataFrame` indexed by ``t`` (needs pandas)."""
        try:
            import pandas as pd  # optional
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("to_dataframe needs pandas: pip install 'spinbeam[pandas]'") from None
        frame = pd.DataFrame(self.columns()).set_index("t")
        frame.attrs["units"] = {name: UNITS.get(name, "") for name in self.columns()}
        frame.attrs["provenance"] = self.provenance()
        return frame

    def to_xarray(self) -> Any:
        """The signals as an :class:`xarray.Dataset` over ``t``, with ``units`` and
        ``long_name`` attributes and the provenance as dataset attributes (needs xarray)."""
        try:
            import xarray as xr  # optional
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("to_xarray needs xarray: pip install 'spinbeam[sweep]'") from None
        info = self.provenance()
        data = {
            name: xr.Variable(("t",), value, attrs={"units": UNITS.get(name, ""),
                                                   "long_name": LABELS.get(name, name)})
            for name, value in self.signals.items()
        }  # fmt: skip
        attrs = {
            "spinbeam_version": info["spinbeam_version"],
            "config": to_json(info.get("config", {})),
            "status": self.status,
            "message": self.message,
        }
        return xr.Dataset(data, coords={"t": ("t", self.t, {"units": "s"})}, attrs=attrs)

    # ------------------------------------------------------------------ display
    def _headline(self) -> tuple[str, list[tuple[str, str]]]:
        case = self.case
        name = (case.name if case is not None else "") or "case"
        what = ""
        if case is not None:
            m = case.model
            what = f"variant {m.variant}, {m.drive} drive, {m.terms} {m.trial_functions} terms"
        end = float(self.t[-1]) if self.t.size else 0.0
        head = f"{name}: {what}; {self.status}, {self.t.size} outputs to t = {end:.6g} s"
        rows: list[tuple[str, str]] = []
        if self.t.size and "tip_deflection" in self.signals:
            s = self.summary()
            rows.append(
                ("peak |w(L)|", f"{1e3 * s['peak_tip_deflection']:.5g} mm (during "
                 f"{1e3 * s['peak_tip_deflection_during']:.5g}, after "
                 f"{1e3 * s['peak_tip_deflection_after']:.5g})")
            )  # fmt: skip
            rows.append(("peak θ̇", f"{s['peak_theta_dot']:.5g} rad/s"))
            vibration = self.residual_vibration()
            if vibration.beam:
                rows.append(
                    (
                        "residual modes",
                        "; ".join(_mode_text(r, vibration.uncertainty) for r in vibration.beam[:3]),
                    )
                )
            if vibration.hub:
                rows.append(
                    (
                        "hub modes",
                        "; ".join(
                            _mode_text(r, vibration.uncertainty, hub=True) for r in vibration.hub
                        ),
                    )
                )
            if vibration.note and not vibration.beam:
                rows.append(("residual modes", f"not given: {vibration.note}"))
        if self.message:
            rows.append(("message", self.message))
        return head, rows

    def __repr__(self) -> str:
        head, rows = self._headline()
        return "\n".join([f"<SimulationResult {head}>", *(f"  {k}: {v}" for k, v in rows)])

    def _repr_html_(self) -> str:
        import html  # start-up

        head, rows = self._headline()
        body = "".join(
            f"<tr><th style='text-align:left'>{html.escape(k)}</th><td style='text-align:left'>"
            f"{html.escape(v)}</td></tr>"
            for k, v in rows
        )
        return f"<div><b>SimulationResult</b> {html.escape(head)}<table>{body}</table></div>"

    def plot(
        self, signal: str = "tip_deflection", ax: matplotlib.axes.Axes | None = None, **kwargs: Any
    ) -> matplotlib.axes.Axes:
        """Plot one named signal against time; returns the axes.

        Parameters
        ----------
        signal
            The signal's name (default ``tip_deflection``).
        ax
            Axes to draw on (default: a new figure's).
        **kwargs
            Passed to :func:`spinbeam.outputs.plotting.plot_signal`.
        """
        return plot_signal(self, signal, ax=ax, **kwargs)

    def animate(self, path: str | Path, **options: Any) -> Path:
        """Write an animation of the hub and the deformed beam (``.gif``, or ``.mp4`` with
        ffmpeg); options as :func:`spinbeam.outputs.animation.animate` (``frame="inertial"``,
        ``scale=``, ``frames=``, ``fps=``, ``signals=``).

        Parameters
        ----------
        path
            The animation file (``.gif``, or ``.mp4`` with ffmpeg).
        **options
            As for :func:`spinbeam.outputs.animation.animate`.
        """
        return animate(self, path, **options)

    def save(self, path: str | Path) -> Path:
        """Save arrays and metadata to a ``.npz`` archive (see :func:`load_result`).

        Parameters
        ----------
        path
            The ``.npz`` archive.
        """
        meta = {
            "status": self.status,
            "message": self.message,
            "warnings": list(self.warnings),
            "stats": self.stats,
            "signals": list(self.signals),
            "case": case_to_dict(self.case, inline=True) if self.case is not None else None,
        }
        arrays = {f"signal:{name}": value for name, value in self.signals.items()}
        arrays["t"] = self.t
        arrays["coordinates"] = self.coordinates
        arrays["coordinate_rates"] = self.coordinate_rates

        def write(target: Path) -> None:
            with open(target, "wb") as handle:
                np.savez_compressed(
                    handle,
                    metadata=np.array(json.dumps(meta, default=str)),
                    provenance=np.array(to_json(self.provenance())),
                    **arrays,  # type: ignore[arg-type]
                )

        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        return atomic_write(path, write)


def _mode_text(r: ResidualMode, uncertainty: float, *, hub: bool = False) -> str:
    damped = f", ζ = {r.damping_ratio:.3g}" if r.damping_ratio > 5e-4 else ""
    what = "" if hub else f"mode {r.mode} at "
    return (
        f"{what}{r.frequency_rad_s:.5g} rad/s{damped}, {_amplitude(r.tip_amplitude, uncertainty)}"
    )


def _amplitude(value: float, uncertainty: float) -> str:
    """An amplitude (m) in mm with the digits its uncertainty allows (at most three)."""
    if uncertainty > 0.0 and value < uncertainty:
        return f"< {1e3 * uncertainty:.1g} mm"
    digits = 3
    if uncertainty > 0.0:
        digits = max(1, min(3, math.floor(math.log10(value / uncertainty))))
    return f"{1e3 * value:.{digits}g} mm"


def load_result(path: str | Path) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.save`.

    The case is rebuilt from the stored config (and the Ritz matrices re-assembled, so that
    :meth:`~SimulationResult.deflection` works) when it can be; a Python-callable maneuver
    cannot be stored, and a table file may have moved: then ``case`` is ``None`` and a line in
    ``warnings`` says why.

    Parameters
    ----------
    path
        A file written by :meth:`SimulationResult.save` (``.npz``).

    Returns
    -------
    SimulationResult
        The result, its signals and its case.
    """
    try:
        with np.load(Path(path), allow_pickle=False) as data:
            meta = json.loads(str(data["metadata"]))
            names = list(meta["signals"])
            signals = {name: np.asarray(data[f"signal:{name}"]) for name in names}
            t = np.asarray(data["t"])
            coordinates = np.asarray(data["coordinates"])
            rates = np.asarray(data["coordinate_rates"])
    except FileNotFoundError:
        raise ConfigError("path", "an existing result file (.npz)", str(path)) from None
    except (
        OSError,
        ValueError,
        KeyError,
        TypeError,
        EOFError,
        zipfile.BadZipFile,
        json.JSONDecodeError,
    ) as exc:
        raise ConfigError(
            "path", "a result file written by SimulationResult.save", f"{path}: {exc}"
        ) from None
    case = matrices = None
    notes = list(meta.get("warnings", []))
    named = path_keys(meta["case"]) if isinstance(meta.get("case"), dict) else []
    if named:  # a result file carries data only: it may not make spinbeam read a file
        notes.append(
            f"the case could not be rebuilt from the file: it names a file ({named[0]}), and "
            "a result file gives data only"
        )
    elif meta.get("case"):
        try:
            case = load_config(meta["case"])
            matrices = VARIANTS.get(case.model.variant).matrices(case)
        except SpinbeamError as exc:
            case = matrices = None
            notes.append(f"the case could not be rebuilt from the file: {exc}")
    return SimulationResult(
        t=t,
        signals=signals,
        coordinates=coordinates,
        coordinate_rates=rates,
        case=case,
        matrices=matrices,
        status=meta["status"],
        message=meta["message"],
        warnings=tuple(notes),
        stats=meta["stats"],
    )
