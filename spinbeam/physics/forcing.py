"""External forcing of one case: the timed loads, gravity and the hub's torque (the
maneuver's open-loop torque or the feedback law).

:class:`ExternalForcing` writes them on the equations' coordinates ``y`` (``[θ; e]`` with a
free hub, ``e`` with a prescribed one) with the small-deflection kinematics; the equations of
motion compose one (:attr:`BeamEquations.forcing <spinbeam.physics.equations.BeamEquations>`)
and the geometrically exact beam its subclass
:class:`~spinbeam.physics.reissner.ExactForcing`, which replaces what the deformation changes
(the loads' arms, gravity on the displaced points). Each load's generalised force is its
load type's declaration (:mod:`spinbeam.physics.loads`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.piecewise import linear_combination
from spinbeam.core.registry import LOAD_TYPES
from spinbeam.discretisation.matrices import RitzMatrices
from spinbeam.physics import loads as _load_types  # noqa: F401  (registers the built-in loads)

if TYPE_CHECKING:
    from spinbeam.core.signals import Context
    from spinbeam.inputs.case import Case
    from spinbeam.physics.drive import HubDrive

__all__ = ["ExternalForcing"]

FloatArray = NDArray[np.float64]


class ExternalForcing:
    """The loads, gravity and hub torque of one case (module docstring).

    Parameters
    ----------
    matrices
        The variant's discretisation.
    variant
        The model variant (its ``stiffening`` flag: gravity's axial weight stiffens).
    case
        The case (its loads, control law, maneuver, initial angle).
    drive
        The equations' drive (:mod:`spinbeam.physics.drive`): the coordinates ``y``.
    mu
        The rigid inertia about the hub axis (kg m²).
    kinematics
        The maneuver's ``(θ, θ̇, θ̈)`` at times ``t`` (the equations' cached evaluation).
    """

    def __init__(
        self,
        matrices: RitzMatrices,
        variant: Any,
        case: Case,
        *,
        drive: HubDrive,
        mu: float,
        kinematics: Callable[[Any], tuple[FloatArray, FloatArray, FloatArray]],
    ) -> None:
        self.case = case
        self.matrices = matrices
        self.variant = variant
        self.drive = drive
        self.free_hub = drive.free_hub
        self.offset = drive.offset
        self.size = matrices.size + self.offset
        self.mu = mu
        assert case.maneuver is not None  # the equations refuse a case without one
        self.maneuver = case.maneuver
        self.initial = case.initial
        self.loads = case.loads if case.loads is not None and case.loads.active else None
        self.control = case.control
        self._kinematics = kinematics
        #: the PD law (its −k_p θ − k_d θ̇ part of the linear model, its reference terms the
        #: known forcing); under a feedback law the maneuver is the reference
        self.pd = self.control is not None and self.control.linear
        if self.pd:
            self.torque_poly = self._pd_polynomial()
        elif self.control is not None:
            self.torque_poly = None
        else:
            self.torque_poly = self.maneuver.torque_polynomial(mu)
        #: the feedback law acts (partly) through the remainder: a callable, or a saturation
        self.control_state = self.control is not None and (
            not self.pd or self.control.saturation is not None
        )
        self.load_terms = self._timed_loads()
        self.gravity = self._gravity_terms()

    def elastic(self, y: FloatArray) -> FloatArray:
        """The elastic coordinates ``e`` of ``y``.

        Parameters
        ----------
        y
            States (rows: coordinates).
        """
        return y[self.offset :]

    def unit_load(self, name: str) -> tuple[FloatArray, float]:
        """The generalised force of a unit load ``name`` about the undeformed beam: its vector
        on ``e`` and its moment arm about the hub axis (the hub row), as the load type
        declares it (:data:`spinbeam.core.registry.LOAD_TYPES`, :mod:`spinbeam.physics.loads`).
        The equations' forcing and :func:`spinbeam.linearize`'s inputs read it.

        Parameters
        ----------
        name
            A registered load type: ``"tip_force"``, ``"tip_moment"``, ``"distributed"`` or a
            plug-in's.
        """
        return LOAD_TYPES.get(name).generalised_force(self.matrices, self.case)

    def load_input(self, name: str, e: FloatArray | None = None) -> FloatArray:
        """A unit load's generalised force on ``y = [θ; e]`` (the hub row its moment about
        the axis), for a linear model's input; the small-deflection beam's does not depend
        on the deformation ``e``.

        Parameters
        ----------
        name
            A registered load type.
        e
            The elastic state about which the model is linearised (unused here).
        """
        vector, arm = self.unit_load(name)
        return np.concatenate([[arm], vector])

    def _timed_loads(self) -> list[tuple[str, Any, FloatArray, float]]:
        """``(name, g(t), vector on e, moment arm about the hub axis)`` of each timed load."""
        if self.loads is None:
            return []
        return [(name, g, *self.unit_load(name)) for name, g in self.loads.timed()]

    def load_vector(self, vector: FloatArray, arm: float) -> FloatArray:
        """A load's generalised force on ``y`` (the hub row is the moment about the axis)."""
        return self.drive.embed(vector, arm)

    def _gravity_terms(self) -> dict[str, Any] | None:
        """Gravity's data: potential ``V = −g [S cos(θ−β) + sin(β−θ) gᵀe]`` (plus, for the
        variants with geometric stiffening, ``½ g cos(θ−β) eᵀK_g e``): the first moment of
        mass ``S``, the vector ``g = ∫ρAΦ_w + m_tΦ_w(L)`` and ``K_g = ∫(ρA(L−x)+m_t)Φ_w′Φ_w′ᵀ``."""
        loads = self.loads
        if loads is None or loads.gravity <= 0.0:
            return None
        m, beam, tip = self.matrices, self.case.beam, self.case.tip
        vector, first = m.distributed_load(beam.mass_per_length)
        vector = vector + tip.mass * m.rows["tip_deflection"]
        first += tip.mass * (self.case.hub.radius + beam.length)
        kg = None
        if self.variant.stiffening:
            x = m.quadrature_points()
            kg = m.axial_matrix(beam.mass_per_length * (beam.length - x) + tip.mass)
        return {
            "g": loads.gravity,
            "direction": loads.gravity_direction,
            "vector": vector,
            "first": first,
            "kg": kg,
        }

    def gravity_force(self, theta: FloatArray, e: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Gravity's generalised force ``(Q_θ (P,), Q_e (N, P))`` at hub angles ``theta``."""
        grav = self.gravity
        assert grav is not None
        g, vector = grav["g"], grav["vector"]
        phase = theta - grav["direction"]
        sn, cs = np.sin(phase), np.cos(phase)
        q_e = -g * np.outer(vector, sn)
        q_theta = -g * (grav["first"] * sn + cs * (vector @ e))
        if grav["kg"] is not None:
            ke = grav["kg"] @ e
            q_e = q_e - (g * cs) * ke
            q_theta = q_theta + 0.5 * g * sn * np.sum(e * ke, axis=0)
        return q_theta, q_e

    def prescribed_angle(self, t: FloatArray) -> FloatArray:
        """The prescribed hub angle (velocity drive), ``initial.angle`` included."""
        offset = self.initial.angle if self.initial is not None else 0.0
        return np.asarray(self._kinematics(t)[0], dtype=float) + offset

    def control_torque(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, *, saturate: bool = True
    ) -> FloatArray:
        """The feedback law's hub torque for states as columns (torque drive)."""
        assert self.control is not None
        return self.control.torque(
            t, y[0], yd[0], self.elastic(y), self.elastic(yd), self.matrices.rows,
            self.maneuver, self.mu, saturate=saturate,
        )  # fmt: skip

    def _pd_polynomial(self) -> Any:
        """The PD law's known forcing ``k_p θ_ref + k_d θ̇_ref (+ μ θ̈_ref)`` as one piecewise
        polynomial over the run, or ``None`` if the reference has no polynomial form."""
        control, m = self.control, self.maneuver
        assert control is not None
        rate, accel = m.rate_polynomial(), m.acceleration_polynomial()
        if rate is None or accel is None:
            return None
        end = max(self.case.simulation.t_end, 1e-12)
        terms = [(control.kp, rate.antiderivative(end)), (control.kd, rate)]
        if control.feedforward:
            terms.append((self.mu, accel))
        return linear_combination(terms, end)

    def hub_forcing(self, t: FloatArray) -> FloatArray:
        """The known hub forcing at times ``t``: the open-loop torque, the PD law's reference
        terms, or 0 under a callable law."""
        if self.pd:
            assert self.control is not None
            if self.torque_poly is not None:
                return np.asarray(self.torque_poly(t), dtype=float)
            return self.control.reference_forcing(t, self.maneuver, self.mu)
        if self.control is not None:
            return np.zeros(t.shape)
        return np.asarray(self.maneuver.torque(t, self.mu), dtype=float)

    def hub_forcing_at(self, t: float) -> float:
        """:meth:`hub_forcing` at one time."""
        if self.control is None:
            return self.maneuver.torque_at(t, self.mu)
        return float(self.hub_forcing(np.array([t]))[0])

    def state_force(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray | None:
        """The state-dependent external forcing on ``y`` (gravity, the feedback torque), as
        columns; ``None`` if there is none."""
        if self.gravity is None and not self.control_state:
            return None
        f = np.zeros(y.shape)
        if self.gravity is not None:
            theta = y[0] if self.free_hub else self.prescribed_angle(t)
            q_theta, q_e = self.gravity_force(theta, self.elastic(y))
            f[self.offset :] += q_e
            if self.free_hub:
                f[0] += q_theta
        if self.pd:  # only the saturation is not in the linear part
            assert self.control is not None
            raw = self.control_torque(t, y, yd, saturate=False)
            f[0] += self.control.saturate(raw) - raw
        elif self.control is not None:
            f[0] += self.control_torque(t, y, yd)
        return f

    def timed_force(self, t: FloatArray) -> FloatArray | None:
        """The timed loads' generalised force on ``y`` at times ``t`` (columns)."""
        if not self.load_terms:
            return None
        f = np.zeros((self.size, t.size))
        for _name, g, vector, arm in self.load_terms:
            f += np.outer(self.load_vector(vector, arm), g(t))
        return f

    def load_moment(self, t: FloatArray, theta: FloatArray, e: FloatArray) -> FloatArray:
        """The loads' moment about the hub axis (N m): what the hub torque must also balance
        under the velocity drive, and the hub row of the load power."""
        out = np.zeros(t.shape)
        for _name, g, _vector, arm in self.load_terms:
            out += arm * g(t)
        if self.gravity is not None:
            out += self.gravity_force(theta, e)[0]
        return out

    def load_power(self, ctx: Context) -> FloatArray | None:
        """The power of the external loads (W), ``None`` without loads."""
        if self.loads is None:
            return None
        power = np.zeros(ctx.t.shape)
        for _name, g, vector, arm in self.load_terms:
            power = power + g(ctx.t) * (arm * ctx.theta_dot + vector @ ctx.e_dot)
        if self.gravity is not None:
            q_theta, q_e = self.gravity_force(ctx.theta, ctx.e)
            power = power + q_theta * ctx.theta_dot + np.sum(q_e * ctx.e_dot, axis=0)
        return power
