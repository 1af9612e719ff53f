"""Immutable inputs: the beam, hub, tip body, model options and simulation options.

All quantities are SI (m, kg, s, Pa, rad). Every constructor validates its arguments and
raises :class:`~spinbeam.errors.ConfigError` naming the field (as its config key, e.g.
``beam.length``) and what it expects. "What if" copies use :func:`dataclasses.replace`.

Examples
--------
>>> from spinbeam.inputs import Beam
>>> beam = Beam.rectangular(length=0.725, youngs_modulus=6.5e10, shear_modulus=2.8e10,
...                         density=2753.0, area=3.175e-4, height=0.0725)
>>> round(beam.height, 6), round(beam.slenderness, 3)
(0.0725, 34.641)
>>> round(beam.with_height(0.03625).area_moment / beam.area_moment, 3)
0.25
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal

from spinbeam.errors import ConfigError

if TYPE_CHECKING:
    from spinbeam.maneuvers import Maneuver

__all__ = [
    "DRIVES",
    "VARIANTS",
    "Beam",
    "Case",
    "Hub",
    "ModelOptions",
    "SimulationOptions",
    "Tip",
]

VARIANTS = ("linear", "softening", "paper", "full")
DRIVES = ("torque", "velocity")
BENDING = ("in-plane", "out-of-plane")
METHODS = ("etd", "radau")

Variant = Literal["linear", "softening", "paper", "full"]
Drive = Literal["torque", "velocity"]
Bending = Literal["in-plane", "out-of-plane"]
Method = Literal["etd", "radau"]


def check_number(
    key: str, value: Any, *, minimum: float = 0.0, strict: bool = True, unit: str = ""
) -> float:
    """Return ``value`` as a float or raise a ConfigError naming ``key``.

    ``strict`` selects ``value > minimum`` (else ``value >= minimum``). NaN, infinities,
    booleans and strings are refused.
    """
    relation = ">" if strict else ">="
    what = f"a finite number {relation} {minimum:g}" + (f" ({unit})" if unit else "")
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(key, what, value)
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(key, what, value)
    if (strict and not number > minimum) or (not strict and not number >= minimum):
        raise ConfigError(key, what, value)
    return number


def check_finite(key: str, value: Any, *, unit: str = "") -> float:
    """Return ``value`` as a float if it is a finite number (of any sign), else raise."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(key, "a finite number" + (f" ({unit})" if unit else ""), value)
    return float(value)


def check_choice(key: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise a ConfigError."""
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(key, "one of " + ", ".join(repr(c) for c in choices), value)
    return value


def check_bool(key: str, value: Any) -> bool:
    """Return ``value`` if it is a bool, else raise a ConfigError."""
    if not isinstance(value, bool):
        raise ConfigError(key, "true or false", value)
    return value


def check_int(key: str, value: Any, *, minimum: int, maximum: int) -> int:
    """Return ``value`` if it is an int in ``[minimum, maximum]``, else raise."""
    if isinstance(value, bool) or not isinstance(value, int) or not minimum <= value <= maximum:
        raise ConfigError(key, f"a whole number from {minimum} to {maximum}", value)
    return int(value)


@dataclass(frozen=True)
class Beam:
    """A uniform beam (Timoshenko theory; spec §1).

    Parameters
    ----------
    length
        ``L`` (m).
    youngs_modulus
        ``E`` (Pa).
    shear_modulus
        ``G`` (Pa). May be ``None`` only for shear-rigid (Euler–Bernoulli) models.
    density
        ``ρ`` (kg/m³).
    area
        Cross-section area ``A`` (m²).
    area_moment
        Second moment of area ``I`` about the bending axis (m⁴). For a rectangle of
        height ``h`` in the bending plane ``I = A h²/12``; see :meth:`rectangular`.
    shear_coefficient
        Timoshenko shear correction ``κ`` (the paper: 5/6).
    """

    length: float
    youngs_modulus: float
    shear_modulus: float | None
    density: float
    area: float
    area_moment: float
    shear_coefficient: float = 5.0 / 6.0

    def __post_init__(self) -> None:
        for name, unit in (
            ("length", "m"),
            ("youngs_modulus", "Pa"),
            ("density", "kg/m^3"),
            ("area", "m^2"),
            ("area_moment", "m^4"),
            ("shear_coefficient", ""),
        ):
            object.__setattr__(
                self, name, check_number(f"beam.{name}", getattr(self, name), unit=unit)
            )
        if self.shear_modulus is not None:
            object.__setattr__(
                self,
                "shear_modulus",
                check_number("beam.shear_modulus", self.shear_modulus, unit="Pa"),
            )

    @classmethod
    def rectangular(
        cls,
        *,
        length: float,
        youngs_modulus: float,
        shear_modulus: float | None,
        density: float,
        area: float,
        height: float,
        shear_coefficient: float = 5.0 / 6.0,
    ) -> Beam:
        """Beam of rectangular section with ``height`` in the bending plane (``I = A h²/12``)."""
        h = check_number("beam.height", height, unit="m")
        a = check_number("beam.area", area, unit="m^2")
        return cls(
            length=length,
            youngs_modulus=youngs_modulus,
            shear_modulus=shear_modulus,
            density=density,
            area=a,
            area_moment=a * h * h / 12.0,
            shear_coefficient=shear_coefficient,
        )

    def with_height(self, height: float) -> Beam:
        """Copy with the section height changed (``I = A h²/12``), all else kept."""
        h = check_number("beam.height", height, unit="m")
        return replace(self, area_moment=self.area * h * h / 12.0)

    @property
    def height(self) -> float:
        """Equivalent rectangular height ``√(12 I / A)`` (m)."""
        return math.sqrt(12.0 * self.area_moment / self.area)

    @property
    def mass_per_length(self) -> float:
        """``ρA`` (kg/m)."""
        return self.density * self.area

    @property
    def mass(self) -> float:
        """``ρAL`` (kg)."""
        return self.density * self.area * self.length

    @property
    def bending_stiffness(self) -> float:
        """``EI`` (N m²)."""
        return self.youngs_modulus * self.area_moment

    @property
    def shear_stiffness(self) -> float:
        """``κGA`` (N); infinite when no shear modulus is given."""
        if self.shear_modulus is None:
            return math.inf
        return self.shear_coefficient * self.shear_modulus * self.area

    @property
    def rotary_inertia_per_length(self) -> float:
        """``ρI`` (kg m)."""
        return self.density * self.area_moment

    @property
    def slenderness(self) -> float:
        """``S = L √(A/I)``."""
        return self.length * math.sqrt(self.area / self.area_moment)

    @property
    def frequency_scale(self) -> float:
        """``√(EI/(ρA L⁴))`` (rad/s): divide a frequency by it to get ``ω̄``."""
        return math.sqrt(self.bending_stiffness / (self.mass_per_length * self.length**4))


@dataclass(frozen=True)
class Hub:
    """The rigid hub: inertia ``I_h`` about its axis (kg m²) and radius ``R`` (m)."""

    inertia: float = 0.0
    radius: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "inertia", check_number("hub.inertia", self.inertia, strict=False, unit="kg m^2")
        )
        object.__setattr__(
            self, "radius", check_number("hub.radius", self.radius, strict=False, unit="m")
        )


@dataclass(frozen=True)
class Tip:
    """The rigid tip body: mass ``m_t`` (kg) and rotary inertia ``J_t`` about its centre,
    which sits at the beam tip (kg m²)."""

    mass: float = 0.0
    rotary_inertia: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "mass", check_number("tip.mass", self.mass, strict=False, unit="kg")
        )
        object.__setattr__(
            self,
            "rotary_inertia",
            check_number("tip.rotary_inertia", self.rotary_inertia, strict=False, unit="kg m^2"),
        )


MAX_TERMS = 60


@dataclass(frozen=True)
class ModelOptions:
    """Which equations to solve and how to discretise them.

    Parameters
    ----------
    variant
        ``"linear"`` (no θ̇² terms), ``"softening"`` (spin softening only), ``"paper"``
        (softening and geometric stiffening; the paper's eqs. 29/30) or ``"full"``
        (``paper`` plus the deformation-dependent hub inertia). See spec §4.
    drive
        ``"torque"`` (hub torque prescribed, hub angle unknown) or ``"velocity"``
        (hub angle prescribed).
    terms
        Number ``n`` of Ritz terms per field (w and ψ), 1 to 60. Default 12: see
        ``docs/numerics.md`` for why.
    trial_functions
        Name of a registered trial-function family (``"legendre"``, ``"modes"``,
        ``"monomial"``).
    bending
        ``"in-plane"`` (the paper's case) or ``"out-of-plane"``.
    shear
        Timoshenko shear deformation; ``False`` gives the Euler–Bernoulli limit ψ = w'.
    rotary_inertia
        Rotary inertia ``ρI`` of the beam sections (the tip body's ``J_t`` is separate).
    quadrature_points
        Gauss points for the matrix integrals; ``None`` picks ``2n + 24``.
    """

    variant: Variant = "paper"
    drive: Drive = "velocity"
    terms: int = 12
    trial_functions: str = "legendre"
    bending: Bending = "in-plane"
    shear: bool = True
    rotary_inertia: bool = True
    quadrature_points: int | None = None

    def __post_init__(self) -> None:
        check_choice("model.variant", self.variant, VARIANTS)
        check_choice("model.drive", self.drive, DRIVES)
        check_int("model.terms", self.terms, minimum=1, maximum=MAX_TERMS)
        from spinbeam.basis import family_names

        check_choice("model.trial_functions", self.trial_functions, family_names())
        check_choice("model.bending", self.bending, BENDING)
        check_bool("model.shear", self.shear)
        check_bool("model.rotary_inertia", self.rotary_inertia)
        if self.quadrature_points is not None:
            check_int("model.quadrature_points", self.quadrature_points, minimum=4, maximum=2000)

    @property
    def n_quadrature(self) -> int:
        """Number of Gauss points actually used."""
        return self.quadrature_points or 2 * self.terms + 24


@dataclass(frozen=True)
class SimulationOptions:
    """Time span, output grid and integrator settings.

    Parameters
    ----------
    t_end
        End of the simulated span (s); the span starts at 0.
    dt
        Output step (s). The integrator chooses its own steps and lands on every output
        time.
    method
        ``"etd"``: exponential integrator exact for the linear part (default, fast);
        ``"radau"``: SciPy's implicit Radau IIA on the full system (slow, for checks).
    rtol
        Relative tolerance of the step control, relative to the largest response so far.
    small_deflection_limit
        Warn when ``|w_L|`` exceeds this fraction of ``L`` (default 0.1).
    divergence_limit
        Stop and report divergence when ``|w_L|`` exceeds this multiple of ``L``
        (default 100: far beyond any bounded response of a linear model, reached within a
        few e-folding times by a genuine instability).
    max_steps
        Give up after this many integrator steps.
    """

    t_end: float = 0.5
    dt: float = 1e-4
    method: Method = "etd"
    rtol: float = 1e-6
    small_deflection_limit: float = 0.1
    divergence_limit: float = 100.0
    max_steps: int = 2_000_000

    def __post_init__(self) -> None:
        object.__setattr__(self, "t_end", check_number("simulation.t_end", self.t_end, unit="s"))
        object.__setattr__(self, "dt", check_number("simulation.dt", self.dt, unit="s"))
        if self.dt > self.t_end:
            raise ConfigError(
                "simulation.dt", f"an output step no larger than t_end = {self.t_end:g} s", self.dt
            )
        if self.t_end / self.dt > 5e7:
            raise ConfigError("simulation.dt", "at most 5e7 output steps in t_end", self.dt)
        check_choice("simulation.method", self.method, METHODS)
        rtol = check_number("simulation.rtol", self.rtol)
        if not rtol < 0.1:
            raise ConfigError("simulation.rtol", "a number between 0 and 0.1", self.rtol)
        object.__setattr__(self, "rtol", rtol)
        object.__setattr__(
            self,
            "small_deflection_limit",
            check_number("simulation.small_deflection_limit", self.small_deflection_limit),
        )
        object.__setattr__(
            self,
            "divergence_limit",
            check_number("simulation.divergence_limit", self.divergence_limit),
        )
        check_int("simulation.max_steps", self.max_steps, minimum=10, maximum=10**9)

    def output_times(self) -> Any:
        """The output grid ``0, dt, 2 dt, …`` ending exactly at ``t_end``."""
        import numpy as np

        count = math.floor(self.t_end / self.dt * (1 + 1e-12)) + 1
        times = np.arange(count) * self.dt
        if self.t_end - times[-1] > 1e-9 * self.dt:
            times = np.append(times, self.t_end)
        else:
            times[-1] = self.t_end
        return times


@dataclass(frozen=True)
class Case:
    """Everything one simulation or modal analysis needs.

    Build it from a TOML file or dict with :func:`spinbeam.load_config`, from a preset
    with :func:`spinbeam.preset`, or directly.
    """

    beam: Beam
    hub: Hub = field(default_factory=Hub)
    tip: Tip = field(default_factory=Tip)
    model: ModelOptions = field(default_factory=ModelOptions)
    maneuver: Maneuver | None = None
    simulation: SimulationOptions = field(default_factory=SimulationOptions)
    name: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.beam, Beam):
            raise ConfigError("beam", "a spinbeam.Beam", self.beam)
        if self.model.shear and self.beam.shear_modulus is None:
            raise ConfigError(
                "beam.shear_modulus",
                "a value when model.shear = true (or set model.shear = false for Euler-Bernoulli)",
            )

    def with_model(self, **changes: Any) -> Case:
        """Copy with some :class:`ModelOptions` fields changed."""
        return replace(self, model=replace(self.model, **changes))

    def with_simulation(self, **changes: Any) -> Case:
        """Copy with some :class:`SimulationOptions` fields changed."""
        return replace(self, simulation=replace(self.simulation, **changes))
