"""Rest-to-rest profiles whose acceleration is a piecewise polynomial: the base commands of
input shaping, the shaped commands, and the smooth profiles :func:`spinbeam.design` finds.

=============  ====================================================================
``bang-bang``  θ̈ = ±4θ_f/t_c² (half the time each): the time-optimal rigid slew
``trapezoid``  accelerate, coast, decelerate (``ramp``: the fraction of t_c of each ramp)
``shaped``     a base profile convolved with impulses (:mod:`~spinbeam.inputs.shapers`)
``spline``     the quintic plus a quintic-spline correction that keeps θ, θ̇, θ̈ at both ends
=============  ====================================================================

Each one's θ̈ is a piecewise polynomial of time, so the integrator forces the beam exactly
(no sampling), in the velocity drive (the hub follows θ) and the torque drive (``M = μθ̈``).

Examples
--------
>>> import numpy as np
>>> from spinbeam.inputs.profiles import BangBang, Shaped
>>> b = BangBang(angle=1.0, duration=0.2)
>>> [round(float(x), 6) for x in b.kinematics(np.array([0.2]))[0]]
[1.0]
>>> s = Shaped(base="quintic", angle=1.0, duration=0.1, impulse_times=(0.0, 0.05),
...            impulse_amplitudes=(0.5, 0.5))
>>> round(s.active_until, 12), round(float(s.kinematics(np.array([0.15]))[0][0]), 12)
(0.15, 1.0)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.checks import documented, param, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.core.piecewise import PiecewisePolynomial, linear_combination
from spinbeam.core.registry import PROFILES
from spinbeam.inputs.maneuvers import Maneuver, Quintic

__all__ = ["BASES", "BangBang", "RestToRest", "Shaped", "Spline", "Trapezoid"]

FloatArray = NDArray[np.float64]


class RestToRest(Maneuver):
    """A rest-to-rest slew whose θ̈ is a piecewise polynomial on ``[0, active_until]``:
    θ̇ and θ are its exact antiderivatives; the hub rests at θ_f afterwards."""

    _polys: Any

    def _acceleration(self) -> PiecewisePolynomial:  # pragma: no cover - abstract
        raise NotImplementedError

    def _build(self) -> None:
        accel = self._acceleration()
        end = float(accel.breaks[-1])
        rate = accel.antiderivative(end)
        theta = rate.antiderivative(end)
        object.__setattr__(self, "_polys", (theta, rate, accel.on(end), end))

    @property
    def active_until(self) -> float:
        return float(self._polys[3])

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(float(b) for b in self._polys[2].breaks[1:])

    def kinematics(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        t = np.asarray(t, dtype=float)
        theta, rate, accel, end = self._polys
        inside = (t >= 0.0) & (t <= end)
        tt = np.clip(t, 0.0, end)
        return (
            np.where(t < 0.0, 0.0, theta(tt)),
            np.where(inside, rate(tt), 0.0),
            np.where(inside & (t < end), accel(tt), 0.0),
        )

    def at(self, t: float) -> tuple[float, float, float]:
        theta, rate, accel, end = self._polys
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t >= end:
            return float(theta.tail), 0.0, 0.0
        return float(theta(t)), float(rate(t)), float(accel(t))

    def torque_at(self, t: float, rigid_inertia: float) -> float:
        return rigid_inertia * self.at(t)[2]

    def acceleration_polynomial(self) -> PiecewisePolynomial:
        return self._polys[2]

    def rate_polynomial(self) -> PiecewisePolynomial:
        return self._polys[1].on(self._polys[3])

    @property
    def peak_rate(self) -> float:
        """Largest ``|θ̇|`` (rad/s), on a fine grid."""
        t = np.linspace(0.0, self.active_until, 4001)
        return float(np.max(np.abs(self.kinematics(t)[1])))

    @property
    def peak_acceleration(self) -> float:
        """Largest ``|θ̈|`` (rad/s²), on a fine grid and at the breaks."""
        t = np.union1d(np.linspace(0.0, self.active_until, 4001), self._polys[2].breaks[:-1])
        return float(np.max(np.abs(self.kinematics(t)[2])))


def _pieces(breaks: list[float], rows: list[tuple[float, ...]]) -> PiecewisePolynomial:
    return PiecewisePolynomial(tuple(breaks), tuple(rows))


@PROFILES.register("bang-bang")
@documented
@dataclass(frozen=True)
class BangBang(RestToRest):
    """θ̈ = +a for ``t < t_c/2``, −a after, ``a = 4θ_f/t_c²``: the rigid body's fastest slew
    under an acceleration limit (and the classic base command of input shaping)."""

    profile: ClassVar[str] = "bang-bang"
    summary: ClassVar[str] = "bang-bang acceleration (±4θ_f/t_c²)"

    angle: float = param(
        math.pi / 2, kind="finite", unit="rad", help="Total angle θ_f.", shown_default="π/2"
    )
    duration: float = param(0.1, unit="s", help="Maneuver time t_c.")
    _polys: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")
        self._build()

    def _acceleration(self) -> PiecewisePolynomial:
        tc = self.duration
        a = 4.0 * self.angle / tc**2
        return _pieces([0.0, tc / 2, tc], [(a,), (-a,)])

    def describe(self) -> str:
        return f"bang-bang rest-to-rest, {self.angle:.6g} rad in {self.duration:g} s"


@PROFILES.register("trapezoid")
@documented
@dataclass(frozen=True)
class Trapezoid(RestToRest):
    """A trapezoidal rate: accelerate for ``ramp·t_c``, coast, decelerate for ``ramp·t_c``."""

    profile: ClassVar[str] = "trapezoid"
    summary: ClassVar[str] = "trapezoidal rate (accelerate, coast, decelerate)"

    angle: float = param(
        math.pi / 2, kind="finite", unit="rad", help="Total angle θ_f.", shown_default="π/2"
    )
    duration: float = param(0.1, unit="s", help="Maneuver time t_c.")
    ramp: float = param(
        1.0 / 3.0,
        unit="",
        help="Each ramp's fraction of t_c (0 to 0.5; 0.5: bang-bang).",
        shown_default="1/3",
    )
    _polys: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")
        if self.ramp > 0.5:
            raise ConfigError("maneuver.ramp", "a fraction of t_c from 0 to 0.5", self.ramp)
        self._build()

    def _acceleration(self) -> PiecewisePolynomial:
        tc, r = self.duration, self.ramp
        a = self.angle / (r * (1.0 - r) * tc**2)
        if r == 0.5:
            return _pieces([0.0, tc / 2, tc], [(a,), (-a,)])
        return _pieces([0.0, r * tc, (1 - r) * tc, tc], [(a,), (0.0,), (-a,)])

    def describe(self) -> str:
        return f"trapezoidal rest-to-rest, {self.angle:.6g} rad in {self.duration:g} s"


#: The base commands a shaper convolves: name → class (with ``angle`` and ``duration``).
BASES: dict[str, Callable[..., Maneuver]] = {
    "quintic": Quintic,
    "bang-bang": BangBang,
    "trapezoid": Trapezoid,
}


def _shifted(p: PiecewisePolynomial, delay: float) -> PiecewisePolynomial:
    """``p(t − delay)``, zero before ``delay`` (``p`` starts at 0)."""
    breaks = [float(b) + delay for b in p.breaks]
    rows = [tuple(c) for c in p.coefficients]
    if delay > 0.0:
        breaks.insert(0, 0.0)
        rows.insert(0, (0.0,))
    return PiecewisePolynomial(tuple(breaks), tuple(rows), tail=p.tail)


@PROFILES.register("shaped")
@documented
@dataclass(frozen=True)
class Shaped(RestToRest):
    """A base profile (``quintic``, ``bang-bang`` or ``trapezoid``, of ``angle`` in
    ``duration``) convolved with impulses: ``θ̈(t) = Σ A_i θ̈_base(t − t_i)``. It ends at
    ``duration + t_N``. The impulses of an input shaper (:mod:`spinbeam.inputs.shapers`) make it a
    shaped command; the amplitudes must sum to 1 (so that it still turns by θ_f)."""

    profile: ClassVar[str] = "shaped"
    summary: ClassVar[str] = "a base profile convolved with an input shaper's impulses"

    base: str = param(
        "quintic",
        kind="choice",
        choices=tuple(BASES),
        help="The base command: `quintic`, `bang-bang` or `trapezoid`.",
    )
    angle: float = param(
        math.pi / 2, kind="finite", unit="rad", help="Total angle θ_f.", shown_default="π/2"
    )
    duration: float = param(0.1, unit="s", help="The base command's time (s).")
    impulse_times: tuple[float, ...] = param(
        (0.0,), kind="numbers", unit="s", help="The impulses' times, from 0, increasing."
    )
    impulse_amplitudes: tuple[float, ...] = param(
        (1.0,), kind="numbers", help="The impulses' amplitudes (summing to 1)."
    )
    _polys: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")
        t, a = self.impulse_times, self.impulse_amplitudes
        if not t or len(t) != len(a):
            raise ConfigError(
                "maneuver.impulse_amplitudes",
                f"one amplitude per impulse time ({len(t)})",
                f"{len(a)} amplitudes",
            )
        if t[0] != 0.0 or any(b <= a_ for a_, b in itertools.pairwise(t)):
            raise ConfigError(
                "maneuver.impulse_times", "times from 0, strictly increasing", list(t)
            )
        if abs(sum(a) - 1.0) > 1e-9:
            raise ConfigError("maneuver.impulse_amplitudes", "amplitudes summing to 1", sum(a))
        self._build()

    def base_maneuver(self) -> Maneuver:
        """The base command alone."""
        return BASES[self.base](angle=self.angle, duration=self.duration)

    def _acceleration(self) -> PiecewisePolynomial:
        accel = self.base_maneuver().acceleration_polynomial()
        assert accel is not None
        end = self.duration + self.impulse_times[-1]
        impulses = zip(self.impulse_times, self.impulse_amplitudes, strict=True)
        terms = [(a, _shifted(accel, t)) for t, a in impulses]
        return linear_combination(terms, end)

    def describe(self) -> str:
        return (
            f"{self.base} rest-to-rest shaped by {len(self.impulse_times)} impulses, "
            f"{self.angle:.6g} rad in {self.active_until:.6g} s"
        )


@PROFILES.register("spline")
@documented
@dataclass(frozen=True)
class Spline(RestToRest):
    """The quintic plus a correction: ``θ(t) = θ_f q(t/t_c) + Σ_j c_j B_j(t)``, with ``B_j``
    the quintic B-splines on ``len(correction)`` uniform pieces... of ``[0, t_c]`` that vanish
    with their first two derivatives at both ends (so the slew stays rest-to-rest, by θ_f,
    with a continuous jerk). :func:`spinbeam.design` finds the ``correction`` (rad)."""

    profile: ClassVar[str] = "spline"
    summary: ClassVar[str] = "the quintic plus a quintic-spline correction (designed slews)"

    angle: float = param(
        math.pi / 2, kind="finite", unit="rad", help="Total angle θ_f.", shown_default="π/2"
    )
    duration: float = param(0.1, unit="s", help="Maneuver time t_c.")
    correction: tuple[float, ...] = param(
        (0.0,), kind="numbers", unit="rad", help="Coefficients c_j of the correction's B-splines."
    )
    _polys: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        validate_fields(self, "maneuver")
        if not 1 <= len(self.correction) <= 200:
            raise ConfigError(
                "maneuver.correction", "from 1 to 200 coefficients", len(self.correction)
            )
        self._build()

    def correction_acceleration(self) -> PiecewisePolynomial:
        """θ̈ of the correction alone, as a piecewise polynomial."""
        return correction_acceleration(np.asarray(self.correction), self.duration)

    def _acceleration(self) -> PiecewisePolynomial:
        quintic = Quintic(angle=self.angle, duration=self.duration).acceleration_polynomial()
        return linear_combination(
            [(1.0, quintic), (1.0, self.correction_acceleration())], self.duration
        )

    def describe(self) -> str:
        return (
            f"quintic + {len(self.correction)}-term spline correction, "
            f"{self.angle:.6g} rad in {self.duration:g} s"
        )


def _knots(count: int, duration: float) -> FloatArray:
    inner = np.linspace(0.0, duration, count + 2)  # count + 1 pieces
    return np.concatenate([np.zeros(5), inner, np.full(5, duration)])


def correction_acceleration(coefficients: FloatArray, duration: float) -> PiecewisePolynomial:
    """θ̈ of ``Σ_j c_j B_j`` (the B-splines of :class:`Spline`) as a piecewise polynomial."""
    from scipy.interpolate import BSpline, PPoly  # start-up

    count = coefficients.size
    knots = _knots(count, duration)
    full = np.zeros(knots.size - 6)  # every quintic B-spline on the knots
    full[3 : 3 + count] = coefficients  # without the 3 at each end that move θ, θ̇ or θ̈ there
    spline = BSpline(knots, full, 5, extrapolate=False).derivative(2)
    pp = PPoly.from_spline(spline)
    x = np.asarray(pp.x)
    rows, breaks = [], []
    for k in range(x.size - 1):
        if x[k + 1] <= x[k]:
            continue
        c = pp.c[:, k]  # descending powers of (t − x_k)
        rows.append(tuple(float(v) for v in c[::-1]))
        breaks.append(float(x[k]))
    breaks.append(float(duration))
    return PiecewisePolynomial(tuple(breaks), tuple(rows))
