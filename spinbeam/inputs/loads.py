"""External loads on the beam: tip force and moment, a distributed load, gravity.

``[loads]`` takes

* ``tip_force`` (N): a force at the tip, transverse to the undeformed beam in the plane of
  bending, turning with the hub (a follower load in the hub frame, positive along +w);
* ``tip_moment`` (N m): a moment on the tip section, positive in the sense of ψ;
* ``distributed`` (N/m): a transverse load ``q(x, t) = f(x) g(t)``, with ``f`` given by the
  coefficients of a polynomial in ``ξ = x/L`` (``[q₀]`` uniform, ``[0, q₁]`` a ramp) or, from
  Python, a function of ``x`` (m); ``distributed_time`` is ``g(t)`` (default 1);
* ``gravity`` (m/s²) along the fixed inertial direction ``gravity_direction`` (rad, measured
  like θ from the beam's direction at θ = 0; default −π/2: "down" when the beam starts
  horizontal): a hub turning in a vertical plane (in-plane bending only; out-of-plane, give
  the weight as a distributed load, ``distributed = [−ρ A g]``).

A plug-in load type (:mod:`spinbeam.physics.loads`) adds its own key, a function of time.

Each of ``tip_force``, ``tip_moment`` and ``distributed_time`` is a function of time
(:mod:`spinbeam.core.timefunctions`): a number, a table ``{times = [...], values = [...]}`` or a
Python callable. Tables and numbers are integrated exactly.

Examples
--------
>>> from spinbeam.inputs.loads import Loads
>>> loads = Loads(tip_force={"times": [0.0, 0.01], "values": [1.0, 0.0]})
>>> loads.describe()
'tip force (table of 2 samples)'
>>> Loads(distributed=(2.0, -1.0)).distribution([0.0, 0.5])
array([2. , 1.5])
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from spinbeam.core.checks import Param, check_numbers, documented, param, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import LOAD_TYPES
from spinbeam.core.timefunctions import EXPECTED, Constant, TimeFunction, TimeTable, time_function
from spinbeam.inputs.case import Section

__all__ = ["Loads"]

FloatArray = NDArray[np.float64]


def _distribution(key: str, value: Any) -> tuple[float, ...] | Callable[[Any], Any]:
    if callable(value) and not isinstance(value, list | tuple):
        return value
    out = check_numbers(key, value, unit="N/m", maximum_length=40)
    if not out:
        raise ConfigError(key, "at least one polynomial coefficient (N/m)", value)
    return out


def _extra(key: str, value: Any) -> tuple[tuple[str, TimeFunction], ...]:
    """``(name, g(t))`` pairs of registered plug-in load types, each ``g`` a time function."""
    out = []
    for name, g in value:
        if name not in _PLUGIN_KEYS:
            raise ConfigError(f"loads.{name}", "a registered plug-in load type", name)
        unit = LOAD_TYPES.get(name).unit
        out.append((str(name), time_function(f"loads.{name}", g, unit=unit)))
    return tuple(out)


class _PluginKeys(Mapping[str, Param]):
    """The ``[loads]`` keys of the plug-in load types (those that are not a field of
    :class:`Loads`), read from :data:`~spinbeam.core.registry.LOAD_TYPES` when asked."""

    def _names(self) -> list[str]:
        return [name for name, load in LOAD_TYPES.items() if not load.builtin]

    def __getitem__(self, name: str) -> Param:
        load = LOAD_TYPES.get(name) if name in self._names() else None
        if load is None:
            raise KeyError(name)
        return Param(
            kind="custom",
            parser=partial(time_function, unit=load.unit),
            what=f"{EXPECTED} ({load.unit})",
            unit=load.unit,
            optional=True,
            help=f"{load.help[:1].upper()}{load.help[1:]} (a plug-in load type): a number, a "
            "table {times, values} or a Python function of t.",
        )

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())


_PLUGIN_KEYS = _PluginKeys()


@documented
@dataclass(frozen=True)
class Loads(Section):
    """External loads (see the module docstring); ``None`` fields are absent. ``extra``
    holds the plug-in load types' magnitudes, ``(name, g(t))`` in the order given."""

    section: ClassVar[str] = "loads"
    config_extras: ClassVar[Mapping[str, Param]] = _PLUGIN_KEYS

    tip_force: TimeFunction | None = param(
        None,
        kind="custom",
        parser=partial(time_function, unit="N"),
        what=EXPECTED + " (N)",
        unit="N",
        optional=True,
        help="Transverse tip force in the plane of bending (hub frame, along +w): a number, a "
        "table {times, values} or a Python function of t.",
    )
    tip_moment: TimeFunction | None = param(
        None,
        kind="custom",
        parser=partial(time_function, unit="N m"),
        what=EXPECTED + " (N m)",
        unit="N m",
        optional=True,
        help="Moment on the tip section (sense of ψ): a number, a table or a function of t.",
    )
    distributed: tuple[float, ...] | Callable[[Any], Any] | None = param(
        None,
        kind="custom",
        parser=_distribution,
        what="a list of polynomial coefficients in x/L (N/m) or a Python function of x",
        unit="N/m",
        optional=True,
        help="Transverse load f(x): coefficients of a polynomial in ξ = x/L ([q0]: uniform).",
    )
    distributed_time: TimeFunction = param(
        Constant(1.0),
        kind="custom",
        parser=time_function,
        what=EXPECTED,
        shown_default="1",
        help="Time factor g(t) of the distributed load q = f(x) g(t).",
    )
    gravity: float = param(
        0.0, unit="m/s^2", strict=False, help="Gravitational acceleration (in-plane bending)."
    )
    gravity_direction: float = param(
        -math.pi / 2,
        kind="finite",
        unit="rad",
        shown_default="−π/2",
        help="Direction of gravity in the inertial frame, measured like θ from the beam at θ = 0.",
    )

    extra: tuple[tuple[str, TimeFunction], ...] = param(
        (),
        kind="custom",
        config=False,
        parser=lambda key, value: _extra(key, value),
        help="The plug-in load types' magnitudes, (name, g(t)) pairs (their [loads] keys).",
    )

    def __post_init__(self) -> None:
        validate_fields(self, "loads")

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Loads:
        """Build from checked config values: the plug-in load types' keys go to ``extra``.

        Parameters
        ----------
        values
            The section's checked config values, by key.
        context
            The sections built so far (unused).
        """
        plugin = cls.config_extras
        extra = tuple((k, v) for k, v in values.items() if k in plugin and v is not None)
        return cls(**{k: v for k, v in values.items() if k not in plugin}, extra=extra)

    @property
    def active(self) -> bool:
        """Whether any load is set (a tip force or moment, a distributed load, gravity)."""
        return (
            self.tip_force is not None
            or self.tip_moment is not None
            or self.distributed is not None
            or self.gravity > 0.0
            or bool(self.extra)
        )

    def distribution(self, x_over_length: ArrayLike) -> FloatArray:
        """``f`` at ``ξ = x/L`` (N/m) for polynomial coefficients (a callable gets ``x/L``
        from :meth:`load_density`).

        Parameters
        ----------
        x_over_length
            Stations ``ξ = x/L`` along the beam.
        """
        xi = np.asarray(x_over_length, dtype=float)
        assert not callable(self.distributed) and self.distributed is not None
        return np.polynomial.polynomial.polyval(xi, np.asarray(self.distributed))

    def load_density(self, x: FloatArray, length: float) -> FloatArray:
        """``f(x)`` (N/m) at positions ``x`` (m).

        Parameters
        ----------
        x
            Stations along the beam (m).
        length
            The beam's length L (m).
        """
        if callable(self.distributed):
            values = np.array([float(self.distributed(float(v))) for v in x])
            if not np.all(np.isfinite(values)):
                raise ConfigError("loads.distributed", "a function of x with finite values")
            return values
        return self.distribution(x / length)

    def timed(self) -> list[tuple[str, TimeFunction]]:
        """The time-dependent loads present: ``(name, g)`` with name in tip_force,
        tip_moment, distributed, then the plug-in load types'."""
        out = []
        if self.tip_force is not None:
            out.append(("tip_force", self.tip_force))
        if self.tip_moment is not None:
            out.append(("tip_moment", self.tip_moment))
        if self.distributed is not None:
            out.append(("distributed", self.distributed_time))
        return out + list(self.extra)

    def describe(self) -> str:
        """One line for captions and reports."""

        def text(g: TimeFunction) -> str:
            if isinstance(g, Constant):
                return f"{g.value:g}"
            if isinstance(g, TimeTable):
                return f"table of {len(g.times)} samples"
            return "function of t"

        def one(name: str, unit: str, g: TimeFunction) -> str:
            label = name.replace("_", " ")
            return (
                f"{label} {g.value:g} {unit}" if isinstance(g, Constant) else f"{label} ({text(g)})"
            )

        parts = [
            one(name, unit, g)
            for name, unit, g in (("tip_force", "N", self.tip_force),
                                  ("tip_moment", "N m", self.tip_moment))
            if g is not None
        ]  # fmt: skip
        if self.distributed is not None:
            parts.append("distributed load")
        parts += [one(name, LOAD_TYPES.get(name).unit, g) for name, g in self.extra]
        if self.gravity > 0.0:
            parts.append(f"gravity {self.gravity:g} m/s² at {self.gravity_direction:.4g} rad")
        return ", ".join(parts) or "no loads"

    def to_config(self) -> dict[str, Any]:
        """The ``[loads]`` values that rebuild this object (unset loads left out)."""
        out: dict[str, Any] = {}
        for name in ("tip_force", "tip_moment"):
            value = getattr(self, name)
            if value is not None:
                out[name] = value.to_config()
        if self.distributed is not None:
            out["distributed"] = (
                self.distributed if callable(self.distributed) else list(self.distributed)
            )
            out["distributed_time"] = self.distributed_time.to_config()
        if self.gravity > 0.0:
            out["gravity"] = self.gravity
            out["gravity_direction"] = self.gravity_direction
        for name, g in self.extra:
            out[name] = g.to_config()
        return out
