"""Equations of motion of the Ritz model: two drives × the small-deflection variants.

Every case is written as a *linear model* plus forcing:

    M₀ ÿ + C₀ ẏ + K₀ y = Σ_f a_f(t) F_f + f_r(t, y, ẏ)

* **velocity drive**: ``y = e``, ``M₀ = M_e``, ``K₀ = K``; known forcing ``θ̈(t) · (−c)``;
  remainder ``f_r = −θ̇(t)² K_c e``. The hub torque needed is ``μ θ̈ + cᵀë`` (with the
  deformation-dependent inertia: ``+ eᵀAe θ̈ + 2θ̇ eᵀAė``, ``A = −K_c``).
* **torque drive**: ``y = [θ; e]``, ``M₀ = [[μ, cᵀ], [c, M_e]]``, ``K₀ = diag(0, K)``; known
  forcing ``M(t) · e_θ``; remainder ``[0; −θ̇² K_c e]``. With the deformation-dependent hub
  inertia the hub equation reads ``(μ + eᵀAe) θ̈ + 2θ̇ eᵀAė + cᵀë = M``; its extra terms are
  moved into the remainder with θ̈ solved exactly (a rank-one update of ``M₀``), so the
  remainder stays explicit.

``C₀`` is the damping (``diag(0, C_e)`` under the torque drive: internal damping does not act
on the rigid rotation). The variant object supplies ``K_c`` and says whether the hub inertia
terms are present; this module never asks which variant it is.

The integrator works in the modes of the linear model (:meth:`RitzEquations.modal_problem`):
known forcing that is piecewise polynomial in time is integrated exactly, and the remainder
is evaluated by :class:`RitzRemainder`, which holds its data as arrays so that many cases can
share one batch.

The Jacobi integral

    h = ½μθ̇² + θ̇ cᵀė + ½ėᵀM_e ė − ½θ̇² eᵀK_c e + ½eᵀK e

obeys ``dh/dt = M θ̇ − ėᵀC_e ė`` exactly for the conservative variants.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError
from spinbeam.core.piecewise import BatchPiecewise
from spinbeam.core.signals import SignalSource
from spinbeam.discretisation.eigen import Modes, damping_matrix, generalized_modes
from spinbeam.discretisation.matrices import RitzMatrices
from spinbeam.discretisation.steady import SteadySpin, steady_spin
from spinbeam.physics.drive import drive_type
from spinbeam.physics.forcing import ExternalForcing
from spinbeam.physics.outputs import RitzOutputs
from spinbeam.solvers.driver import Trajectory
from spinbeam.solvers.linear import Oscillators, oscillators
from spinbeam.solvers.problem import CompiledRemainder, KnownForcing, ModalProblem

if TYPE_CHECKING:
    from spinbeam.core.signals import Context
    from spinbeam.inputs.case import Case

__all__ = [
    "CRITICAL_RATE_MARGIN",
    "HUB_INERTIA_FLOOR",
    "BeamEquations",
    "EquationsOfMotion",
    "RitzEquations",
    "RitzRemainder",
]

#: Under the torque drive a run stops as diverged once its hub rate exceeds this multiple of
#: its variant's critical rate. Past the critical rate ``K + θ̇² K_c`` is indefinite; at four
#: times it the unstable mode grows at a rate of at least √15 times its frequency at rest
#: (Rayleigh's quotient), and the free hub's θ̇² coupling feeds the rate: the small-deflection
#: models then blow up in finite time (the paper's beam under a 0.01 s torque slew: from the
#: critical rate to a non-finite state in 0.07 ms, four fifths of the run's 43 000 steps).
#: Stopping here gives the same status and the same explanation, for a fifth of the work.
#: Not for ``full``: there a runaway rate follows the collapse of the hub's effective inertia,
#: and the run goes on to the deformation that shows it, which its message names (and which
#: :data:`HUB_INERTIA_FLOOR` stops).
CRITICAL_RATE_MARGIN = 4.0

#: Under the torque drive the ``full`` variant's hub equation ``(μ + eᵀAe)θ̈ + … = M`` is
#: singular where the deformation-dependent inertia, a second-order expansion, cancels the
#: hub's: its remainder is undefined (non-finite, so the run stops as diverged) once the
#: effective inertia ``1 + s (M₀⁻¹)₀₀`` has fallen below this fraction of its undeformed
#: value. θ̈ is then amplified a thousandfold, long past where the expansion holds; the
#: integration would take steps shorter and shorter as it went on (the paper's beam under a
#: 0.02 s torque slew: 544 steps to here, then 522 000 more, nine seconds, until the state
#: became non-finite, with the same explanation).
HUB_INERTIA_FLOOR = 1e-3

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


def _columns(a: FloatArray) -> FloatArray:
    return a if a.ndim == 2 else a[:, None]


@runtime_checkable
class EquationsOfMotion(SignalSource, Protocol):
    """What the simulation, the outputs and the analyses ask of a case's equations of motion
    (with what the signals ask, :class:`~spinbeam.core.signals.SignalSource`):
    the seam between the physics and everything after it (:class:`RitzEquations` implements
    it for the small-deflection variants and
    :class:`~spinbeam.physics.reissner.ExactEquations` for the geometrically exact beam,
    both on :class:`BeamEquations`).

    ``y`` is ``[θ; e]`` for a free hub (``offset = 1``) and ``e`` for a clamped one; arrays
    of states have one column per time.
    """

    case: Case
    matrices: RitzMatrices
    #: the :class:`~spinbeam.physics.variants.Variant` (its capabilities)
    variant: Any
    free_hub: bool
    offset: int
    #: integrated with other cases in one NumPy batch (else one at a time)
    stackable: bool
    #: the variant's centrifugal matrix ``K_c`` (``None``: no θ̇² stiffness)
    centrifugal: FloatArray | None
    #: the linear part ``M₀ ÿ + C₀ ẏ + K₀ y`` (``damping`` ``None``: undamped)
    mass: FloatArray
    stiffness: FloatArray
    damping: FloatArray | None

    @property
    def size(self) -> int:
        """Number of coordinates of ``y``."""

    def modes(self) -> Modes:
        """The modes of the linear part (the integrator's and the outputs')."""

    def critical_rate(self) -> float:
        """The variant's critical spin rate (rad/s; ``inf``: none)."""

    def below_critical_rate(self, rate: float) -> bool:
        """Whether ``|rate|`` is at most the critical rate."""

    def initial_state(self) -> tuple[FloatArray, FloatArray]:
        """``y`` and ``ẏ`` at t = 0."""

    def remainder_vanishes_after(self) -> float:
        """The time after which the equations are linear (``inf``: never)."""

    def modal_problem(self, t_end: float) -> tuple[ModalProblem, Modes, Oscillators]:
        """The modal problem the exponential integrator advances."""

    def integrate(self, t_out: FloatArray) -> Trajectory | None:
        """Its own integration at ``t_out``, or ``None`` to be integrated as a modal problem."""

    def accelerations(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """``ÿ`` from the equations of motion."""

    def modal_accelerations(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray:
        """``ÿ`` in the coordinates of :meth:`modes`."""

    def hub_motion(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """θ, θ̇ and θ̈ (``None`` when not known without ``ÿ``) at the states given."""

    def hub_acceleration(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray | None:
        """θ̈ of a free hub without solving for ``ÿ``, when the model allows it."""

    def elastic(self, y: FloatArray) -> FloatArray:
        """The elastic coordinates ``e`` inside ``y``."""

    def output_row(self, row: FloatArray) -> FloatArray:
        """A row acting on ``e`` extended to act on ``y``."""

    def diagnose(self, y: FloatArray) -> dict[str, float]:
        """Numbers that explain a divergence (the largest deflection over the length, ...)."""

    def about_spin(self, spin_rate: float) -> SteadySpin:
        """The linear system about steady spin at ``spin_rate``."""

    def hub_momentum(self, y: FloatArray, yd: FloatArray) -> float:
        """The angular momentum about the hub axis at one state of a free hub."""

    def steady_rate(
        self, momentum: float, *, angle: float | None = None, time: float = 0.0
    ) -> float:
        """The steady hub rate that holds ``momentum`` with the beam at rest relative to the
        hub (under the static loads at ``time``, gravity at ``angle``)."""


class BeamEquations:
    """What the equations of every variant share: the linear model of the straight beam on
    its hub (``M₀, K₀, C₀`` and its modes), composed of three parts, the hub's drive
    (:attr:`hub_drive`), the external forcing (:attr:`forcing`) and the outputs
    (:attr:`outputs`), and what is read through them (initial state, loads, hub motion and
    torque, energy, signals). It has no equations of motion of its own: the small-deflection
    variants' are :class:`RitzEquations`, the geometrically exact beam's
    :class:`~spinbeam.physics.reissner.ExactEquations`; each brings its force, its
    linearisation about steady spin and its way to integrate.

    Parameters
    ----------
    matrices
        Output of :func:`spinbeam.discretisation.matrices.assemble`.
    variant
        A :class:`spinbeam.physics.variants.Variant`.
    case
        The case (for the drive, the maneuver and the options).
    """

    #: the small-deflection variants' centrifugal matrix ``K_c`` of the θ̇² terms, which the
    #: drive and the outputs add where it is set (``None``: no such terms)
    centrifugal: FloatArray | None = None
    #: the small-deflection hub inertia terms ``eᵀAe θ̈ + 2θ̇ eᵀAė`` are present
    hub_inertia: bool = False

    #: what writes the loads, gravity and the hub torque (the exact beam has its own)
    forcing_type: ClassVar[type[ExternalForcing]] = ExternalForcing
    #: what reports the hub torque, energy, dissipation and diagnosis (the exact beam has its own)
    outputs_type: ClassVar[type[RitzOutputs]] = RitzOutputs

    def __init__(self, matrices: RitzMatrices, variant: Any, case: Case) -> None:
        maneuver = case.maneuver
        drive = case.model.drive
        if maneuver is None:
            raise ConfigError("maneuver", "a maneuver (a [maneuver] table with a profile)")
        self.case = case
        self.matrices = matrices
        self.variant = variant
        self.drive = drive
        self.maneuver = maneuver
        self.mu = matrices.rigid_inertia
        #: the hub's drive: its coordinates and equation (:mod:`spinbeam.physics.drive`)
        self.hub_drive = drive_type(drive)(self)
        self.free_hub = self.hub_drive.free_hub
        self.offset = self.hub_drive.offset
        self.initial = case.initial
        self.loads = case.loads if case.loads is not None and case.loads.active else None
        self.control = case.control  # the forcing's: what the linear model must know of them
        damping = matrices.damping
        if damping is None and case.damping is not None:
            damping = damping_matrix(case.damping, matrices.stiffness, matrices.mass)
        m0, k0, c0 = self.hub_drive.system(damping)
        self.mass, self.stiffness, self.damping = m0, k0, c0
        try:
            self._cho = scipy.linalg.cho_factor(m0)
        except np.linalg.LinAlgError:
            raise ConfigError(
                "model.trial_functions",
                "trial functions that are numerically independent (the mass matrix is "
                "singular to working precision); use fewer terms or the 'legendre' family",
            ) from None
        #: ``M₀⁻¹`` (the outputs' rows of ``ÿ`` without solving)
        self.inverse_mass = scipy.linalg.cho_solve(self._cho, np.eye(m0.shape[0]))
        #: ``(M₀⁻¹)₀₀``: the hub's compliance (a free hub's reduced inertia is its inverse)
        self.hub_compliance = float(self.inverse_mass[0, 0])
        self._accel_poly = maneuver.acceleration_polynomial()
        self._rate_poly = maneuver.rate_polynomial()
        if self.initial is not None:
            self.initial.check(drive, matrices.size)
        self.forcing = self.forcing_type(
            matrices, variant, case, drive=self.hub_drive, mu=self.mu,
            kinematics=self._kinematics,
        )  # fmt: skip
        #: the hub torque, energy, dissipation and diagnosis at the outputs
        self.outputs = self.outputs_type(self)
        #: cases with loads, a feedback law or non-classical damping run one at a time, and
        #: so do those of a variant with its own stepper
        self.stackable = variant.modal and not (
            self.loads is not None
            or self.control is not None
            or (self.free_hub and self.damping is not None)
        )

    # ------------------------------------------------------------------ structure
    @property
    def size(self) -> int:
        """Number of coordinates of ``y``."""
        return int(self.mass.shape[0])

    def modes(self) -> Modes:
        """Mass-normalised modes of ``(M₀, K₀)`` (with the exact rigid mode if the hub is
        free); computed once."""
        cached = self.__dict__.get("_modes")
        if cached is None:
            if self.forcing.pd:  # the PD law's k_p holds the hub: no rigid mode
                cached = generalized_modes(self.stiffness, self.mass)
            else:
                cached = self.hub_drive.modes()
            self._modes = cached
        return cached

    def critical_rate(self) -> float:
        """The variant's critical spin rate for these matrices (rad/s, ``inf`` if none; see
        :meth:`spinbeam.physics.variants.Variant.critical_rate`); computed once."""
        cached = self.__dict__.get("_critical_rate")
        if cached is None:
            cached = self._critical_rate = float(self.variant.critical_rate(self.matrices))
        return cached

    def below_critical_rate(self, rate: float) -> bool:
        """``|rate|`` is at most the critical rate: compared with it once it is known, else
        shown by a Cholesky factor of ``K + θ̇² K_c`` (a tenth of the eigenvalue solve; the
        rates where that matrix is positive definite are an interval from 0 that reaches up
        to the critical rate)."""
        if self.centrifugal is None:
            return True
        known = self.__dict__.get("_critical_rate")
        if known is not None:
            return not abs(rate) > known
        try:
            np.linalg.cholesky(self.matrices.stiffness + rate**2 * self.centrifugal)
        except np.linalg.LinAlgError:
            return False
        return True

    def share_model(self, other: BeamEquations) -> None:
        """Take ``other``'s modes and critical rate, computed once for both: ``other`` must
        be the equations of a case with the same matrices object, drive and feedback law
        (what those depend on; the maneuver, loads and simulation settings may differ)."""
        if other.matrices is not self.matrices or other.drive != self.drive:
            raise ValueError("share_model: the equations of another model")
        if self.forcing.pd or other.forcing.pd:  # the PD law's k_p is part of the linear model
            return
        self._modes = other.modes()
        self._critical_rate = other.critical_rate()

    def elastic(self, y: FloatArray) -> FloatArray:
        """The elastic coordinates ``e`` inside ``y`` (rows)."""
        return y[self.offset :]

    def output_row(self, row: FloatArray) -> FloatArray:
        """A row acting on ``e`` extended to act on ``y``."""
        return np.concatenate([np.zeros(self.offset), row])

    def initial_state(self) -> tuple[FloatArray, FloatArray]:
        """The state at t = 0: ``[initial]`` if given, else at rest and undeformed; under the
        torque drive θ(0) = ``initial.angle`` and θ̇(0) = ``initial.rate`` or the maneuver's
        initial rate."""
        y0 = np.zeros(self.size)
        yd0 = np.zeros(self.size)
        init = self.initial
        self.hub_drive.initial_hub(y0, yd0)
        if init is not None and init.deformed:
            e0, ed0 = self.initial_shape()
            y0[self.offset :] = e0
            yd0[self.offset :] = ed0
        return y0, yd0

    def clamped_mode_shapes(self) -> tuple[FloatArray, FloatArray]:
        """The non-rotating clamped modes as columns of ``e``, each scaled to a largest
        deflection of +1 (the units of ``initial.modal_amplitudes``), and their ω (rad/s)."""
        m = self.matrices
        modes = self.hub_drive.held_modes()
        x = np.linspace(0.0, m.beam.length, 401)
        w = m.deflection(x, modes.vectors.T)
        peak = w[np.arange(w.shape[0]), np.argmax(np.abs(w), axis=1)]
        peak = np.where(np.abs(peak) > 0.0, peak, 1.0)
        return modes.vectors / peak, modes.omega

    def initial_shape(self) -> tuple[FloatArray, FloatArray]:
        """The beam's ``e`` and ``ė`` at t = 0 from ``[initial]``."""
        init = self.initial
        m = self.matrices
        n = m.size
        e0, ed0 = np.zeros(n), np.zeros(n)
        if init is None:
            return e0, ed0
        if init.tip_deflection is not None:
            row = m.rows["tip_deflection"]
            shape = np.linalg.solve(m.stiffness, row)  # the static shape under a tip force
            e0 = np.asarray(shape * (init.tip_deflection / float(row @ shape)), dtype=float)
        if init.modal_amplitudes is not None or init.modal_velocities is not None:
            shapes, _ = self.clamped_mode_shapes()
            if init.modal_amplitudes is not None:
                a = np.asarray(init.modal_amplitudes)
                e0 = shapes[:, : a.size] @ a
            if init.modal_velocities is not None:
                v = np.asarray(init.modal_velocities)
                ed0 = shapes[:, : v.size] @ v
        return e0, ed0

    # ------------------------------------------------------------------ physics
    def _kinematics(self, t: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The maneuver's θ, θ̇, θ̈ at ``t``; the last array asked for is remembered (the
        outputs ask twice: for the accelerations and for the hub motion)."""
        cached = self.__dict__.get("_kinematics_cache")
        if cached is not None and cached[0] is t:
            return cached[1]
        value = self.maneuver.kinematics(t)
        if isinstance(t, np.ndarray) and t.size > 16:
            self._kinematics_cache = (t, value)
        return value

    # ------------------------------------------------------------------ forcing
    def unit_load(self, name: str) -> tuple[FloatArray, float]:
        """The generalised force of a unit load ``name`` about the undeformed beam: its vector
        on ``e`` and its moment arm about the hub axis (:meth:`ExternalForcing.unit_load`).

        Parameters
        ----------
        name
            A registered load type.
        """
        return self.forcing.unit_load(name)

    def load_input(self, name: str, e: FloatArray | None = None) -> FloatArray:
        """A unit load's generalised force on ``y = [θ; e]`` about the state ``e``, for a
        linear model's input (:meth:`ExternalForcing.load_input`).

        Parameters
        ----------
        name
            A registered load type.
        e
            The elastic state about which the model is linearised.
        """
        return self.forcing.load_input(name, e)

    def load_power(self, ctx: Context) -> FloatArray | None:
        """The power of the external loads (W), ``None`` without loads (:attr:`forcing`)."""
        return self.forcing.load_power(ctx)

    def dissipation_power(self, ctx: Context) -> FloatArray | None:
        """The power the damping dissipates (W), ``None`` when undamped (:attr:`outputs`)."""
        return self.outputs.dissipation_power(ctx)

    def rate_accel(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The maneuver's θ̇ and θ̈ at times ``t`` (the velocity drive's hub motion).

        Parameters
        ----------
        t
            Times (s).
        """
        _, rate, accel = self._kinematics(t)
        return np.asarray(rate, dtype=float), np.asarray(accel, dtype=float)

    def accelerations(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """``ÿ`` from the equations of motion (states as columns, or one state)."""
        return self.inverse_mass @ self._rhs(t, y, yd)

    def _rhs(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        rhs = self.force(t, y, yd) - self.stiffness @ y
        if self.damping is not None:
            rhs = rhs - self.damping @ yd
        return rhs

    def modal_accelerations(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray:
        """``ẍ`` in the modes of :meth:`modes` (mass-normalised, so ``ẍ = Φᵀ M₀ ÿ = Φᵀ(f −
        K₀y − C₀ẏ)``: no solve for ``ÿ``)."""
        return np.asarray(self.modes().vectors.T @ self._rhs(t, y, yd))

    def row_acceleration(self, ctx: Context, row: FloatArray) -> FloatArray:
        """``rᵀë`` at the outputs for a row ``r`` acting on ``e`` (:attr:`outputs`)."""
        return self.outputs.row_acceleration(ctx, row)

    def hub_acceleration(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray | None:
        """A free hub's θ̈ without the beam's accelerations, where the model allows it
        (:attr:`outputs`)."""
        return self.outputs.hub_acceleration(t, y, yd)

    def hub_motion(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """θ, θ̇, θ̈ at times ``t`` for states given as columns (θ̈ is ``None`` for a free
        hub when the accelerations ``ydd`` are not given)."""
        return self.hub_drive.hub_motion(t, y, yd, ydd)

    def hub_torque(self, ctx: Context) -> FloatArray:
        """The hub torque (N m): prescribed (torque drive) or needed (velocity drive)
        (:attr:`outputs`)."""
        return self.outputs.hub_torque(ctx)

    def energy(self, ctx: Context) -> FloatArray:
        """The Jacobi integral ``h`` (J) of the module docstring, per output time
        (:attr:`outputs`)."""
        return self.outputs.energy(ctx)

    def diagnose(self, y: FloatArray) -> dict[str, float]:
        """What a diverged run's states (columns ``y``) say about why (:attr:`outputs`)."""
        return self.outputs.diagnose(y)

    def signal(self, name: str, ctx: Context) -> FloatArray | None:
        """Signals this model computes its own way (:attr:`outputs`; ``None``: the registry's
        default)."""
        return self.outputs.signal(name, ctx)

    # ------------------------------------------------------------------ modal form
    def modal_problem(self, t_end: float) -> tuple[ModalProblem, Modes, Oscillators]:
        """This case as a one-case :class:`~spinbeam.solvers.problem.ModalProblem`.

        Returns the problem, the undamped modes ``Φ`` (physical ``y = Φ x``) and the
        oscillator blocks (with the transform from integrator to modal coordinates, if the
        damping is not classical). Built once per ``t_end``.
        """
        cache = self.__dict__.setdefault("_modal_problems", {})
        if t_end not in cache:
            cache[t_end] = self._modal_problem(t_end)
        return cache[t_end]

    def force(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """All the forcing ``f(t, y, ẏ)`` on the linear model ``M₀ ÿ + C₀ ẏ + K₀ y = f``
        (states as columns, or one): each variant's own equations."""
        raise NotImplementedError

    def _modal_problem(self, t_end: float) -> tuple[ModalProblem, Modes, Oscillators]:
        raise TypeError(
            f"the {self.variant.name} variant has no modal problem for the exponential "
            "integrator: it is integrated by its own stepper (integrate())"
        )


class RitzEquations(BeamEquations):
    """The equations of one case of a small-deflection variant (drive, variant, maneuver)
    for assembled Ritz matrices: the linear model of :class:`BeamEquations` plus the
    variant's θ̇² stiffness ``K_c`` and hub inertia terms, integrated in the modes of the
    linear model with those terms as the remainder (:meth:`modal_problem`).

    Parameters
    ----------
    matrices
        Output of :func:`spinbeam.discretisation.matrices.assemble`.
    variant
        A :class:`spinbeam.physics.variants.Variant`.
    case
        The case (for the drive, the maneuver and the options).
    """

    def __init__(self, matrices: RitzMatrices, variant: Any, case: Case) -> None:
        self.centrifugal = variant.centrifugal(matrices) if variant.rate_terms else None
        self.hub_inertia = bool(variant.hub_inertia)
        super().__init__(matrices, variant, case)

    def about_spin(self, spin_rate: float) -> SteadySpin:
        """The linear system about steady spin at ``spin_rate`` (rad/s) with this drive's hub
        (clamped or free): :func:`spinbeam.discretisation.steady.steady_spin` of the straight beam.
        The
        geometrically exact beam overrides it with its linearisation about the stretched
        equilibrium (:meth:`spinbeam.physics.reissner.ExactEquations.about_spin`).

        Parameters
        ----------
        spin_rate
            The steady hub rate Ω (rad/s).
        """
        return steady_spin(self.case, spin_rate, free_hub=self.free_hub, matrices=self.matrices)

    def integrate(self, t_out: FloatArray) -> Trajectory | None:
        """``None``: these equations are integrated through their modal problem
        (:meth:`modal_problem`) by the integrator ``simulation.method`` names. Equations
        that bring their own stepper return its :class:`~spinbeam.solvers.Trajectory` at the
        outputs ``t_out`` (the geometrically exact beam does).

        Parameters
        ----------
        t_out
            The output times (s).
        """
        return None

    def hub_momentum(self, y: FloatArray, yd: FloatArray) -> float:
        """The angular momentum about the hub axis at one state of a free hub, ``μθ̇ + cᵀė``
        (what the torque drive keeps once the torque is off).

        Parameters
        ----------
        y, yd
            The state ``[θ; e]`` and its rate.
        """
        return float(self.mass[0] @ yd)

    def steady_rate(
        self, momentum: float, *, angle: float | None = None, time: float = 0.0
    ) -> float:
        """The steady hub rate that holds the angular momentum ``momentum`` (kg m²/s) about
        the hub axis with the beam at rest: ``H/μ``, μ the rigid inertia of hub, beam and tip
        body (small deflection: the inertia does not depend on the deformation to first
        order). ``angle`` and ``time`` (of the loads) do not enter."""
        return float(momentum) / self.mu

    def remainder_vanishes_after(self) -> float:
        """The time from which the remainder is identically zero (``inf``: never)."""
        if self.forcing.gravity is not None or self.forcing.control_state:
            return np.inf  # state-dependent forcing
        if any(g.polynomial() is None for _n, g, _v, _a in self.forcing.load_terms):
            return np.inf  # a load sampled inside the steps
        end = self.maneuver.active_until
        if self.centrifugal is None and not self.hub_inertia:
            if self.hub_drive.known_polynomial():
                return 0.0
            return float(end) if end is not None else np.inf
        if end is None or not self.hub_drive.may_settle():
            return np.inf
        return float(end)

    def force(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """All the forcing ``f(t, y, ẏ)`` (known + remainder; states as columns or one)."""
        single = y.ndim == 1
        y2, yd2 = _columns(y), _columns(yd)
        t_arr = (
            t
            if isinstance(t, np.ndarray) and t.shape == (y2.shape[1],) and t.dtype == float
            else np.broadcast_to(np.asarray(t, dtype=float), (y2.shape[1],))
        )
        external = self.forcing.timed_force(t_arr)
        state = self.forcing.state_force(t_arr, y2, yd2)
        if state is not None:
            external = state if external is None else external + state
        f = self.hub_drive.force(t_arr, y2, yd2, external)
        return f[:, 0] if single else f

    def _modal_problem(self, t_end: float) -> tuple[ModalProblem, Modes, Oscillators]:
        modes = self.modes()
        phi = modes.vectors
        n = phi.shape[1]
        damping = None if self.damping is None else phi.T @ self.damping @ phi
        osc = oscillators(modes.omega, modes.rigid, damping)
        y0, yd0 = self.initial_state()
        u0 = np.concatenate([modes.to_modal(y0), modes.to_modal(yd0)])
        if osc.inverse is not None:
            u0 = osc.inverse @ u0
        vector, poly, scalar = self.hub_drive.known_forcing()

        def modal(vec: FloatArray) -> FloatArray:
            out = np.concatenate([np.zeros(n), phi.T @ vec])
            return osc.inverse @ out if osc.inverse is not None else out

        forcing = []
        if self.control is None or self.forcing.pd:  # a callable law lives in the remainder
            forcing.append(KnownForcing.single(modal(vector), poly, scalar))
        stops = tuple(self.maneuver.breakpoints)
        if poly is not None:
            stops = stops + tuple(poly.breaks)
        for _name, g, load, arm in self.forcing.load_terms:
            polynomial = g.polynomial()
            forcing.append(
                KnownForcing.single(modal(self.forcing.load_vector(load, arm)), polynomial, g.at)
            )
            stops = stops + tuple(g.breakpoints)
            if polynomial is not None:
                stops = stops + tuple(polynomial.breaks)
        remainder = RitzRemainder.single(self, modes, osc)
        zero_after = self.remainder_vanishes_after()
        row = self.output_row(self.matrices.rows["tip_deflection"]) @ phi
        monitor = np.concatenate([row, np.zeros(n)])
        if osc.transform is not None:
            monitor = monitor @ osc.transform
        limit = self.case.simulation.divergence_limit * self.case.beam.length
        guard, guard_limit = None, None
        critical = self.hub_drive.guard()
        if critical is not None:  # the hub rate θ̇ = Φ[0]·ẋ, bounded past recovery
            guard = np.concatenate([np.zeros(n), phi[0]])
            if osc.transform is not None:
                guard = guard @ osc.transform
            guard_limit = np.array([CRITICAL_RATE_MARGIN * critical])
        problem = ModalProblem(
            omega=osc.omega[:, None],
            zeta=osc.zeta[:, None],
            rigid=osc.rigid[:, None],
            u0=u0[:, None],
            forcing=forcing,
            remainder=remainder if remainder.active else None,
            zero_after=np.array([zero_after]),
            stops=[stops],
            monitor=monitor[:, None],
            limit=np.array([limit]),
            guard=None if guard is None else guard[:, None],
            guard_limit=guard_limit,
            data={"ritz_remainder": remainder},
            # in uncoupled modal coordinates r = [0; Φᵀf]; a companion transform mixes them
            velocity_remainder=osc.inverse is None,
        )
        return problem, modes, osc


@dataclass(eq=False)
class RitzRemainder:
    """The remainder of the small-deflection Ritz equations in modal coordinates, for a batch.

    All cases of a batch share the drive (``free_hub``) and the number of modes; everything
    else is per case: ``kc`` (B, N, N) the modal centrifugal matrix (zero for ``linear``),
    ``full`` (B,) whether the hub inertia terms apply, ``ainv`` (B, N, N) ``ΦᵀAΦ`` for them,
    ``lam`` (N, B) ``ω²``, ``hub`` (N, B) the hub row of ``Φ`` (torque drive), ``cdamp``
    (B, N, N) the modal damping matrix, ``transform``/``inverse`` (B, 2N, 2N) for non-classical
    damping. ``rate`` gives θ̇ (velocity drive) and ``torque`` M (torque drive, for the hub
    inertia terms) per column; ``sampled_accel`` is θ̈ for maneuvers without a polynomial form
    (it is then part of the known forcing's sampled terms, not of this remainder).
    """

    free_hub: bool
    kc: FloatArray
    has_rate: NDArray[np.bool_]
    full: NDArray[np.bool_]
    ainv: FloatArray
    lam: FloatArray
    hub: FloatArray
    hub_norm: FloatArray
    cdamp: FloatArray | None
    transform: FloatArray | None
    inverse: FloatArray | None
    rate_poly: BatchPiecewise | None
    rate_functions: list[Any]
    torque_poly: BatchPiecewise | None
    torque_functions: list[Any]
    external: Any = None
    phi: FloatArray | None = None

    @property
    def active(self) -> bool:
        return bool(np.any(self.has_rate) or np.any(self.full) or self.external is not None)

    @classmethod
    def single(cls, eom: RitzEquations, modes: Modes, osc: Oscillators) -> RitzRemainder:
        phi = modes.vectors
        n = phi.shape[1]
        pe = phi[eom.offset :]
        kc = pe.T @ eom.centrifugal @ pe if eom.centrifugal is not None else np.zeros((n, n))
        full = eom.hub_inertia and eom.centrifugal is not None
        ainv = pe.T @ (-eom.centrifugal) @ pe if full else np.zeros((n, n))  # type: ignore[operator]
        hub = phi[0].copy() if eom.free_hub else np.zeros(n)
        damping = None if eom.damping is None else phi.T @ eom.damping @ phi
        maneuver = eom.maneuver
        rate_poly = eom._rate_poly
        torque_poly = eom.forcing.torque_poly
        state = eom.forcing.gravity is not None or eom.forcing.control_state
        torque_functions = [eom.forcing.hub_forcing_at]
        return cls(
            free_hub=eom.free_hub,
            kc=kc[None],
            has_rate=np.array([eom.centrifugal is not None]),
            full=np.array([full]),
            ainv=ainv[None],
            lam=modes.eigenvalues[:, None],
            hub=hub[:, None],
            hub_norm=np.array([float(hub @ hub)]),
            cdamp=None if damping is None else damping[None],
            transform=None if osc.transform is None else osc.transform[None],
            inverse=None if osc.inverse is None else osc.inverse[None],
            rate_poly=None if rate_poly is None else BatchPiecewise.stack([rate_poly]),
            rate_functions=[lambda t, m=maneuver: m.at(t)[1]],
            torque_poly=None if torque_poly is None else BatchPiecewise.stack([torque_poly]),
            torque_functions=torque_functions,
            external=eom.forcing.state_force if state else None,
            phi=phi if state else None,
        )

    @classmethod
    def stack(cls, parts: list[RitzRemainder]) -> RitzRemainder:
        """One remainder for the concatenated batches ``parts`` (same drive and size)."""

        def cat(name: str, axis: int) -> Any:
            arrays = [getattr(p, name) for p in parts]
            if any(a is None for a in arrays):
                if all(a is None for a in arrays):
                    return None
                raise ValueError(f"cannot stack remainders with and without {name}")
            return np.concatenate(arrays, axis=axis)

        def polys(name: str) -> BatchPiecewise | None:
            items = [getattr(p, name) for p in parts]
            if any(i is None for i in items):
                return None
            return BatchPiecewise.concat(items)

        if any(p.external is not None for p in parts):
            raise ValueError("cases with state-dependent external forcing are not stacked")
        return cls(
            free_hub=parts[0].free_hub,
            kc=cat("kc", 0),
            has_rate=cat("has_rate", 0),
            full=cat("full", 0),
            ainv=cat("ainv", 0),
            lam=cat("lam", 1),
            hub=cat("hub", 1),
            hub_norm=cat("hub_norm", 0),
            cdamp=cat("cdamp", 0),
            transform=cat("transform", 0),
            inverse=cat("inverse", 0),
            rate_poly=polys("rate_poly"),
            rate_functions=[f for p in parts for f in p.rate_functions],
            torque_poly=polys("torque_poly"),
            torque_functions=[f for p in parts for f in p.torque_functions],
        )

    def compiled(self) -> CompiledRemainder | None:
        """The compiled kernel's form of this one-case remainder, or ``None`` where the
        kernel cannot take it: non-classical damping (a transform), state-dependent external
        forcing (loads, feedback), a θ̇(t) or M(t) the terms need but without a polynomial.
        Made once (the kernel asks whether it can take the problem, then runs it)."""
        if "_compiled" not in self.__dict__:
            self._compiled = self._compile()
        return self._compiled

    def _compile(self) -> CompiledRemainder | None:
        if self.kc.shape[0] != 1 or self.transform is not None or self.external is not None:
            return None
        has_rate, full = bool(self.has_rate[0]), bool(self.full[0])
        if has_rate and not self.free_hub and self.rate_poly is None:
            return None
        if full and self.torque_poly is None:
            return None

        def table(poly: BatchPiecewise | None) -> tuple[FloatArray, FloatArray]:
            if poly is None:
                return np.full(2, np.inf), np.zeros((1, 1))
            return np.ascontiguousarray(poly.breaks[0]), np.ascontiguousarray(poly.table[0])

        from spinbeam.physics import _ritz_compiled  # optional (numba)

        n = self.kc.shape[1]
        cdiag = np.diag(self.cdamp[0]) if self.cdamp is not None else np.zeros(n)
        real, ints = _ritz_compiled.pack(
            free_hub=self.free_hub, has_rate=has_rate, full=full,
            kc=self.kc[0], ainv=self.ainv[0], lam2=self.lam[:, 0], hub=self.hub[:, 0],
            hub_norm=float(self.hub_norm[0]), cdiag=cdiag, floor=HUB_INERTIA_FLOOR,
            rate=table(self.rate_poly), torque=table(self.torque_poly),
        )  # fmt: skip
        return CompiledRemainder(_ritz_compiled.remainder, real, ints)

    def _scalar(
        self, poly: BatchPiecewise | None, functions: list[Any], t: FloatArray, cases: IntArray
    ) -> FloatArray:
        if poly is not None:
            return poly.derivatives(t, cases, 0)[0]
        return np.array([functions[c](float(x)) for x, c in zip(t, cases, strict=True)])

    def evaluate(self, t: FloatArray, u: FloatArray, cases: IntArray) -> FloatArray:
        """The remainder (2N, P) at times ``t`` and states ``u`` (2N, P) of ``cases``."""
        n = u.shape[0] // 2
        single = self.kc.shape[0] == 1
        if self.transform is not None:
            tr = self.transform[0] if single else self.transform[cases]
            uu = tr @ u if single else np.einsum("pij,jp->ip", tr, u)
        else:
            uu = u
        x, v = uu[:n], uu[n:]

        def mat(a: FloatArray, w: FloatArray) -> FloatArray:
            return a[0] @ w if single else np.einsum("pij,jp->ip", a[cases], w)

        hub = None
        if self.free_hub:
            hub = self.hub if single else self.hub[:, cases]
            rate = np.sum(hub * v, axis=0)
        else:
            rate = self._scalar(self.rate_poly, self.rate_functions, t, cases)
        has_rate = self.has_rate if single else self.has_rate[cases]
        g = -(rate * rate * has_rate) * mat(self.kc, x)
        if self.external is not None:  # one case: gravity and the feedback torque
            assert self.phi is not None
            f = self.external(t, self.phi @ x, self.phi @ v)
            g = g + self.phi.T @ f
        full = self.full if single else self.full[cases]
        if np.any(full) and hub is not None:
            ax = mat(self.ainv, x)
            s = np.sum(x * ax, axis=0) * full
            q = np.sum(v * ax, axis=0) * full
            torque = self._scalar(self.torque_poly, self.torque_functions, t, cases)
            total = g + (torque - 2.0 * rate * q) * hub
            lam = self.lam if single else self.lam[:, cases]
            accel_rhs = total - lam * x
            if self.cdamp is not None:
                accel_rhs = accel_rhs - mat(self.cdamp, v)
            norm = self.hub_norm if single else self.hub_norm[cases]
            margin = 1.0 + s * norm  # the effective hub inertia over the undeformed one
            with np.errstate(divide="ignore", invalid="ignore"):
                accel = np.where(
                    margin >= HUB_INERTIA_FLOOR, np.sum(hub * accel_rhs, axis=0) / margin, np.nan
                )
            g = g - 2.0 * rate * q * hub - (s * accel) * hub
        out = np.concatenate([np.zeros_like(g), g])
        if self.inverse is not None:
            inv = self.inverse[0] if single else self.inverse[cases]
            out = inv @ out if single else np.einsum("pij,jp->ip", inv, out)
        return out
