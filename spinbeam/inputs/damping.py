"""Structural damping of the beam: modal ratios, Rayleigh or material, as a config section.

``[damping]`` takes one of

* ``modal = ζ`` (every elastic mode) or ``modal = [ζ₁, ζ₂, …]`` (per mode of the non-rotating
  clamped beam with its tip body, the remaining modes taking the last value): the damping
  matrix ``C_e = M_e Φ diag(2 ζ_k ω_k) Φᵀ M_e`` with ``Φ`` the mass-normalised clamped modes;
* ``rayleigh = { mass = α, stiffness = β }``: ``C_e = α M_e + β K`` (ζ_k = α/(2ω_k) + βω_k/2);
* ``material = β``: Kelvin–Voigt damping of the beam's material, the stress resultants
  ``N + β EA ε̇``, ``Q + β κGA γ̇``, ``M + β EI κ̇``. In the geometrically exact variant the
  strain rates are those of its large-deflection strains (the damping force follows the
  deformed beam); in the small-deflection variants, whose strains are linear, it is exactly
  ``C_e = β K``.

The damping acts on the deformation only, never on the rigid rotation of the hub. The
default is no section: undamped, as in the paper.
:func:`spinbeam.discretisation.eigen.damping_matrix`
builds ``C_e``; the integrator integrates it exactly with the linear part (overdamped
modes included).

Examples
--------
>>> from spinbeam.inputs.damping import Damping
>>> Damping(modal=0.02).ratios(3)
(0.02, 0.02, 0.02)
>>> Damping(modal=(0.01, 0.05)).ratios(3)
(0.01, 0.05, 0.05)
>>> Damping.rayleigh(mass=0.5, stiffness=1e-5).describe()
'Rayleigh damping C = 0.5 M + 1e-05 K'
>>> Damping(material=1e-5).describe()
'material (Kelvin–Voigt) damping β = 1e-05 s'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from spinbeam.core.checks import Param, documented, param, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.inputs.case import Section

__all__ = ["Damping"]


@documented
@dataclass(frozen=True)
class Damping(Section):
    """Modal damping ratios ``modal`` or Rayleigh coefficients (see the module docstring)."""

    section: ClassVar[str] = "damping"
    config_extras: ClassVar[dict[str, Param]] = {
        "rayleigh": Param(
            kind="mapping",
            choices=("mass", "stiffness"),
            help="Rayleigh damping C = α M + β K: a table { mass = α (1/s), stiffness = β (s) }.",
        )
    }
    config_alternatives: ClassVar[tuple[tuple[str, ...], ...]] = (
        ("modal", "rayleigh", "material"),
    )

    modal: tuple[float, ...] | None = param(
        None,
        kind="ratios",
        optional=True,
        help="Damping ratio ζ of every elastic mode, or a list per mode of the non-rotating "
        "clamped beam (the rest take the last value); 0 <= ζ < 1.",
    )
    rayleigh_mass: float = param(
        0.0, unit="1/s", strict=False, config=False, help="Rayleigh α (C = α M + β K)."
    )
    rayleigh_stiffness: float = param(
        0.0, unit="s", strict=False, config=False, help="Rayleigh β (C = α M + β K)."
    )
    material: float = param(
        0.0,
        unit="s",
        strict=False,
        help="Kelvin–Voigt material damping β: stress resultants N + β EA ε̇, Q + β κGA γ̇, "
        "M + β EI κ̇ (the exact variant's large-deflection strain rates; C_e = β K in the "
        "small-deflection variants).",
    )

    def __post_init__(self) -> None:
        validate_fields(self, "damping")
        rayleigh = self.rayleigh_mass > 0.0 or self.rayleigh_stiffness > 0.0
        if self.modal is not None and rayleigh:
            raise ConfigError("damping.modal", "either damping.modal or damping.rayleigh, not both")
        if self.material > 0.0 and (self.modal is not None or rayleigh):
            raise ConfigError(
                "damping.material", "damping.material alone (not with modal or rayleigh)"
            )

    @classmethod
    def rayleigh(cls, *, mass: float = 0.0, stiffness: float = 0.0) -> Damping:
        """Rayleigh damping ``C = mass · M + stiffness · K``.

        Parameters
        ----------
        mass
            The mass-proportional coefficient α (1/s).
        stiffness
            The stiffness-proportional coefficient β (s).
        """
        return cls(rayleigh_mass=mass, rayleigh_stiffness=stiffness)

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Damping:
        """The damping of a ``[damping]`` section (``rayleigh = {mass, stiffness}``).

        Parameters
        ----------
        values
            The section's checked config values, by key.
        context
            The sections built so far, by name.
        """
        values = dict(values)
        table = values.pop("rayleigh", None)
        if table is not None:
            values["rayleigh_mass"] = table.get("mass", 0.0)
            values["rayleigh_stiffness"] = table.get("stiffness", 0.0)
        return cls(**values)

    def to_config(self) -> dict[str, Any]:
        """The ``[damping]`` values that rebuild this object."""
        if self.modal is not None:
            return {"modal": list(self.modal)}
        if self.material > 0.0:
            return {"material": self.material}
        return {"rayleigh": {"mass": self.rayleigh_mass, "stiffness": self.rayleigh_stiffness}}

    @property
    def active(self) -> bool:
        """Whether any damping is set (all-zero ratios or coefficients are undamped)."""
        if self.modal is not None:
            return any(z > 0.0 for z in self.modal)
        return self.rayleigh_mass > 0.0 or self.rayleigh_stiffness > 0.0 or self.material > 0.0

    def ratios(self, count: int) -> tuple[float, ...]:
        """The modal ratios of the first ``count`` clamped modes (modal damping only; the
        last ratio given applies to the modes beyond the list).

        Parameters
        ----------
        count
            Number of modes.
        """
        if self.modal is None:
            raise ValueError("Rayleigh damping has no prescribed modal ratios")
        given = self.modal[:count]
        return given + (self.modal[-1],) * (count - len(given))

    def describe(self) -> str:
        """One line for captions and reports."""
        if self.modal is not None:
            if len(self.modal) == 1:
                return f"modal damping ζ = {self.modal[0]:g} in every mode"
            return "modal damping ζ = " + ", ".join(f"{z:g}" for z in self.modal) + ", …"
        if self.material > 0.0:
            return f"material (Kelvin–Voigt) damping β = {self.material:g} s"
        return f"Rayleigh damping C = {self.rayleigh_mass:g} M + {self.rayleigh_stiffness:g} K"
