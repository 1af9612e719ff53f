"""Feedback torque laws for the torque drive: a built-in PD law or any Python callable.

``[control]`` turns the torque drive into a closed loop. The ``[maneuver]`` is then the
*reference* motion θ_ref(t) (a profile with a hub motion: quintic, spin-up, constant, an
angle table), and the hub torque is

    M = sat( M_ff(t) + k_p (θ_ref − θ) + k_d (θ̇_ref − θ̇) )        (law = "pd")

with the feed-forward ``M_ff = μ θ̈_ref`` (the paper's open-loop torque; ``feedforward =
false`` drops it) and ``sat`` the optional symmetric limit ``±saturation``. From Python the law
may be any callable ``law(t, state) -> M`` (N m); ``state`` exposes the named signals at that
instant (:class:`ControlState`: ``theta``, ``theta_dot``, ``tip_deflection``, ``tip_slope``,
``root_moment``, ``root_shear``, the reference ``theta_ref``, ``theta_dot_ref``,
``theta_ddot_ref``, and the Ritz coordinates ``e``, ``e_dot``). The saturation applies to a
callable too. A law that returns a non-finite torque stops the run with an error naming
``control.law`` and the time.

Examples
--------
>>> from spinbeam.inputs.control import Control
>>> Control(law="pd", kp=50.0, kd=4.0, saturation=20.0).describe()
'PD law kp = 50 N m/rad, kd = 4 N m s/rad, with feed-forward, saturated at ±20 N m'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.checks import documented, param, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import PROFILES
from spinbeam.inputs.case import Section

__all__ = ["LAWS", "Control", "ControlState"]

FloatArray = NDArray[np.float64]

#: The built-in laws a config file can name.
LAWS = ("pd",)


def _law(key: str, value: Any) -> str | Callable[..., Any]:
    if isinstance(value, str):
        if value not in LAWS:
            raise ConfigError(key, "one of " + ", ".join(map(repr, LAWS)) + " or, from Python, "
                              "a callable law(t, state) -> torque", value)  # fmt: skip
        return value
    if callable(value):
        return value
    raise ConfigError(key, "'pd' or a callable law(t, state) -> torque (N m)", value)


class ControlState:
    """The state a torque law sees at one instant: named signals (SI units).

    Attributes are computed when read: ``t``, ``theta``, ``theta_dot``, ``e``, ``e_dot``,
    ``theta_ref``, ``theta_dot_ref``, ``theta_ddot_ref`` and every linear output signal
    (``tip_deflection``, ``tip_slope``, ``root_moment``, ``root_shear``). ``e`` and ``e_dot``
    are read-only copies.

    Parameters
    ----------
    t
        Time (s).
    theta, theta_dot
        Hub angle (rad) and rate (rad/s).
    e, e_dot
        The beam's Ritz coordinates and their rates (copied, read-only).
    rows
        The linear output signals' rows acting on ``e``, by name.
    reference
        The maneuver's reference angle, rate and acceleration at ``t``.
    """

    __slots__ = ("_reference", "_rows", "e", "e_dot", "t", "theta", "theta_dot")

    def __init__(
        self,
        t: float,
        theta: float,
        theta_dot: float,
        e: FloatArray,
        e_dot: FloatArray,
        rows: dict[str, FloatArray],
        reference: tuple[float, float, float],
    ) -> None:
        self.t, self.theta, self.theta_dot = t, theta, theta_dot
        # copies the law may read but not change (a live view would change the integration)
        self.e, self.e_dot = np.array(e, dtype=float), np.array(e_dot, dtype=float)
        self.e.flags.writeable = False
        self.e_dot.flags.writeable = False
        self._rows, self._reference = rows, reference

    @property
    def theta_ref(self) -> float:
        """The maneuver's reference hub angle at ``t`` (rad)."""
        return self._reference[0]

    @property
    def theta_dot_ref(self) -> float:
        """The maneuver's reference hub rate at ``t`` (rad/s)."""
        return self._reference[1]

    @property
    def theta_ddot_ref(self) -> float:
        """The maneuver's reference hub acceleration at ``t`` (rad/s²)."""
        return self._reference[2]

    def __getattr__(self, name: str) -> float:
        rows = object.__getattribute__(self, "_rows")
        if name in rows:
            return float(rows[name] @ object.__getattribute__(self, "e"))
        known = ["t", "theta", "theta_dot", "theta_ref", "theta_dot_ref", "theta_ddot_ref"]
        raise AttributeError(
            f"the control state has no signal {name!r}; it has " + ", ".join(known + list(rows))
        )

    def __repr__(self) -> str:
        return (
            f"ControlState(t={self.t:.6g}, theta={self.theta:.6g}, theta_dot={self.theta_dot:.6g})"
        )


@documented
@dataclass(frozen=True)
class Control(Section):
    """A feedback torque law (see the module docstring)."""

    section: ClassVar[str] = "control"

    law: str | Callable[..., Any] = param(
        "pd",
        kind="custom",
        parser=_law,
        what="'pd' or a callable law(t, state) -> torque (N m)",
        help="`pd`: the built-in PD law tracking the maneuver; from Python any callable "
        "law(t, state) -> hub torque.",
    )
    kp: float = param(
        0.0,
        unit="N m/rad",
        strict=False,
        shown_default="required (pd)",
        help="PD angle gain k_p (> 0 for the PD law).",
    )
    kd: float = param(0.0, unit="N m s/rad", strict=False, help="PD rate gain k_d.")
    feedforward: bool = param(
        True, kind="bool", help="Add the reference's open-loop torque μ θ̈_ref (PD law)."
    )
    saturation: float | None = param(
        None, unit="N m", optional=True, help="Limit the torque to ±saturation (any law)."
    )
    reference: str | None = param(
        None,
        kind="choice",
        choices=PROFILES.names,
        optional=True,
        help="The reference's profile: the [maneuver] section, whose keys it reuses (default: "
        "whatever [maneuver] gives).",
    )

    def __post_init__(self) -> None:
        validate_fields(self, "control")
        if self.law == "pd" and not self.kp > 0.0:
            raise ConfigError(
                "control.kp", "a gain kp > 0 for the PD law (N m/rad; it holds the angle)", self.kp
            )

    @property
    def callable_law(self) -> bool:
        """Whether the law is a Python callable (else the built-in ``"pd"``)."""
        return callable(self.law)

    def check(self, drive: str, maneuver: Any) -> None:
        """Raise a ConfigError if the law cannot drive this case.

        Parameters
        ----------
        drive
            The model's drive.
        maneuver
            The ``[maneuver]`` (the reference), or ``None``.
        """
        if drive != "torque":
            raise ConfigError(
                "control.law",
                "model.drive = 'torque' (a feedback law sets the hub torque; under the velocity "
                "drive the hub motion is prescribed)",
                drive,
            )
        if maneuver is None or not maneuver.supports("velocity"):
            raise ConfigError(
                "maneuver.profile",
                "a reference motion for the feedback law (a profile with a hub angle: "
                "quintic, spin-up, constant or an angle table)",
                None if maneuver is None else maneuver.describe(),
            )
        if self.reference is not None and self.reference != maneuver.profile:
            raise ConfigError(
                "control.reference",
                f"the [maneuver] profile '{maneuver.profile}' (the reference reuses its keys)",
                self.reference,
            )

    def torque(
        self,
        t: FloatArray,
        theta: FloatArray,
        theta_dot: FloatArray,
        e: FloatArray,
        e_dot: FloatArray,
        rows: dict[str, FloatArray],
        maneuver: Any,
        rigid_inertia: float,
        *,
        saturate: bool = True,
    ) -> FloatArray:
        """The hub torque at times ``t`` (P,) for states as columns (``e`` is (N, P));
        ``saturate=False``: before the saturation.

        Parameters
        ----------
        t
            Times (s), (P,).
        theta, theta_dot
            Hub angle (rad) and rate (rad/s), (P,).
        e, e_dot
            Ritz coordinates and their rates, (N, P).
        rows
            The output rows a callable law may read (``state.rows``).
        maneuver
            The reference maneuver.
        rigid_inertia
            ``μ`` (kg m²).
        saturate
            Apply the saturation.
        """
        ref, ref_rate, ref_accel = (np.asarray(a, dtype=float) for a in maneuver.kinematics(t))
        if callable(self.law):
            law = self.law
            values = np.empty(t.shape)
            for j in range(t.size):
                state = ControlState(
                    float(t[j]), float(theta[j]), float(theta_dot[j]), e[:, j], e_dot[:, j], rows,
                    (float(ref[j]), float(ref_rate[j]), float(ref_accel[j])),
                )  # fmt: skip
                try:
                    values[j] = float(law(float(t[j]), state))
                except (TypeError, ValueError) as exc:
                    raise ConfigError(
                        "control.law", "a callable law(t, state) returning a torque (N m)",
                        f"{type(exc).__name__}: {exc}",
                    ) from None  # fmt: skip
        else:
            values = self._reference_terms(ref, ref_rate, ref_accel, rigid_inertia)
            values = values - self.kp * theta - self.kd * theta_dot
        # a non-finite torque is the law's fault only at a finite state: a state that has
        # already diverged passes its NaN on, and the integrator reports the divergence
        finite_state = (
            np.isfinite(theta) & np.isfinite(theta_dot)
            & np.all(np.isfinite(e), axis=0) & np.all(np.isfinite(e_dot), axis=0)
        )  # fmt: skip
        bad = ~np.isfinite(values) & finite_state
        if np.any(bad):
            j = int(np.argmax(bad))
            raise ConfigError(
                "control.law",
                "a torque law that returns finite torques (N m)",
                f"{values[j]} at t = {float(t[j]):.6g} s",
            )
        return self.saturate(values) if saturate else values

    def saturate(self, values: FloatArray) -> FloatArray:
        """``values`` clipped to ``±saturation`` (unchanged without a saturation).

        Parameters
        ----------
        values
            Torques (N m).
        """
        if self.saturation is None:
            return values
        return np.clip(values, -self.saturation, self.saturation)

    def _reference_terms(
        self, ref: Any, ref_rate: Any, ref_accel: Any, rigid_inertia: float
    ) -> FloatArray:
        out = self.kp * ref + self.kd * ref_rate
        return np.asarray(out + rigid_inertia * ref_accel if self.feedforward else out)

    def reference_forcing(self, t: FloatArray, maneuver: Any, rigid_inertia: float) -> FloatArray:
        """The PD law's terms that do not depend on the state,
        ``k_p θ_ref + k_d θ̇_ref (+ μ θ̈_ref)``, at times ``t``.

        Parameters
        ----------
        t
            Times (s).
        maneuver
            The reference maneuver.
        rigid_inertia
            ``μ`` (kg m²), for the feed-forward.
        """
        ref, ref_rate, ref_accel = (np.asarray(a, dtype=float) for a in maneuver.kinematics(t))
        return self._reference_terms(ref, ref_rate, ref_accel, rigid_inertia)

    @property
    def linear(self) -> bool:
        """The PD law, whose unsaturated part is linear in the state (the integrator puts
        ``k_p`` and ``k_d`` into the linear part and the saturation into the remainder)."""
        return self.law == "pd"

    def describe(self) -> str:
        """One line for captions and reports."""
        if callable(self.law):
            text = f"torque law {getattr(self.law, '__name__', 'callable')}"
        else:
            text = f"PD law kp = {self.kp:g} N m/rad, kd = {self.kd:g} N m s/rad"
            text += ", with feed-forward" if self.feedforward else ", no feed-forward"
        if self.saturation is not None:
            text += f", saturated at ±{self.saturation:g} N m"
        return text
