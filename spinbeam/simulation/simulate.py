"""``run()``: inputs → matrices → equations → integration → :class:`SimulationResult`.

The variant object builds the equations of motion; the equations give their modal problem
(ETD) or their first-order form (Radau); the shared driver integrates it; the signals of
:mod:`spinbeam.core.signals` are computed from the solution at the output times.
"""

from __future__ import annotations

import collections
import dataclasses
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy.linalg

from spinbeam.core.errors import (
    AccuracyWarning,
    ConfigError,
    Note,
    SimulationError,
    SimulationWarning,
    SmallDeflectionWarning,
)
from spinbeam.core.registry import VARIANTS
from spinbeam.core.signals import Context, LazySignals
from spinbeam.discretisation.eigen import check_rounding, generalized_modes
from spinbeam.discretisation.steady import spin_stiffness
from spinbeam.inputs.case import MAX_TERMS, Case
from spinbeam.inputs.config import load_config
from spinbeam.outputs.results import SimulationResult
from spinbeam.outputs.summary import peak_error, peak_step
from spinbeam.physics.equations import CRITICAL_RATE_MARGIN, EquationsOfMotion
from spinbeam.physics.residual import residual_vibration
from spinbeam.solvers import (
    ETDRK4,
    GUARD_PREFIX,
    MAX_STEP_PERIODS,
    RadauStepper,
    Status,
    StepController,
    Trajectory,
    first_step,
    integrate,
    integrate_states,
    kernel,
    max_step,
    row_monitor,
)

__all__ = ["CheckReport", "check", "run", "simulate"]


def _physical(vectors: np.ndarray, x: np.ndarray, eom: EquationsOfMotion) -> np.ndarray:
    """``Φ x`` (coordinates as rows); when the elastic coordinates are all of them (the
    velocity drive) made as a (time, coordinate) array, the layout of the result's
    coordinates, which then need no transposed copy."""
    if eom.offset == 0:
        return np.asarray((x.T @ vectors.T).T)
    return np.asarray(vectors @ x)


def stop_state(u_stop: np.ndarray | None, modes: Any, osc: Any, diverged: bool) -> Any:
    """The physical displacements at a diverged run's stop (``None`` otherwise): integrator
    coordinates ``u_stop`` (one column or a vector) through the companion transform, if any,
    and the modes."""
    if not diverged or u_stop is None:
        return None
    u = np.asarray(u_stop, dtype=float).reshape(-1)
    if osc.transform is not None:
        u = osc.transform @ u
    return np.asarray(modes.vectors @ u[: modes.vectors.shape[1]])


def _integrate_etd(eom: EquationsOfMotion, t_out: np.ndarray, case: Case) -> Trajectory:
    sim = case.simulation
    problem, modes, osc = eom.modal_problem(float(t_out[-1]))
    n = modes.vectors.shape[1]
    if kernel.available() and kernel.supports(problem):
        fast = kernel.integrate_compiled(problem, t_out, rtol=sim.rtol, max_steps=sim.max_steps)

        def trajectory(times: np.ndarray, u: np.ndarray) -> Trajectory:
            if osc.transform is not None:  # non-classical damping: companion → modal
                u = osc.transform @ u
            return Trajectory(
                t=times[: u.shape[1]].copy(),
                y=_physical(modes.vectors, u[:n], eom),
                yd=_physical(modes.vectors, u[n:], eom),
                modal=(modes, u[:n], u[n:]),
                status=fast.status,
                message=fast.message,
                t_stop=fast.t_stop,
                y_stop=stop_state(fast.u_stop, modes, osc, fast.status == Status.DIVERGED),
                stats={
                    "method": "etd (compiled)",
                    "steps": fast.steps,
                    "rejected": fast.rejected,
                    "modes": int(n),
                    "highest_frequency": float(np.max(modes.omega)),
                    "seconds": fast.seconds,
                },
                resample=resample,
            )

        states_at = fast.states_at  # finer outputs from the recorded steps (run_case)
        resample = None if states_at is None else lambda times: trajectory(times, states_at(times))
        return trajectory(t_out, fast.states)
    stepper = ETDRK4(problem)
    store = np.empty((problem.u0.shape[0], t_out.size))

    def sink(cases: np.ndarray, index: np.ndarray, states: np.ndarray) -> None:
        store[:, index] = states

    sol = integrate(
        stepper,
        t_out,
        problem.u0,
        sink=sink,
        controller=StepController(rtol=sim.rtol),
        stops=problem.stops,
        zero_after=problem.zero_after,
        first_step=first_step(stepper),
        max_step=max_step(stepper),
        monitor=row_monitor(problem.monitor),
        limit=problem.limit,
        guard=row_monitor(problem.guard),
        guard_limit=problem.guard_limit,
        max_steps=sim.max_steps,
    )
    reached = int(sol.reached[0])
    u = store[:, :reached]
    if osc.transform is not None:
        u = osc.transform @ u
    y = modes.vectors @ u[:n]
    yd = modes.vectors @ u[n:]
    return Trajectory(
        t=t_out[:reached].copy(),
        y=y,
        yd=yd,
        modal=(modes, u[:n], u[n:]),
        status=sol.status[0],
        message=sol.message[0],
        t_stop=float(sol.t_stop[0]),
        y_stop=stop_state(
            None if sol.u_stop is None else sol.u_stop[:, 0],
            modes,
            osc,
            sol.status[0] == Status.DIVERGED,
        ),
        stats={
            "method": "etd",
            "steps": int(sol.steps[0]),
            "rejected": int(sol.rejected[0]),
            "modes": int(n),
            "highest_frequency": float(np.max(modes.omega)),
            "seconds": sol.seconds,
        },
    )


def _integrate_radau(eom: EquationsOfMotion, t_out: np.ndarray, case: Case) -> Trajectory:
    sim = case.simulation
    y0, yd0 = eom.initial_state()
    stepper = RadauStepper(
        eom.accelerations,
        eom.mass,
        eom.stiffness,
        eom.damping,
        rtol=sim.rtol,
        atol=1e-12 * case.beam.length,
    )
    out = integrate_states(
        stepper,
        t_out,
        y0,
        yd0,
        monitor_row=eom.output_row(eom.matrices.rows["tip_deflection"]),
        limit=sim.divergence_limit * case.beam.length,
        stops=tuple(case.maneuver.breakpoints) if case.maneuver is not None else (),
        max_steps=sim.max_steps,
    )
    out.stats = {"method": "radau", **out.stats, "rhs_evaluations": stepper.evaluations}
    return out


def _divergence_message(case: Case, eom: EquationsOfMotion, out: Trajectory, rate: float) -> str:
    variant = VARIANTS.get(case.model.variant)
    matrices = eom.matrices
    first = float(generalized_modes(matrices.stiffness, matrices.mass).omega[0])
    critical = eom.critical_rate()
    limit = case.simulation.divergence_limit
    what = out.message or (
        f"|tip deflection| exceeded {limit:g} L = {limit * case.beam.length:.4g} m"
    )
    if out.message.startswith(GUARD_PREFIX):  # the rate guard of the torque drive
        rate = max(rate, CRITICAL_RATE_MARGIN * critical)  # reached between the outputs
        what = (
            f"the hub rate exceeded {CRITICAL_RATE_MARGIN:g} × the critical rate "
            f"({CRITICAL_RATE_MARGIN * critical:.4g} rad/s), past which the run blows up"
        )
    states = out.y
    stop = out.y_stop
    if stop is not None and np.all(np.isfinite(stop)):
        # where it stopped, between outputs: the last finite state of a run that became
        # non-finite (one past the deflection limit says nothing the limit does not)
        if eom.diagnose(stop[:, None]).get("max_tip_over_length", math.inf) <= limit:
            states = np.column_stack([out.y, stop])
    details = eom.diagnose(states)
    return f"diverged at t = {out.t_stop:.6g} s: {what}" + variant.explain_divergence(
        rate, critical, first, details
    )


def _instability(
    case: Case, eom: EquationsOfMotion, t: np.ndarray, rate: np.ndarray
) -> tuple[str, str, str]:
    """A run that stayed bounded but spun faster than its variant's critical rate.

    Above the critical rate ``K + θ̇² K_c`` is not positive definite: the undeflected state
    is an unstable equilibrium and any disturbance grows like ``e^{σt}``. If the run spent
    at least one e-folding time there, its bounded (often exactly zero) response is not
    physical: the status becomes ``diverged``; a shorter excursion is a warning.
    """
    variant = VARIANTS.get(case.model.variant)
    if not variant.rate_terms or eom.centrifugal is None:
        return "ok", "", ""
    fastest = float(np.max(np.abs(rate)))
    m = eom.matrices
    if eom.below_critical_rate(fastest):
        return "ok", "", ""
    critical = eom.critical_rate()
    if not fastest > critical:
        return "ok", "", ""
    lowest = float(
        scipy.linalg.eigh(
            spin_stiffness(m, variant.name, fastest),
            m.mass,
            eigvals_only=True,
            subset_by_index=[0, 0],
        )[0]
    )
    sigma = math.sqrt(max(-lowest, 0.0))
    dt = float(np.median(np.diff(t)))
    above = float(np.count_nonzero(np.abs(rate) > critical)) * dt
    start = float(t[np.argmax(np.abs(rate) > critical)])
    what = (
        f"the hub rate reached {fastest:.4g} rad/s, beyond the '{variant.name}' variant's "
        f"critical rate {critical:.4g} rad/s (from t = {start:.4g} s, for {above:.3g} s), "
        f"where K + θ̇² K_c is not positive definite and any disturbance grows like e^(σt), "
        f"σ = {sigma:.3g} 1/s"
    )
    if sigma * above >= 1.0:
        return (
            "diverged",
            f"unstable: {what}; the computed response is that of an unstable equilibrium, "
            "not a physical one",
            "",
        )
    return "ok", "", f"{what}, for less than one e-folding time"


def equations_of(case: Case) -> EquationsOfMotion:
    """The equations of motion of ``case`` (its variant's), after checking the case."""
    if not isinstance(case, Case):
        raise ConfigError("case", "a spinbeam.Case", type(case).__name__)
    if case.maneuver is None:
        raise ConfigError("maneuver", "a maneuver (a [maneuver] table with a profile)")
    variant = VARIANTS.get(case.model.variant)
    variant.check(case)
    return variant.equations(case)  # the variant assembles the matrices its model needs


def finish(
    case: Case, eom: EquationsOfMotion, out: Trajectory, signals: tuple[str, ...] | None = None
) -> SimulationResult:
    """The result of an integration ``out`` (times, physical states, status): the signals
    (all, or only ``signals``), the divergence message and the validity warnings."""
    t, y, yd = out.t, out.y, out.yd
    matrices = eom.matrices
    theta, rate, prescribed = eom.hub_motion(t, y, yd, None)  # θ̈: None for a free hub
    # the integrator's modal coordinates, if it integrated in the modes of these equations
    modal = out.modal
    if modal is not None and modal[0] is not eom.modes():
        modal = None

    def accelerations() -> tuple[Any, Any]:
        """θ̈ and ë, solved for only when a signal asks."""
        ydd = eom.accelerations(t, y, yd) if t.size else np.zeros_like(y)
        return eom.hub_motion(t, y, yd, ydd)[2], eom.elastic(ydd)

    ctx = Context(
        t=t,
        theta=theta,
        theta_dot=rate,
        e=eom.elastic(y),
        e_dot=eom.elastic(yd),
        rows=matrices.rows,
        eom=eom,
        theta_ddot_given=prescribed,
        accelerations=accelerations,
        hub_acceleration=(
            (lambda: eom.hub_acceleration(t, y, yd) if t.size else None)
            if prescribed is None
            else None
        ),
        modal=None if modal is None else (modal[1], modal[2]),
    )
    values: Mapping[str, Any]
    if signals is None:
        values = LazySignals(ctx)  # each computed when first read
    else:
        values = {}
        for name in signals:
            value = ctx.get(name)
            if value is not None:
                values[name] = value
    status, message = str(out.status), out.message
    notes: list[str] = []
    if status == "diverged":
        fastest = float(np.max(np.abs(rate))) if t.size else 0.0
        if case.model.drive == "velocity":  # the prescribed rate, even past the last output
            fastest = max(fastest, abs(float(getattr(case.maneuver, "peak_rate", 0.0) or 0.0)))
        message = _divergence_message(case, eom, out, fastest)
    elif status == "ok" and t.size > 1:
        status, message, note = _instability(case, eom, t, rate)
        if note:
            notes.append(Note(note, SimulationWarning))
    if status == "ok" and t.size > 1 and not np.any(ctx.e) and not np.any(ctx.e_dot):
        notes.append(
            Note(
                f"nothing excites the beam: its deflection is zero throughout ({case.model.bending}"
                " bending"
                + (
                    ", which the hub's rotation does not drive: add [loads] or an [initial] "
                    "deflection, or bend in-plane"
                    if case.model.bending != "in-plane"
                    else ": neither the maneuver, loads nor an initial state deflect it"
                )
                + ")",
                SimulationWarning,
            )
        )
    length = case.beam.length
    limit = case.simulation.small_deflection_limit
    w_tip = values["tip_deflection"] if "tip_deflection" in values else ctx.get("tip_deflection")
    peak = float(np.max(np.abs(w_tip))) if w_tip is not None and w_tip.size else 0.0
    large = VARIANTS.get(case.model.variant).large_deflection  # then there is no such limit
    if peak > limit * length and status == "ok" and not large:
        notes.append(
            Note(
                f"max |tip deflection| = {peak:.4g} m = {peak / length:.3g} L exceeds "
                f"simulation.small_deflection_limit = {limit:g} L: beyond it the small-deflection "
                "model is off by more than about 1 % (docs/large-deflection.md); "
                "use variant 'exact'",
                SmallDeflectionWarning,
            )
        )
    stats = dict(out.stats)
    stats["ritz_coordinates"] = matrices.size
    end = case.maneuver.active_until if case.maneuver is not None else None
    after = (
        float(np.max(np.abs(w_tip[t >= end])))
        if w_tip is not None and end is not None and np.any(t >= end)
        else math.nan
    )
    vibration = residual_vibration(
        case, eom, t, theta, rate, ctx.e.T, ctx.e_dot.T, peak_after=after, largest=peak
    )
    return SimulationResult(
        t=t,
        signals=values,
        # (time, coordinate) arrays: the integrator's own when it made them in this layout
        coordinates=np.ascontiguousarray(ctx.e.T),
        coordinate_rates=np.ascontiguousarray(ctx.e_dot.T),
        case=case,
        matrices=matrices,
        linear_modes=eom.modes(),
        status=status,
        message=message,
        warnings=tuple(notes),
        stats=stats,
        vibration=vibration,
    )


def integrate_case(
    case: Case, eom: EquationsOfMotion, t_out: np.ndarray | None = None
) -> Trajectory:
    """Integrate one case with its configured method (physical states at the outputs, or at
    the times ``t_out``)."""
    if t_out is None:
        t_out = case.simulation.output_times()
    if case.simulation.method == "radau":
        return _integrate_radau(eom, t_out, case)
    own = eom.integrate(t_out)  # the geometrically exact beam brings its implicit stepper
    return own if own is not None else _integrate_etd(eom, t_out, case)


#: Points per period of the first elastic mode at which peaks are taken when the output step
#: is coarser than a sixteenth of that period.
PEAK_SAMPLES_PER_PERIOD = 32
#: The most points of such a finer grid (beyond it the peaks come from the outputs, with a
#: warning that they may be missed).
PEAK_GRID_LIMIT = 2_000_000


def peak_grid(
    case: Case, eom: EquationsOfMotion, step: float | None = None
) -> tuple[np.ndarray, np.ndarray | None, str]:
    """The times to integrate to, the indices of the outputs among them (``None``: the same),
    and a note when the output step cannot resolve the response.

    When ``simulation.dt`` exceeds a sixteenth of the first elastic period (or of the
    maneuver's duration), the solution is also sampled at 32 points per period so that peaks
    and summaries come from the continuous solution, not from the outputs alone. ``step``
    asks for a finer sampling than that (:func:`resolving_step`).
    """
    user = case.simulation.output_times()
    if user.size < 2:
        return user, None, ""
    modes = eom.modes()
    elastic = modes.omega[~modes.rigid & (modes.omega > 0)]
    if elastic.size == 0:
        return user, None, ""
    period = 2.0 * np.pi / float(elastic[0])
    scale = period
    end = case.maneuver.active_until if case.maneuver is not None else None
    if end is not None and 0.0 < end < scale:
        scale = float(end)
    dt = case.simulation.dt
    if step is not None and step < min(dt, scale / PEAK_SAMPLES_PER_PERIOD):
        count = math.ceil(case.simulation.t_end / step) + 1
        if count + user.size <= PEAK_GRID_LIMIT:
            fine = np.linspace(0.0, case.simulation.t_end, count)
            grid = np.union1d(user, fine)
            return grid, np.searchsorted(grid, user), ""
        step = None
        note = (
            f"the response rings in modes that a sampling within {PEAK_GRID_LIMIT} points "
            "does not resolve: its peaks may be off by more than 1e-4"
        )
        return (*peak_grid(case, eom)[:2], note)
    if dt <= scale / 16.0:
        return user, None, ""
    what = (
        f"simulation.dt = {dt:g} s does not resolve the response (the first elastic period is "
        f"{period:.3g} s"
        + (f", the maneuver lasts {end:.3g} s" if end is not None and end < period else "")
        + ")"
    )
    step = scale / PEAK_SAMPLES_PER_PERIOD
    count = math.ceil(case.simulation.t_end / step) + 1
    if count + user.size > PEAK_GRID_LIMIT:
        return user, None, f"{what}: its peaks may be missed between the outputs"
    fine = np.linspace(0.0, case.simulation.t_end, count)
    grid = np.union1d(user, fine)
    index = np.searchsorted(grid, user)
    # between 4 and 16 outputs per period the peaks are refined quietly; fewer: say so
    note = ""
    if dt > scale / 4.0:
        note = f"{what}: the outputs may miss its peaks; summary() is taken at {step:.3g} s"
    return grid, index, note


def at_outputs(result: SimulationResult, index: np.ndarray | None, note: str) -> SimulationResult:
    """A result computed on a :func:`peak_grid`, reduced to the outputs (``index``) with its
    summary and peaks kept, and the grid's note among its warnings."""
    if note:
        note = Note(note, SimulationWarning)
    if index is None:
        if note:
            return dataclasses.replace(result, warnings=(*result.warnings, note))
        return result
    return result.refined_at(index[index < result.t.size], note)


def check_resources(case: Case, eom: EquationsOfMotion, outputs: int) -> None:
    """Refuse, before it starts, a run that would exceed its memory or step budget.

    Memory: every output holds the states, their rates and accelerations, the modal states
    and the signals (about ``8 (8N + 20)`` bytes for N coordinates). Steps: where the θ̇²
    terms act, a step spans at most :data:`~spinbeam.solvers.MAX_STEP_PERIODS` of the first
    elastic period, which bounds the steps from below.
    """
    sim = case.simulation
    size = int(eom.size) or 1
    need = outputs * 8.0 * (8 * size + 20)
    limit = sim.memory_limit * 2.0**30
    if need > limit:
        raise ConfigError(
            "simulation.dt",
            f"outputs that fit simulation.memory_limit = {sim.memory_limit:g} GiB "
            f"({outputs} outputs of {size} coordinates need about {need / 2**30:.3g} GiB: a "
            "longer dt, a shorter t_end, or a larger memory_limit)",
            sim.dt,
        )
    if sim.method != "etd":
        return
    found = eom.modes()
    elastic = found.omega[~found.rigid & (found.omega > 0)]
    start = float(eom.remainder_vanishes_after())
    if elastic.size == 0 or start <= 0.0:
        return
    staged = min(sim.t_end, start)  # the remainder acts until it vanishes
    longest = MAX_STEP_PERIODS * 2.0 * math.pi / float(elastic[0])
    steps = staged / longest
    if steps > sim.max_steps:
        raise ConfigError(
            "simulation.max_steps",
            f"a budget for at least {steps:.3g} steps (the nonlinear terms act for "
            f"{staged:.4g} s and a step spans at most {longest:.3g} s, 1/16 of the first "
            "elastic period: a shorter t_end or a larger max_steps)",
            sim.max_steps,
        )


def resolving_step(eom: EquationsOfMotion, out: Trajectory) -> float:
    """The output step that resolves the peaks of the integrated response ``out``
    (:func:`spinbeam.outputs.summary.peak_step`) from every mode's ringing tip amplitude over the
    run,
    in the modes of the equations' linear part: ``|r_k| max |ẍ_k|/ω_k²`` (free vibration
    has ``ẍ = −ω² x``; the quasi-static response to a slow forcing has ``ẍ/ω² ≪ x``, so it
    does not count as ringing); ``inf`` when the equations have no modes."""
    if not out.t.size:
        return math.inf
    modes = eom.modes()
    elastic = ~modes.rigid & (modes.omega > 0.0)
    if not np.any(elastic):
        return math.inf
    row = eom.output_row(eom.matrices.rows["tip_deflection"])
    tip = np.abs(row @ modes.vectors)[elastic]
    omega = modes.omega[elastic]
    # every k-th output, about 1000 of them: the largest |ẍ_k|/ω_k² over many periods
    # of a mode does not depend on where they fall (no aliasing can hide a ringing mode)
    every = max(1, out.t.size // 1000)
    t, y, yd = out.t[::every], out.y[:, ::every], out.yd[:, ::every]
    acceleration = eom.modal_accelerations(t, y, yd)[elastic]
    amplitude = tip * np.max(np.abs(acceleration), axis=1) / omega**2
    w = row @ out.y
    largest = float(np.max(np.abs(w))) if w.size else 0.0
    return peak_step(omega, amplitude, largest)


def _sampling(grid: np.ndarray) -> float:
    return float(np.max(np.diff(grid))) if grid.size > 1 else math.inf


def run_case(
    case: Case, eom: EquationsOfMotion, signals: tuple[str, ...] | None = None
) -> SimulationResult:
    """Integrate ``case`` and finish it, with peaks from the continuous solution: when the
    response rings in modes that the sampling does not resolve to the stated accuracy of
    the peaks (:func:`resolving_step`), the case is sampled finer: from the dense output of
    the steps already taken (:attr:`Trajectory.resample`), or integrated again."""
    grid, index, note = peak_grid(case, eom)
    check_resources(case, eom, grid.size)
    accuracy = _rounding_note(case, eom)
    out = integrate_case(case, eom, grid)
    if str(out.status) == "ok":
        step = resolving_step(eom, out)
        if step < 0.8 * _sampling(grid):
            grid, index, note = peak_grid(case, eom, step)
            check_resources(case, eom, grid.size)
            # from the steps already taken where the integrator keeps them
            out = out.resample(grid) if out.resample else integrate_case(case, eom, grid)
    result = finish(case, eom, out, signals=signals)
    if accuracy:
        result = dataclasses.replace(result, warnings=(*result.warnings, accuracy))
    return at_outputs(result, index, note)


def _rounding_note(case: Case, eom: EquationsOfMotion) -> Note | None:
    """The eigenproblem's rounding, checked (see
    :func:`spinbeam.discretisation.eigen.check_rounding`)."""
    b = case.beam
    note = check_rounding(
        eom.modes(), b.length * math.sqrt(b.area / b.area_moment), case.model.shear
    )
    return Note(note, AccuracyWarning) if note else None


class SharedModels:
    """The equations of cases, with what only the model decides computed once per model:
    cases that differ only in the maneuver, the loads or the simulation settings (a sweep
    over maneuver times, say, or a script's loop over ``run``) share the Ritz matrices, the
    modes (with their rounding check) and the critical rate. Those are computed from the same
    inputs by the same code whichever case comes first, so sharing changes no number.

    Parameters
    ----------
    limit
        Keep the models of at most this many recent cases (``None``: all, for one batch).
    """

    def __init__(self, limit: int | None = None) -> None:
        self.models: collections.OrderedDict[Any, Any] = collections.OrderedDict()
        self.limit = limit

    def equations(self, case: Case) -> Any:
        """The equations of ``case``, sharing its model's with an earlier case's."""
        key: Any = (case.beam, case.hub, case.tip, case.model, case.control is None)
        try:
            first = self.models.get(key)
        except TypeError:  # an input that cannot be hashed: no sharing
            return equations_of(case)
        if first is not None:  # a modal (Ritz) model
            self.models.move_to_end(key)
            variant = VARIANTS.get(case.model.variant)
            variant.check(case)
            eom = variant.equations(case, matrices=first.matrices)
            eom.share_model(first)
            return eom
        eom = equations_of(case)
        if eom.variant.modal:  # (a model with its own stepper is not shared)
            self.models[key] = eom
            if self.limit is not None and len(self.models) > self.limit:
                self.models.popitem(last=False)
        return eom


#: the models of the last few single runs, shared with the next run of the same model
_RECENT = SharedModels(limit=8)


def simulate(case: Case, *, strict: bool = False, warn: bool = True) -> SimulationResult:
    """Simulate one case (see :func:`run`); ``warn=False`` leaves the warnings in
    ``result.warnings`` without issuing them (the command line prints them itself). Runs of
    one model share its matrices and modes (:class:`SharedModels`)."""
    eom = _RECENT.equations(case)
    with np.errstate(all="ignore"):  # non-finite states are reported as a status, not noise
        result = run_case(case, eom)
    problems = [str(n) for n in result.warnings]
    if not result.ok:
        problems.insert(0, result.message or f"the run {result.status}")
    if strict and problems:
        raise SimulationError("; ".join(problems))
    if not warn:
        return result
    for note in result.warnings:
        warnings.warn(str(note), getattr(note, "category", SimulationWarning), stacklevel=3)
    if not result.ok:
        warnings.warn(problems[0], SimulationWarning, stacklevel=3)
    return result


@dataclass(frozen=True)
class CheckReport:
    """How far a result can be trusted (see :func:`check`).

    Parameters
    ----------
    changes
        Summary quantity → relative change when the case is rerun finer (NaN where the
        quantity is not defined, e.g. no "after" window).
    terms, refined_terms, rtol, refined_rtol
        The discretisation and tolerance of the result and of the rerun.
    energy_error
        For a conservative variant, the largest ``|h(t) − h(0) − W(t)|`` over the largest
        ``|W|`` (the Jacobi integral against the hub work); ``None`` otherwise.
    note
        Why a rerun could not be made, if it could not.
    accuracy
        The case's ``simulation.accuracy`` (``None`` if it asked for none): :attr:`met` says
        whether the estimate reaches it.
    peak_error
        The estimated error of the peaks in the sense of ``simulation.accuracy``
        (:func:`spinbeam.outputs.summary.peak_error` against the rerun; NaN without one).
    """

    changes: dict[str, float]
    terms: int
    refined_terms: int
    rtol: float
    refined_rtol: float
    energy_error: float | None
    note: str = ""
    accuracy: float | None = None
    peak_error: float = math.nan

    @property
    def met(self) -> bool | None:
        """Whether the estimated error of the peaks is within ``accuracy`` (``None`` when no
        accuracy was asked for, or there is no estimate)."""
        if self.accuracy is None or not math.isfinite(self.peak_error):
            return None
        return self.peak_error <= self.accuracy

    @property
    def worst(self) -> float:
        """The largest relative change (NaN-free; 0 if none)."""
        values = [v for v in self.changes.values() if math.isfinite(v)]
        return max(values, default=0.0)

    def __str__(self) -> str:
        lines = [
            f"check: rerun with {self.refined_terms} terms (from {self.terms}) and rtol = "
            f"{self.refined_rtol:g} (from {self.rtol:g})"
        ]
        if self.note:
            lines.append(f"  {self.note}")
        for key, value in self.changes.items():
            shown = "—" if not math.isfinite(value) else f"{value:.1e}"
            lines.append(f"  {key:<28} estimated relative error {shown}")
        if self.energy_error is not None:
            lines.append(
                "  energy balance (Jacobi integral against the work done and dissipated): "
                f"{self.energy_error:.1e}"
            )
        if self.met is not None:
            verdict = "met" if self.met else "NOT met"
            lines.append(
                f"  simulation.accuracy = {self.accuracy:g}: {verdict} (the peaks' estimated "
                f"error is {self.peak_error:.1e})"
            )
        return "\n".join(lines)


def check(result: SimulationResult) -> CheckReport:
    """Estimate the numerical error of ``result``: rerun its case with 1.5 times the Ritz
    terms (at most the package's limit) and half the tolerance, and compare the summaries;
    for a conservative variant, also check that the Jacobi integral changes by the hub work.

    Parameters
    ----------
    result
        A result of :func:`run` that keeps its case.

    Returns
    -------
    CheckReport
        The relative change of every summary value, the refined settings, the energy
        balance's error (conservative variants) and a note.

    Examples
    --------
    >>> import spinbeam
    >>> r = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 1e-3}})
    >>> report = spinbeam.check(r)
    >>> report.refined_terms, report.worst < 1e-4
    (18, True)
    """
    if not isinstance(result, SimulationResult):
        raise ConfigError("result", "a SimulationResult (of spinbeam.run)", type(result).__name__)
    case = result.case
    if case is None:
        raise ConfigError("result", "a result that keeps its case (this one has none)")
    terms = case.model.terms
    finer_terms = min(MAX_TERMS, max(terms + 1, math.ceil(1.5 * terms)))
    rtol = case.simulation.rtol
    finer = dataclasses.replace(
        case.with_model(terms=finer_terms),
        simulation=dataclasses.replace(case.simulation, rtol=max(rtol / 2.0, 1e-13)),
    )
    base = {k: v for k, v in result.summary().items() if k != "status"}
    note = ""
    peak = math.nan
    changes = dict.fromkeys(base, math.nan)
    if not result.ok:  # a rerun of a diverged run measures nothing about its error
        return CheckReport(
            changes=changes,
            terms=terms,
            refined_terms=finer_terms,
            rtol=rtol,
            refined_rtol=finer.simulation.rtol,
            energy_error=None,
            note=f"no error estimate for a run that {result.status} "
            f"({result.message or 'no message'}): its numbers are of the part computed",
            accuracy=case.simulation.accuracy,
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            again = simulate(finer, warn=False)
        other = again.summary()
        for key, value in base.items():
            ref = other.get(key, math.nan)
            if math.isfinite(value) and math.isfinite(ref) and ref != 0.0:
                changes[key] = abs(value - ref) / abs(ref)
            elif value == ref == 0.0:
                changes[key] = 0.0
        peak = peak_error(base, other, case.model.drive)
        if again.status != result.status:
            note = f"the rerun ended '{again.status}' where the result ended '{result.status}'"
    except ConfigError as exc:
        note = f"no rerun: {exc}"
    energy = None
    if VARIANTS.get(case.model.variant).conservative and "energy" in result.signals:
        h, work = result.signals["energy"], result.signals.get("work")
        if work is not None and work.size:
            # h − h(0) = hub work + the loads' work − the dissipated work
            supplied = work + result.signals.get("load_work", 0.0)
            balance = h - h[0] - supplied + result.signals.get("dissipated_work", 0.0)
            scale = max(float(np.max(np.abs(supplied))), float(np.max(np.abs(h))), 1e-300)
            energy = float(np.max(np.abs(balance))) / scale
    return CheckReport(
        changes=changes,
        terms=terms,
        refined_terms=finer_terms,
        rtol=rtol,
        refined_rtol=finer.simulation.rtol,
        energy_error=energy,
        note=note,
        accuracy=case.simulation.accuracy,
        peak_error=peak,
    )


_check = check


def run(
    config: str | Path | dict[str, Any] | Case, *, strict: bool = False, check: bool = False
) -> SimulationResult:
    """Run a simulation.

    Parameters
    ----------
    config
        A path to a TOML file, a dict of the same structure (see ``docs/config.md``), or a
        :class:`~spinbeam.inputs.case.Case`.
    strict
        Raise :class:`~spinbeam.core.errors.SimulationError` instead of returning a result that
        diverged, failed or carries a warning (beyond small-deflection theory, outputs that
        do not resolve the response, ...).
    check
        Also estimate the run's numerical error (:func:`check`) and keep the report in
        ``result.check_report``.

    Returns
    -------
    SimulationResult
        Named outputs; if the run diverged, the part computed, with
        ``status == "diverged"`` and a ``message`` saying when and the likely cause (and a
        :class:`~spinbeam.core.errors.SimulationWarning` is issued). Warnings about the result
        are issued as :class:`~spinbeam.core.errors.SimulationWarning` (or its subclass
        :class:`~spinbeam.core.errors.SmallDeflectionWarning`) and kept in ``result.warnings``.
        With ``check=True``, ``result.check_report`` holds :func:`check`'s estimate of its
        numerical error (a second, finer run).

    Notes
    -----
    Runs of one model (the same beam, hub, tip body and ``[model]``, whatever the maneuver,
    loads or simulation settings) share its Ritz matrices, modes and critical rate with the
    last few runs' (:class:`SharedModels`), with the same numbers as a model of their own.

    Examples
    --------
    >>> import spinbeam
    >>> result = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 5e-4}})
    >>> result.status, round(float(abs(result.tip_deflection).max()) * 1e3, 2)
    ('ok', 10.08)
    """
    for name, flag in (("strict", strict), ("check", check)):
        if not isinstance(flag, bool):
            raise ConfigError(name, "True or False", flag)
    case = load_config(config)
    result = simulate(case, strict=strict)
    if check:
        result = dataclasses.replace(result, check_report=_check(result))
    return result
