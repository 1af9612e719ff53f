"""Equations of motion of spec §4: two drives × four variants, in one second-order form.

Every case is written as a *linear model* plus a *nonlinear remainder*:

    M₀ ÿ + K₀ y = f(t, y, ẏ)

* **velocity drive**: ``y = e``, ``M₀ = M_e``, ``K₀ = K`` and
  ``f = −θ̈(t) c − θ̇(t)² K_c e``; the hub torque needed is ``μ θ̈ + cᵀë`` (``full`` adds
  ``eᵀAe θ̈ + 2θ̇ eᵀAė``).
* **torque drive**: ``y = [θ; e]``, ``M₀ = [[μ, cᵀ], [c, M_e]]``, ``K₀ = diag(0, K)`` and
  ``f = [M(t); −θ̇² K_c e]``. For ``full`` the hub equation reads
  ``(μ + eᵀAe) θ̈ + 2θ̇ eᵀAė + cᵀë = M`` with ``A = −K_c``; its extra terms are moved into
  ``f``, with θ̈ solved exactly (a rank-one update of ``M₀``), so ``f`` stays explicit.

``K_c`` is the variant's centrifugal matrix (:meth:`RitzMatrices.centrifugal`). The integrator
only sees ``(M₀, K₀)`` and ``f``; it never knows which variant it is solving.

The Jacobi integral

    h = ½μθ̇² + θ̇ cᵀė + ½ėᵀM_e ė − ½θ̇² eᵀK_c e + ½eᵀK e

obeys ``dh/dt = M θ̇`` exactly for ``linear`` (with ``K_c = 0``) and ``full``; ``paper`` and
``softening`` drop terms of the Lagrangian and conserve nothing exactly.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from spinbeam.eigen import Modes, free_hub_modes, generalized_modes
from spinbeam.errors import ConfigError
from spinbeam.maneuvers import Maneuver
from spinbeam.matrices import RitzMatrices

__all__ = ["EquationsOfMotion", "ModalForce"]

FloatArray = NDArray[np.float64]
#: ``g(t, x, v)``: the remainder ``f`` in modal coordinates, ``Φᵀ f(t, Φx, Φv)``.
ModalForce = Callable[[float, FloatArray, FloatArray], FloatArray]


def _columns(a: FloatArray) -> FloatArray:
    return a if a.ndim == 2 else a[:, None]


class EquationsOfMotion:
    """The equations of one drive and variant for assembled Ritz matrices.

    Parameters
    ----------
    matrices
        Output of :func:`spinbeam.matrices.assemble`.
    variant
        ``"linear"``, ``"softening"``, ``"paper"`` or ``"full"``.
    drive
        ``"torque"`` or ``"velocity"``.
    maneuver
        What drives the hub (:mod:`spinbeam.maneuvers`).
    """

    def __init__(
        self, matrices: RitzMatrices, variant: str, drive: str, maneuver: Maneuver
    ) -> None:
        if not maneuver.supports(drive):
            raise ConfigError(
                "maneuver", f"a profile that can drive model.drive = '{drive}'", maneuver.describe()
            )
        self.matrices = matrices
        self.variant = variant
        self.drive = drive
        self.maneuver = maneuver
        self.centrifugal = matrices.centrifugal(variant)
        self.deformation_inertia = -self.centrifugal  # A of spec §4 (used by "full")
        n = matrices.size
        self.mu = matrices.rigid_inertia
        self.hub = drive == "torque"
        self.offset = 1 if self.hub else 0
        if self.hub:
            m0 = np.zeros((n + 1, n + 1))
            m0[0, 0] = self.mu
            m0[0, 1:] = m0[1:, 0] = matrices.coupling
            m0[1:, 1:] = matrices.mass
            k0 = np.zeros((n + 1, n + 1))
            k0[1:, 1:] = matrices.stiffness
        else:
            m0, k0 = matrices.mass, matrices.stiffness
        self.mass, self.stiffness = m0, k0
        try:
            self._cho = scipy.linalg.cho_factor(m0)
            # (M₀⁻¹)_θθ, used by the full variant's hub equation on every call
            unit = np.zeros(m0.shape[0])
            unit[0] = 1.0
            self._hub_compliance = float(scipy.linalg.cho_solve(self._cho, unit)[0])
        except np.linalg.LinAlgError:
            raise ConfigError(
                "model.trial_functions",
                "trial functions that are numerically "
                "independent (the mass matrix is singular to working precision); "
                "use fewer terms or the 'legendre' family",
            ) from None

    # ------------------------------------------------------------------ structure
    @property
    def size(self) -> int:
        """Number of coordinates of ``y``."""
        return int(self.mass.shape[0])

    def modes(self) -> Modes:
        """Mass-normalised modes of the linear model ``(M₀, K₀)`` (hub free if torque)."""
        m = self.matrices
        if self.hub:
            return free_hub_modes(m.stiffness, m.mass, m.coupling, self.mu)
        return generalized_modes(m.stiffness, m.mass)

    def elastic(self, y: FloatArray) -> FloatArray:
        """The elastic coordinates ``e`` inside ``y`` (rows)."""
        return y[self.offset :]

    def output_row(self, row: FloatArray) -> FloatArray:
        """A row acting on ``e`` extended to act on ``y``."""
        return np.concatenate([np.zeros(self.offset), row])

    def initial_state(self) -> tuple[FloatArray, FloatArray]:
        """At rest and undeformed; under the torque drive θ̇(0) = the maneuver's rate."""
        y0 = np.zeros(self.size)
        yd0 = np.zeros(self.size)
        if self.hub:
            yd0[0] = self.maneuver.initial_rate
        return y0, yd0

    # ------------------------------------------------------------------ physics
    def hub_motion(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """θ, θ̇, θ̈ at times ``t`` for states given as columns."""
        if self.hub:
            return _columns(y)[0], _columns(yd)[0], _columns(ydd)[0]
        theta, rate, accel = self.maneuver.kinematics(t)
        shape = np.shape(t)
        return (
            np.broadcast_to(theta, shape).astype(float),
            np.broadcast_to(rate, shape).astype(float),
            np.broadcast_to(accel, shape).astype(float),
        )

    def _quadratic(self, e: FloatArray, ed: FloatArray) -> tuple[FloatArray, FloatArray]:
        ae = self.deformation_inertia @ e
        return np.sum(e * ae, axis=0), np.sum(ed * ae, axis=0)

    def force(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """The remainder ``f(t, y, ẏ)`` (states as columns, or one state)."""
        single = y.ndim == 1
        y2, yd2 = _columns(y), _columns(yd)
        t_arr = np.broadcast_to(np.asarray(t, dtype=float), (y2.shape[1],))
        e = self.elastic(y2)
        if not self.hub:
            _, rate, accel = self.maneuver.kinematics(t_arr)
            f = -np.outer(self.matrices.coupling, accel) - rate**2 * (self.centrifugal @ e)
            return f[:, 0] if single else f
        rate = yd2[0]
        torque = self.maneuver.torque(t_arr, self.mu)
        f = np.vstack([torque[None, :], -(rate**2) * (self.centrifugal @ e)])
        if self.variant == "full":
            s, q = self._quadratic(e, self.elastic(yd2))
            f[0] -= 2.0 * rate * q
            r = scipy.linalg.cho_solve(self._cho, f - self.stiffness @ y2)
            accel = r[0] / (1.0 + s * self._hub_compliance)
            f[0] -= s * accel
        return f[:, 0] if single else f

    def accelerations(self, t: FloatArray | float, y: FloatArray, yd: FloatArray) -> FloatArray:
        """``ÿ`` from the equations of motion (states as columns, or one state)."""
        return scipy.linalg.cho_solve(self._cho, self.force(t, y, yd) - self.stiffness @ y)

    def hub_torque(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray
    ) -> FloatArray:
        """The hub torque: prescribed (torque drive) or needed (velocity drive), N m."""
        if self.hub:
            return self.maneuver.torque(t, self.mu)
        _, rate, accel = self.hub_motion(t, y, yd, ydd)
        e, ed, edd = _columns(y), _columns(yd), _columns(ydd)
        torque = self.mu * accel + self.matrices.coupling @ edd
        if self.variant == "full":
            s, q = self._quadratic(e, ed)
            torque = torque + s * accel + 2.0 * rate * q
        return np.asarray(torque)

    def energy(self, t: FloatArray, y: FloatArray, yd: FloatArray, rate: FloatArray) -> FloatArray:
        """The Jacobi integral ``h`` (J) of the module docstring, per column."""
        m = self.matrices
        e, ed = self.elastic(_columns(y)), self.elastic(_columns(yd))
        return (
            0.5 * self.mu * rate**2
            + rate * (m.coupling @ ed)
            + 0.5 * np.sum(ed * (m.mass @ ed), axis=0)
            - 0.5 * rate**2 * np.sum(e * (self.centrifugal @ e), axis=0)
            + 0.5 * np.sum(e * (m.stiffness @ e), axis=0)
        )

    # ------------------------------------------------------------------ modal form
    def modal_force(self, modes: Modes) -> ModalForce:
        """``g(t, x, v) = Φᵀ f(t, Φx, Φv)`` with the projections precomputed.

        This is the integrator's hot path; it must agree with :meth:`force` (tested).
        """
        phi = modes.vectors
        pe = phi[self.offset :]  # e = pe @ x
        kc = pe.T @ self.centrifugal @ pe
        maneuver = self.maneuver
        if not self.hub:
            coupling = phi.T @ self.matrices.coupling
            if self.variant == "linear":

                def velocity_linear(t: float, x: FloatArray, v: FloatArray) -> FloatArray:
                    return -maneuver.at(t)[2] * coupling

                return velocity_linear

            def velocity(t: float, x: FloatArray, v: FloatArray) -> FloatArray:
                _, rate, accel = maneuver.at(t)
                return -accel * coupling - (rate * rate) * (kc @ x)

            return velocity

        hub_row = phi[0].copy()  # θ = hub_row @ x ; Φᵀ e_θ = hub_row
        mu = self.mu
        if self.variant == "linear":

            def torque_linear(t: float, x: FloatArray, v: FloatArray) -> FloatArray:
                return maneuver.torque_at(t, mu) * hub_row

            return torque_linear
        if self.variant != "full":

            def torque(t: float, x: FloatArray, v: FloatArray) -> FloatArray:
                rate = float(hub_row @ v)
                return maneuver.torque_at(t, mu) * hub_row - (rate * rate) * (kc @ x)

            return torque

        ainv = pe.T @ self.deformation_inertia @ pe
        lam = modes.eigenvalues
        hub_norm = float(hub_row @ hub_row)  # (M₀⁻¹)_θθ

        def torque_full(t: float, x: FloatArray, v: FloatArray) -> FloatArray:
            rate = float(hub_row @ v)
            ax = ainv @ x
            s = float(x @ ax)
            q = float(v @ ax)
            g = (maneuver.torque_at(t, mu) - 2.0 * rate * q) * hub_row - (rate * rate) * (kc @ x)
            accel = float(hub_row @ (g - lam * x)) / (1.0 + s * hub_norm)
            return g - (s * accel) * hub_row

        return torque_full
