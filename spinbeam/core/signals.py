"""The output signals: name → unit, label, and how each is computed.

This registry is the one list of what a simulation outputs. The Ritz assembly builds an output
row for every signal that is a linear functional of the beam's shape (:attr:`Signal.row`);
the simulation computes every signal from its :class:`Context` (:attr:`Signal.compute`);
results expose them as attributes (``result.tip_deflection``), the CSV writer writes them as
columns in this order, and the plots take their labels and units from here. Adding an output
signal is one :func:`register` call.

A model whose physics differs (the geometrically exact variant, say) may compute a signal its
own way: :meth:`Context.get` asks the equations of motion first (``eom.signal(name, ctx)``)
and falls back on the default here. A signal whose ``compute`` returns ``None`` does not apply
to the run (e.g. the dissipated work of an undamped model) and is left out.

Examples
--------
>>> from spinbeam.core.signals import SIGNALS
>>> SIGNALS["tip_deflection"].unit, SIGNALS["tip_deflection"].label
('m', 'tip deflection w(L)')
>>> list(SIGNALS)[:4]
['theta', 'theta_dot', 'theta_ddot', 'hub_torque']
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError

__all__ = [
    "SIGNALS",
    "Context",
    "LazySignals",
    "Signal",
    "SignalSource",
    "check_signal_names",
    "cumulative",
    "register",
    "signal_names",
    "signal_table",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Signal:
    """One output signal.

    Parameters
    ----------
    name
        Attribute and CSV column name (SI units).
    unit, label
        For tables and axes; ``display`` optionally rescales for plots, e.g. ``(1e3, "mm")``.
    description
        One line for the docs.
    row
        ``row(maps) -> array``: for signals linear in the elastic coordinates ``e``, the row
        ``r`` with ``signal = r · e``, built from the field maps at the root and tip
        (``maps.root``, ``maps.tip``) and the section constants (``maps.ei``, ``maps.kga``,
        ``maps.shear``). Linear signals are also the outputs a linearised model offers.
    compute
        ``compute(ctx) -> array | None``; the default for row signals is ``row · e``.
    linear
        The signal is linear in the state (θ, e and their rates) for the ``linear`` variant.
    """

    name: str
    unit: str
    label: str
    description: str = ""
    row: Callable[[Any], FloatArray] | None = None
    compute: Callable[[Context], FloatArray | None] | None = None
    linear: bool = False
    display: tuple[float, str] | None = None

    def evaluate(self, ctx: Context) -> FloatArray | None:
        if self.compute is not None:
            return self.compute(ctx)
        if self.row is not None:
            return ctx.rows[self.name] @ ctx.e
        raise AssertionError(f"signal {self.name} has neither row nor compute")


SIGNALS: dict[str, Signal] = {}


def register(signal: Signal) -> Signal:
    """Add ``signal`` at the end of the registry (or replace one of the same name)."""
    SIGNALS[signal.name] = signal
    return signal


def signal_names() -> tuple[str, ...]:
    """Every registered signal name, in column order."""
    return tuple(SIGNALS)


def signal_table() -> str:
    """The Markdown table of :data:`SIGNALS` (name, unit, meaning) for the docs, in column
    order, after the time column ``t`` (a signal without a description shows its label)."""
    lines = ["| name | unit | meaning |", "|---|---|---|", "| `t` | s | output times |"]
    for name, signal in SIGNALS.items():
        meaning = (signal.description or signal.label).replace("|", "\\|")
        lines.append(f"| `{name}` | {signal.unit} | {meaning} |")
    return "\n".join(lines)


def check_signal_names(names: Any, key: str) -> tuple[str, ...]:
    """``names`` as a tuple, or a ConfigError on ``key``: not a list of registered signal
    names (with the closest name for a misspelt one)."""
    if isinstance(names, str) or not isinstance(names, Sequence):
        raise ConfigError(key, "a list of signal names", names)
    for name in names:
        if name not in SIGNALS:
            close = difflib.get_close_matches(str(name), list(SIGNALS), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(key, "signal names" + hint, name)
    return tuple(names)


class SignalSource(Protocol):
    """What the signals ask of the equations of motion (a run's ``Context.eom``): the part of
    :class:`spinbeam.physics.equations.EquationsOfMotion` this layer sees."""

    def signal(self, name: str, ctx: Context) -> FloatArray | None:
        """The named signal computed the model's own way, or ``None`` for the default."""
        ...

    def hub_torque(self, ctx: Context) -> FloatArray:
        """The hub torque (N m) at the output times."""
        ...

    def energy(self, ctx: Context) -> FloatArray:
        """The energy or Jacobi integral (J) at the output times."""
        ...

    def load_power(self, ctx: Context) -> FloatArray | None:
        """The power of the external loads (W), ``None`` without loads."""
        ...

    def dissipation_power(self, ctx: Context) -> FloatArray | None:
        """The power dissipated by damping (W), ``None`` when undamped."""
        ...

    def row_acceleration(self, ctx: Context, row: FloatArray) -> FloatArray:
        """The second time derivative of the linear signal ``row · y``."""
        ...


@dataclass
class Context:
    """What a signal is computed from: the solution at the output times.

    ``e``, ``e_dot``, ``e_ddot`` are the elastic coordinates as columns (shape ``(N, T)``);
    ``theta``, ``theta_dot``, ``theta_ddot`` the hub motion; ``rows`` the output rows of the
    Ritz assembly; ``eom`` the equations of motion (for signals that need the physics).
    Signals computed once are kept, so one signal may use another (``ctx.get("hub_torque")``).

    The accelerations may be given as arrays or as ``accelerations``, a function returning
    ``(theta_ddot, e_ddot)`` that is called the first time one that is not given is read (a
    run that reports only displacement signals never solves for them; under the velocity
    drive θ̈ is the maneuver's, given, and the hub torque needs only ``c·ë``, which the
    equations may take from the modal coordinates without solving for ``ë``; a free hub's
    θ̈ may come from ``hub_acceleration``, a function returning it without ``ë`` or
    ``None``).

    ``modal`` holds the integrator's own coordinates, ``(x, x_dot)`` with ``y = Φ x`` in the
    modes ``eom.modes()``, when it integrated in them: the equations may then compute the
    energy and the hub torque from them (diagonal mass and stiffness) instead of from ``y``.
    """

    t: FloatArray
    theta: FloatArray
    theta_dot: FloatArray
    e: FloatArray
    e_dot: FloatArray
    rows: dict[str, FloatArray]
    eom: SignalSource
    theta_ddot_given: FloatArray | None = None
    e_ddot_given: FloatArray | None = None
    accelerations: Callable[[], tuple[FloatArray, FloatArray]] | None = None
    hub_acceleration: Callable[[], FloatArray | None] | None = None
    modal: tuple[FloatArray, FloatArray] | None = None
    cache: dict[str, FloatArray | None] = field(default_factory=dict)
    _solved_theta_ddot: FloatArray | None = field(default=None, init=False, repr=False)

    def _solve(self) -> None:
        assert self.accelerations is not None, "Context needs accelerations"
        self._solved_theta_ddot, self.e_ddot_given = self.accelerations()

    @property
    def theta_ddot(self) -> FloatArray:
        # the same θ̈ whichever signal asks first: a free hub's from ``hub_acceleration``
        # (without ë) when it gives one, else the one solved with ë
        if self.theta_ddot_given is None and self.hub_acceleration is not None:
            self.theta_ddot_given = self.hub_acceleration()
            self.hub_acceleration = None  # asked once
        if self.theta_ddot_given is None:  # solved with ë
            if self._solved_theta_ddot is None:
                self._solve()
            self.theta_ddot_given = self._solved_theta_ddot
        assert self.theta_ddot_given is not None
        return self.theta_ddot_given

    @property
    def e_ddot(self) -> FloatArray:
        if self.e_ddot_given is None:
            self._solve()
        assert self.e_ddot_given is not None
        return self.e_ddot_given

    def get(self, name: str) -> FloatArray | None:
        """The named signal (``None`` if it does not apply to this run)."""
        if name not in self.cache:
            value = self.eom.signal(name, self)
            if value is None:
                value = SIGNALS[name].evaluate(self)
            self.cache[name] = (
                None if value is None else np.broadcast_to(value, self.t.shape).astype(float)
            )
        return self.cache[name]

    def all(self) -> dict[str, FloatArray]:
        """Every signal that applies, in registry order."""
        out = {}
        for name in SIGNALS:
            value = self.get(name)
            if value is not None:
                out[name] = value
        return out


class LazySignals(Mapping[str, FloatArray]):
    """A run's signals, each computed from its :class:`Context` when first read.

    ``signals["energy"]``, ``"energy" in signals`` and ``result.energy`` compute that signal
    (and what it reads) only; iterating, ``len`` and copying compute every signal that
    applies, in registry order, as an eager run would. The values do not depend on the
    order of access (the context's accelerations are solved the same way whichever signal
    asks first). Non-finite states give NaN without numpy's warnings, as during the run.
    Pickled, it is the plain dictionary of every signal.

    Until every signal has been computed it keeps the context, and with it the run's
    states (under the torque drive a copy the size of the coordinates and their rates);
    once they all have been, it keeps only the signals.
    """

    def __init__(self, ctx: Context) -> None:
        self._ctx: Context | None = ctx
        self._every: dict[str, FloatArray] | None = None

    def __getitem__(self, name: str) -> FloatArray:
        if self._every is not None or self._ctx is None:
            return self._all()[name]
        if name not in SIGNALS:
            raise KeyError(name)
        with np.errstate(all="ignore"):
            value = self._ctx.get(name)
        if value is None:
            raise KeyError(name)
        return value

    def _all(self) -> dict[str, FloatArray]:
        if self._every is None:
            assert self._ctx is not None
            with np.errstate(all="ignore"):
                self._every = self._ctx.all()
            self._ctx = None  # the states are no longer needed
        return self._every

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())

    def __repr__(self) -> str:
        return f"LazySignals({list(self._all())})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (dict, (self._all(),))


def cumulative(t: FloatArray, power: FloatArray) -> FloatArray:
    """``∫₀ᵗ P dt`` by cumulative Simpson's rule on the output grid (trapezoids below 3
    points)."""
    if t.size >= 3:
        steps = np.diff(t)
        if np.ptp(steps) <= 1e-9 * steps[0]:  # the usual equally spaced output grid
            return _simpson_equal(np.asarray(power, dtype=float), float(steps[0]))
        from scipy.integrate import cumulative_simpson  # start-up

        return np.asarray(cumulative_simpson(power, x=t, initial=0.0))
    steps = 0.5 * (power[1:] + power[:-1]) * np.diff(t)
    return np.concatenate([[0.0], np.cumsum(steps)])


def _simpson_equal(power: FloatArray, h: float) -> FloatArray:
    """SciPy's ``cumulative_simpson(power, dx=h, initial=0)``, bit for bit, in a third of its
    time (it is on every run's path): the integral over each interval from the parabola
    through it and its neighbour, the next one for even intervals and the previous one for
    odd ones and the last, then their running sum (``tests/test_equations.py`` pins the two)."""
    f1, f2, f3 = power[:-2:2], power[1:-1:2], power[2::2]
    d = h / 3
    sub = np.empty(power.size - 1)
    sub[:-1:2] = d * (5 * f1 / 4 + 2 * f2 - f3 / 4)  # [t_i, t_i+1] from t_i, t_i+1, t_i+2
    odd = sub[1::2]
    odd[:] = (d * (5 * f3 / 4 + 2 * f2 - f1 / 4))[: odd.size]  # [t_i+1, t_i+2] from the same
    sub[-1] = d * (5 * power[-1] / 4 + 2 * power[-2] - power[-3] / 4)
    out = np.empty(power.size)
    out[0] = 0.0
    np.cumsum(sub, out=out[1:])
    return out


def _work(ctx: Context) -> FloatArray:
    """∫ M θ̇ dt."""
    power = ctx.get("hub_torque")
    assert power is not None
    return cumulative(ctx.t, power * ctx.theta_dot)


def _power_integral(
    power_of: Callable[[SignalSource, Context], FloatArray | None],
) -> Callable[[Context], FloatArray | None]:
    def compute(ctx: Context) -> FloatArray | None:
        power = power_of(ctx.eom, ctx)
        return None if power is None else cumulative(ctx.t, np.asarray(power, dtype=float))

    return compute


def _row_acceleration(ctx: Context, name: str) -> FloatArray:
    """The acceleration of a row signal: the equations' own (by rows, without solving for
    the beam's accelerations)."""
    return np.asarray(ctx.eom.row_acceleration(ctx, ctx.rows[name]))


def _root_shear(maps: Any) -> FloatArray:
    root = maps.root
    if maps.shear:
        return np.asarray(maps.kga * (root.dw[:, 0] - root.psi[:, 0]))
    return np.asarray(-maps.ei * root.d3w[:, 0])


for _signal in (
    Signal(
        "theta",
        "rad",
        "hub angle θ",
        "hub angle (prescribed under the velocity drive)",
        compute=lambda ctx: ctx.theta,
        linear=True,
    ),
    Signal(
        "theta_dot",
        "rad/s",
        "hub rate θ̇",
        "hub rate",
        compute=lambda ctx: ctx.theta_dot,
        linear=True,
    ),
    Signal(
        "theta_ddot",
        "rad/s^2",
        "hub acceleration θ̈",
        "hub acceleration",
        compute=lambda ctx: ctx.theta_ddot,
    ),
    Signal(
        "hub_torque",
        "N m",
        "hub torque M",
        "prescribed (torque drive) or needed to follow the profile (velocity drive)",
        compute=lambda ctx: ctx.eom.hub_torque(ctx),
        linear=True,
    ),
    Signal(
        "tip_deflection",
        "m",
        "tip deflection w(L)",
        "w(L), relative to the rotating hub frame; negative when the tip lags",
        row=lambda maps: maps.tip.w[:, 0],
        linear=True,
        display=(1e3, "mm"),
    ),
    Signal(
        "tip_slope",
        "rad",
        "tip section rotation ψ(L)",
        "ψ(L), the tip section's rotation relative to the hub",
        row=lambda maps: maps.tip.psi[:, 0],
        linear=True,
        display=(1e3, "mrad"),
    ),
    Signal(
        "root_moment",
        "N m",
        "root bending moment EIψ'(0)",
        "EI ψ'(0)",
        row=lambda maps: maps.ei * maps.root.dpsi[:, 0],
        linear=True,
    ),
    Signal(
        "root_shear",
        "N",
        "root shear force κGA(w'(0) − ψ(0))",
        "κGA (w'(0) − ψ(0)); Euler–Bernoulli: −EI w'''(0)",
        row=_root_shear,
        linear=True,
    ),
    Signal(
        "tip_acceleration",
        "m/s^2",
        "tip acceleration ẅ(L)",
        "ẅ(L), the tip's acceleration relative to the rotating hub frame (a tip "
        "accelerometer's reading less the frame's own); it refines the peaks of w(L)",
        compute=lambda ctx: _row_acceleration(ctx, "tip_deflection"),
    ),
    Signal(
        "tip_axial_displacement",
        "m",
        "tip axial displacement u(L)",
        "u(L) along the undeformed beam in the hub frame; negative when the tip is drawn in "
        "(geometrically exact variant only)",
        compute=lambda ctx: None,
        display=(1e3, "mm"),
    ),
    Signal(
        "root_axial_force",
        "N",
        "root axial force EAu′(0)",
        "the exact normal force at the clamped root (geometrically exact variant only)",
        compute=lambda ctx: None,
    ),
    Signal(
        "energy",
        "J",
        "Jacobi integral h",
        "the Jacobi integral (energy in the hub frame); changes only by the hub work "
        "(and the dissipated work) for the conservative variants",
        compute=lambda ctx: ctx.eom.energy(ctx),
    ),
    Signal(
        "work",
        "J",
        "hub work ∫M θ̇ dt",
        "work done by the hub torque, cumulative Simpson's rule on the output grid",
        compute=_work,
    ),
    Signal(
        "load_work",
        "J",
        "load work",
        "work done by the external loads (tip force and moment, distributed load, gravity); "
        "only with [loads]",
        compute=_power_integral(lambda eom, ctx: eom.load_power(ctx)),
    ),
    Signal(
        "dissipated_work",
        "J",
        "dissipated work ∫ėᵀCė dt",
        "energy removed by the structural damping; only with [damping]",
        compute=_power_integral(lambda eom, ctx: eom.dissipation_power(ctx)),
    ),
):
    register(_signal)
