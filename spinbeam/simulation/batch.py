"""Many cases at once: the engine under sweeps and the stiffening map.

:func:`run_batch` integrates a list of cases that may differ in any physical or maneuver
parameter, drive and variant. Cases that share the discretisation (number of modes) and the
output grid are advanced together:

* with the compiled fast path (numba installed), each case runs through the compiled kernel
  in turn (the loop is cheap next to the integration);
* otherwise they are stacked into one :class:`~spinbeam.solvers.ModalProblem` with the batch
  along the last axis (states ``(2N, B)``) and advanced by the NumPy driver, each case at its
  own time and step size.

Every case is then finished exactly as :func:`spinbeam.run` finishes it (same signals, same
summary), so a batched case agrees with a single run to rounding. A case that cannot be built
is ``invalid`` and one that diverges or fails keeps its status and message; neither stops the
batch.

Examples
--------
>>> from spinbeam.simulation.batch import run_batch
>>> out = run_batch([{"preset": "paper-hL0.10", "model": {"variant": v}} for v in
...                  ("linear", "paper")])
>>> [o.status for o in out], round(out[0].values["peak_tip_deflection"] * 1e3, 2)
(['ok', 'ok'], 10.09)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError, SpinbeamError
from spinbeam.core.signals import check_signal_names
from spinbeam.inputs.case import Case
from spinbeam.inputs.config import load_config
from spinbeam.outputs.results import SimulationResult
from spinbeam.outputs.summary import SUMMARIES, SUMMARY_UNITS
from spinbeam.physics.equations import RitzRemainder
from spinbeam.simulation.simulate import (
    SharedModels,
    at_outputs,
    finish,
    peak_grid,
    run_case,
    stop_state,
)
from spinbeam.solvers import (
    ETDRK4,
    ModalProblem,
    Status,
    StepController,
    Trajectory,
    first_step,
    integrate,
    kernel,
    max_step,
    row_monitor,
)

__all__ = ["SUMMARY_UNITS", "CaseOutcome", "nan_values", "run_batch", "summarize"]

FloatArray = NDArray[np.float64]

#: Signals every case of a batch computes besides those the summaries read.
_BASE = ("theta", "theta_dot", "tip_deflection")
#: Cases stacked into one NumPy batch at most (bounds the memory of the dense output).
STACK = 64


@dataclass
class CaseOutcome:
    """One case of a batch: how it ended, its summary, the requested histories."""

    status: str  # ok | diverged | failed | invalid
    message: str
    values: dict[str, float]
    histories: dict[str, FloatArray] = field(default_factory=dict)
    t: FloatArray | None = None
    result: SimulationResult | None = None


def summarize(result: SimulationResult) -> dict[str, float]:
    """:meth:`SimulationResult.summary` without the status (a case's outcome has its own)."""
    return {k: v for k, v in result.summary().items() if k != "status"}


def nan_values() -> dict[str, float]:
    """Every summary quantity, NaN (a case that did not run)."""
    return dict.fromkeys(SUMMARY_UNITS, math.nan)


def _signals(histories: tuple[str, ...]) -> tuple[str, ...]:
    """The signals a case computes: those the summaries read, and the histories asked for."""
    needed = [s for _name, entry in SUMMARIES.items() for s in entry.signals]
    return tuple(dict.fromkeys((*_BASE, *needed, *histories)))


def _from_result(
    case: Case, result: SimulationResult, histories: tuple[str, ...], keep: bool
) -> CaseOutcome:
    values = summarize(result)
    hist = {}
    for name in histories:
        series = np.full(case.simulation.output_times().size, np.nan)
        if name in result.signals:
            series[: result.t.size] = result.signals[name]
        hist[name] = series
    return CaseOutcome(
        status=result.status,
        message=result.message,
        values=values,
        histories=hist,
        t=result.t,
        result=result if keep else None,
    )


def _invalid(case: Case | None, message: str, histories: tuple[str, ...]) -> CaseOutcome:
    size = case.simulation.output_times().size if case is not None else 0
    return CaseOutcome(
        status="invalid",
        message=message,
        values=nan_values(),
        histories={name: np.full(size, np.nan) for name in histories},
    )


def _stacked(items: list[tuple[int, Case, Any]], t_out: FloatArray) -> dict[int, Trajectory]:
    """Integrate cases of one drive, size and output grid as one NumPy batch."""
    problems, bases = [], []
    for _index, _case, eom in items:
        problem, modes, osc = eom.modal_problem(float(t_out[-1]))
        problems.append(problem)
        bases.append((modes, osc))
    remainder = RitzRemainder.stack([p.data["ritz_remainder"] for p in problems])
    batch = ModalProblem.stack(problems, remainder if remainder.active else None)
    stepper = ETDRK4(batch)
    n = batch.modes
    store = np.empty((2 * n, t_out.size, batch.batch))

    def sink(cases: np.ndarray, index: np.ndarray, states: np.ndarray) -> None:
        store[:, index, cases] = states

    rtol = items[0][1].simulation.rtol
    max_steps = max(c.simulation.max_steps for _i, c, _e in items)
    sol = integrate(
        stepper,
        t_out,
        batch.u0,
        sink=sink,
        controller=StepController(rtol=rtol),
        stops=batch.stops,
        zero_after=batch.zero_after,
        first_step=first_step(stepper),
        max_step=max_step(stepper),
        monitor=row_monitor(batch.monitor),
        limit=batch.limit,
        guard=row_monitor(batch.guard),
        guard_limit=batch.guard_limit,
        max_steps=max_steps,
    )
    outs = {}
    for b, (index, _case, _eom) in enumerate(items):
        modes, osc = bases[b]
        reached = int(sol.reached[b])
        u = store[:, :reached, b]
        if osc.transform is not None:
            u = osc.transform @ u
        outs[index] = Trajectory(
            t=t_out[:reached].copy(),
            y=modes.vectors @ u[:n],
            yd=modes.vectors @ u[n:],
            status=sol.status[b],
            message=sol.message[b],
            t_stop=float(sol.t_stop[b]),
            y_stop=stop_state(
                None if sol.u_stop is None else sol.u_stop[:, b],
                modes,
                osc,
                sol.status[b] == Status.DIVERGED,
            ),
            stats={
                "method": "etd (batch)",
                "steps": int(sol.steps[b]),
                "rejected": int(sol.rejected[b]),
                "modes": int(n),
                "batch": batch.batch,
                "seconds": sol.seconds,
            },
        )
    return outs


def run_batch(
    cases: Sequence[Case | Mapping[str, Any] | str],
    *,
    histories: Sequence[str] = (),
    keep_results: bool = False,
    progress: Callable[[int], None] | None = None,
) -> list[CaseOutcome]:
    """Integrate ``cases`` (Cases, config dicts or TOML paths); one outcome per case, in order.

    Parameters
    ----------
    cases
        The cases. One that cannot be built (a ConfigError) is reported ``invalid``.
    histories
        Signals to keep on each case's output grid (NaN after a diverged case stopped).
    keep_results
        Also keep each case's :class:`SimulationResult` (memory: all its signals).
    progress
        Called with the number of cases just finished.
    """
    histories = check_signal_names(histories, "histories")
    if not isinstance(keep_results, bool):
        raise ConfigError("keep_results", "True or False", keep_results)
    if progress is not None and not callable(progress):
        raise ConfigError("progress", "a function progress(cases_done), or None", progress)
    with np.errstate(all="ignore"):  # non-finite states become a status, not numpy noise
        return _run_batch(cases, histories, keep_results, progress)


def _run_batch(
    cases: Sequence[Case | Mapping[str, Any] | str],
    histories: tuple[str, ...],
    keep_results: bool,
    progress: Callable[[int], None] | None,
) -> list[CaseOutcome]:
    outcomes: list[CaseOutcome | None] = [None] * len(cases)
    prepared: list[tuple[int, Case, Any]] = []
    models = SharedModels()
    for index, config in enumerate(cases):
        case = None
        try:
            case = load_config(config)
            prepared.append((index, case, models.equations(case)))
        except SpinbeamError as exc:
            outcomes[index] = _invalid(case, str(exc), histories)
            if progress:
                progress(1)
    use_compiled = kernel.available()
    groups: dict[tuple[Any, ...], list[tuple[int, Case, Any]]] = {}
    for item in prepared:
        index, case, eom = item
        sim = case.simulation
        compiled = not eom.stackable  # integrated on its own
        if use_compiled and sim.method == "etd" and not compiled:
            problem = eom.modal_problem(sim.t_end)[0]
            compiled = kernel.supports(problem)
        if sim.method == "radau" or compiled:
            try:
                result = run_case(case, eom, signals=_signals(histories))
                outcomes[index] = _from_result(case, result, histories, keep_results)
            except ConfigError as exc:
                outcomes[index] = _invalid(case, str(exc), histories)
            if progress:
                progress(1)
            continue
        key = (case.model.drive, eom.size, sim.t_end, sim.dt, sim.rtol, eom.damping is None)
        groups.setdefault(key, []).append(item)
    for items in groups.values():
        for start in range(0, len(items), STACK):
            chunk = items[start : start + STACK]
            # one grid for the stack: the outputs and every case's finer peak grid
            plans = {index: peak_grid(case, eom) for index, case, eom in chunk}
            grid = plans[chunk[0][0]][0]
            for plan in plans.values():
                grid = np.union1d(grid, plan[0])
            outs = _stacked(chunk, grid)
            for index, case, eom in chunk:
                result = finish(case, eom, outs[index], signals=_signals(histories))
                own, at, note = plans[index]  # this case's own grid, as its single run has
                if own.size < grid.size:
                    result = result.subset(np.searchsorted(grid, own))
                result = at_outputs(result, at, note)
                outcomes[index] = _from_result(case, result, histories, keep_results)
            if progress:
                progress(len(chunk))
    assert all(o is not None for o in outcomes)
    return outcomes  # type: ignore[return-value]
