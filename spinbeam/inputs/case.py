"""Immutable inputs: the beam, hub, tip body, model options and simulation options.

All quantities are SI (m, kg, s, Pa, rad). Each configurable field is declared once, with
:func:`spinbeam.core.checks.param`: its unit, default, limits and help text. The constructors
validate every field and raise :class:`~spinbeam.core.errors.ConfigError` naming it as its config
key (``beam.length``); :mod:`spinbeam.inputs.config` reads the same declarations to parse TOML files
and to write the key reference. "What if" copies use :func:`dataclasses.replace`.

Examples
--------
>>> from spinbeam.inputs.case import Beam
>>> beam = Beam.rectangular(length=0.725, youngs_modulus=6.5e10, shear_modulus=2.8e10,
...                         density=2753.0, area=3.175e-4, height=0.0725)
>>> round(beam.height, 6), round(beam.slenderness, 3)
(0.0725, 34.641)
>>> round(beam.with_height(0.03625).area_moment / beam.area_moment, 3)
0.25
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.checks import Param, check_number, documented, param, params, validate_fields
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import FAMILIES, VARIANTS

if TYPE_CHECKING:
    from spinbeam.inputs.control import Control
    from spinbeam.inputs.damping import Damping
    from spinbeam.inputs.initial import Initial
    from spinbeam.inputs.loads import Loads
    from spinbeam.inputs.maneuvers import Maneuver

__all__ = [
    "BENDING",
    "DRIVES",
    "MAX_TERMS",
    "METHODS",
    "Beam",
    "Case",
    "Hub",
    "ModelOptions",
    "SimulationOptions",
    "Tip",
]

DRIVES = ("torque", "velocity")
BENDING = ("in-plane", "out-of-plane")
METHODS = ("etd", "radau")
#: Largest number of Ritz terms per field (beyond it the quadrature and the conditioning of
#: the polynomial bases stop paying off).
MAX_TERMS = 60


class Section:
    """Mixin of the input dataclasses that are a ``[section]`` of a config file.

    ``config_extras`` are keys that are not fields (e.g. ``beam.height``, which sets the
    area moment); ``config_alternatives`` are groups of keys of which at most one may be
    given, and which replace each other when config layers are merged.
    """

    section: ClassVar[str] = ""
    config_extras: ClassVar[Mapping[str, Param]] = {}
    config_alternatives: ClassVar[tuple[tuple[str, ...], ...]] = ()

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Any:
        """Build from checked config values (``context`` holds the sections built so far).

        Parameters
        ----------
        values
            The section's checked config values, by key.
        context
            The sections built so far, by name (``beam`` before ``tip``, ...).
        """
        return cls(**values)

    def to_config(self) -> dict[str, Any]:
        """The config values that rebuild this object (``None`` values left out)."""
        return {
            name: getattr(self, name)
            for name in params(type(self))
            if getattr(self, name) is not None
        }


@dataclass(frozen=True)
class Beam(Section):
    """A uniform beam (Timoshenko theory).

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

    section: ClassVar[str] = "beam"
    config_extras: ClassVar[dict[str, Param]] = {
        "height": Param(
            unit="m",
            help="Section height h in the bending plane; sets I = A h²/12. Give this or "
            "`area_moment`.",
        )
    }
    config_alternatives: ClassVar[tuple[tuple[str, ...], ...]] = (("height", "area_moment"),)

    length: float = param(unit="m", help="Beam length L.")
    youngs_modulus: float = param(unit="Pa", help="Young's modulus E.")
    shear_modulus: float | None = param(
        unit="Pa", optional=True, help="Shear modulus G; required unless `model.shear = false`."
    )
    density: float = param(unit="kg/m^3", help="Density ρ.")
    area: float = param(unit="m^2", help="Cross-section area A.")
    area_moment: float = param(
        unit="m^4", help="Second moment of area I about the bending axis. Give this or `height`."
    )
    shear_coefficient: float = param(
        5.0 / 6.0, unit="", help="Timoshenko shear coefficient κ.", shown_default="5/6"
    )

    def __post_init__(self) -> None:
        validate_fields(self, "beam")
        # derived quantities must stay representable, and E/G physical
        for value, what, keys, unit in (
            (self.density * self.area, "mass per length ρA", ("density", "area"), "kg/m"),
            (self.youngs_modulus * self.area_moment, "bending stiffness EI",
             ("youngs_modulus", "area_moment"), "N m²"),
            (self.youngs_modulus * self.area, "axial stiffness EA", ("youngs_modulus", "area"),
             "N"),
            (self.density * self.area * self.length, "mass ρAL", ("density", "area", "length"),
             "kg"),
        ):  # fmt: skip
            if not 1e-30 <= value <= 1e30:
                named = " × ".join(f"beam.{k}" for k in keys)
                raise ConfigError(
                    f"beam.{keys[0]}",
                    f"values whose {what} ({named}) lies from 1e-30 to 1e30 {unit}",
                    value,
                )
        if self.shear_modulus is not None:
            ratio = self.youngs_modulus / self.shear_modulus
            if not 1e-6 <= ratio <= 1e4:
                raise ConfigError(
                    "beam.shear_modulus",
                    "a shear modulus with E/G from 1e-6 to 1e4 (isotropic materials: about 2.6; "
                    f"composites up to a few hundred); E/G = {ratio:.3g}",
                    self.shear_modulus,
                )

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Beam:
        """The beam of a ``[beam]`` section: ``height`` sets the area moment ``A h²/12``.

        Parameters
        ----------
        values
            The section's checked config values, by key.
        context
            The sections built so far, by name (``beam`` before ``tip``, ...).
        """
        values = dict(values)
        values.setdefault("shear_modulus", None)
        height = values.pop("height", None)
        if height is not None:
            values["area_moment"] = values["area"] * height * height / 12.0
        return cls(**values)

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
        """Beam of rectangular section with ``height`` in the bending plane (``I = A h²/12``).

        Parameters
        ----------
        length
            Beam length L (m).
        youngs_modulus
            Young's modulus E (Pa).
        shear_modulus
            Shear modulus G (Pa); ``None`` for a shear-rigid beam only.
        density
            Density ρ (kg/m³).
        area
            Cross-section area A (m²).
        height
            Section height h in the bending plane (m).
        shear_coefficient
            Timoshenko shear coefficient κ (5/6 for a rectangle).
        """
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
        """Copy with the section height changed (``I = A h²/12``), all else kept.

        Parameters
        ----------
        height
            The new section height h (m).
        """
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
    def axial_stiffness(self) -> float:
        """``EA`` (N)."""
        return self.youngs_modulus * self.area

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


@documented
@dataclass(frozen=True)
class Hub(Section):
    """The rigid hub: inertia ``I_h`` about its axis (kg m²) and radius ``R`` (m)."""

    section: ClassVar[str] = "hub"

    inertia: float = param(
        0.0, unit="kg m^2", strict=False, help="Hub inertia I_h about the spin axis."
    )
    radius: float = param(
        0.0, unit="m", strict=False, help="Hub radius R: the beam root sits at x = R."
    )

    def __post_init__(self) -> None:
        validate_fields(self, "hub")


@documented
@dataclass(frozen=True)
class Tip(Section):
    """The rigid tip body: mass ``m_t`` (kg) and rotary inertia ``J_t`` (kg m²) about its
    centre, which sits at the beam tip."""

    section: ClassVar[str] = "tip"
    config_extras: ClassVar[dict[str, Param]] = {
        "mass_ratio": Param(strict=False, help="Alternative to `mass`: m_t / (ρ A L)."),
        "rotary_inertia_ratio": Param(
            strict=False, help="Alternative to `rotary_inertia`: J_t / (ρ A L³)."
        ),
    }
    config_alternatives: ClassVar[tuple[tuple[str, ...], ...]] = (
        ("mass", "mass_ratio"),
        ("rotary_inertia", "rotary_inertia_ratio"),
    )

    mass: float = param(0.0, unit="kg", strict=False, help="Tip body mass m_t (centre at the tip).")
    rotary_inertia: float = param(
        0.0, unit="kg m^2", strict=False, help="Tip body rotary inertia J_t about its centre."
    )

    def __post_init__(self) -> None:
        validate_fields(self, "tip")

    @classmethod
    def from_config(cls, values: dict[str, Any], context: dict[str, Any]) -> Tip:
        """The tip body of a ``[tip]`` section: ``mass_ratio`` is the mass over the beam's.

        Parameters
        ----------
        values
            The section's checked config values, by key.
        context
            The sections built so far, by name (``beam`` before ``tip``, ...).
        """
        values = dict(values)
        beam: Beam = context["beam"]
        ratio = values.pop("mass_ratio", None)
        if ratio is not None:
            values["mass"] = ratio * beam.mass
        ratio = values.pop("rotary_inertia_ratio", None)
        if ratio is not None:
            values["rotary_inertia"] = ratio * beam.mass * beam.length**2
        return cls(**values)


@documented
@dataclass(frozen=True)
class ModelOptions(Section):
    """Which equations to solve and how to discretise them.

    Parameters
    ----------
    variant
        A registered model variant: ``"linear"`` (no θ̇² terms), ``"softening"`` (spin
        softening only), ``"paper"`` (softening and geometric stiffening; the paper's eqs.
        29/30) or ``"full"`` (``paper`` plus the deformation-dependent hub inertia). See
        ``docs/model.md``.
    drive
        ``"torque"`` (hub torque prescribed, hub angle unknown) or ``"velocity"``
        (hub angle prescribed).
    terms
        Number ``n`` of Ritz terms per field (w and ψ), 1 to 60. Default 12: see
        ``docs/numerics.md`` for why.
    trial_functions
        Name of a registered trial-function family (``"legendre"``, ``"modes"``,
        ``"monomial"``, or one a plug-in registered).
    bending
        ``"in-plane"`` (the paper's case) or ``"out-of-plane"``.
    shear
        Timoshenko shear deformation; ``False`` gives the Euler–Bernoulli limit ψ = w'.
    rotary_inertia
        Rotary inertia ``ρI`` of the beam sections (the tip body's ``J_t`` is separate).
    quadrature_points
        Gauss points for the matrix integrals; ``None`` picks ``2n + 24``.
    """

    section: ClassVar[str] = "model"

    variant: str = param(
        "paper",
        kind="choice",
        choices=VARIANTS.names,
        aliases=VARIANTS.aliases,
        help=lambda: "; ".join(f"`{n}`: {v.description}" for n, v in VARIANTS.items()) + ".",
    )
    drive: str = param(
        "velocity",
        kind="choice",
        choices=DRIVES,
        help="`torque`: hub torque prescribed; `velocity`: hub angle prescribed.",
    )
    terms: int = param(12, kind="int", minimum=1, maximum=MAX_TERMS, help="Ritz terms n per field.")
    trial_functions: str = param(
        "legendre",
        kind="choice",
        choices=FAMILIES.names,
        help="Trial-function family: `legendre`, `modes` (closed-form non-rotating modes, the "
        "paper's basis) or `monomial`.",
    )
    bending: str = param(
        "in-plane",
        kind="choice",
        choices=BENDING,
        help="Bending in the plane of rotation (the paper) or out of it (flapwise).",
    )
    shear: bool = param(
        True, kind="bool", help="Timoshenko shear deformation; `false`: Euler-Bernoulli (ψ = w')."
    )
    rotary_inertia: bool = param(True, kind="bool", help="Rotary inertia ρI of the beam sections.")
    quadrature_points: int | None = param(
        None,
        kind="int",
        minimum=4,
        maximum=2000,
        optional=True,
        help="Gauss points for the integrals (default 2n + 24).",
    )

    def __post_init__(self) -> None:
        validate_fields(self, "model")

    @property
    def n_quadrature(self) -> int:
        """Number of Gauss points actually used."""
        return self.quadrature_points or 2 * self.terms + 24


@documented
@dataclass(frozen=True)
class SimulationOptions(Section):
    """Time span, output grid and integrator settings.

    Parameters
    ----------
    t_end
        End of the simulated span (s); the span starts at 0.
    dt
        Output step (s). The integrator chooses its own steps; outputs come from its
        continuous (dense) solution.
    method
        ``"etd"``: exponential integrator exact for the linear part (default, fast);
        ``"radau"``: SciPy's implicit Radau IIA on the full system (slow, for checks).
    rtol
        Relative tolerance of the step control, relative to the largest response so far.
    accuracy
        The relative accuracy wanted of the peaks (1e-6 to 1e-2): ``model.terms`` and
        ``rtol`` are then chosen from the measured table of the variant and drive
        (:mod:`spinbeam.inputs.accuracy`), where the config does not give them.
    small_deflection_limit
        Warn when ``|w_L|`` exceeds this fraction of ``L`` (default 0.1).
    divergence_limit
        Stop and report divergence when ``|w_L|`` exceeds this multiple of ``L``
        (default 100: far beyond any bounded response of a linear model, reached within a
        few e-folding times by a genuine instability).
    max_steps
        Give up after this many integrator steps (a run that would need more is refused
        before it starts).
    memory_limit
        Refuse, before it starts, a run whose outputs would need more memory than this (GiB).
    """

    section: ClassVar[str] = "simulation"

    t_end: float = param(0.5, unit="s", help="End of the simulated span (starts at 0).")
    dt: float = param(1e-4, unit="s", help="Output step.")
    method: str = param(
        "etd",
        kind="choice",
        choices=METHODS,
        help="`etd`: exponential integrator, exact for the linear part (fast); `radau`: SciPy "
        "Radau on the full system (slow; for checks).",
    )
    rtol: float = param(
        1e-6,
        minimum=1e-13,
        strict=False,
        maximum=0.1,
        help="Step-control tolerance relative to the largest response so far (1e-13 to 0.1).",
    )
    accuracy: float | None = param(
        None,
        minimum=1e-6,
        maximum=1e-2,
        optional=True,
        help="Relative accuracy of the peaks (1e-6 to 1e-2): chooses model.terms and "
        "simulation.rtol from the variant's measured table where they are not given "
        "(docs/accuracy.md).",
    )
    small_deflection_limit: float = param(
        0.15,
        help="Warn when max |w(L)| of a small-deflection variant exceeds this fraction of L "
        "(0.15: where the paper model is off by 1 % against the exact beam, "
        "docs/large-deflection.md).",
    )
    divergence_limit: float = param(
        100.0, help="Stop and report divergence when |w(L)| exceeds this multiple of L."
    )
    max_steps: int = param(
        2_000_000, kind="int", minimum=10, maximum=10**9, help="Integrator step budget."
    )
    memory_limit: float = param(
        2.0,
        unit="GiB",
        help="Refuse a run whose outputs would need more memory than this (estimated before "
        "it starts).",
    )

    def __post_init__(self) -> None:
        validate_fields(self, "simulation")
        if self.dt > self.t_end:
            raise ConfigError(
                "simulation.dt", f"an output step no larger than t_end = {self.t_end:g} s", self.dt
            )
        if self.t_end / self.dt > 5e7:
            raise ConfigError("simulation.dt", "at most 5e7 output steps in t_end", self.dt)

    def output_times(self) -> NDArray[np.float64]:
        """The output grid ``0, dt, 2 dt, …`` ending exactly at ``t_end``."""
        count = math.floor(self.t_end / self.dt * (1 + 1e-12)) + 1
        times: NDArray[np.float64] = np.arange(count, dtype=float) * self.dt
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

    Parameters
    ----------
    beam, hub, tip
        The beam, the rigid hub and the tip body (``[beam]``, ``[hub]``, ``[tip]``).
    model
        The variant, the drive and the discretisation (``[model]``).
    maneuver
        The prescribed hub motion or torque (``[maneuver]``); ``None`` with a control law.
    simulation
        Time span, output step, tolerance and method (``[simulation]``).
    name
        A label for captions.
    initial, loads, damping, control
        The initial state, the external loads, the structural damping and the hub's
        control law (``None``: none).
    """

    beam: Beam
    hub: Hub = field(default_factory=Hub)
    tip: Tip = field(default_factory=Tip)
    model: ModelOptions = field(default_factory=ModelOptions)
    maneuver: Maneuver | None = None
    simulation: SimulationOptions = field(default_factory=SimulationOptions)
    name: str = ""
    initial: Initial | None = None
    loads: Loads | None = None
    damping: Damping | None = None
    control: Control | None = None

    #: The config sections, in the order they are built (later ones may use earlier ones).
    SECTIONS: ClassVar[tuple[type[Section], ...]] = (
        ModelOptions,
        Beam,
        Tip,
        Hub,
        SimulationOptions,
    )
    #: Sections that are absent (``None``) unless given: initial conditions, loads, damping,
    #: feedback control (their classes live in modules of their own).
    OPTIONAL: ClassVar[tuple[str, ...]] = ("initial", "loads", "damping", "control")

    def __post_init__(self) -> None:
        for name, cls in (
            ("beam", Beam),
            ("hub", Hub),
            ("tip", Tip),
            ("model", ModelOptions),
            ("simulation", SimulationOptions),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ConfigError(name, f"a spinbeam.{cls.__name__}", getattr(self, name))
        if not isinstance(self.name, str):
            raise ConfigError("name", "a string", self.name)
        for name in self.OPTIONAL:
            value = getattr(self, name)
            if value is not None and getattr(value, "section", None) != name:
                raise ConfigError(name, f"a spinbeam.{name.capitalize()} or None", value)
        if self.model.shear and self.beam.shear_modulus is None:
            raise ConfigError(
                "beam.shear_modulus",
                "a value (Pa) when model.shear = true (or set model.shear = false for "
                "Euler-Bernoulli)",
            )
        beam_mass = self.beam.mass
        for value, key, what in (
            (self.tip.mass / beam_mass, "tip.mass", "tip mass over the beam's mass"),
            (
                self.tip.rotary_inertia / (beam_mass * self.beam.length**2),
                "tip.rotary_inertia",
                "tip rotary inertia over ρAL³",
            ),
        ):
            if value > 1e8:
                raise ConfigError(key, f"a {what} of at most 1e8", value)
        if self.control is not None:
            self.control.check(self.model.drive, self.maneuver)
        elif self.maneuver is not None and not self.maneuver.supports(self.model.drive):
            raise ConfigError(
                "maneuver",
                f"a profile that can drive model.drive = '{self.model.drive}'",
                self.maneuver.describe(),
            )
        if self.initial is not None:
            self.initial.check(self.model.drive)
        if self.loads is not None and self.loads.gravity > 0.0 and self.model.bending != "in-plane":
            raise ConfigError(
                "loads.gravity",
                "model.bending = 'in-plane' (gravity in the plane of rotation; for out-of-plane "
                "bending give the weight as a distributed load, loads.distributed = [-ρ A g])",
                self.loads.gravity,
            )

    def with_model(self, **changes: Any) -> Case:
        """Copy with some :class:`ModelOptions` fields changed.

        Parameters
        ----------
        **changes
            ``[model]`` fields and their new values, e.g. ``variant="full"``.
        """
        return replace(self, model=replace(self.model, **changes))

    def with_simulation(self, **changes: Any) -> Case:
        """Copy with some :class:`SimulationOptions` fields changed.

        Parameters
        ----------
        **changes
            ``[simulation]`` fields and their new values, e.g. ``rtol=1e-9``.
        """
        return replace(self, simulation=replace(self.simulation, **changes))
