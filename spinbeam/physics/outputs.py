"""What the small-deflection Ritz equations report at the output times: the hub torque, the
energy, the power the damping dissipates, the accelerations of linear signals
without solving for ``ë``, and the diagnosis of a diverged run.

:class:`RitzOutputs` is one part of :class:`~spinbeam.physics.equations.BeamEquations`
(``eom.outputs``), beside its external forcing (``eom.forcing``): it reads the equations'
matrices, modes and drive and writes nothing back. The geometrically exact beam has its own
(:class:`spinbeam.physics.reissner.ExactOutputs`), which replaces what the deformation
changes. The equations answer the signals' questions
(:class:`~spinbeam.core.signals.SignalSource`) by asking this part.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from spinbeam.core.signals import Context
    from spinbeam.physics.equations import BeamEquations

__all__ = ["RitzOutputs", "quadratic"]

FloatArray = NDArray[np.float64]


def quadratic(a: FloatArray, x: FloatArray) -> FloatArray:
    """``xᵀ a x`` per column of ``x``."""
    return np.asarray(np.einsum("ij,ij->j", x, a @ x))


class RitzOutputs:
    """The outputs of one case's small-deflection equations (module docstring).

    Parameters
    ----------
    eom
        The equations whose outputs these are.
    """

    def __init__(self, eom: BeamEquations) -> None:
        self.eom = eom

    def dissipation_power(self, ctx: Context) -> FloatArray | None:
        """``ėᵀC_e ė`` (W), ``None`` when undamped."""
        eom = self.eom
        if eom.damping is None:
            return None
        c = eom.damping[eom.offset :, eom.offset :]
        return quadratic(c, ctx.e_dot)

    def modal_terms(self) -> tuple[FloatArray, FloatArray | None, FloatArray | None]:
        """``Φᵀc`` (the hub-angle coupling in the modes; zeros for a free hub), ``Φₑᵀ K_c Φₑ``
        and ``Φᵀ C Φ`` (``None`` if absent) in the modes of the equations; computed once per
        set of modes."""
        eom = self.eom
        cached = self.__dict__.get("_modal_terms_cache")
        if cached is None or cached[0] is not eom.modes():
            phi = eom.modes().vectors
            phi_e = phi[eom.offset :]
            coupling = np.zeros(phi.shape[1]) if eom.free_hub else phi.T @ eom.matrices.coupling
            kc = None if eom.centrifugal is None else phi_e.T @ eom.centrifugal @ phi_e
            c = None if eom.damping is None else phi.T @ eom.damping @ phi
            cached = self._modal_terms_cache = (eom.modes(), (coupling, kc, c))
        return cached[1]

    def coupling_acceleration(self, ctx: Context) -> FloatArray:
        """``cᵀë`` at the outputs (the beam's share of the hub torque): see
        :meth:`row_acceleration`."""
        return self.row_acceleration(ctx, self.eom.matrices.coupling)

    def row_acceleration(self, ctx: Context, row: FloatArray) -> FloatArray:
        """``rᵀë`` at the outputs for a row ``r`` acting on ``e`` (a signal's acceleration).
        From ``ë`` once it is solved for; before, without loads or a feedback law, by rows
        (one product per output, without solving for ``ë``):

        * velocity drive, from the modal coordinates, where ``ẍ = −ω²x − θ̇² K̃_c x − C̃ẋ −
          c̃ θ̈_ref``: ``rᵀΦẍ = r̃ᵀẍ = −(r̃∘ω²)ᵀx − θ̇² (K̃_c r̃)ᵀx − (r̃·c̃) θ̈_ref −
          (C̃ r̃)ᵀẋ`` with ``r̃ = Φᵀr``, ``c̃ = Φᵀc``;
        * torque drive, from ``ÿ = M₀⁻¹ (f − K₀ y − C₀ ẏ)`` with the row ``ρ = (M₀⁻¹)ᵀ[0; r]``:
          ``ρ₀ M − θ̇² (ρₑᵀK_c)·e − (ρᵀK₀)·y − (ρᵀC₀)·ẏ`` (not with the deformation-dependent
          hub inertia, whose hub equation is not linear in ``ÿ``'s forcing)."""
        eom = self.eom
        row = np.asarray(row, dtype=float)
        if ctx.e_ddot_given is None and eom.loads is None and eom.control is None:
            if not eom.free_hub and ctx.modal is not None:
                x, xd = ctx.modal
                phi = eom.modes().vectors
                coupling, kc, c = self.modal_terms()
                r = phi.T @ row
                rate, accel = eom.rate_accel(ctx.t)
                out = -((r * eom.modes().eigenvalues) @ x) - (r @ coupling) * accel
                if kc is not None:
                    out -= rate**2 * ((kc @ r) @ x)
                if c is not None:
                    out -= (c @ r) @ xd
                return np.asarray(out)
            if eom.free_hub and not (eom.hub_inertia and eom.centrifugal is not None):
                y = np.vstack([ctx.theta[None, :], ctx.e])
                yd = np.vstack([ctx.theta_dot[None, :], ctx.e_dot])
                return self.solved_row(ctx.t, y, yd, eom.inverse_mass @ eom.output_row(row))
        return np.asarray(row @ ctx.e_ddot)

    def solved_row(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, rho: FloatArray
    ) -> FloatArray:
        """``ρᵀ(f − K₀ y − C₀ ẏ)`` of a free hub's equations (``ρ`` a row of ``M₀⁻¹``)."""
        eom = self.eom
        out = rho[0] * eom.forcing.hub_forcing(t) - (rho @ eom.stiffness) @ y
        if eom.centrifugal is not None:
            out -= yd[0] ** 2 * ((rho[1:] @ eom.centrifugal) @ y[1:])
        if eom.damping is not None:
            out -= (rho @ eom.damping) @ yd
        return np.asarray(out)

    def hub_acceleration(self, t: FloatArray, y: FloatArray, yd: FloatArray) -> FloatArray | None:
        """A free hub's θ̈ at the outputs without the beam's accelerations: the first row of
        ``ÿ = M₀⁻¹ (f − K₀ y − C₀ ẏ)``, i.e. ``(M₀⁻¹)₀₀ M − θ̇² ((M₀⁻¹)₀ₑ K_c)·e − ((M₀⁻¹)₀
        K₀)·y − ((M₀⁻¹)₀ C₀)·ẏ``, products with one row per output. ``None`` where that
        row is not the whole story (the velocity drive, loads, a feedback law, the hub
        equation of the deformation-dependent inertia): the caller then solves for ``ÿ``."""
        eom = self.eom
        if not eom.free_hub or eom.loads is not None or eom.control is not None:
            return None
        if eom.hub_inertia and eom.centrifugal is not None:
            return None
        return self.solved_row(t, y, yd, eom.inverse_mass[0])

    def hub_torque(self, ctx: Context) -> FloatArray:
        """The hub torque: prescribed (torque drive) or needed (velocity drive), N m; the
        drive's (:meth:`spinbeam.physics.drive.HubDrive.hub_torque`)."""
        return self.eom.hub_drive.hub_torque(ctx)

    def energy(self, ctx: Context) -> FloatArray:
        """The Jacobi integral ``h`` (J) of the module docstring, per output time."""
        eom = self.eom
        m = eom.matrices
        e, ed, rate = ctx.e, ctx.e_dot, ctx.theta_dot
        if ctx.modal is not None and not eom.forcing.pd:
            # in the modes (without the PD law's k_p) ẏᵀM₀ẏ = |ẋ|² and yᵀK₀y = Σ ω² x²;
            # under the velocity drive the hub's rate adds its own kinetic terms
            x, xd = ctx.modal
            lam = eom.modes().eigenvalues
            h = 0.5 * np.einsum("ij,ij->j", xd, xd) + 0.5 * (lam @ (x * x))
            if not eom.free_hub:
                h += 0.5 * eom.mu * rate**2 + rate * (self.modal_terms()[0] @ xd)
            kc = self.modal_terms()[1]
            if kc is not None:
                h -= 0.5 * rate**2 * np.einsum("ij,ij->j", x, kc @ x)
            return np.asarray(h)
        h = (
            0.5 * eom.mu * rate**2
            + rate * (m.coupling @ ed)
            + 0.5 * quadratic(m.mass, ed)
            + 0.5 * quadratic(m.stiffness, e)
        )
        if eom.centrifugal is not None:
            h = h - 0.5 * rate**2 * quadratic(eom.centrifugal, e)
        return np.asarray(h)

    def diagnose(self, y: FloatArray) -> dict[str, float]:
        """What a diverged run's states (columns ``y``) say about why: the largest tip
        deflection over the length and, for a free hub with the deformation-dependent
        inertia, the smallest ratio of the hub's effective inertia to its undeformed value
        (``1 + s (M₀⁻¹)₀₀``; the hub equation is singular where it reaches zero)."""
        eom = self.eom
        out: dict[str, float] = {}
        if y.shape[1] == 0:
            return out
        e = eom.elastic(y)
        tip = eom.matrices.rows["tip_deflection"] @ e
        out["max_tip_over_length"] = float(np.max(np.abs(tip))) / eom.case.beam.length
        if eom.free_hub and eom.hub_inertia and eom.centrifugal is not None:
            s = quadratic(-eom.centrifugal, e)
            margin = 1.0 + s * eom.hub_compliance
            k = int(np.argmin(margin))
            out["hub_inertia_margin"] = float(margin[k])
            out["hub_inertia_tip"] = float(abs(tip[k])) / eom.case.beam.length
            out["reduced_hub_inertia"] = 1.0 / eom.hub_compliance
        return out

    def signal(self, name: str, ctx: Context) -> FloatArray | None:
        """Signals this model computes its own way (none: the registry's defaults apply)."""
        return None
