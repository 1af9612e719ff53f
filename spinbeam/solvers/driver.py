"""The driver shared by every stepper: stop times, output, divergence monitor, status.

It advances a batch of cases, each at its own time with its own step size, until every case
reaches the end of the span, diverges or fails:

* steps end exactly on each case's stop times (breakpoints of its forcing) and on the end;
* a case whose remainder vanishes (``t ≥ zero_after``) takes exact steps from stop to stop;
* outputs are taken from the stepper's dense output at the common output times and handed to
  ``sink(cases, indices, states)``; no step is shortened to land on an output time;
* after every accepted step ``monitor(states, cases)`` is compared with ``limit`` (and
  ``guard(states, cases)`` with ``guard_limit``, when given): a case beyond either, or with a
  non-finite state, ends as :attr:`Status.DIVERGED`;
* a case that needs more than ``max_steps`` attempts ends as :attr:`Status.FAILED`.

The stepper is either controlled here (ETDRK4: the :class:`~spinbeam.solvers.controller.
StepController` accepts or rejects each attempt) or controls itself (Radau: every attempt is
an accepted step and says where it ended, ``Attempt.t_new``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.solvers.controller import StepController, on_ladder
from spinbeam.solvers.etd import relaxed_cap

__all__ = [
    "GUARD_PREFIX",
    "Solution",
    "Status",
    "Trajectory",
    "guard_message",
    "integrate",
    "integrate_states",
    "row_monitor",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
Sink = Callable[[IntArray, IntArray, FloatArray], None]
Monitor = Callable[[FloatArray, IntArray], FloatArray]


def row_monitor(rows: FloatArray | None) -> Monitor | None:
    """The monitor ``rows[:, cases] · states`` of rows given per case, (D, B) (``None`` for
    none): what a :class:`~spinbeam.solvers.problem.ModalProblem`'s ``monitor`` and
    ``guard`` become for :func:`integrate`.

    Parameters
    ----------
    rows
        One row per case, as columns.
    """
    if rows is None:
        return None
    fixed = rows

    def monitor(states: FloatArray, cases: IntArray) -> FloatArray:
        return np.sum(fixed[:, cases] * states, axis=0)

    return monitor


class Status(StrEnum):
    """How a case's integration ended (compares equal to its string value)."""

    OK = "ok"
    DIVERGED = "diverged"
    FAILED = "failed"


def guard_message(t: float) -> str:
    """The message of a case stopped by its guard (a second bound, :class:`ModalProblem`'s
    ``guard``): the physics side recognises it by :data:`GUARD_PREFIX`."""
    return f"{GUARD_PREFIX} at t = {t:.6g} s"


#: how the message of a case stopped by its guard begins
GUARD_PREFIX = "the guarded quantity exceeded its bound"


@dataclass
class Trajectory:
    """One integrated case as physical states: what every integrator hands to the outputs.

    Parameters
    ----------
    t
        The output times reached (s).
    y, yd
        The states and their rates at ``t``, one column per time.
    status
        How the integration ended.
    message
        Why it ended early (empty when :attr:`Status.OK`).
    t_stop
        The time it reached.
    stats
        The integrator's statistics (``method``, ``steps``, ``seconds``, ...).
    modal
        ``(modes, x, ẋ)``: the modal coordinates it integrated in, when it did (the states
        are ``modes.vectors @ x``), else ``None``.
    y_stop
        The state at ``t_stop`` (the end of the last accepted step) when the run diverged,
        else ``None``: what the diagnosis of a divergence reads besides the outputs.
    resample
        ``resample(t_out)``: the same solution at other output times within the run, from
        the dense output of the steps already taken (no new integration; the steps do not
        depend on the output times); ``None`` where the integrator keeps no steps.
    """

    t: FloatArray
    y: FloatArray
    yd: FloatArray
    status: str
    message: str
    t_stop: float
    stats: dict[str, Any]
    modal: tuple[Any, FloatArray, FloatArray] | None = None
    y_stop: FloatArray | None = None
    resample: Callable[[FloatArray], Trajectory] | None = field(
        default=None, repr=False, compare=False
    )


@dataclass
class Solution:
    """Per-case outcome of :func:`integrate`."""

    status: list[Status]
    message: list[str]
    t_stop: FloatArray  # the time each case reached
    reached: IntArray  # how many output times each case wrote
    steps: IntArray
    rejected: IntArray
    seconds: float
    stats: dict[str, Any] = field(default_factory=dict)
    #: each case's state at ``t_stop`` (columns; the last accepted one)
    u_stop: FloatArray | None = None


def _stop_table(
    stops: Sequence[Sequence[float]], batch: int, t0: float, t_end: float
) -> FloatArray:
    lists = [sorted({float(x) for x in s if t0 < x < t_end}) for s in stops] if stops else []
    lists += [[] for _ in range(batch - len(lists))]
    width = max((len(s) for s in lists), default=0) + 1
    table = np.full((batch, width), t_end)
    for b, values in enumerate(lists):
        table[b, : len(values)] = values
    return table


def integrate(
    stepper: Any,
    t_out: FloatArray,
    u0: FloatArray,
    *,
    sink: Sink,
    controller: StepController | None = None,
    stops: Sequence[Sequence[float]] = (),
    zero_after: FloatArray | None = None,
    first_step: FloatArray | None = None,
    max_step: FloatArray | None = None,
    monitor: Monitor | None = None,
    limit: FloatArray | None = None,
    guard: Monitor | None = None,
    guard_limit: FloatArray | None = None,
    max_steps: int = 2_000_000,
    fixed_step: float | None = None,
    flush_at: int = 20_000,
) -> Solution:
    """Integrate a batch (states ``u0`` of shape (D, B)) over the output times ``t_out``.

    Dense outputs are buffered and evaluated ``flush_at`` at a time (vectorised).
    ``max_step`` (per case) bounds the controlled steps; exact steps are not bounded.
    """
    start_clock = time.perf_counter()
    _dimension, batch = u0.shape
    t0, t_end = float(t_out[0]), float(t_out[-1])
    table = _stop_table(stops, batch, t0, t_end)
    k = np.zeros(batch, dtype=np.intp)
    t = np.full(batch, t0)
    u = np.array(u0, dtype=float, copy=True)
    never = np.full(batch, np.inf)
    zero_after = never if zero_after is None else np.asarray(zero_after, dtype=float)
    h = np.full(batch, 1e-3) if first_step is None else np.array(first_step, dtype=float)
    cap = np.full(batch, np.inf) if max_step is None else np.array(max_step, dtype=float)
    cap = np.where(np.isfinite(cap), cap, max(t_end - t0, 1.0))
    longest = max(t_end - t0, 1.0)
    if fixed_step is None:
        cap = on_ladder(cap)
        h = on_ladder(np.minimum(h, cap))
    cap_now = cap.copy()  # relaxed while the remainder is negligible (etd.relaxed_cap)
    active = np.ones(batch, dtype=bool)
    status = [Status.OK] * batch
    message = [""] * batch
    all_cases = np.arange(batch)
    sink(all_cases, np.zeros(batch, dtype=np.intp), u)
    next_out = np.ones(batch, dtype=np.intp)
    controlled = controller is not None
    if controlled:
        peak_el, peak_rig = stepper.norms(u, all_cases)
    steps = np.zeros(batch, dtype=np.intp)
    rejected = np.zeros(batch, dtype=np.intp)
    pending: list[tuple[Any, FloatArray, IntArray, IntArray]] = []
    pending_count = 0

    def flush(items: list[tuple[Any, FloatArray, IntArray, IntArray]]) -> int:
        """Evaluate the buffered dense outputs in one vectorised call and hand them on."""
        if items:
            states = stepper.evaluate([i[0] for i in items], np.concatenate([i[1] for i in items]))
            sink(
                np.concatenate([i[2] for i in items]), np.concatenate([i[3] for i in items]), states
            )
            items.clear()
        return 0

    while True:
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        over = steps[idx] + rejected[idx] >= max_steps
        if np.any(over):
            for b in idx[over]:
                status[b] = Status.FAILED
                message[b] = f"step limit of {max_steps} reached at t = {t[b]:.6g} s"
                active[b] = False
            continue
        tt = t[idx]
        target = table[idx, k[idx]]
        remaining = target - tt
        exact = tt >= zero_after[idx]
        h[idx] = np.minimum(h[idx], cap_now[idx])
        proposal = h[idx] if fixed_step is None else np.full(idx.size, float(fixed_step))
        landing = exact | (proposal >= remaining * (1.0 - 1e-9))
        size = np.where(landing, remaining, proposal)
        att = stepper.attempt(idx, tt, u[:, idx], size, exact, target)
        if att.failure is not None:
            for b in idx:
                status[b] = Status.FAILED
                message[b] = att.failure
                active[b] = False
            continue
        if att.t_new is not None:  # the stepper controls its own steps
            t_new = att.t_new
            landing = t_new >= target - 1e-12 * np.maximum(np.abs(target), 1.0)
            t_new = np.where(landing, target, t_new)
            size = t_new - tt
            finite = np.all(np.isfinite(att.new), axis=0)
            accept = finite
            blowup = ~finite
            ratio = None
        else:
            assert controller is not None
            ratio = controller.ratio(att.error, att.size, (peak_el[idx], peak_rig[idx]))
            finite = np.isfinite(att.size[0]) & np.isfinite(att.size[1])
            tiny = size <= 1e-14 * np.maximum(np.abs(tt), 1.0)
            forced = exact | tiny | (fixed_step is not None)
            accept = finite & ((ratio <= 1.0) | forced)
            blowup = ~finite & forced
            t_new = np.where(landing, target, tt + size)
        for col in np.flatnonzero(blowup):
            b = idx[col]
            status[b] = Status.DIVERGED
            message[b] = f"the state became non-finite at t = {tt[col]:.6g} s"
            active[b] = False
        rejected[idx[~accept & ~blowup]] += 1
        cols = np.flatnonzero(accept)
        if cols.size:
            cases = idx[cols]
            tn = t_new[cols]
            hi = np.searchsorted(t_out, tn, side="right")
            lo = next_out[cases]
            counts = np.maximum(hi - lo, 0)
            total = int(counts.sum())
            if total:
                pair_cols = np.repeat(cols, counts)
                start = np.cumsum(counts) - counts
                out_idx = np.arange(total) + np.repeat(lo - start, counts)
                offset = np.clip(t_out[out_idx] - tt[pair_cols], 0.0, size[pair_cols])
                pending.append(
                    (stepper.dense_block(att, pair_cols), offset, idx[pair_cols], out_idx)
                )
                pending_count += total
                if pending_count >= flush_at:
                    pending_count = flush(pending)
                next_out[cases] = np.maximum(hi, lo)
            u[:, cases] = att.new[:, cols]
            t[cases] = tn
            steps[cases] += 1
            if controlled:
                peak_el[cases] = np.maximum(peak_el[cases], att.size[0][cols])
                peak_rig[cases] = np.maximum(peak_rig[cases], att.size[1][cols])
                if att.remainder_rate is not None and fixed_step is None:
                    assert controller is not None
                    cap_now[cases] = relaxed_cap(
                        cap[cases], longest, controller.rtol, controller.floor,
                        (peak_el[cases], peak_rig[cases]),
                        (att.size[0][cols], att.size[1][cols]),
                        (att.remainder_rate[0][cols], att.remainder_rate[1][cols]),
                    )  # fmt: skip
            if monitor is not None and limit is not None:
                value = monitor(att.new[:, cols], cases)
                bad = ~np.isfinite(value) | (np.abs(value) > limit[cases])
                guarded = np.zeros_like(bad)
                if guard is not None and guard_limit is not None:
                    guarded = ~bad & (np.abs(guard(att.new[:, cols], cases)) > guard_limit[cases])
                for col in np.flatnonzero(bad | guarded):
                    b = cases[col]
                    status[b] = Status.DIVERGED
                    if guarded[col]:
                        message[b] = guard_message(float(tn[col]))
                    active[b] = False
            landed = cols[landing[cols]]
            if landed.size:
                cases_landed = idx[landed]
                k[cases_landed] += 1
                finished = target[landed] >= t_end
                active[cases_landed[finished]] = False
        if ratio is not None and fixed_step is None:
            assert controller is not None
            current = h[idx]
            new_h = controller.next_step(current, size, controller.factor(ratio), accept, landing)
            h[idx] = np.where(exact, current, new_h)
    flush(pending)
    return Solution(
        status=status,
        message=message,
        t_stop=t,
        reached=next_out,
        steps=steps,
        rejected=rejected,
        seconds=time.perf_counter() - start_clock,
        u_stop=u,
    )


def integrate_states(
    stepper: Any,
    t_out: FloatArray,
    y0: FloatArray,
    yd0: FloatArray,
    *,
    monitor_row: FloatArray,
    limit: float,
    stops: Sequence[float] = (),
    max_steps: int = 2_000_000,
) -> Trajectory:
    """One case of a self-controlled stepper on physical states ``u = [y; ẏ]``.

    ``monitor_row · y`` is the divergence monitor (against ``limit``). Returns the
    :class:`Trajectory` of the outputs reached (``stats``: steps and seconds; the caller adds
    its stepper's own).
    """
    d = y0.size
    store = np.empty((2 * d, t_out.size))

    def sink(cases: IntArray, index: IntArray, states: FloatArray) -> None:
        store[:, index] = states

    row = np.concatenate([monitor_row, np.zeros(d)])

    def monitor(states: FloatArray, cases: IntArray) -> FloatArray:
        return np.asarray(row @ states)

    sol = integrate(
        stepper,
        t_out,
        np.concatenate([y0, yd0])[:, None],
        sink=sink,
        stops=[tuple(stops)],
        monitor=monitor,
        limit=np.array([limit]),
        max_steps=max_steps,
    )
    reached = int(sol.reached[0])
    diverged = sol.status[0] == Status.DIVERGED and sol.u_stop is not None
    return Trajectory(
        t=t_out[:reached].copy(),
        y=store[:d, :reached],
        yd=store[d:, :reached],
        status=sol.status[0],
        message=sol.message[0],
        t_stop=float(sol.t_stop[0]),
        stats={"steps": int(sol.steps[0]), "seconds": sol.seconds},
        y_stop=sol.u_stop[:d, 0].copy() if diverged and sol.u_stop is not None else None,
    )
