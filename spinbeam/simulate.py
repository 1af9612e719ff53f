"""``run()``: inputs → matrices → equations → integration → :class:`SimulationResult`."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import cumulative_simpson

from spinbeam.equations import EquationsOfMotion
from spinbeam.errors import ConfigError, SmallDeflectionWarning
from spinbeam.inputs import Case
from spinbeam.integrate import IntegrationOutput, Monitor, integrate_etd, integrate_radau
from spinbeam.matrices import RitzMatrices, assemble
from spinbeam.results import SimulationResult

__all__ = ["run", "simulate"]


def _integrate(case: Case, eom: EquationsOfMotion, monitor: Monitor) -> IntegrationOutput:
    sim = case.simulation
    assert case.maneuver is not None
    y0, yd0 = eom.initial_state()
    t_out = sim.output_times()
    if sim.method == "radau":
        return integrate_radau(
            eom.accelerations,
            eom.mass,
            eom.stiffness,
            y0,
            yd0,
            t_out,
            rtol=sim.rtol,
            atol=1e-12 * case.beam.length,
            monitor=monitor,
        )
    modes = eom.modes()
    return integrate_etd(
        modes,
        eom.modal_force(modes),
        y0,
        yd0,
        t_out,
        rtol=sim.rtol,
        breakpoints=case.maneuver.breakpoints,
        monitor=monitor,
        max_steps=sim.max_steps,
    )


def _divergence_message(
    case: Case, matrices: RitzMatrices, out: IntegrationOutput, rate: float
) -> str:
    from spinbeam.eigen import generalized_modes

    first = float(generalized_modes(matrices.stiffness, matrices.mass).omega[0])
    critical = matrices.critical_rate(case.model.variant)
    limit = case.simulation.divergence_limit
    what = out.message or (
        f"|tip deflection| exceeded {limit:g} L = {limit * case.beam.length:.4g} m"
    )
    text = f"diverged at t = {out.t_stop:.6g} s: {what}"
    variant = case.model.variant
    if abs(rate) > critical:
        text += (
            f"; the hub rate {abs(rate):.4g} rad/s exceeds {critical:.4g} rad/s, above "
            f"which the '{variant}' stiffness K + θ̇² K_c is not positive definite"
        )
        if variant == "softening":
            text += (
                f" (the first bending frequency is {first:.4g} rad/s: spin softening "
                "without geometric stiffening is unstable above it; use variant "
                "'paper' or 'full')"
            )
        else:
            text += " (rotary softening of the sections and the tip body beats bending)"
    else:
        text += "; the response grew without bound (check the inputs and the maneuver)"
    return text


def simulate(case: Case) -> SimulationResult:
    """Simulate one case (see :func:`run`)."""
    if case.maneuver is None:
        raise ConfigError("maneuver", "a maneuver (a [maneuver] table with a profile)")
    matrices = assemble(case.beam, case.hub, case.tip, case.model)
    eom = EquationsOfMotion(matrices, case.model.variant, case.model.drive, case.maneuver)
    length = case.beam.length
    monitor = Monitor(
        row=eom.output_row(matrices.tip_deflection_row),
        limit=case.simulation.divergence_limit * length,
    )
    out = _integrate(case, eom, monitor)

    t, y, yd = out.t, out.y, out.yd
    ydd = eom.accelerations(t, y, yd) if t.size else np.zeros_like(y)
    theta, rate, accel = eom.hub_motion(t, y, yd, ydd)
    torque = np.broadcast_to(eom.hub_torque(t, y, yd, ydd), t.shape).astype(float)
    e, ed = eom.elastic(y), eom.elastic(yd)
    energy = eom.energy(t, y, yd, rate)
    power = torque * rate
    work = (
        cumulative_simpson(power, x=t, initial=0.0)
        if t.size >= 3
        else np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    )
    w_tip = matrices.tip_deflection_row @ e

    status, message = out.status, out.message
    if status == "diverged":
        message = _divergence_message(case, matrices, out, float(rate[-1]) if t.size else 0.0)
    notes: list[str] = []
    limit = case.simulation.small_deflection_limit
    peak = float(np.max(np.abs(w_tip))) if w_tip.size else 0.0
    if peak > limit * length and status == "ok":
        notes.append(
            f"max |tip deflection| = {peak:.4g} m = {peak / length:.3g} L exceeds "
            f"simulation.small_deflection_limit = {limit:g} L: the result is outside "
            "the range of small-deflection theory"
        )
    for note in notes:
        warnings.warn(note, SmallDeflectionWarning, stacklevel=3)
    stats = dict(out.stats)
    stats["ritz_coordinates"] = matrices.size
    return SimulationResult(
        t=t,
        theta=theta,
        theta_dot=rate,
        theta_ddot=accel,
        hub_torque=torque,
        tip_deflection=w_tip,
        tip_slope=matrices.tip_slope_row @ e,
        root_moment=matrices.root_moment_row @ e,
        root_shear=matrices.root_shear_row @ e,
        energy=energy,
        work=work,
        coordinates=e.T.copy(),
        coordinate_rates=ed.T.copy(),
        case=case,
        matrices=matrices,
        status=status,
        message=message,
        warnings=tuple(notes),
        stats=stats,
    )


def run(config: str | Path | dict[str, Any] | Case) -> SimulationResult:
    """Run a simulation.

    Parameters
    ----------
    config
        A path to a TOML file, a dict of the same structure (see ``docs/config.md``), or a
        :class:`~spinbeam.inputs.Case`.

    Returns
    -------
    SimulationResult
        Named outputs; if the run diverged, the part computed, with
        ``status == "diverged"`` and a ``message`` saying when and the likely cause.

    Examples
    --------
    >>> import spinbeam
    >>> result = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 5e-4}})
    >>> result.status, round(float(abs(result.tip_deflection).max()) * 1e3, 2)
    ('ok', 10.08)
    """
    from spinbeam.config import load_config

    case = config if isinstance(config, Case) else load_config(config)
    return simulate(case)
