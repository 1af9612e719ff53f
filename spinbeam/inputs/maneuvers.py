"""Hub maneuvers: what the hub does (velocity drive) or what drives it (torque drive).

A maneuver supplies

* for the **velocity drive**, the hub angle and its derivatives
  ``kinematics(t) -> (theta, theta_dot, theta_ddot)``;
* for the **torque drive**, the hub torque ``torque(t, rigid_inertia) -> M`` and the
  hub rate at ``t = 0`` (:attr:`Maneuver.initial_rate`).

Profiles defined by a reference motion (the quintic and the spin-up) drive the torque case
with ``M = μ θ̈_ref``: the torque that would carry the *rigid* system through that motion.

Where the forcing is a polynomial in time on each piece, the maneuver says so
(:meth:`Maneuver.acceleration_polynomial`, :meth:`Maneuver.torque_polynomial`); the
integrator then integrates it exactly instead of sampling it.

Each profile is one class, registered by its name in :data:`spinbeam.core.registry.PROFILES`.
Its dataclass fields, declared with :func:`spinbeam.core.checks.param`, are its config keys; a
profile that needs more than "one key per field" overrides :meth:`Maneuver.from_config` and
:meth:`Maneuver.to_config`. Adding a profile is one class in one file.

Examples
--------
>>> import numpy as np
>>> from spinbeam.inputs.maneuvers import Quintic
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
import os
import stat
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.checks import Param, check_choice, documented, param, params, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.core.piecewise import PiecewisePolynomial
from spinbeam.core.registry import PROFILES

__all__ = [
    "ConstantRate",
    "FunctionManeuver",
    "Maneuver",
    "Quintic",
    "SpinUp",
    "Table",
]

FloatArray = NDArray[np.float64]
QUANTITIES = ("theta", "torque")
#: Other header names a table column of a quantity may have.
COLUMN_ALIASES = {"torque": ("hub_torque",)}


class Maneuver(ABC):
    """Base class of hub maneuvers.

    A subclass that overrides a method without a docstring of its own takes the base
    class's (the meaning is the same), so that the API reference documents it.
    """

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        for name, value in list(vars(cls).items()):
            if name.startswith("_"):
                continue
            base = getattr(Maneuver, name, None)
            if base is None:
                continue
            target = value.fget if isinstance(value, property) else value
            target = getattr(target, "__func__", target)
            source = base.fget if isinstance(base, property) else base
            source = getattr(source, "__func__", source)
            if callable(target) and not getattr(target, "__doc__", None):
                try:
                    target.__doc__ = source.__doc__
                except (AttributeError, TypeError):
                    pass
            if isinstance(value, property) and not value.__doc__:
                setattr(cls, name, property(value.fget, value.fset, value.fdel, source.__doc__))

    #: Name of the profile in a config file (and in :data:`spinbeam.core.registry.PROFILES`).
    profile: ClassVar[str] = ""
    #: One line for the config reference.
    summary: ClassVar[str] = ""

    # ------------------------------------------------------------------ config
    @classmethod
    def config_keys(cls) -> dict[str, Param]:
        """The profile's config keys (besides ``profile``) and what each accepts."""
        return {name: p for name, (_f, p) in params(cls).items()}

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Maneuver:
        """Build from checked config values.

        Parameters
        ----------
        values
            The ``[maneuver]`` keys, checked.
        context
            ``drive`` (the model's drive) and ``base`` (the config file's folder, or
            ``None``).

        Returns
        -------
        Maneuver
            The maneuver.
        """
        return cls(**values)

    def to_config(self) -> dict[str, Any]:
        """The ``[maneuver]`` table that rebuilds this maneuver."""
        out: dict[str, Any] = {"profile": self.profile}
        for name in params(type(self)):
            value = getattr(self, name)
            if value is not None:
                out[name] = list(value) if isinstance(value, tuple) else value
        return out

    # ------------------------------------------------------------------ timing
    @property
    def initial_rate(self) -> float:
        """Hub rate θ̇(0) used as initial condition under the torque drive (rad/s)."""
        return 0.0

    @property
    def active_until(self) -> float | None:
        """End of the forced phase (s), or ``None`` if the maneuver never ends."""
        return None

    @property
    def final_rate(self) -> float:
        """Velocity drive: the constant hub rate after :attr:`active_until` (rad/s)."""
        return 0.0

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the profile is not smooth; the integrator steps onto them."""
        return ()

    def supports(self, drive: str) -> bool:
        """Whether this maneuver can drive ``drive``.

        Parameters
        ----------
        drive
            ``"torque"`` or ``"velocity"``.

        Returns
        -------
        bool
            ``True`` if it can.
        """
        return True

    # ------------------------------------------------------------------ values
    @abstractmethod
    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Hub angle (rad), rate (rad/s) and acceleration (rad/s²) at times ``t``.

        Parameters
        ----------
        t
            Times (s), a number or an array.

        Returns
        -------
        tuple of numpy.ndarray
            θ, θ̇ and θ̈ at ``t``.
        """

    def torque(self, t: ArrayLike, rigid_inertia: float) -> FloatArray:
        """Hub torque (N m) at times ``t``; by default ``μ θ̈_ref(t)``.

        Parameters
        ----------
        t
            Times (s).
        rigid_inertia
            ``μ``, the rigid body's inertia about the hub axis (kg m²).

        Returns
        -------
        numpy.ndarray
            M at ``t``.
        """
        return rigid_inertia * self.kinematics(t)[2]

    def at(self, t: float) -> tuple[float, float, float]:
        """:meth:`kinematics` at one time, as floats (the integrator's fast path).

        Parameters
        ----------
        t
            A time (s).

        Returns
        -------
        tuple of float
            θ, θ̇ and θ̈.
        """
        theta, rate, accel = self.kinematics(float(t))
        return float(theta), float(rate), float(accel)

    def torque_at(self, t: float, rigid_inertia: float) -> float:
        """:meth:`torque` at one time, as a float.

        Parameters
        ----------
        t
            A time (s).
        rigid_inertia
            ``μ`` (kg m²).

        Returns
        -------
        float
            M (N m).
        """
        return float(self.torque(float(t), rigid_inertia))

    # ------------------------------------------------------------------ exact forcing
    def acceleration_polynomial(self) -> PiecewisePolynomial | None:
        """θ̈(t) as a piecewise polynomial, or ``None`` if it is not one."""
        return None

    def rate_polynomial(self) -> PiecewisePolynomial | None:
        """θ̇(t) as a piecewise polynomial, or ``None`` if it is not one."""
        return None

    def torque_polynomial(self, rigid_inertia: float) -> PiecewisePolynomial | None:
        """M(t) as a piecewise polynomial, or ``None``; by default ``μ θ̈_ref(t)``.

        Parameters
        ----------
        rigid_inertia
            ``μ`` (kg m²).

        Returns
        -------
        PiecewisePolynomial or None
            M(t).
        """
        accel = self.acceleration_polynomial()
        return None if accel is None else accel.scaled(rigid_inertia)

    def describe(self) -> str:
        """One line for logs and captions."""
        return self.profile


@PROFILES.register("quintic")
@documented
@dataclass(frozen=True)
class Quintic(Maneuver):
    """Rest-to-rest quintic ``θ = θ_f (10τ³ − 15τ⁴ + 6τ⁵)``, ``τ = t/t_c`` (the paper's eq. 31).

    Parameters
    ----------
    angle
        ``θ_f`` (rad); the paper: π/2.
    duration
        ``t_c`` (s); the paper: 0.1 s. The hub rests at ``θ_f`` afterwards.
    """

    profile: ClassVar[str] = "quintic"
    summary: ClassVar[str] = "rest-to-rest quintic (the paper's eq. 31)"

    angle: float = param(
        math.pi / 2, kind="finite", unit="rad", help="Total angle θ_f.", shown_default="π/2"
    )
    duration: float = param(0.1, unit="s", help="Maneuver time t_c.")

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")

    @property
    def active_until(self) -> float:
        return self.duration

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (self.duration,)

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

    def acceleration_polynomial(self) -> PiecewisePolynomial:
        a, tc = self.angle, self.duration
        return PiecewisePolynomial(
            (0.0, tc), ((0.0, 60.0 * a / tc**3, -180.0 * a / tc**4, 120.0 * a / tc**5),)
        )

    def rate_polynomial(self) -> PiecewisePolynomial:
        a, tc = self.angle, self.duration
        return PiecewisePolynomial(
            (0.0, tc), ((0.0, 0.0, 30.0 * a / tc**3, -60.0 * a / tc**4, 30.0 * a / tc**5),)
        )

    def describe(self) -> str:
        return f"quintic rest-to-rest, {self.angle:.6g} rad in {self.duration:g} s"


@PROFILES.register("constant")
@documented
@dataclass(frozen=True)
class ConstantRate(Maneuver):
    """Spin at a constant rate from ``t = 0`` (the beam starts undeformed).

    Under the torque drive the hub starts at ``rate`` and no torque acts.
    """

    profile: ClassVar[str] = "constant"
    summary: ClassVar[str] = "constant rate"

    rate: float = param(kind="finite", unit="rad/s", help="The hub rate.")

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")

    @property
    def initial_rate(self) -> float:
        return self.rate

    @property
    def final_rate(self) -> float:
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

    def acceleration_polynomial(self) -> PiecewisePolynomial:
        return PiecewisePolynomial((0.0, 1.0), ((0.0,),))

    def rate_polynomial(self) -> PiecewisePolynomial:
        return PiecewisePolynomial((0.0, 1.0), ((self.rate,),), tail=self.rate)

    def describe(self) -> str:
        return f"constant rate {self.rate:g} rad/s"


@PROFILES.register("spin-up")
@documented
@dataclass(frozen=True)
class SpinUp(Maneuver):
    """Spin-up of Kane, Ryan & Banerjee (1987):
    ``Ω(t) = (Ω_s/T_s) [t − (T_s/2π) sin(2πt/T_s)]`` for ``t < T_s``, ``Ω_s`` after.

    Parameters
    ----------
    rate
        Final rate ``Ω_s`` (rad/s).
    duration
        Spin-up time ``T_s`` (s).
    """

    profile: ClassVar[str] = "spin-up"
    summary: ClassVar[str] = "spin-up of Kane, Ryan & Banerjee (1987)"

    rate: float = param(kind="finite", unit="rad/s", help="Final rate Ω_s.")
    duration: float = param(unit="s", help="Spin-up time T_s.")

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")

    @property
    def active_until(self) -> float:
        return self.duration

    @property
    def final_rate(self) -> float:
        return self.rate

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return (self.duration,)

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


#: Largest table file read (bytes); ``SPINBEAM_MAX_TABLE_BYTES`` raises it. A table of a
#: million samples is about 40 MB.
MAX_TABLE_BYTES = 100 * 2**20


def max_table_bytes() -> int:
    """:data:`MAX_TABLE_BYTES`, or the environment's ``SPINBEAM_MAX_TABLE_BYTES``."""
    text = os.environ.get("SPINBEAM_MAX_TABLE_BYTES", "").strip()
    if not text:
        return MAX_TABLE_BYTES
    try:
        value = int(text)
    except ValueError:
        raise ConfigError("SPINBEAM_MAX_TABLE_BYTES", "a whole number of bytes", text) from None
    if value < 1:
        raise ConfigError("SPINBEAM_MAX_TABLE_BYTES", "a whole number of bytes >= 1", text)
    return value


def read_table_file(path: Path, key: str) -> bytes:
    """The bytes of a table file: a regular file (not a device, a pipe or a folder: those
    could be endless or block) of at most :func:`max_table_bytes`; a ConfigError on ``key``."""
    try:
        info = os.stat(path)
    except OSError as exc:
        raise ConfigError(key, "a readable CSV file", f"{path}: {exc.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(key, "a regular file (not a folder, pipe or device)", str(path))
    limit = max_table_bytes()
    if info.st_size > limit:
        raise ConfigError(
            key,
            f"a table of at most {limit} bytes (SPINBEAM_MAX_TABLE_BYTES raises the limit)",
            f"{path}: {info.st_size} bytes",
        )
    try:
        with open(path, "rb") as handle:
            raw = handle.read(limit + 1)
    except OSError as exc:
        raise ConfigError(key, "a readable CSV file", f"{path}: {exc.strerror}") from None
    if len(raw) > limit:  # it grew while being read
        raise ConfigError(key, f"a table of at most {limit} bytes", str(path))
    return raw


def _read_table(
    path: Path, quantity: str | None
) -> tuple[tuple[float, ...], tuple[float, ...], str]:
    """(times, values, column) of a CSV with a header row ``t,theta`` or ``t,torque``."""
    raw = read_table_file(path, "maneuver.file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError("maneuver.file", "a UTF-8 text CSV file", str(path)) from None
    if "\x00" in text:
        raise ConfigError("maneuver.file", "a text CSV file (found NUL bytes)", str(path))
    rows = list(
        csv.reader(
            line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")
        )
    )
    if not rows:
        raise ConfigError("maneuver.file", "a CSV file with a header row", str(path))
    header = [h.strip().lower() for h in rows[0]]
    if "t" not in header:
        raise ConfigError(
            "maneuver.file",
            "a header row with a 't' column and a 'theta' or 'torque' column",
            ",".join(rows[0]),
        )
    # a column may also carry its signal's name (``hub_torque``, as spinbeam writes it)
    columns = {q: next((c for c in (q, *COLUMN_ALIASES.get(q, ())) if c in header), None)
               for q in QUANTITIES}  # fmt: skip
    wanted = [quantity] if quantity else [q for q in QUANTITIES if columns[q]]
    if not wanted or columns[wanted[0]] is None:
        what = f"a '{quantity}' column" if quantity else "a 'theta' or 'torque' column"
        raise ConfigError("maneuver.file", what, ",".join(rows[0]))
    column = wanted[0]
    it, iv = header.index("t"), header.index(str(columns[column]))
    times, values = [], []
    for line_no, row in enumerate(rows[1:], start=2):
        try:
            times.append(float(row[it]))
            values.append(float(row[iv]))
        except (ValueError, IndexError, OverflowError):
            raise ConfigError(
                "maneuver.file",
                f"numbers in every row ({path.name} row {line_no})",
                ",".join(row),
            ) from None
    return tuple(times), tuple(values), column


@PROFILES.register("table")
@documented
@dataclass(frozen=True)
class Table(Maneuver):
    """A tabulated time series: ``theta`` (rad) for the velocity drive or ``torque``
    (N m) for the torque drive.

    ``theta`` is interpolated by a cubic spline (so θ̈ is continuous and piecewise linear);
    after the last sample the hub keeps its final rate. ``torque`` is interpolated linearly
    and is zero after the last sample. Times must start at 0 and increase strictly.

    In a config file give either ``file`` (a CSV with a header row naming the columns ``t``
    and ``theta`` or ``torque``; relative to the config file's folder) or ``times`` and
    ``values``. Use :meth:`from_csv` from Python.
    """

    profile: ClassVar[str] = "table"
    summary: ClassVar[str] = "tabulated hub angle or torque"

    times: tuple[float, ...] = param(
        None, kind="numbers", unit="s", optional=True, help="Sample times (or give `file`)."
    )
    values: tuple[float, ...] = param(
        None, kind="numbers", optional=True, help="The samples (rad or N m)."
    )
    quantity: str = param(
        "theta",
        kind="choice",
        choices=QUANTITIES,
        help="`theta` or `torque` (default: what the drive needs).",
    )
    file: str | None = param(
        None,
        kind="path",
        optional=True,
        help="CSV with a header row `t,theta` (velocity drive) or `t,torque` (torque drive); "
        "a relative path is taken from the config file's folder.",
    )
    _spline: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")
        key = "maneuver.file" if self.file else "maneuver.times"
        if self.times is None or self.values is None:
            raise ConfigError("maneuver.times", "sample times and values (or a file)")
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        minimum = 4 if self.quantity == "theta" else 2
        if t.shape != v.shape or t.size < minimum:
            raise ConfigError(
                key, f"at least {minimum} (t, {self.quantity}) samples", f"{t.size} samples"
            )
        if t[0] != 0.0:
            raise ConfigError(key, "a first time of 0 s", float(t[0]))
        if np.any(np.diff(t) <= 0.0):
            raise ConfigError(key, "strictly increasing times")
        if self.quantity == "theta":
            from scipy.interpolate import CubicSpline  # start-up

            object.__setattr__(self, "_spline", CubicSpline(t, v))

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Table:
        values = dict(values)
        drive = context.get("drive", "velocity")
        wanted = "theta" if drive == "velocity" else "torque"
        quantity = values.get("quantity") or wanted
        if quantity != wanted:
            raise ConfigError(
                "maneuver.quantity", f"'{wanted}' for model.drive = '{drive}'", quantity
            )
        if values.get("file") is not None:
            if values.get("times") is not None or values.get("values") is not None:
                raise ConfigError("maneuver.file", "either a file or times/values, not both")
            path = Path(values["file"]).expanduser()
            base = context.get("base")
            if not path.is_absolute() and base is not None:
                path = Path(base) / path
            return cls.from_csv(path, quantity=quantity)
        for name in ("times", "values"):
            if values.get(name) is None:
                raise ConfigError(f"maneuver.{name}", "a value (the key is missing)")
        return cls(times=values["times"], values=values["values"], quantity=quantity)

    def to_config(self) -> dict[str, Any]:
        if self.file:
            return {"profile": "table", "file": self.file, "quantity": self.quantity}
        return {
            "profile": "table",
            "times": list(self.times),
            "values": list(self.values),
            "quantity": self.quantity,
        }

    @classmethod
    def from_csv(cls, path: str | Path, quantity: str | None = None) -> Table:
        """Read a CSV with a header row ``t,theta`` or ``t,torque`` (extra columns ignored;
        ``hub_torque`` is read as ``torque``, so a ``spinbeam design`` table reads directly).

        Parameters
        ----------
        path
            The CSV file: a regular file of at most ``MAX_TABLE_BYTES`` (100 MiB;
            the environment variable ``SPINBEAM_MAX_TABLE_BYTES`` raises it).
        quantity
            ``"theta"`` or ``"torque"``: the column, when the file has both.
        """
        if quantity is not None:
            check_choice("maneuver.quantity", quantity, QUANTITIES)
        path = Path(path)
        times, values, column = _read_table(path, quantity)
        return cls(times=times, values=values, quantity=column, file=str(path))

    def supports(self, drive: str) -> bool:
        return (drive == "velocity") == (self.quantity == "theta")

    @property
    def active_until(self) -> float:
        return self.times[-1]

    @property
    def final_rate(self) -> float:
        return float(self._spline(self.times[-1], 1)) if self.quantity == "theta" else 0.0

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return self.times[1:]

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.quantity != "theta":
            raise ConfigError("maneuver.file", "a 'theta' column for the velocity drive", self.file)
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
            raise ConfigError("maneuver.file", "a 'torque' column for the torque drive", self.file)
        t = np.asarray(t, dtype=float)
        value = np.interp(t, self.times, self.values)
        return np.where(t <= self.times[-1], value, 0.0)

    def _spline_pieces(self, derivative: int) -> PiecewisePolynomial:
        # scipy's CubicSpline: s(t) = Σ_m c[m, k] (t − x_k)^(3−m) on piece k
        c = self._spline.c
        x = np.asarray(self.times)
        coeffs = []
        for k in range(x.size - 1):
            power = [float(c[3 - d, k]) for d in range(4)]  # coefficient of (t − x_k)^d
            for _ in range(derivative):
                power = [d * power[d] for d in range(1, len(power))]
            coeffs.append(tuple(power))
        tail = self.final_rate if derivative == 1 else 0.0
        return PiecewisePolynomial(tuple(float(v) for v in x), tuple(coeffs), tail=tail)

    def acceleration_polynomial(self) -> PiecewisePolynomial | None:
        return self._spline_pieces(2) if self.quantity == "theta" else None

    def rate_polynomial(self) -> PiecewisePolynomial | None:
        return self._spline_pieces(1) if self.quantity == "theta" else None

    def torque_polynomial(self, rigid_inertia: float) -> PiecewisePolynomial | None:
        if self.quantity != "torque":
            return None
        t, v = self.times, self.values
        pieces = tuple((v[k], (v[k + 1] - v[k]) / (t[k + 1] - t[k])) for k in range(len(t) - 1))
        return PiecewisePolynomial(tuple(t), pieces)

    def describe(self) -> str:
        where = f" from {self.file}" if self.file else ""
        return f"tabulated {self.quantity}{where} ({len(self.times)} samples)"


@PROFILES.register("callable")
@dataclass(frozen=True)
class FunctionManeuver(Maneuver):
    """A maneuver given by a Python callable (dict configs and the API only).

    Parameters
    ----------
    function
        For ``quantity="theta"``: ``f(t) -> (theta, theta_dot, theta_ddot)``;
        for ``quantity="torque"``: ``f(t) -> M``. It should accept numpy arrays; a
        function that only takes scalars (it raises ``TypeError`` or ``ValueError`` on an
        array, or returns the wrong shape) is called point by point.
    quantity
        ``"theta"`` (velocity drive) or ``"torque"`` (torque drive).
    initial_rate
        θ̇(0) for the torque drive (rad/s).
    breakpoints
        Times where ``function`` is not smooth (optional; helps accuracy).

    Examples
    --------
    >>> import numpy as np
    >>> from spinbeam.inputs.maneuvers import FunctionManeuver
    >>> bump = FunctionManeuver(lambda t: 0.01 * np.sin(40 * t) * (t < np.pi / 40),
    ...                         quantity="torque", breakpoints=(np.pi / 40,))
    >>> float(bump.torque(0.0, 1.0))
    0.0
    """

    profile: ClassVar[str] = "callable"
    summary: ClassVar[str] = "a Python function (dict configs only)"

    function: Callable[..., Any] = param(
        kind="callable", help="f(t) -> (θ, θ̇, θ̈) (velocity drive) or M (torque drive)."
    )
    quantity: str = param(
        "theta",
        kind="choice",
        choices=QUANTITIES,
        help="`theta` or `torque` (default: what the drive needs).",
    )
    initial_rate: float = param(0.0, kind="finite", unit="rad/s", help="Torque drive: θ̇(0).")
    breakpoints: tuple[float, ...] = param(
        (), kind="numbers", unit="s", help="Times where the function is not smooth."
    )

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")
        probe = self._call(np.array([0.0, 1e-3]))
        if self.quantity == "theta" and probe.shape != (3, 2):
            raise ConfigError(
                "maneuver.function", "a callable returning (theta, theta_dot, theta_ddot)"
            )

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> FunctionManeuver:
        values = dict(values)
        drive = context.get("drive", "velocity")
        wanted = "theta" if drive == "velocity" else "torque"
        quantity = values.pop("quantity", None) or wanted
        if quantity != wanted:
            raise ConfigError(
                "maneuver.quantity", f"'{wanted}' for model.drive = '{drive}'", quantity
            )
        if "function" not in values:
            raise ConfigError("maneuver.function", "a Python callable (the key is missing)")
        return cls(quantity=quantity, **values)

    def _call(self, t: FloatArray) -> FloatArray:
        expected = (3, t.size) if self.quantity == "theta" else (t.size,)
        out: FloatArray | None = None
        try:
            raw = np.asarray(self.function(t), dtype=float)
            if raw.shape == expected:
                out = raw
            elif raw.ndim == 2 and raw.T.shape == expected:
                out = raw.T.copy()
            elif raw.shape == () and self.quantity == "torque":
                out = np.full(expected, float(raw))
        except (TypeError, ValueError):  # a scalar-only function: call point by point below
            out = None
        if out is None:
            try:
                points = np.array([np.asarray(self.function(float(x)), dtype=float) for x in t])
            except Exception as exc:  # the user's function failed: report it, whatever it was
                raise ConfigError(
                    "maneuver.function",
                    "a callable of time that returns numbers",
                    f"{type(exc).__name__}: {exc}",
                ) from None
            out = points.T if self.quantity == "theta" else points.reshape(t.size)
            if out.shape != expected:
                raise ConfigError(
                    "maneuver.function",
                    "a callable returning (theta, theta_dot, theta_ddot)"
                    if self.quantity == "theta"
                    else "a callable returning one torque per time",
                )
        if not np.all(np.isfinite(out)):
            raise ConfigError("maneuver.function", "finite values", "NaN or infinity")
        return out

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

    def to_config(self) -> dict[str, Any]:
        return {
            "profile": "callable",
            "function": self.function,
            "quantity": self.quantity,
            "initial_rate": self.initial_rate,
            "breakpoints": list(self.breakpoints),
        }

    def describe(self) -> str:
        name = getattr(self.function, "__name__", "function")
        return f"user {self.quantity} function {name}"
