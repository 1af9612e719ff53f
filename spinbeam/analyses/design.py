"""Maneuver design: a slew that reaches θ_f in t_c, within limits, and leaves the beam still.

:func:`design` returns a :class:`Design`: a maneuver (usable in any run, sweep or TOML file)
and what it was designed for. Two kinds of method:

* **Input shapers** (``zv``, ``zvd``, ``zvdd``, ``ei``; :mod:`spinbeam.inputs.shapers`): a base
  command (``quintic``, ``bang-bang``, ``trapezoid``) convolved with impulses that cancel
  the vibration of a *fixed linear* oscillator, at the frequencies of a chosen basis
  (``clamped``: the beam on a held hub at rest; ``free``: on the free hub; ``stiffened``:
  the held or free hub spinning at the base command's peak rate), for ``modes`` modes, with
  the damping ratios of ``[damping]``. The shaped command ends at ``duration``: the base
  command takes what the shaper leaves.
* **optimal** (the default): the quintic plus a quintic-spline correction
  (:class:`spinbeam.inputs.profiles.Spline`) whose coefficients minimise the vibration energy left
  at ``t_c`` *in the equations of the design variant* (the stiffened ``paper`` model by
  default, θ̇² terms included), integrated by spinbeam's own solver. The energy is a sum of
  squares of the final state (``½ėᵀMė + ½eᵀKe``, with the hub's motion and angle error
  under the torque drive), so the problem is a nonlinear least-squares problem: SciPy's
  ``least_squares`` (trust-region reflective) solves it with finite-difference Jacobians,
  each a few milliseconds a case. It needs no optimal-control library: the profile class is
  small (a dozen coefficients), and every evaluation is the real simulator rather than a
  collocation model of it. With ``robust = δ`` the energies at frequencies scaled across
  ``1 ± δ`` (:data:`ROBUST_SAMPLES`; the beam's moduli scaled by the square) are added. With limits
  on the rate, acceleration or torque, SciPy's SLSQP continues from there with the limits
  as constraints (linear in the coefficients for the rate and acceleration, and for the
  torque under the torque drive, where ``M = μθ̈``).

Under the torque drive the hub torque is ``μθ̈`` of the profile; the beam still at ``t_c``
then means the hub at rest at θ_f too (the angular momentum is ``μθ̇_ref`` and the rigid
angle ``μθ_ref``), so one objective serves both drives.

Every design is **verified by simulation** (:meth:`Design.verify`): the maneuver is run in a
variant until ten periods of its first mode after ``t_c``, and the peak ``|w(L)|`` after
``t_c`` is its residual.

Examples
--------
>>> import spinbeam
>>> d = spinbeam.design("paper-hL0.05", method="zv")
>>> d.method, round(d.maneuver.active_until, 3)
('zv', 0.1)
>>> v = d.verify("linear")
>>> v.status, v.residual_after < 0.01 * d.verify_reference("linear").residual_after
('ok', True)
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import math
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.analyses.modal import natural_frequencies
from spinbeam.core.checks import (
    Param,
    check_choice,
    check_finite,
    check_number,
    documented,
    param,
    params,
    validate_fields,
)
from spinbeam.core.errors import ConfigError, SpinbeamWarning
from spinbeam.core.registry import VARIANTS
from spinbeam.inputs.case import Case
from spinbeam.inputs.config import case_to_dict, case_to_toml, load_config
from spinbeam.inputs.maneuvers import Maneuver, Quintic, Table
from spinbeam.inputs.profiles import BASES, Shaped, Spline, correction_acceleration
from spinbeam.inputs.shapers import SHAPERS, Shaper, convolve, design_shaper
from spinbeam.outputs.io import atomic_folder, csv_text, write_csv
from spinbeam.outputs.plotting import figure, image_metadata
from spinbeam.outputs.provenance import record, to_json
from spinbeam.outputs.results import SimulationResult
from spinbeam.simulation.simulate import equations_of, integrate_case, simulate

if TYPE_CHECKING:
    import matplotlib.axes


__all__ = [
    "BASES_OF_FREQUENCY",
    "METHODS",
    "Design",
    "DesignSettings",
    "DesignWarning",
    "Limits",
    "Sensitivity",
    "Verification",
    "design",
    "design_keys",
]

FloatArray = NDArray[np.float64]

#: ``optimal`` and the shapers of :data:`spinbeam.inputs.shapers.SHAPERS`.
METHODS: tuple[str, ...] = ("optimal", *SHAPERS.names())
#: The frequencies a shaper is designed at.
BASES_OF_FREQUENCY = ("clamped", "free", "stiffened")
#: Periods of the first mode after the maneuver over which its residual is measured.
RESIDUAL_PERIODS = 10
#: Coefficients of the optimal profile's correction (its pieces: one more), and of a robust
#: one (which must cancel a band of frequencies, not one).
DEFAULT_COEFFICIENTS = 12
ROBUST_COEFFICIENTS = 20
#: The most residual evaluations of the least-squares solve (each: one run to t_c per model).
MAX_EVALUATIONS = 200
#: Durations scanned by ``min_time`` before the bisection (geometric, bound to the first
#: feasible guess).
SCAN_POINTS = 16
#: Where a robust design samples its band of frequency errors (in units of ``robust``).
ROBUST_SAMPLES = np.array([-1.0, -0.6, -0.25, 0.25, 0.6, 1.0])
#: How closely a run of ``maneuver.csv`` reproduces the design's residual (relative) ...
TABLE_AGREEMENT = 0.01
#: ... where both runs are made at this tolerance ...
TABLE_RTOL = 1e-10
#: ... and a residual below this fraction of the peak deflection counts as that fraction.
TABLE_FLOOR = 1e-9
#: The most rows of ``maneuver.csv``.
MAX_SAMPLES = 320_001
#: The variants a design is verified in by default.
DEFAULT_VERIFY = ("linear", "paper", "full")


@dataclass(frozen=True)
class Limits:
    """Limits on the designed maneuver (``None``: no limit), checked on the verified run.

    Parameters
    ----------
    max_torque
        Peak hub torque (N m).
    max_rate
        Peak hub rate (rad/s).
    max_acceleration
        Peak hub acceleration (rad/s²).
    """

    max_torque: float | None = None
    max_rate: float | None = None
    max_acceleration: float | None = None

    def __post_init__(self) -> None:
        for name in ("max_torque", "max_rate", "max_acceleration"):
            value = getattr(self, name)
            if value is not None:
                unit = {"max_torque": "N m", "max_rate": "rad/s"}.get(name, "rad/s^2")
                object.__setattr__(self, name, check_number(f"design.{name}", value, unit=unit))

    def any(self) -> bool:
        """Whether any limit is set."""
        return any(v is not None for v in dataclasses.astuple(self))

    def to_dict(self) -> dict[str, float | None]:
        """The limits by name (for ``summary.json``)."""
        return dataclasses.asdict(self)


#: What each design setting means (the docs table of the keys is made from these).
_HELP = {
    "method": "`optimal`, or an input shaper.",
    "variant": "The variant designed on (default: the case's; not `exact`).",
    "angle": "θ_f (default: the case's maneuver angle).",
    "duration": "t_c (default: the case's maneuver time).",
    "min_time": "Find the shortest maneuver that reaches `residual`.",
    "residual": "The residual peak |w(L)| that `min_time` must reach.",
    "max_torque": "Limit of the peak hub torque.",
    "max_rate": "Limit of the peak hub rate.",
    "max_acceleration": "Limit of the peak hub acceleration.",
    "base": "Shapers: the profile shaped.",
    "basis": "Shapers: the frequencies shaped (default: clamped under the velocity drive, "
    "free under the torque drive).",
    "modes": "Shapers: how many modes are shaped.",
    "tolerance": "EI: the vibration allowed at the design frequency.",
    "robust": "Optimal: the relative frequency error it is made insensitive to.",
    "coefficients": "Optimal: the correction's coefficients (default 12; 20 when robust).",
}


@documented
@dataclass(frozen=True)
class DesignSettings:
    """The inputs of :func:`design` as config keys: a study's ``[design]`` section and its
    ``design.*`` axes (see docs/sweeps.md). One declaration gives the keys, their checks and
    the docs table; :meth:`design` designs a case with them."""

    method: str = param("optimal", kind="choice", choices=METHODS, help=_HELP["method"])
    variant: str | None = param(
        None, kind="choice", choices=VARIANTS.names, aliases=VARIANTS.aliases, optional=True,
        help=_HELP["variant"],
    )  # fmt: skip
    angle: float | None = param(None, kind="finite", unit="rad", optional=True,
                                help=_HELP["angle"])  # fmt: skip
    duration: float | None = param(None, unit="s", optional=True, help=_HELP["duration"])
    min_time: bool = param(False, kind="bool", help=_HELP["min_time"])
    residual: float | None = param(None, unit="m", optional=True, help=_HELP["residual"])
    max_torque: float | None = param(None, unit="N m", optional=True, help=_HELP["max_torque"])
    max_rate: float | None = param(None, unit="rad/s", optional=True, help=_HELP["max_rate"])
    max_acceleration: float | None = param(None, unit="rad/s^2", optional=True,
                                           help=_HELP["max_acceleration"])  # fmt: skip
    base: str = param("quintic", kind="choice", choices=tuple(BASES), help=_HELP["base"])
    basis: str | None = param(None, kind="choice", choices=BASES_OF_FREQUENCY, optional=True,
                              help=_HELP["basis"])  # fmt: skip
    modes: int = param(1, kind="int", minimum=1, maximum=10, help=_HELP["modes"])
    tolerance: float = param(0.05, maximum=0.99, help=_HELP["tolerance"])
    robust: float = param(0.0, strict=False, maximum=0.5, help=_HELP["robust"])
    coefficients: int | None = param(None, kind="int", minimum=2, maximum=60, optional=True,
                                     help=_HELP["coefficients"])  # fmt: skip

    def __post_init__(self) -> None:
        validate_fields(self, "design")

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any], section: str = "design") -> DesignSettings:
        """Settings from ``{name: value}``; an unknown name is a ConfigError naming it.

        Parameters
        ----------
        values
            Design keys (without the ``design.`` prefix) and their values.
        section
            The name errors give the keys (``design``).

        Returns
        -------
        DesignSettings
            The checked settings.
        """
        known = params(cls)
        for name in values:
            if name not in known:
                close = difflib.get_close_matches(str(name), list(known), n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise ConfigError(f"{section}.{name}", "a design key" + hint)
        return cls(**dict(values))

    def design(self, case: Any) -> Design:
        """:func:`design` of ``case`` with these settings.

        Parameters
        ----------
        case
            A case, preset name, config file or dict.

        Returns
        -------
        Design
            The design.
        """
        return design(
            case,
            angle=self.angle,
            duration=self.duration,
            method=self.method,
            design_variant=self.variant,
            limits=Limits(self.max_torque, self.max_rate, self.max_acceleration),
            base=self.base,
            basis=self.basis,
            modes=self.modes,
            tolerance=self.tolerance,
            robust=self.robust,
            coefficients=self.coefficients,
            min_time=self.min_time,
            residual=self.residual,
        )


def design_keys() -> dict[str, Param]:
    """Every design setting as ``design.name`` → its :class:`~spinbeam.core.checks.Param`."""
    return {f"design.{name}": p for name, (_f, p) in params(DesignSettings).items()}


@dataclass(frozen=True)
class Verification:
    """A maneuver simulated in one variant: its peaks, its residual, its status.

    Parameters
    ----------
    variant, drive, status
        The variant and drive simulated, and how the run ended.
    peak_during
        Peak ``|w(L)|`` during the maneuver (m).
    residual_after
        Peak ``|w(L)|`` over the first ``RESIDUAL_PERIODS`` periods after it (m).
    peak_torque, peak_rate, peak_acceleration
        Peaks of the hub torque (N m), rate (rad/s) and acceleration (rad/s²).
    final_angle_error
        Hub angle at the end minus the target (rad).
    message
        Why, when the status is not ``ok``.
    """

    variant: str
    drive: str
    status: str
    peak_during: float  # m
    residual_after: float  # m: peak |w(L)| over RESIDUAL_PERIODS periods after t_c
    peak_torque: float  # N m
    peak_rate: float  # rad/s
    peak_acceleration: float  # rad/s²
    final_angle_error: float  # rad
    message: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The fields by name (for ``summary.json``)."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Sensitivity:
    """Residual after the maneuver against a relative error of a parameter of the case.

    Parameters
    ----------
    parameter
        ``frequency`` or ``tip_mass``.
    errors
        The relative errors.
    design, reference
        The residuals (m) of the design and of the quintic of the same time and angle.
    variant
        The variant simulated.
    """

    parameter: str  # "frequency" or "tip_mass"
    errors: FloatArray
    design: FloatArray  # m
    reference: FloatArray  # m: the quintic of the same time and angle
    variant: str

    def to_dict(self) -> dict[str, list[float]]:
        """``error``, ``design`` and ``quintic`` as lists (for ``summary.json``)."""
        return {
            "error": self.errors.tolist(),
            "design": self.design.tolist(),
            "quintic": self.reference.tolist(),
        }

    def plot(self, ax: matplotlib.axes.Axes | None = None) -> matplotlib.axes.Axes:
        """Residual of the design and of the quintic against the error (log scale).

        Parameters
        ----------
        ax
            Axes to draw on (default: a new figure's).

        Returns
        -------
        matplotlib.axes.Axes
            The axes.
        """
        if ax is None:
            _fig, ax = figure()
        what = "first frequency" if self.parameter == "frequency" else "tip mass"
        ax.semilogy(100 * self.errors, 1e3 * self.reference, "o-", label="quintic")
        ax.semilogy(100 * self.errors, 1e3 * self.design, "s-", label="design")
        ax.set_xlabel(f"error in the {what} (%)")
        ax.set_ylabel(f"residual |w(L)| ({self.variant}, mm)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
        return ax


@dataclass(frozen=True)
class Design:
    """A designed maneuver and what it was designed for.

    Parameters
    ----------
    case
        The case that runs the maneuver: its maneuver, drive and the design variant.
    method
        ``optimal`` or the shaper's name.
    design_variant
        The variant designed on.
    limits
        The limits it was designed within.
    robust
        The frequency error it was made insensitive to (0: none).
    details
        The frequencies, the shaper or the optimiser's figures.
    """

    case: Case
    method: str
    design_variant: str
    limits: Limits
    robust: float
    details: dict[str, Any] = field(default_factory=dict)

    @property
    def maneuver(self) -> Maneuver:
        """The designed maneuver (usable in any run, sweep or TOML file)."""
        assert self.case.maneuver is not None
        return self.case.maneuver

    @property
    def drive(self) -> str:
        """The drive it was designed for."""
        return self.case.model.drive

    @property
    def duration(self) -> float:
        """The maneuver time t_c (s)."""
        end = self.maneuver.active_until
        assert end is not None
        return float(end)

    @property
    def angle(self) -> float:
        """The angle θ_f (rad)."""
        return float(getattr(self.maneuver, "angle", math.nan))

    def reference(self) -> Quintic:
        """The quintic of the same angle and time (what the design is compared with)."""
        return Quintic(angle=self.angle, duration=self.duration)

    def config(self) -> dict[str, Any]:
        """The config that runs the designed maneuver (``spinbeam.run(design.config())``)."""

        return case_to_dict(self.case)

    def verify(self, variant: str | None = None) -> Verification:
        """The design simulated in ``variant`` over its residual window.

        Parameters
        ----------
        variant
            The variant simulated (default: the design variant).

        Returns
        -------
        Verification
            Its peaks, residual and status.
        """
        return self._verified("design", variant or self.design_variant)

    def verify_reference(self, variant: str | None = None) -> Verification:
        """The quintic of the same angle and time, simulated in ``variant``.

        Parameters
        ----------
        variant
            The variant simulated (default: the design variant).

        Returns
        -------
        Verification
            Its peaks, residual and status.
        """
        return self._verified("quintic", variant or self.design_variant)

    def _verified(self, which: str, variant: str) -> Verification:
        """:func:`verify` of the design or the quintic in ``variant``, run once per design
        (a design is verified by the search, the limits, the summary and the command)."""
        cache = self.__dict__.setdefault("_verifications", {})
        key = (which, variant)
        if key not in cache:
            maneuver = self.maneuver if which == "design" else self.reference()
            cache[key] = verify(self.case, maneuver, variant)
        result: Verification = cache[key]
        return result

    def run(self, variant: str | None = None, **simulation: Any) -> SimulationResult:
        """The design's run in ``variant`` over its residual window.

        Parameters
        ----------
        variant
            The variant simulated (default: the design variant).
        **simulation
            ``[simulation]`` keys instead of the residual window's (``t_end``, ``dt``, ...).

        Returns
        -------
        SimulationResult
            The run.
        """
        return _run(self.case, self.maneuver, variant or self.design_variant, **simulation)

    def sensitivity(
        self,
        parameter: str = "frequency",
        errors: Sequence[float] | None = None,
        variant: str | None = None,
    ) -> Sensitivity:
        """Residual against a relative error of the first frequency or the tip mass, for the
        design and the quintic of the same time and angle.

        Parameters
        ----------
        parameter
            ``frequency`` (the beam's moduli scaled by ``(1 + ε)²``) or ``tip_mass``.
        errors
            The relative errors (default: −30 % to +30 % in steps of 5 %).
        variant
            The variant simulated (default: the design variant).

        Returns
        -------
        Sensitivity
            The two curves.
        """
        check_choice("parameter", parameter, ("frequency", "tip_mass"))
        eps = np.asarray(np.linspace(-0.3, 0.3, 13) if errors is None else errors, dtype=float)
        if eps.ndim != 1 or eps.size == 0 or np.any(eps <= -1.0) or not np.all(np.isfinite(eps)):
            raise ConfigError("errors", "relative errors above -1", list(np.ravel(eps)))
        variant = variant or self.design_variant
        out = np.zeros((2, eps.size))
        for k, e in enumerate(eps):
            case = _perturbed(self.case, parameter, float(e))
            for j, m in enumerate((self.maneuver, self.reference())):
                out[j, k] = verify(case, m, variant).residual_after
        return Sensitivity(parameter, eps, out[0], out[1], variant)

    def plot(self, variant: str | None = None) -> Any:
        """Two panels: the profile (θ̇, or the torque under the torque drive) and the tip
        response of the design against the quintic.

        Parameters
        ----------
        variant
            The variant simulated (default: the design variant).

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """

        variant = variant or self.design_variant
        fig, _ = figure(6.4, 5.6)
        fig.clear()
        top, bottom = fig.subplots(2, 1, sharex=True)
        for label, m in ((f"{self.method} design", self.maneuver), ("quintic", self.reference())):
            r = _run(self.case, m, variant)
            if self.drive == "torque":
                top.plot(r.t, r.hub_torque, label=label)
            else:
                top.plot(r.t, r.theta_dot, label=label)
            bottom.plot(r.t, 1e3 * r.tip_deflection, label=label)
        top.set_ylabel("hub torque (N m)" if self.drive == "torque" else "θ̇ (rad/s)")
        bottom.set_ylabel(f"w(L), {variant} (mm)")
        bottom.set_xlabel("t (s)")
        bottom.axvline(self.duration, color="0.6", lw=0.8)
        top.legend(fontsize="small")
        return fig

    def table(self) -> tuple[Table, dict[str, FloatArray], float]:
        """The maneuver as ``maneuver.csv`` tabulates it: a
        :class:`~spinbeam.inputs.maneuvers.Table`
        of θ (velocity drive; its θ̈ is linear between rows) or of the hub torque (torque
        drive), its samples, and how closely a run of it reproduces the design's residual
        (relative, or in units of :data:`TABLE_FLOOR` × the peak deflection where the
        residual is below that). The rows start from :func:`_sample_count` and double until
        the agreement is :data:`TABLE_AGREEMENT` or better (both runs at ``rtol`` =
        :data:`TABLE_RTOL`, so that the integrator's own error does not count), up to
        :data:`MAX_SAMPLES`."""
        tight = self.case.with_simulation(rtol=TABLE_RTOL)
        exact = verify(tight, self.maneuver, self.design_variant)
        floor = TABLE_FLOOR * max(exact.peak_during, 1e-300)
        count = _sample_count(self)
        while True:
            samples = self.samples(count)
            column = "hub_torque" if self.drive == "torque" else "theta"
            table = Table(times=tuple(samples["t"]), values=tuple(samples[column]),
                          quantity="torque" if self.drive == "torque" else "theta")  # fmt: skip
            check = verify(tight, table, self.design_variant)
            gap = abs(check.residual_after - exact.residual_after)
            agreement = gap / max(exact.residual_after, floor)
            if agreement <= TABLE_AGREEMENT or count >= MAX_SAMPLES:
                return table, samples, agreement
            count = min(MAX_SAMPLES, 2 * count - 1)

    def samples(self, count: int | None = None) -> dict[str, FloatArray]:
        """``t, theta, theta_dot, theta_ddot, hub_torque`` on ``[0, t_c]`` (SI units): the
        profile exactly, the torque from a run in the design variant (under the velocity
        drive, the torque that makes the hub follow; under the torque drive ``μθ̈``).

        Parameters
        ----------
        count
            How many equally spaced rows (default: 40 per period of the third mode).

        Returns
        -------
        dict of numpy.ndarray
            The columns by name.
        """
        count = count or _sample_count(self)
        t = np.linspace(0.0, self.duration, count)
        theta, rate, accel = self.maneuver.kinematics(t)
        t_out = t if t[-1] > 0 else np.array([0.0])
        r = _run(self.case, self.maneuver, self.design_variant, t_end=float(t_out[-1]),
                 dt=float(t_out[1] - t_out[0]))  # fmt: skip
        torque = np.interp(t, r.t, r.hub_torque)
        return {
            "t": t,
            "theta": theta,
            "theta_dot": rate,
            "theta_ddot": accel,
            "hub_torque": torque,
        }

    def to_csv(self, path: str | Path) -> Path:
        """Write the rows of :meth:`table` to ``path`` with its provenance sidecar.

        Parameters
        ----------
        path
            The CSV file.

        Returns
        -------
        pathlib.Path
            The file written.
        """

        info = record(self.case, what=f"spinbeam design: the {self.method} maneuver")
        return write_csv(path, self.table()[1], info)

    def summary(self, variants: Sequence[str] = DEFAULT_VERIFY) -> dict[str, Any]:
        """The design's figures and its verification, against the quintic of the same time
        and angle and (for the optimal method) the ZV and ZVD shapers designed on the linear
        clamped frequencies, each in every variant of ``variants``.

        Parameters
        ----------
        variants
            The variants verified in (default: linear, paper, full).

        Returns
        -------
        dict
            What ``summary.json`` holds.
        """
        variants = _checked_variants(variants)
        compared: dict[str, Maneuver] = {"design": self.maneuver, "quintic": self.reference()}
        if self.method == "optimal":
            for name in ("zv", "zvd"):
                try:
                    compared[f"{name} (linear, clamped)"] = _shaped(
                        self.case, name, "linear", "clamped", self.angle, self.duration,
                        base="quintic", modes=1, tolerance=0.05,
                    )[0]  # fmt: skip
                except ConfigError:
                    pass  # the shaper alone is longer than the maneuver
        out: dict[str, Any] = {
            "method": self.method,
            "design_variant": self.design_variant,
            "drive": self.drive,
            "angle_rad": self.angle,
            "duration_s": self.duration,
            "limits": self.limits.to_dict(),
            "robust": self.robust,
            "details": _plain(self.details),
            "maneuvers": {},
        }
        for name, m in compared.items():
            if name in ("design", "quintic"):
                check = self.verify if name == "design" else self.verify_reference
                results = {v: check(v).to_dict() for v in variants}
            else:
                results = {v: verify(self.case, m, v).to_dict() for v in variants}
            out["maneuvers"][name] = {"profile": m.to_config(), "verified": results}
        ratios = {}
        for v in variants:
            q = out["maneuvers"]["quintic"]["verified"][v]["residual_after"]
            d = out["maneuvers"]["design"]["verified"][v]["residual_after"]
            ratios[v] = d / q if q > 0 else math.nan
        out["residual_over_quintic"] = ratios
        return out

    def save(
        self,
        folder: str | Path,
        *,
        variants: Sequence[str] = DEFAULT_VERIFY,
        force: bool = False,
        sensitivity: str = "frequency",
    ) -> list[Path]:
        """Write ``maneuver.csv`` (+ sidecar), ``design.toml``, ``summary.json``,
        ``design.png`` and ``sensitivity.png`` into ``folder`` (replaced as a whole).

        Parameters
        ----------
        folder
            The output folder.
        variants
            The variants the summary verifies in.
        force
            Replace a folder that holds files spinbeam did not write.
        sensitivity
            The parameter of ``sensitivity.png``: ``frequency`` or ``tip_mass``.

        Returns
        -------
        list of pathlib.Path
            The files written.
        """

        info = record(self.case, what=f"spinbeam design ({self.method})")
        summary = self.summary(variants)
        curve = self.sensitivity(sensitivity)
        summary["sensitivity"] = {"parameter": curve.parameter, **curve.to_dict()}
        _table, samples, agreement = self.table()
        summary["table"] = {"samples": int(samples["t"].size), "residual_agreement": agreement}
        toml = (
            f"# spinbeam design: {self.method}, designed on '{self.design_variant}' "
            f"({self.maneuver.describe()})\n"
            f"# run it: spinbeam simulate --config design.toml --out run.csv\n"
            + case_to_toml(self.case)
        )
        names = ["maneuver.csv", "maneuver.csv.json", "design.toml", "summary.json",
                 "design.png", "sensitivity.png"]  # fmt: skip
        meta = image_metadata("png", info)

        def write(tmp: Path) -> None:
            (tmp / names[0]).write_text(csv_text(samples), encoding="utf-8")
            (tmp / names[1]).write_text(to_json(info), encoding="utf-8")
            (tmp / names[2]).write_text(toml, encoding="utf-8")
            text = json.dumps(_plain(summary), indent=1, sort_keys=False, allow_nan=True)
            (tmp / names[3]).write_text(text + "\n", encoding="utf-8")
            self.plot().savefig(tmp / names[4], dpi=120, metadata=meta)
            fig, ax = figure()
            curve.plot(ax=ax)
            fig.savefig(tmp / names[5], dpi=120, metadata=meta)

        atomic_folder(folder, write, force=force)
        return [Path(folder) / n for n in names]

    def __repr__(self) -> str:
        return (
            f"<Design {self.method} on '{self.design_variant}', {self.drive} drive: "
            f"{self.angle:.4g} rad in {self.duration:.4g} s, {self.maneuver.describe()}>"
        )


# ---------------------------------------------------------------- verification
def _first_frequency(case: Case, variant: str) -> float:
    """The first elastic frequency of the system after a rest-to-rest maneuver (rad/s)."""

    return float(
        _elastic(case.with_model(variant=variant), 0.0, case.model.drive == "torque", 1)[0][0]
    )


def _elastic(
    case: Case, spin_rate: float, free_hub: bool, count: int
) -> tuple[FloatArray, FloatArray]:
    """The first ``count`` elastic frequencies (rad/s) and damping ratios (the rigid mode of
    a free hub left out)."""

    modal = natural_frequencies(case, spin_rate, free_hub=free_hub, count=count)
    elastic = np.array([k == "elastic" for k in modal.kinds])
    ratios = modal.damping_ratios if modal.damping_ratios is not None else np.zeros(elastic.size)
    return (
        np.asarray(modal.frequencies)[elastic][:count],
        np.asarray(ratios)[elastic][:count],
    )


def _run(case: Case, maneuver: Maneuver, variant: str, **simulation: Any) -> SimulationResult:

    c = dataclasses.replace(case, maneuver=maneuver).with_model(variant=variant)
    if not simulation:
        end = float(maneuver.active_until or 0.0)
        period = 2 * math.pi / _first_frequency(case, variant)
        dt = min(case.simulation.dt, end / 400.0 if end > 0 else period, period / 32.0)
        simulation = {"t_end": end + RESIDUAL_PERIODS * period, "dt": dt}
    c = c.with_simulation(**simulation)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SpinbeamWarning)
        return simulate(c, warn=False)


def verify(case: Case, maneuver: Maneuver, variant: str) -> Verification:
    """Simulate ``maneuver`` on ``case`` in ``variant`` and measure it (see the module)."""
    r = _run(case, maneuver, variant)
    s = r.summary()
    angle = float(getattr(maneuver, "angle", math.nan))
    final = float(r.theta[-1]) if r.t.size else math.nan
    return Verification(
        variant=variant,
        drive=case.model.drive,
        status=r.status,
        peak_during=float(s["peak_tip_deflection_during"]),
        residual_after=float(s["peak_tip_deflection_after"]),
        peak_torque=float(np.max(np.abs(r.hub_torque))) if r.t.size else math.nan,
        peak_rate=float(np.max(np.abs(r.theta_dot))) if r.t.size else math.nan,
        peak_acceleration=float(np.max(np.abs(r.theta_ddot))) if r.t.size else math.nan,
        final_angle_error=abs(final - angle),
        message=r.message,
    )


def _perturbed(case: Case, parameter: str, error: float) -> Case:
    if parameter == "tip_mass":
        return dataclasses.replace(
            case, tip=dataclasses.replace(case.tip, mass=case.tip.mass * (1 + error))
        )
    scale = (1.0 + error) ** 2  # frequencies ∝ √(stiffness)
    beam = case.beam
    shear = None if beam.shear_modulus is None else beam.shear_modulus * scale
    return dataclasses.replace(
        case,
        beam=dataclasses.replace(
            beam, youngs_modulus=beam.youngs_modulus * scale, shear_modulus=shear
        ),
    )


def _checked_variants(variants: Sequence[str]) -> tuple[str, ...]:
    if isinstance(variants, str):
        variants = [v.strip() for v in variants.split(",")]
    out = tuple(variants)
    if not out:
        raise ConfigError("design.verify", "at least one variant", "none")
    for v in out:
        VARIANTS.get(v)
    return out


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _sample_count(d: Design) -> int:
    """Enough samples that θ̈ interpolated linearly between them forces the beam like the
    design: 40 per period of the highest mode that matters (the first three), at least 2001."""
    omega, _ = _elastic(d.case.with_model(variant="linear"), 0.0, d.drive == "torque", 3)
    period = 2 * math.pi / float(np.max(omega))
    return int(min(200_001, max(2001, math.ceil(40 * d.duration / period) + 1)))


# ---------------------------------------------------------------- shapers
def _frequencies(
    case: Case, variant: str, basis: str, count: int, spin_rate: float
) -> tuple[FloatArray, FloatArray]:
    # clamped: the held hub; free: the free hub; stiffened: the drive's own hub, spinning
    free = basis == "free" or (basis == "stiffened" and case.model.drive == "torque")
    rate = spin_rate if basis == "stiffened" else 0.0
    return _elastic(case.with_model(variant=variant), rate, free, count)


def _shaped(
    case: Case,
    method: str,
    variant: str,
    basis: str,
    angle: float,
    duration: float,
    *,
    base: str,
    modes: int,
    tolerance: float,
) -> tuple[Shaped, dict[str, Any]]:
    base_class = BASES[base]
    peak_rate = float(
        getattr(base_class(angle=angle, duration=duration), "peak_rate", angle / duration)
    )
    omega, zeta = _frequencies(case, variant, basis, modes, peak_rate)
    shapers: list[Shaper] = [
        design_shaper(method, float(w), float(z), tolerance)
        for w, z in zip(omega, zeta, strict=True)
    ]
    shaper = convolve(shapers) if len(shapers) > 1 else shapers[0]
    base_time = duration - shaper.duration
    if base_time <= 0.0:
        raise ConfigError(
            "design.duration",
            f"more than the {method} shaper's own span, {shaper.duration:.4g} s "
            f"(at {', '.join(f'{w:.4g}' for w in omega)} rad/s)",
            duration,
        )
    maneuver = Shaped(
        base=base,
        angle=angle,
        duration=base_time,
        impulse_times=shaper.times,
        impulse_amplitudes=shaper.amplitudes,
    )
    details = {
        "basis": basis,
        "frequencies_rad_s": omega.tolist(),
        "damping_ratios": zeta.tolist(),
        "base": base,
        "base_duration_s": base_time,
        "impulse_times_s": list(shaper.times),
        "impulse_amplitudes": list(shaper.amplitudes),
    }
    return maneuver, details


# ---------------------------------------------------------------- the optimal profile
class _Objective:
    """The vibration left at ``t_c`` by a :class:`Spline` profile, as residuals whose sum of
    squares is the energy relative to the quintic's (one block per model of ``cases``)."""

    def __init__(self, cases: list[Case], angle: float, duration: float) -> None:

        self.cases = cases
        self.angle = angle
        self.duration = duration
        self.evaluations = 0
        self.norms = []
        self.mu = float(equations_of(cases[0]).matrices.rigid_inertia)
        for case in cases:
            m = equations_of(case).matrices
            mass = np.asarray(m.mass)
            if case.model.drive == "torque":
                c = np.asarray(m.coupling).reshape(-1)
                mass = np.block([[np.array([[m.rigid_inertia]]), c[None, :]], [c[:, None], mass]])
            omega1 = _first_frequency(case, case.model.variant)
            self.norms.append(
                (
                    np.linalg.cholesky(mass).T,
                    np.linalg.cholesky(np.asarray(m.stiffness)).T,
                    math.sqrt(m.rigid_inertia) * omega1,
                )
            )
        self.scale = 1.0
        q = self.residuals(np.zeros(1), reference=True)
        self.scale = max(float(np.linalg.norm(q)), 1e-300)

    def state(self, case: Case, maneuver: Maneuver) -> tuple[FloatArray, FloatArray, str]:

        c = dataclasses.replace(case, maneuver=maneuver)
        with np.errstate(all="ignore"):
            out = integrate_case(c, equations_of(c), np.array([0.0, self.duration]))
        self.evaluations += 1
        y, yd = np.asarray(out.y), np.asarray(out.yd)
        return y[:, -1], yd[:, -1], str(out.status)

    def residuals(self, x: FloatArray, reference: bool = False) -> FloatArray:
        if reference:
            maneuver: Maneuver = Quintic(angle=self.angle, duration=self.duration)
        else:
            maneuver = Spline(angle=self.angle, duration=self.duration, correction=tuple(x))
        blocks = []
        for case, (lm, lk, k_theta) in zip(self.cases, self.norms, strict=True):
            y, yd, status = self.state(case, maneuver)
            if status != "ok" or not np.all(np.isfinite(y)):
                blocks.append(np.full(lm.shape[0] + lk.shape[0] + 1, 1e6))
                continue
            if case.model.drive == "torque":
                kinetic = lm @ yd
                potential = lk @ y[1:]
                angle = np.array([k_theta * (y[0] - self.angle)])
            else:
                kinetic = lm @ yd
                potential = lk @ y
                angle = np.zeros(1)
            blocks.append(np.concatenate([kinetic, potential, angle]))
        return np.concatenate(blocks) / self.scale


def _basis_rows(count: int, duration: float, t: FloatArray) -> tuple[FloatArray, FloatArray]:
    """θ̇ and θ̈ of each correction B-spline at ``t``: matrices (len(t), count)."""
    rate = np.zeros((t.size, count))
    accel = np.zeros((t.size, count))
    for j in range(count):
        unit = np.zeros(count)
        unit[j] = 1.0
        a = correction_acceleration(unit, duration)
        r = a.antiderivative(duration)
        accel[:, j] = a(t)
        rate[:, j] = r(t)
    return rate, accel


class DesignWarning(SpinbeamWarning):
    """A design that does not do what it was made for (see :func:`design`)."""


def _warn_if_not_better(d: Design) -> None:
    """Warn when the optimal design leaves more than a tenth of the quintic's residual in
    the model it was designed on: the optimiser did not converge. Measured: the ``full``
    variant under the torque drive (its hub equation is nonlinear in the deformation), where
    a design on ``paper`` is the better choice."""
    mine = d.verify().residual_after
    quintic = d.verify_reference().residual_after
    if quintic > 0.0 and mine > 0.1 * quintic:
        warnings.warn(
            f"the optimal design leaves {mine / quintic:.2g} of the quintic's residual in "
            f"'{d.design_variant}' (the optimiser did not converge); under the torque drive "
            "design on 'paper', or give a longer --duration",
            DesignWarning,
            stacklevel=3,
        )


def _optimal(
    case: Case,
    variant: str,
    angle: float,
    duration: float,
    *,
    coefficients: int,
    robust: float,
    limits: Limits,
) -> tuple[Spline, dict[str, Any]]:
    from scipy.optimize import least_squares, minimize  # start-up

    start = time.perf_counter()
    base = case.with_model(variant=variant).with_simulation(t_end=duration)
    cases = [base]
    if robust > 0.0:  # the band ±robust, sampled at its ends and in between
        cases += [_perturbed(base, "frequency", e) for e in ROBUST_SAMPLES * robust]
    objective = _Objective(cases, angle, duration)
    x0 = np.zeros(coefficients)
    sol = least_squares(
        objective.residuals, x0, x_scale=max(abs(angle), 1e-3), method="trf",
        xtol=1e-12, ftol=1e-14, gtol=1e-14, max_nfev=MAX_EVALUATIONS,
    )  # fmt: skip
    x = np.asarray(sol.x)
    constrained = False
    if limits.any():
        t = np.linspace(0.0, duration, 801)
        quintic = Quintic(angle=angle, duration=duration)
        _q, q_rate, q_accel = quintic.kinematics(t)
        b_rate, b_accel = _basis_rows(coefficients, duration, t)
        mu = objective.mu
        rows: list[tuple[FloatArray, FloatArray, float]] = []  # |offset + B x| <= limit
        if limits.max_rate is not None:
            rows.append((q_rate, b_rate, limits.max_rate))
        if limits.max_acceleration is not None:
            rows.append((q_accel, b_accel, limits.max_acceleration))
        if limits.max_torque is not None and case.model.drive == "torque":
            rows.append((mu * q_accel, mu * b_accel, limits.max_torque))
        velocity_torque = limits.max_torque is not None and case.model.drive == "velocity"

        def linear(x: FloatArray) -> FloatArray:
            parts = [lim - (off + b @ x) for off, b, lim in rows] + [
                lim + (off + b @ x) for off, b, lim in rows
            ]
            return np.concatenate(parts) if parts else np.zeros(0)

        def torque(x: FloatArray) -> FloatArray:
            m = Spline(angle=angle, duration=duration, correction=tuple(x))
            r = _run(base, m, variant, t_end=duration, dt=duration / 200)
            assert limits.max_torque is not None
            return limits.max_torque - np.abs(r.hub_torque)

        def violated(x: FloatArray) -> bool:
            ok = np.all(linear(x) >= -1e-9 * max(1.0, abs(angle)))
            return not ok or (velocity_torque and bool(np.any(torque(x) < 0)))

        if violated(x):
            constrained = True

            def linear_jacobian(x: FloatArray) -> FloatArray:
                if not rows:
                    return np.zeros((0, x.size))
                return np.concatenate([-b for _o, b, _l in rows] + [b for _o, b, _l in rows])

            constraints = [{"type": "ineq", "fun": linear, "jac": linear_jacobian}]
            if velocity_torque:
                constraints.append({"type": "ineq", "fun": torque})

            def energy(x: FloatArray) -> float:
                r = objective.residuals(x)
                return float(r @ r)

            res = minimize(energy, x, method="SLSQP", constraints=constraints,
                           options={"maxiter": 200, "ftol": 1e-16})  # fmt: skip
            x = np.asarray(res.x)
    maneuver = Spline(angle=angle, duration=duration, correction=tuple(float(v) for v in x))
    final = objective.residuals(x)
    details = {
        "coefficients": coefficients,
        "energy_over_quintic": float(final @ final),
        "evaluations": objective.evaluations,
        "constrained": constrained,
        "seconds": time.perf_counter() - start,
        "optimizer": "scipy.optimize.least_squares (trf)" + (" then SLSQP" if constrained else ""),
    }
    return maneuver, details


# ---------------------------------------------------------------- feasibility
def _rigid_bounds(case: Case, angle: float, duration: float) -> dict[str, float]:
    """The least limit any rest-to-rest profile of ``angle`` in ``duration`` needs (the
    rigid body's: mean rate, bang-bang acceleration and torque)."""

    mu = equations_of(case.with_simulation(t_end=duration)).matrices.rigid_inertia
    a = 4.0 * abs(angle) / duration**2
    return {"max_rate": abs(angle) / duration, "max_acceleration": a, "max_torque": mu * a}


def _check_limits(case: Case, limits: Limits, angle: float, duration: float) -> None:
    bounds = _rigid_bounds(case, angle, duration)
    units = {"max_rate": "rad/s", "max_acceleration": "rad/s²", "max_torque": "N m"}
    for name, least in bounds.items():
        value = getattr(limits, name)
        if value is not None and value < least:
            raise ConfigError(
                f"design.{name}",
                f"at least {least:.4g} {units[name]}: no rest-to-rest maneuver of "
                f"{angle:.4g} rad in {duration:.4g} s needs less (the rigid body's bound)",
                value,
            )


def _within(v: Verification, limits: Limits) -> list[str]:
    """The limits the verified run exceeds (by more than 0.1 %)."""
    out = []
    for name, measured in (("max_torque", v.peak_torque), ("max_rate", v.peak_rate),
                           ("max_acceleration", v.peak_acceleration)):  # fmt: skip
        limit = getattr(limits, name)
        if limit is not None and measured > limit * 1.001:
            out.append(f"design.{name} ({measured:.4g} > {limit:.4g})")
    return out


# ---------------------------------------------------------------- the entry point
def design(
    case: Any,
    *,
    angle: float | None = None,
    duration: float | None = None,
    method: str = "optimal",
    design_variant: str | None = None,
    limits: Limits | None = None,
    max_torque: float | None = None,
    max_rate: float | None = None,
    max_acceleration: float | None = None,
    base: str = "quintic",
    basis: str | None = None,
    modes: int = 1,
    tolerance: float = 0.05,
    robust: float = 0.0,
    coefficients: int | None = None,
    min_time: bool = False,
    residual: float | None = None,
) -> Design:
    """Design a rest-to-rest maneuver of ``case``'s beam (see the module).

    Parameters
    ----------
    case
        A case, preset name, config file or dict: the beam, hub, tip, variant, drive and
        damping. Its maneuver gives the defaults of ``angle`` and ``duration``.
    angle, duration
        θ_f (rad) and the maneuver time t_c (s).
    method
        ``optimal`` (default) or a shaper: ``zv``, ``zvd``, ``zvdd``, ``ei``.
    design_variant
        The model it is designed on (default: the case's variant).
    limits, max_torque, max_rate, max_acceleration
        Limits of the designed maneuver (N m, rad/s, rad/s²).
    base, basis, modes, tolerance
        Shapers: the base command, the frequencies (``clamped``, ``free``, ``stiffened``;
        default: ``clamped`` under the velocity drive, ``free`` under the torque drive), the
        number of modes shaped, EI's vibration tolerance.
    robust
        Optimal: the relative frequency error ``δ`` it is made insensitive to (0: none).
    coefficients
        Optimal: the correction's number of coefficients (default 12; 20 when ``robust``).
    min_time, residual
        ``min_time``: the shortest duration (between the rigid body's bound and ``duration``
        or the case's maneuver time, doubled until feasible) whose verified residual in the
        design variant is at most ``residual`` (m) within the limits. The residual is not
        monotone in the duration, so the search scans ``SCAN_POINTS`` durations from the
        bound up and bisects (to 0.1 %) between the last infeasible and the first feasible
        one; ``details["infeasible_below_s"]`` is the infeasible end of that bracket. A
        feasible island narrower than the scan's spacing below it can be missed.

    Raises
    ------
    ConfigError
        For bad input and infeasible requests (naming the limit and the least feasible
        value).
    """

    case = load_config(case)
    method = check_choice("design.method", method, METHODS)
    variant = design_variant or case.model.variant
    entry = VARIANTS.get(variant)
    if not entry.modal:
        modal = ", ".join(n for n in VARIANTS.names() if VARIANTS.get(n).modal)
        raise ConfigError(
            "design.variant",
            f"a variant with a modal model to design on ({modal}: design.variant, "
            f"--design-variant), then verify the maneuver on {variant!r} "
            f"(Design.verify({variant!r}), --verify {variant})",
            variant,
        )
    base = check_choice("design.base", base, tuple(BASES))
    basis = check_choice(
        "design.basis", basis or ("free" if case.model.drive == "torque" else "clamped"),
        BASES_OF_FREQUENCY,
    )  # fmt: skip
    if isinstance(modes, bool) or not isinstance(modes, int) or not 1 <= modes <= 10:
        raise ConfigError("design.modes", "a whole number of modes from 1 to 10", modes)
    robust = check_number("design.robust", robust, strict=False, maximum=0.5)
    if coefficients is None:
        coefficients = ROBUST_COEFFICIENTS if robust > 0 else DEFAULT_COEFFICIENTS
    if (
        isinstance(coefficients, bool)
        or not isinstance(coefficients, int)
        or not 2 <= coefficients <= 60
    ):
        raise ConfigError("design.coefficients", "a whole number from 2 to 60", coefficients)
    tolerance = check_number("design.tolerance", tolerance, maximum=0.99)
    limits = limits or Limits(max_torque, max_rate, max_acceleration)
    default = case.maneuver
    if angle is None:
        angle = float(getattr(default, "angle", math.pi / 2))
    angle = float(check_finite("design.angle", angle, unit="rad"))
    if angle == 0.0:
        raise ConfigError("design.angle", "a non-zero angle (rad)", angle)
    if duration is None:
        end = getattr(default, "active_until", None)
        duration = float(end) if end else 0.1
    duration = float(check_number("design.duration", duration, unit="s"))

    def make(t: float) -> Design:
        _check_limits(case, limits, angle, t)
        m: Maneuver
        if method == "optimal":
            m, details = _optimal(case, variant, angle, t, coefficients=coefficients,
                                  robust=robust, limits=limits)  # fmt: skip
        else:
            m, details = _shaped(case, method, variant, basis, angle, t, base=base,
                                 modes=modes, tolerance=tolerance)  # fmt: skip
        d = Design(
            case=dataclasses.replace(case, maneuver=m).with_model(variant=variant),
            method=method, design_variant=variant, limits=limits, robust=robust,
            details=details,
        )  # fmt: skip
        return d

    if not min_time:
        d = make(duration)
        if method == "optimal":
            _warn_if_not_better(d)
        if limits.any():
            over = _within(d.verify(), limits)
            if over:
                raise ConfigError(
                    over[0].split(" ")[0],
                    f"a limit the {method} design of {duration:.4g} s can meet: the verified "
                    "run exceeds " + ", ".join(over) + "; a longer --duration",
                    getattr(limits, over[0].split(" ")[0].split(".")[1]),
                )
        if residual is not None:
            got = d.verify().residual_after
            if got > residual:
                raise ConfigError(
                    "design.residual",
                    f"at least {got:.3g} m: the least residual the {method} design reaches in "
                    f"{duration:.4g} s (or --min-time)",
                    residual,
                )
        return d
    return _shortest(make, case, limits, angle, duration, residual)


def _shortest(
    make: Any, case: Case, limits: Limits, angle: float, duration: float, residual: float | None
) -> Design:
    """Bisection on the duration for the shortest feasible design (see :func:`design`)."""
    if residual is None:
        raise ConfigError("design.residual", "a residual (m) for --min-time to reach", None)
    residual = check_number("design.residual", residual, unit="m")
    bounds = _rigid_bounds(case, angle, 1.0)  # scale with 1/t (rate) and 1/t² (the others)
    lowest = 1e-6
    for name, at_one in bounds.items():
        limit = getattr(limits, name)
        if limit is not None:
            power = 1.0 if name == "max_rate" else 0.5
            lowest = max(lowest, (at_one / limit) ** power)

    def feasible(t: float) -> Design | None:
        try:
            d = make(t)
        except ConfigError:
            return None
        v = d.verify()
        return (
            d
            if v.status == "ok" and v.residual_after <= residual and not _within(v, limits)
            else None
        )

    hi = max(duration, 1.05 * lowest)
    best = feasible(hi)
    tries = 0
    while best is None:
        hi *= 2.0
        tries += 1
        if tries > 6:
            raise ConfigError(
                "design.residual",
                f"a residual reachable within {hi:.4g} s (none was, within the limits)",
                residual,
            )
        best = feasible(hi)
    # the residual is not monotone in the duration (the base profile's spectrum has zeros),
    # so a plain bisection could stop at any of several boundaries: scan from the bound up
    # and bisect between the last infeasible scan point and the first feasible one
    lo = lowest
    for t in np.geomspace(lowest, hi, SCAN_POINTS)[1:-1]:
        d = feasible(float(t))
        if d is not None:
            hi, best = float(t), d
            break
        lo = float(t)
    for _ in range(40):
        if hi - lo <= 1e-3 * hi:
            break
        mid = 0.5 * (lo + hi)
        d = feasible(mid)
        if d is None:
            lo = mid
        else:
            hi, best = mid, d
    assert best is not None
    return dataclasses.replace(
        best,
        details={
            **best.details,
            "min_time": True,
            "residual_target_m": residual,
            "infeasible_below_s": lo,
        },
    )
