"""Hub maneuvers: what the hub does (velocity drive) or what drives it (torque drive).

A maneuver supplies

* for the **velocity drive**, the hub angle and its derivatives
  ``kinematics(t) -> (theta, theta_dot, theta_ddot)``;
* for the **torque drive**, the hub torque ``torque(t, rigid_inertia) -> M`` and the
  hub rate at ``t = 0`` (:attr:`Maneuver.initial_rate`).

Profiles defined by a reference motion (the quintic and the spin-up) drive the torque case
with ``M = μ θ̈_ref``: the torque that would carry the *rigid* system through that motion
(spec §5).

Examples
--------
>>> import numpy as np
>>> from spinbeam.maneuvers import Quintic
>>> q = Quintic(angle=np.pi / 2, duration=0.1)
>>> _, rate, accel = q.kinematics(np.array([0.05, 0.2]))
>>> [round(float(r), 2) for r in rate]
[29.45, 0.0]
>>> round(float(q.peak_acceleration), 1)
906.9
"""

from __future__ import annotations

import csv
import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.errors import ConfigError
from spinbeam.inputs import check_choice, check_finite, check_number

__all__ = [
    "ConstantRate",
    "FunctionManeuver",
    "Maneuver",
    "Quintic",
    "SpinUp",
    "Table",
]

FloatArray = NDArray[np.float64]


class Maneuver(ABC):
    """Base class of hub maneuvers."""

    #: Name of the profile in a config file.
    profile: str = ""

    @property
    def initial_rate(self) -> float:
        """Hub rate θ̇(0) used as initial condition under the torque drive (rad/s)."""
        return 0.0

    @property
    def active_until(self) -> float | None:
        """End of the forced phase (s), or ``None`` if the maneuver never ends."""
        return None

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the profile is not smooth; the integrator steps onto them."""
        return ()

    def supports(self, drive: str) -> bool:
        """Whether this maneuver can drive ``drive`` (``"torque"`` or ``"velocity"``)."""
        return True

    @abstractmethod
    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Hub angle (rad), rate (rad/s) and acceleration (rad/s²) at times ``t``."""

    def torque(self, t: ArrayLike, rigid_inertia: float) -> FloatArray:
        """Hub torque (N m) at times ``t``; by default ``μ θ̈_ref(t)``."""
        return rigid_inertia * self.kinematics(t)[2]

    def at(self, t: float) -> tuple[float, float, float]:
        """:meth:`kinematics` at one time, as floats (the integrator's fast path)."""
        theta, rate, accel = self.kinematics(float(t))
        return float(theta), float(rate), float(accel)

    def torque_at(self, t: float, rigid_inertia: float) -> float:
        """:meth:`torque` at one time, as a float."""
        return float(self.torque(float(t), rigid_inertia))

    def describe(self) -> str:
        """One line for logs and captions."""
        return self.profile


class _Timed(Maneuver):
    """A profile that is active from 0 to ``duration`` and smooth inside."""

    duration: float

    def _check_duration(self) -> None:
        value = check_number("maneuver.duration", self.duration, unit="s")
        object.__setattr__(self, "duration", value)

    @property
    def active_until(self) -> float:
        return self.duration

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (self.duration,)


@dataclass(frozen=True)
class Quintic(_Timed):
    """Rest-to-rest quintic ``θ = θ_f (10τ³ − 15τ⁴ + 6τ⁵)``, ``τ = t/t_c`` (spec §5).

    Parameters
    ----------
    angle
        ``θ_f`` (rad); the paper: π/2.
    duration
        ``t_c`` (s); the paper: 0.1 s. The hub rests at ``θ_f`` afterwards.
    """

    angle: float = math.pi / 2
    duration: float = 0.1
    profile = "quintic"

    def __post_init__(self) -> None:
        object.__setattr__(self, "angle", check_finite("maneuver.angle", self.angle, unit="rad"))
        self._check_duration()

    @property
    def peak_rate(self) -> float:
        """``1.875 θ_f / t_c`` at ``τ = 1/2``."""
        return 30.0 / 16.0 * self.angle / self.duration

    @property
    def peak_acceleration(self) -> float:
        """``(10/√3) θ_f / t_c²`` at ``τ = (3 − √3)/6``."""
        return 10.0 / math.sqrt(3.0) * abs(self.angle) / self.duration**2

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        t = np.asarray(t, dtype=float)
        tau = np.clip(t / self.duration, 0.0, 1.0)
        on = (t >= 0.0) & (t <= self.duration)
        a, tc = self.angle, self.duration
        theta = a * tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
        rate = np.where(on, a / tc * 30.0 * tau**2 * (1.0 - tau) ** 2, 0.0)
        accel = np.where(on, a / tc**2 * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau), 0.0)
        return theta, rate, accel

    def at(self, t: float) -> tuple[float, float, float]:
        a, tc = self.angle, self.duration
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t > tc:
            return a, 0.0, 0.0
        tau = t / tc
        return (
            a * tau**3 * (10.0 - 15.0 * tau + 6.0 * tau * tau),
            a / tc * 30.0 * tau * tau * (1.0 - tau) ** 2,
            a / tc**2 * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
        )

    def torque_at(self, t: float, rigid_inertia: float) -> float:
        return rigid_inertia * self.at(t)[2]

    def describe(self) -> str:
        return f"quintic rest-to-rest, {self.angle:.6g} rad in {self.duration:g} s"


@dataclass(frozen=True)
class ConstantRate(Maneuver):
    """Spin at a constant rate from ``t = 0`` (the beam starts undeformed).

    Under the torque drive the hub starts at ``rate`` and no torque acts.
    """

    rate: float = 0.0
    profile = "constant"

    def __post_init__(self) -> None:
        object.__setattr__(self, "rate", check_finite("maneuver.rate", self.rate, unit="rad/s"))

    @property
    def initial_rate(self) -> float:
        return self.rate

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        t = np.asarray(t, dtype=float)
        return self.rate * t, np.full_like(t, self.rate), np.zeros_like(t)

    def torque(self, t: ArrayLike, rigid_inertia: float) -> FloatArray:
        return np.zeros_like(np.asarray(t, dtype=float))

    def at(self, t: float) -> tuple[float, float, float]:
        return self.rate * t, self.rate, 0.0

    def torque_at(self, t: float, rigid_inertia: float) -> float:
        return 0.0

    def describe(self) -> str:
        return f"constant rate {self.rate:g} rad/s"


@dataclass(frozen=True)
class SpinUp(_Timed):
    """Spin-up of Kane, Ryan & Banerjee (1987):
    ``Ω(t) = (Ω_s/T_s) [t − (T_s/2π) sin(2πt/T_s)]`` for ``t < T_s``, ``Ω_s`` after.

    Parameters
    ----------
    rate
        Final rate ``Ω_s`` (rad/s).
    duration
        Spin-up time ``T_s`` (s).
    """

    rate: float = 6.0
    duration: float = 15.0
    profile = "spin-up"

    def __post_init__(self) -> None:
        object.__setattr__(self, "rate", check_finite("maneuver.rate", self.rate, unit="rad/s"))
        self._check_duration()

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        t = np.asarray(t, dtype=float)
        ts, om = self.duration, self.rate
        tt = np.clip(t, 0.0, ts)
        k = 2.0 * math.pi / ts
        theta = om / ts * (tt**2 / 2.0 + (np.cos(k * tt) - 1.0) / k**2)
        theta = theta + om * np.maximum(t - ts, 0.0)
        rate = np.where(t < ts, om / ts * (tt - np.sin(k * tt) / k), om)
        accel = np.where(t < ts, om / ts * (1.0 - np.cos(k * tt)), 0.0)
        return theta, rate, accel

    def at(self, t: float) -> tuple[float, float, float]:
        ts, om = self.duration, self.rate
        k = 2.0 * math.pi / ts
        if t >= ts:
            return om * ts / 2.0 + om * (t - ts), om, 0.0
        tt = max(t, 0.0)
        return (
            om / ts * (tt * tt / 2.0 + (math.cos(k * tt) - 1.0) / k**2),
            om / ts * (tt - math.sin(k * tt) / k),
            om / ts * (1.0 - math.cos(k * tt)),
        )

    def torque_at(self, t: float, rigid_inertia: float) -> float:
        return rigid_inertia * self.at(t)[2]

    def describe(self) -> str:
        return f"spin-up to {self.rate:g} rad/s in {self.duration:g} s"


@dataclass(frozen=True)
class Table(Maneuver):
    """A tabulated time series: ``theta`` (rad) for the velocity drive or ``torque``
    (N m) for the torque drive.

    ``theta`` is interpolated by a cubic spline (so θ̈ is continuous); after the last
    sample the hub keeps its final rate. ``torque`` is interpolated linearly and is zero
    after the last sample. Times must start at 0 and increase strictly.

    Use :meth:`from_csv` to read a file with a header row naming the columns ``t`` and
    ``theta`` or ``torque``.
    """

    times: tuple[float, ...]
    values: tuple[float, ...]
    quantity: str = "theta"
    source: str = ""
    profile = "table"
    _spline: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        key = "maneuver.file" if self.source else "maneuver.times"
        check_choice("maneuver.quantity", self.quantity, ("theta", "torque"))
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        minimum = 4 if self.quantity == "theta" else 2
        if t.ndim != 1 or t.shape != v.shape or t.size < minimum:
            raise ConfigError(
                key, f"at least {minimum} (t, {self.quantity}) samples", f"{t.size} samples"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise ConfigError(key, "finite numbers only (found NaN or infinity)")
        if t[0] != 0.0:
            raise ConfigError(key, "a first time of 0 s", float(t[0]))
        if np.any(np.diff(t) <= 0.0):
            raise ConfigError(key, "strictly increasing times")
        object.__setattr__(self, "times", tuple(float(x) for x in t))
        object.__setattr__(self, "values", tuple(float(x) for x in v))
        if self.quantity == "theta":
            from scipy.interpolate import CubicSpline

            object.__setattr__(self, "_spline", CubicSpline(t, v))

    @classmethod
    def from_csv(cls, path: str | Path, quantity: str | None = None) -> Table:
        """Read a CSV with a header row ``t,theta`` or ``t,torque`` (extra columns ignored).

        ``quantity`` picks the column when the file has both.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigError("maneuver.file", "a readable CSV file", str(path)) from exc
        rows = [
            r
            for r in csv.reader(
                line
                for line in text.splitlines()
                if line.strip() and not line.lstrip().startswith("#")
            )
        ]
        if not rows:
            raise ConfigError("maneuver.file", "a CSV file with a header row", str(path))
        header = [h.strip().lower() for h in rows[0]]
        if "t" not in header:
            raise ConfigError(
                "maneuver.file",
                "a header row with a 't' column and a 'theta' or 'torque' column",
                ",".join(rows[0]),
            )
        wanted = [quantity] if quantity else [q for q in ("theta", "torque") if q in header]
        if not wanted or wanted[0] not in header:
            what = f"a '{quantity}' column" if quantity else "a 'theta' or 'torque' column"
            raise ConfigError("maneuver.file", what, ",".join(rows[0]))
        column = wanted[0]
        it, iv = header.index("t"), header.index(column)
        times, values = [], []
        for line_no, row in enumerate(rows[1:], start=2):
            try:
                times.append(float(row[it]))
                values.append(float(row[iv]))
            except (ValueError, IndexError) as exc:
                raise ConfigError(
                    "maneuver.file",
                    f"numbers in every row ({path.name} row {line_no})",
                    ",".join(row),
                ) from exc
        return cls(times=tuple(times), values=tuple(values), quantity=column, source=str(path))

    def supports(self, drive: str) -> bool:
        return (drive == "velocity") == (self.quantity == "theta")

    @property
    def active_until(self) -> float:
        return self.times[-1]

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return self.times[1:] if len(self.times) <= 20_000 else (self.times[-1],)

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.quantity != "theta":
            raise ConfigError(
                "maneuver.file",
                "a 'theta' column for the velocity drive",
                self.source or "torque table",
            )
        t = np.asarray(t, dtype=float)
        end = self.times[-1]
        tt = np.clip(t, 0.0, end)
        s = self._spline
        theta = s(tt) + s(end, 1) * np.maximum(t - end, 0.0)
        rate = np.where(t <= end, s(tt, 1), s(end, 1))
        accel = np.where(t <= end, s(tt, 2), 0.0)
        return np.asarray(theta), np.asarray(rate), np.asarray(accel)

    def torque(self, t: ArrayLike, rigid_inertia: float) -> FloatArray:
        if self.quantity != "torque":
            raise ConfigError(
                "maneuver.file",
                "a 'torque' column for the torque drive",
                self.source or "theta table",
            )
        t = np.asarray(t, dtype=float)
        value = np.interp(t, self.times, self.values)
        return np.where(t <= self.times[-1], value, 0.0)

    def describe(self) -> str:
        where = f" from {self.source}" if self.source else ""
        return f"tabulated {self.quantity}{where} ({len(self.times)} samples)"


@dataclass(frozen=True)
class FunctionManeuver(Maneuver):
    """A maneuver given by a Python callable.

    Parameters
    ----------
    function
        For ``quantity="theta"``: ``f(t) -> (theta, theta_dot, theta_ddot)``;
        for ``quantity="torque"``: ``f(t) -> M``. It should accept numpy arrays; a
        scalar-only function is called point by point.
    quantity
        ``"theta"`` (velocity drive) or ``"torque"`` (torque drive).
    initial_rate_value
        θ̇(0) for the torque drive (rad/s).
    breakpoint_times
        Times where ``function`` is not smooth (optional; helps accuracy).

    Examples
    --------
    >>> import numpy as np
    >>> from spinbeam.maneuvers import FunctionManeuver
    >>> bump = FunctionManeuver(lambda t: 0.01 * np.sin(40 * t) * (t < np.pi / 40),
    ...                         quantity="torque", breakpoint_times=(np.pi / 40,))
    >>> float(bump.torque(0.0, 1.0))
    0.0
    """

    function: Callable[..., Any]
    quantity: str = "theta"
    initial_rate_value: float = 0.0
    breakpoint_times: tuple[float, ...] = ()
    profile = "callable"

    def __post_init__(self) -> None:
        if not callable(self.function):
            raise ConfigError("maneuver.function", "a callable", self.function)
        check_choice("maneuver.quantity", self.quantity, ("theta", "torque"))
        probe = self._call(np.array([0.0, 1e-3]))
        if self.quantity == "theta" and probe.shape != (3, 2):
            raise ConfigError(
                "maneuver.function", "a callable returning (theta, theta_dot, theta_ddot)"
            )

    def _call(self, t: FloatArray) -> FloatArray:
        try:
            out = np.asarray(self.function(t), dtype=float)
            expected = (3, t.size) if self.quantity == "theta" else (t.size,)
            if out.shape != expected:
                out = np.broadcast_to(
                    out.T if out.ndim == 2 and self.quantity == "theta" else out, expected
                ).copy()
        except Exception:
            try:
                out = np.array([np.asarray(self.function(float(x)), dtype=float) for x in t])
            except Exception as exc:
                raise ConfigError(
                    "maneuver.function",
                    "a callable of time that returns numbers",
                    f"{type(exc).__name__}: {exc}",
                ) from exc
            out = out.T if self.quantity == "theta" else out.reshape(t.size)
        if not np.all(np.isfinite(out)):
            raise ConfigError("maneuver.function", "finite values", "NaN or infinity")
        return out

    @property
    def initial_rate(self) -> float:
        return float(self.initial_rate_value)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(float(b) for b in self.breakpoint_times)

    def supports(self, drive: str) -> bool:
        return (drive == "velocity") == (self.quantity == "theta")

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.quantity != "theta":
            raise ConfigError("maneuver.quantity", "'theta' for the velocity drive", self.quantity)
        t = np.asarray(t, dtype=float)
        out = self._call(np.atleast_1d(t).ravel())
        theta, rate, accel = (o.reshape(t.shape) for o in out)
        return theta, rate, accel

    def torque(self, t: ArrayLike, rigid_inertia: float) -> FloatArray:
        if self.quantity != "torque":
            raise ConfigError("maneuver.quantity", "'torque' for the torque drive", self.quantity)
        t = np.asarray(t, dtype=float)
        return self._call(np.atleast_1d(t).ravel()).reshape(t.shape)

    def describe(self) -> str:
        name = getattr(self.function, "__name__", "function")
        return f"user {self.quantity} function {name}"
