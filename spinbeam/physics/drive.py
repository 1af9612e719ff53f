"""The hub's drive: what the torque and the velocity drive change in the equations of motion.

The drive decides the coordinates and the hub's equation; everything else (the beam, the
loads, the outputs) is the same under both. One class per drive, in :data:`DRIVE_TYPES`:

* :class:`VelocityDrive`: the maneuver prescribes θ(t). The coordinates are ``y = e``;
  the hub's angular acceleration enters as the known forcing ``−c θ̈(t)`` and its rate as
  ``−θ̇² K_c e``. The hub torque is an output: the torque that makes the hub follow θ(t).
* :class:`TorqueDrive`: the maneuver prescribes the torque and the hub is free. The
  coordinates are ``y = [θ; e]`` with the hub row ``[μ  cᵀ]`` in the mass matrix (a PD law's
  gains, when linear, in the hub's stiffness and damping); the torque is the known forcing of
  the hub row, and the rate is the state's ``θ̇``.

:class:`~spinbeam.physics.equations.BeamEquations` composes the drive of its case as
``eom.hub_drive``, beside ``eom.forcing`` and ``eom.outputs``, and asks it wherever the two
differ.

>>> import spinbeam
>>> from spinbeam.core.registry import VARIANTS
>>> case = spinbeam.load_config("paper-hL0.10").with_model(drive="torque")
>>> eom = VARIANTS.get("paper").equations(case)
>>> type(eom.hub_drive).__name__, eom.hub_drive.offset, eom.size - eom.matrices.size
('TorqueDrive', 1, 1)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from spinbeam.discretisation.eigen import (
    Modes,
    free_hub_modes,
    free_hub_system,
    generalized_modes,
)

if TYPE_CHECKING:
    from spinbeam.core.signals import Context
    from spinbeam.physics.equations import BeamEquations

__all__ = ["DRIVE_TYPES", "HubDrive", "TorqueDrive", "VelocityDrive", "drive_type"]

FloatArray = NDArray[np.float64]
Known = tuple[FloatArray, Any, Any]


def _columns(a: FloatArray) -> FloatArray:
    return a[:, None] if a.ndim == 1 else a


class HubDrive:
    """What a drive declares (module docstring); the equations it belongs to are ``eom``.

    Parameters
    ----------
    eom
        The equations this drive is part of (read lazily: the part is made first).
    """

    #: the ``model.drive`` value
    name: ClassVar[str]
    #: the hub angle is a coordinate (``y = [θ; e]``)
    free_hub: ClassVar[bool]
    #: where ``e`` starts inside ``y``
    offset: ClassVar[int]

    def __init__(self, eom: BeamEquations) -> None:
        self.eom = eom

    def system(
        self, damping: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """``M₀, K₀, C₀`` on ``y`` from the beam's matrices and damping ``C_e``."""
        raise NotImplementedError

    def modes(self) -> Modes:
        """The undamped modes of ``(M₀, K₀)`` without a PD law's hub stiffness."""
        raise NotImplementedError

    def held_modes(self) -> Modes:
        """The modes with the hub held (the units of ``initial.modal_amplitudes``)."""
        m = self.eom.matrices
        return generalized_modes(m.stiffness, m.mass)

    def initial_hub(self, y0: FloatArray, yd0: FloatArray) -> None:
        """Write the hub's part of the state at t = 0 into ``y0``, ``yd0`` (in place)."""

    def known_polynomial(self) -> bool:
        """The hub's known forcing is a piecewise polynomial in t."""
        raise NotImplementedError

    def may_settle(self) -> bool:
        """A remainder that depends on the hub rate can vanish after the maneuver (the
        rate is then known to be zero)."""
        raise NotImplementedError

    def force(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, external: FloatArray | None
    ) -> FloatArray:
        """The forcing ``f(t, y, ẏ)`` on ``y`` (columns) with the loads' ``external`` added."""
        raise NotImplementedError

    def known_forcing(self) -> Known:
        """The hub's known forcing for the modal problem: its vector on ``y``, its piecewise
        polynomial in t (``None``: sampled) and its scalar value at one t."""
        raise NotImplementedError

    def guard(self) -> float | None:
        """The hub-rate bound past which a run cannot recover (``None``: no guard)."""
        return None

    def hub_motion(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        """θ, θ̇, θ̈ at times ``t`` for states as columns."""
        raise NotImplementedError

    def hub_torque(self, ctx: Context) -> FloatArray:
        """The hub torque (N m) at the outputs."""
        raise NotImplementedError

    def embed(self, vector: FloatArray, arm: float) -> FloatArray:
        """A generalised force on ``e`` with its moment ``arm`` about the hub, on ``y``."""
        raise NotImplementedError


class VelocityDrive(HubDrive):
    """θ(t) prescribed by the maneuver; ``y = e`` (module docstring)."""

    name = "velocity"
    free_hub = False
    offset = 0

    def system(
        self, damping: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        m = self.eom.matrices
        return m.mass, m.stiffness, damping

    def modes(self) -> Modes:
        m = self.eom.matrices
        return generalized_modes(m.stiffness, m.mass)

    def held_modes(self) -> Modes:
        return self.eom.modes()  # the hub held: this run's own modes (computed once)

    def known_polynomial(self) -> bool:
        return self.eom._accel_poly is not None

    def may_settle(self) -> bool:
        maneuver = self.eom.maneuver
        return maneuver.active_until is not None and maneuver.final_rate == 0.0

    def force(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, external: FloatArray | None
    ) -> FloatArray:
        eom = self.eom
        rate, accel = eom.rate_accel(t)
        f = -np.outer(eom.matrices.coupling, accel)
        if eom.centrifugal is not None:
            f = f - rate**2 * (eom.centrifugal @ y)
        if external is not None:
            f = f + external
        return f

    def known_forcing(self) -> Known:
        maneuver = self.eom.maneuver

        def scalar(t: float) -> float:
            return maneuver.at(t)[2]

        return -self.eom.matrices.coupling, self.eom._accel_poly, scalar

    def hub_motion(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        eom = self.eom
        theta, rate, accel = eom._kinematics(t)
        shape = np.shape(t)
        if eom.initial is not None and eom.initial.angle:
            theta = np.asarray(theta) + eom.initial.angle
        return (
            np.broadcast_to(theta, shape).astype(float),
            np.broadcast_to(rate, shape).astype(float),
            np.broadcast_to(accel, shape).astype(float),
        )

    def hub_torque(self, ctx: Context) -> FloatArray:
        """The torque the hub needs to follow θ(t): ``μθ̈ + cᵀë`` (with the deformation's
        inertia ``s θ̈ + 2θ̇ q`` where the variant keeps it, less the loads' moment)."""
        eom = self.eom
        torque = eom.mu * ctx.theta_ddot + eom.outputs.coupling_acceleration(ctx)
        if eom.hub_inertia and eom.centrifugal is not None:
            ae = -eom.centrifugal @ ctx.e
            s = np.sum(ctx.e * ae, axis=0)
            q = np.sum(ctx.e_dot * ae, axis=0)
            torque = torque + s * ctx.theta_ddot + 2.0 * ctx.theta_dot * q
        if eom.loads is not None:
            torque = torque - eom.forcing.load_moment(ctx.t, ctx.theta, ctx.e)
        return np.asarray(torque)

    def embed(self, vector: FloatArray, arm: float) -> FloatArray:
        return vector


class TorqueDrive(HubDrive):
    """The torque prescribed and the hub free; ``y = [θ; e]`` (module docstring)."""

    name = "torque"
    free_hub = True
    offset = 1

    def system(
        self, damping: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        eom = self.eom
        m = eom.matrices
        m0, k0, c0 = free_hub_system(eom.mu, m.coupling, m.mass, m.stiffness, damping)
        n = m.size
        control = eom.control
        if control is not None and control.linear:
            # the PD law's −k_p θ − k_d θ̇ is part of the linear model (exact, like the
            # beam's stiffness); its reference terms are the known forcing
            k0[0, 0] += control.kp
            c0 = np.zeros((n + 1, n + 1)) if c0 is None else c0
            c0[0, 0] += control.kd
        return m0, k0, c0

    def modes(self) -> Modes:
        m = self.eom.matrices
        return free_hub_modes(m.stiffness, m.mass, m.coupling, self.eom.mu)

    def initial_hub(self, y0: FloatArray, yd0: FloatArray) -> None:
        init = self.eom.initial
        rate = init.rate if init is not None and init.rate is not None else None
        yd0[0] = self.eom.maneuver.initial_rate if rate is None else rate
        y0[0] = init.angle if init is not None else 0.0

    def known_polynomial(self) -> bool:
        return self.eom.forcing.torque_poly is not None

    def may_settle(self) -> bool:
        return False  # the free hub's rate is part of the state

    def force(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, external: FloatArray | None
    ) -> FloatArray:
        eom = self.eom
        e = y[1:]
        rate = yd[0]
        torque = eom.forcing.hub_forcing(t)
        elastic = (
            -(rate**2) * (eom.centrifugal @ e) if eom.centrifugal is not None else np.zeros_like(e)
        )
        f = np.vstack([torque[None, :], elastic])
        if external is not None:
            f = f + external
        if eom.hub_inertia and eom.centrifugal is not None:
            # the deformation's hub inertia s θ̈ + 2θ̇ q, s = eᵀ(−K_c)e, q = ėᵀ(−K_c)e: θ̈
            # from the hub row of M₀ÿ = f − K₀y − C₀ẏ with s θ̈ moved to the left
            a = -eom.centrifugal
            ae = a @ e
            s = np.sum(e * ae, axis=0)
            q = np.sum(yd[1:] * ae, axis=0)
            f[0] -= 2.0 * rate * q
            rhs = f - eom.stiffness @ y
            if eom.damping is not None:
                rhs = rhs - eom.damping @ yd
            accel = (eom.inverse_mass[0] @ rhs) / (1.0 + s * eom.hub_compliance)
            f[0] -= s * accel
        return f

    def known_forcing(self) -> Known:
        vector = np.zeros(self.eom.size)
        vector[0] = 1.0
        return vector, self.eom.forcing.torque_poly, self.eom.forcing.hub_forcing_at

    def guard(self) -> float | None:
        # not for the deformation-dependent hub inertia: its runaway is the inertia's
        # collapse, which the divergence message names from the deformation reached
        eom = self.eom
        if eom.centrifugal is None or eom.hub_inertia:
            return None
        critical = eom.critical_rate()
        return critical if np.isfinite(critical) else None

    def hub_motion(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray | None
    ) -> tuple[FloatArray, FloatArray, FloatArray | None]:
        accel = None if ydd is None else _columns(ydd)[0].copy()
        return _columns(y)[0].copy(), _columns(yd)[0].copy(), accel

    def hub_torque(self, ctx: Context) -> FloatArray:
        """The applied torque: the maneuver's, or the feedback law's at the state."""
        eom = self.eom
        if eom.control is not None:
            y = np.vstack([ctx.theta[None, :], ctx.e])
            yd = np.vstack([ctx.theta_dot[None, :], ctx.e_dot])
            return eom.forcing.control_torque(ctx.t, y, yd)
        return np.asarray(eom.maneuver.torque(ctx.t, eom.mu), dtype=float)

    def embed(self, vector: FloatArray, arm: float) -> FloatArray:
        return np.concatenate([[arm], vector])


#: The drive part of each ``model.drive`` value.
DRIVE_TYPES: dict[str, type[HubDrive]] = {d.name: d for d in (VelocityDrive, TorqueDrive)}


def drive_type(name: str) -> type[HubDrive]:
    """The drive part of ``model.drive = name``.

    Parameters
    ----------
    name
        ``"velocity"`` or ``"torque"``.
    """
    return DRIVE_TYPES[name]
