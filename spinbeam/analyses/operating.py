"""The state a linearisation is about: steady spin, or the state a run passes through.

:func:`~spinbeam.linearize` and :func:`~spinbeam.natural_frequencies` linearise about an
:class:`OperatingPoint`: a steady spin rate, the hub angle gravity acts at and the time the
static loads take their values at. Given a spin rate, it is steady spin under the loads at
t = 0 with gravity at the initial hub angle. Given a run's result and a time ``t``
(:func:`from_run`), it is the steady state the run passes through at ``t``:

* **spin rate**: under the velocity drive the prescribed θ̇(t); under the torque drive the
  rate that holds the run's angular momentum about the hub axis at ``t`` with the beam at rest
  relative to the hub (``steady_rate`` of the equations: ``H/μ`` for the small-deflection
  variants; ``m(e*) Ω = H`` with the deformed beam's inertia for the exact one). The hub's
  jitter as the beam vibrates is left out; what remains is the rate the hub would turn at
  once the vibration is gone.
* **hub angle**: the run's θ(t), where gravity acts;
* **loads**: their values at ``t``.

The variants that linearise about their own deformed equilibrium (the geometrically exact
beam) use all three. The small-deflection variants use the spin rate only: their plant does
not depend on the loads.

Under gravity the only steady state is at rest: the hub must be at rest at ``t`` (its rate at
most :data:`AT_REST` of the run's largest), and the spin rate is then 0. The state used is the
run's output row nearest ``t``; its time is the operating point's ``time``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import VARIANTS
from spinbeam.inputs.case import Case
from spinbeam.inputs.config import load_config
from spinbeam.outputs.results import SimulationResult
from spinbeam.physics.equations import EquationsOfMotion
from spinbeam.simulation.simulate import equations_of

__all__ = ["AT_REST", "OperatingPoint", "case_of", "from_run", "operating_case"]

#: Under gravity, the hub counts as at rest where its rate is at most this share of the
#: run's largest hub rate.
AT_REST = 0.01


@dataclass(frozen=True)
class OperatingPoint:
    """A steady state to linearise about.

    Parameters
    ----------
    spin_rate
        The steady hub rate Ω (rad/s).
    angle
        The hub angle gravity acts at (rad); ``None``: the case's initial angle.
    time
        The time the static loads take their values at (s).
    source
        Where it comes from (``"steady spin"`` or ``"run at t = … s"``).
    """

    spin_rate: float
    angle: float | None = None
    time: float = 0.0
    source: str = "steady spin"

    def hub_angle(self, case: Case) -> float:
        """The hub angle gravity acts at: :attr:`angle`, or the case's initial angle."""
        if self.angle is not None:
            return self.angle
        return case.initial.angle if case.initial is not None else 0.0

    def as_dict(self) -> dict[str, Any]:
        """Its fields, for a file's metadata."""
        return asdict(self)


def from_run(result: SimulationResult, time: Any) -> tuple[Case, OperatingPoint]:
    """The case of ``result`` and the operating point its run passes through at ``time`` (s;
    module docstring).

    Parameters
    ----------
    result
        A run (:func:`spinbeam.run`, or :func:`spinbeam.load_result` of a saved one).
    time
        The time of the run's state (s), within the run.
    """
    case = result.case
    if case is None:
        raise ConfigError("result", "a result whose case can be rebuilt", "a result without one")
    t = np.asarray(result.t, dtype=float)
    if t.size == 0:
        raise ConfigError("result", "a result with at least one output row", "an empty one")
    span = f"a time within the run, {t[0]:g} to {t[-1]:g} s"
    if isinstance(time, bool) or not isinstance(time, int | float | np.floating):
        raise ConfigError("time", span, time)
    if not math.isfinite(float(time)) or not t[0] <= float(time) <= t[-1]:
        raise ConfigError("time", span, time)
    row = int(np.argmin(np.abs(t - float(time))))
    at = float(t[row])
    theta, rate = float(result.theta[row]), float(result.theta_dot[row])
    eom: EquationsOfMotion = equations_of(case)
    gravity = (
        VARIANTS.get(case.model.variant).large_deflection
        and case.loads is not None
        and case.loads.gravity > 0.0
    )
    if eom.free_hub:  # the rate that holds the run's angular momentum, the beam at rest
        y = np.concatenate([[theta], result.coordinates[row]])
        yd = np.concatenate([[rate], result.coordinate_rates[row]])
        angle = theta if gravity else None
        rate = eom.steady_rate(eom.hub_momentum(y, yd), angle=angle, time=at)
    if gravity:
        largest = float(np.max(np.abs(result.theta_dot)))
        if abs(rate) > AT_REST * largest:
            raise ConfigError(
                "time",
                f"a time the hub is at rest (under gravity the only steady state; its rate "
                f"at most {AT_REST:g} × the run's largest, {largest:.4g} rad/s)",
                f"{time} (a steady rate of {rate:.4g} rad/s there)",
            )
        rate = 0.0
    return case, OperatingPoint(rate, theta, at, f"run at t = {at:g} s")


def case_of(config: str | Path | Mapping[str, Any] | Case, model: Mapping[str, Any]) -> Case:
    """The case of ``config`` (a case, a preset name, a TOML path or a config dict) with the
    ``[model]`` overrides ``model``, checked by its variant."""
    if isinstance(config, Case):
        case = config.with_model(**model) if model else config
    else:
        case = load_config(config, overrides={"model": dict(model)} if model else None)
    VARIANTS.get(case.model.variant).check_model(case.model)
    return case


def _rate(spin_rate: Any) -> float:
    if isinstance(spin_rate, bool) or not isinstance(spin_rate, int | float | np.floating):
        raise ConfigError("spin_rate", "a finite spin rate (rad/s)", spin_rate)
    if not math.isfinite(float(spin_rate)):
        raise ConfigError("spin_rate", "a finite spin rate (rad/s)", spin_rate)
    return float(spin_rate)


def operating_case(
    config: str | Path | Mapping[str, Any] | Case | SimulationResult,
    spin_rate: Any,
    time: Any,
    model: Mapping[str, Any],
) -> tuple[Case, OperatingPoint]:
    """The case and the operating point an analysis is about: steady spin at ``spin_rate``
    (``None``: 0) of the case ``config``, or (``config`` a run's result) the state the run
    passes through at ``time`` (:func:`from_run`); ``model`` overrides ``[model]`` keys of
    the case analysed (the operating point is the run's own)."""
    if isinstance(config, SimulationResult):
        if spin_rate is not None:
            raise ConfigError(
                "spin_rate", "no spin rate with a run (the run's state at time= gives it)",
                spin_rate,
            )  # fmt: skip
        if time is None:
            raise ConfigError("time", "the time (s) of the run's state to linearise about", None)
        case, point = from_run(config, time)
        return case_of(case, model), point
    if time is not None:
        raise ConfigError(
            "time", "a run's result as the first argument (time= picks its state)", time
        )
    rate = _rate(0.0 if spin_rate is None else spin_rate)
    return case_of(config, model), OperatingPoint(rate)
