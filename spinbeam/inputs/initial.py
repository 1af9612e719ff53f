"""Initial conditions: the hub's angle and rate, and the beam's initial deformation.

``[initial]`` takes

* ``angle`` (rad): the hub angle at t = 0 (both drives; it matters to gravity and to the
  ``theta`` output);
* ``rate`` (rad/s): the hub rate at t = 0, torque drive only (under the velocity drive the
  maneuver prescribes it); default: the maneuver's initial rate;
* the beam's shape at t = 0, either ``tip_deflection`` (m): the static shape under a tip
  force that gives this tip deflection (a "pluck", released at t = 0), or
  ``modal_amplitudes`` (m): amplitudes of the non-rotating clamped modes, each mode scaled to
  a largest deflection of 1 (positive; so the first mode's amplitude is its tip deflection);
* ``modal_velocities`` (m/s): the modal velocities in the same modes (default: at rest).

The bending plane is the model's (``model.bending``): in-plane or out-of-plane.

Examples
--------
>>> from spinbeam.inputs.initial import Initial
>>> Initial(tip_deflection=0.01).describe()
'released from a static tip deflection of 0.01 m'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from spinbeam.core.checks import documented, param, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.inputs.case import Section

__all__ = ["Initial"]


@documented
@dataclass(frozen=True)
class Initial(Section):
    """The state at t = 0 (see the module docstring)."""

    section: ClassVar[str] = "initial"
    config_alternatives: ClassVar[tuple[tuple[str, ...], ...]] = (
        ("tip_deflection", "modal_amplitudes"),
    )

    angle: float = param(0.0, kind="finite", unit="rad", help="Hub angle at t = 0.")
    rate: float | None = param(
        None,
        kind="finite",
        unit="rad/s",
        optional=True,
        help="Hub rate at t = 0 (torque drive; default: the maneuver's initial rate).",
    )
    tip_deflection: float | None = param(
        None,
        kind="finite",
        unit="m",
        optional=True,
        help="Release from the static shape under a tip force with this tip deflection.",
    )
    modal_amplitudes: tuple[float, ...] | None = param(
        None,
        kind="numbers",
        unit="m",
        optional=True,
        help="Amplitudes of the non-rotating clamped modes (each scaled to max |w| = 1).",
    )
    modal_velocities: tuple[float, ...] | None = param(
        None,
        kind="numbers",
        unit="m/s",
        optional=True,
        help="Modal velocities in the same modes (default: at rest).",
    )

    def __post_init__(self) -> None:
        validate_fields(self, "initial")
        if self.tip_deflection is not None and self.modal_amplitudes is not None:
            raise ConfigError(
                "initial.tip_deflection",
                "either initial.tip_deflection or initial.modal_amplitudes, not both",
            )

    @property
    def deformed(self) -> bool:
        """Whether the beam starts deformed or moving."""
        return any(
            v is not None and (not isinstance(v, tuple) or any(v))
            for v in (self.tip_deflection, self.modal_amplitudes, self.modal_velocities)
        )

    def check(self, drive: str, modes: int | None = None) -> None:
        """Raise a ConfigError if this does not fit the drive (or the number of modes, when
        known).

        Parameters
        ----------
        drive
            The model's drive, ``"velocity"`` or ``"torque"``.
        modes
            The model's number of modes, or ``None`` when not yet known.
        """
        if self.rate is not None and drive != "torque":
            raise ConfigError(
                "initial.rate",
                "no value under the velocity drive (the maneuver prescribes the hub rate); "
                "it sets the free hub's rate with model.drive = 'torque'",
                self.rate,
            )
        for key in ("modal_amplitudes", "modal_velocities"):
            values = getattr(self, key)
            if values is not None and modes is not None and len(values) > modes:
                raise ConfigError(
                    f"initial.{key}",
                    f"at most {modes} values (the model has {modes} modes)",
                    f"{len(values)} values",
                )

    def describe(self) -> str:
        """One line for captions and reports."""
        parts = []
        if self.tip_deflection is not None:
            parts.append(f"released from a static tip deflection of {self.tip_deflection:g} m")
        if self.modal_amplitudes is not None:
            parts.append("modal amplitudes " + ", ".join(f"{a:g}" for a in self.modal_amplitudes))
        if self.modal_velocities is not None:
            parts.append("modal velocities " + ", ".join(f"{a:g}" for a in self.modal_velocities))
        if self.angle:
            parts.append(f"hub angle {self.angle:g} rad")
        if self.rate is not None:
            parts.append(f"hub rate {self.rate:g} rad/s")
        return "; ".join(parts) or "at rest"

    def to_config(self) -> dict[str, Any]:
        """The ``[initial]`` values that rebuild this object (unset ones left out)."""
        out = super().to_config()
        for key in ("modal_amplitudes", "modal_velocities"):
            if key in out:
                out[key] = list(out[key])
        return out
