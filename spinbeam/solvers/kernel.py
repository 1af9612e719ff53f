"""The compiled fast path: one case of the small-deflection Ritz model, integrated by the
numba-compiled kernels of :mod:`._compiled`.

The NumPy step, controller and driver (:mod:`.etd`, :mod:`.controller`, :mod:`.driver`) are
the reference: general (batches, any remainder, non-classical damping, sampled forcing,
Radau) and readable. For the common case (one case, the Ritz remainder, classical or no
damping, a maneuver whose forcing is piecewise polynomial) their per-step cost is dominated
by the overhead of many small NumPy calls, so the same algorithm is also compiled. It is used
automatically (numba is a core dependency) when the problem is one it handles; the first use
on a fresh install announces the compilation in one line on stderr (about 20 s, once: numba
caches the kernels); set the environment variable ``SPINBEAM_COMPILED=0`` to use the reference
instead. ``tests/test_kernel.py`` checks that both give the same numbers (to rounding).
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.solvers.driver import Status, guard_message
from spinbeam.solvers.etd import ETDRK4, NEGLIGIBLE_REMAINDER, first_step, max_step
from spinbeam.solvers.problem import CompiledRemainder, ModalProblem

__all__ = [
    "CompiledSolution",
    "announce_compilation",
    "available",
    "integrate_compiled",
    "supports",
]

FloatArray = NDArray[np.float64]
_MAX_DEGREE = 7


def available() -> bool:
    """Whether numba is installed and the compiled path is enabled."""
    if os.environ.get("SPINBEAM_COMPILED", "1").strip() in ("0", "no", "false", "off"):
        return False
    return importlib.util.find_spec("numba") is not None


#: What has been announced as compiling in this process (a module name each).
_ANNOUNCED: set[str] = set()


def cold(kernels: Sequence[Any]) -> bool:
    """Whether calling the numba functions ``kernels`` will compile one of them: it is
    neither compiled in this process nor in numba's cache (a fresh install, a new numba, or
    changed source, or other closure constants such as the kernel's rules digest).
    ``False`` when it cannot be told."""
    for dispatcher in kernels:
        if getattr(dispatcher, "signatures", None):
            continue  # compiled (or loaded) in this process
        try:  # numba's cache index: {} when the cache is missing or stale
            cache = dispatcher._cache
            index = cache._cache_file._load_index()
            codegen = dispatcher.targetctx.codegen()
            # an entry counts only if its key is this function's own (the index keeps the
            # entries of the same source with other closure constants)
            if not any(cache._index_key(key[0], codegen) == key for key in index):
                return True
        except Exception:  # not a cached numba function, or another numba: say nothing
            return False
    return False


def announce_compilation(kernels: Sequence[Any], what: str, seconds: float) -> None:
    """Print one line on stderr, once per process and ``what``, before the entry points
    ``kernels`` compile (see :func:`cold`): ``what`` is compiled, once, in about
    ``seconds``."""
    if what in _ANNOUNCED:
        return
    _ANNOUNCED.add(what)
    if cold(kernels):
        import sys  # start-up

        print(
            f"spinbeam: compiling {what}, once, about {seconds:.0f} s (numba caches them for "
            "later runs)",
            file=sys.stderr,
            flush=True,
        )


#: Measured time to compile the integrator's kernels from a cold cache (2-core host, s).
COMPILE_SECONDS = 15.0


def supports(problem: ModalProblem) -> bool:
    """Whether :func:`integrate_compiled` can integrate ``problem``: one case, no overdamped
    mode, and a remainder and forcing it can call (compiled, or in Python through
    :func:`~spinbeam.solvers._compiled.python_remainder` where they act on the velocities
    only)."""
    if problem.batch != 1:
        return False
    if problem.degree() > _MAX_DEGREE or np.any(problem.zeta >= 1.0):  # overdamped: NumPy
        return False
    return not _in_python(problem) or problem.velocity_remainder


def _in_python(problem: ModalProblem) -> bool:
    """The remainder (with any forcing sampled inside the steps) is called back in Python."""
    if any(f.polynomial is None for f in problem.forcing):
        return True
    return problem.remainder is not None and problem.remainder.compiled() is None


@dataclass
class CompiledSolution:
    """States at the output times reached, and how the case ended."""

    states: FloatArray  # (2N, reached)
    status: Status
    message: str
    t_stop: float
    steps: int
    rejected: int
    seconds: float
    #: the state where a diverged run stopped (the end of its last accepted step), for the
    #: diagnosis of why; ``None`` for a run that did not diverge
    u_stop: FloatArray | None = None
    #: ``states_at(times)``: the states at other sorted output times from ``times[0] = 0``,
    #: from the recorded steps (those reached)
    states_at: Callable[[FloatArray], FloatArray] | None = field(default=None, repr=False)
    #: the start times of the accepted steps (where the steps went: benchmarks/bench_steps.py)
    step_starts: FloatArray | None = field(default=None, repr=False)


#: Rows of the step record a staged problem starts with (it grows fourfold when full).
RECORD_ROWS = 4096


def _grown(record: np.ndarray, capacity: int) -> np.ndarray:
    """``record`` (rows: steps) in an array of ``capacity`` rows, the new rows zero."""
    out = np.zeros((capacity, *record.shape[1:]), dtype=record.dtype)
    out[: record.shape[0]] = record
    return out


def integrate_compiled(
    problem: ModalProblem,
    t_out: FloatArray,
    *,
    rtol: float,
    floor: float = 0.1,
    max_steps: int = 2_000_000,
) -> CompiledSolution:
    """Integrate a one-case problem (see :func:`supports`) over the output times ``t_out``."""
    from spinbeam.solvers import _compiled as k  # optional (numba)

    announce_compilation((k.advance, k.dense), "the integrator's kernels", COMPILE_SECONDS)
    start = time.perf_counter()
    reference = ETDRK4(problem)  # for its error weights, the first step size (and remainder)
    in_python = _in_python(problem)
    n = problem.modes
    t_end = float(t_out[-1])
    omega = np.ascontiguousarray(problem.omega[:, 0])
    zeta = np.ascontiguousarray(problem.zeta[:, 0])
    wel = np.ascontiguousarray(reference.weight_elastic[:, 0])
    wrig = np.ascontiguousarray(reference.weight_rigid[:, 0])
    u0 = np.ascontiguousarray(problem.u0[:, 0])
    known = [f for f in problem.forcing if f.polynomial is not None]  # the rest: the remainder's
    nf = len(known)
    fvec = np.zeros((max(nf, 1), 2 * n))
    width = max((f.polynomial.breaks.shape[1] for f in known if f.polynomial), default=2)
    degree = max(problem.degree(), 0)
    pbreaks = np.full((max(nf, 1), width), np.inf)
    ptable = np.zeros((max(nf, 1), width, degree + 1))
    pdeg = np.zeros(max(nf, 1), dtype=np.int64)
    for i, f in enumerate(known):
        assert f.polynomial is not None
        fvec[i] = f.vectors[:, 0]
        b, tab = f.polynomial.breaks[0], f.polynomial.table[0]
        pbreaks[i, : b.size] = b
        ptable[i, : tab.shape[0], : tab.shape[1]] = tab
        ptable[i, tab.shape[0] :, 0] = tab[-1, 0]
        pdeg[i] = f.polynomial.degree
    if nf == 0:
        nf_used = 0
        fvec, pbreaks, ptable, pdeg = fvec[:0], pbreaks[:0], ptable[:0], pdeg[:0]
    else:
        nf_used = nf
    r = problem.remainder
    cases = np.zeros(1, dtype=np.intp)

    def python_part(t: float, u: FloatArray, g: FloatArray) -> None:
        """The reference's remainder (with the sampled forcing): its velocity part."""
        g[:] = reference.remainder(np.array([t]), u[:, None], cases)[n:, 0]

    caller: contextlib.AbstractContextManager[Any] = contextlib.nullcontext()
    form: CompiledRemainder | None
    if in_python:
        assert problem.velocity_remainder, "integrate_compiled needs supports(problem)"
        caller = python = k.calling_python(python_part)
        key = np.array([python.key], dtype=np.int64)
        form = CompiledRemainder(k.python_remainder, np.zeros(1), key, 1)
    else:
        form = CompiledRemainder.none() if r is None else r.compiled()
    assert form is not None, "integrate_compiled needs supports(problem)"
    function = k.addressed(k.zero_remainder if form.function is None else form.function)
    rdata = (
        np.ascontiguousarray(form.real, dtype=float),
        np.ascontiguousarray(form.ints, dtype=np.int64),
        np.zeros(max(int(form.work), 1)),
    )
    stops = [*sorted({float(x) for x in problem.stops[0] if 0.0 < x < t_end}), t_end]
    stop_array = np.asarray(stops)
    zero_after = float(problem.zero_after[0]) if problem.zero_after is not None else math.inf
    mon = (
        np.ascontiguousarray(problem.monitor[:, 0])
        if problem.monitor is not None
        else np.zeros(2 * n)
    )
    limit = float(problem.limit[0]) if problem.limit is not None else math.inf
    guard = (
        np.ascontiguousarray(problem.guard[:, 0]) if problem.guard is not None else np.zeros(2 * n)
    )
    guard_limit = (
        float(problem.guard_limit[0])
        if problem.guard is not None and problem.guard_limit is not None
        else math.inf
    )
    h0 = float(first_step(reference)[0])
    hmax = float(max_step(reference)[0])
    if not math.isfinite(hmax):
        hmax = max(t_end, 1.0)
    top = max(3, degree + 1)
    longest = max(t_end, 1.0)
    # one record per accepted step: exact problems take one step per stop. A full record is
    # grown fourfold, its rows kept, and the kernel goes on from where it stopped. Only
    # rec_staged needs clearing: the kernels read rec_c and rec_tay only where advance
    # wrote them.
    capacity = len(stops) + 8 if r is None and not in_python else RECORD_ROWS
    rec_t = np.empty(capacity)
    rec_h = np.empty(capacity)
    rec_u = np.empty((capacity, 2 * n))
    rec_staged = np.zeros(capacity, dtype=np.bool_)
    rec_c = np.empty((capacity, 3, 2 * n))
    rec_tay = np.empty((capacity, max(nf_used, 1), 8))
    resume = np.zeros(9)
    u_resume = np.empty(2 * n)
    start_u = u0
    values = {
        "zero_after": zero_after, "limit": limit, "guard_limit": guard_limit, "rtol": rtol,
        "floor": floor, "max_steps": max_steps, "h0": h0, "hmax": hmax, "longest": longest,
        "share": NEGLIGIBLE_REMAINDER, "top": top,
    }  # fmt: skip
    settings = np.array([float(values[name]) for name in k.SETTINGS])
    modes = (omega, zeta, wel, wrig)
    forcing = (
        np.ascontiguousarray(fvec), np.ascontiguousarray(pbreaks),
        np.ascontiguousarray(ptable), np.ascontiguousarray(pdeg, dtype=np.int64),
    )  # fmt: skip
    k.ready()
    advance: Any = k.advance
    while True:
        record = (rec_t, rec_h, rec_u, rec_staged, rec_c, rec_tay)
        with caller:  # a Python remainder's exception is raised here
            code, steps, rejected, t_reached = advance(
                modes,
                start_u,
                forcing,
                function,
                rdata,
                stop_array,
                (mon, guard),
                settings,
                record,
                resume,
                u_resume,
            )
        if code != k.FULL:
            break
        capacity *= 4
        rec_t, rec_h, rec_u, rec_staged, rec_c, rec_tay = (
            _grown(a, capacity) for a in (rec_t, rec_h, rec_u, rec_staged, rec_c, rec_tay)
        )
        start_u = u_resume.copy()
    steps = int(steps)
    ends = rec_t[:steps] + rec_h[:steps]
    if steps:
        ends[-1] = t_reached
    if steps > 1:
        ends[:-1] = rec_t[1:steps]

    def states_at(times: FloatArray) -> FloatArray:
        """The states at the sorted ``times`` (``times[0]`` the start) that the run reached,
        each from the recorded step that ends at or after it."""
        reached = int(np.searchsorted(times, t_reached, side="right"))
        states = np.empty((2 * n, reached))
        states[:, 0] = u0
        if reached > 1:
            inner = times[1:reached]
            index = np.minimum(np.searchsorted(ends, inner, side="left"), steps - 1)
            offset = np.clip(inner - rec_t[index], 0.0, rec_h[index])
            k.dense(
                omega, zeta, fvec, pdeg, top, rec_t, rec_h, rec_u, rec_staged, rec_c, rec_tay,
                index, offset, states, 1,
            )  # fmt: skip
        return states

    states = states_at(t_out)
    status, message = Status.OK, ""
    u_stop = None
    if code in (k.DIVERGED, k.NONFINITE, k.GUARDED):
        status = Status.DIVERGED
        u_stop = u_resume.copy()  # advance leaves the state where it stopped there
        if code == k.NONFINITE:
            message = f"the state became non-finite at t = {t_reached:.6g} s"
        elif code == k.GUARDED:
            message = guard_message(float(t_reached))
    elif code == k.STEP_LIMIT:
        status = Status.FAILED
        message = f"step limit of {max_steps} reached at t = {t_reached:.6g} s"
    return CompiledSolution(
        states=states,
        status=status,
        message=message,
        t_stop=float(t_reached),
        steps=steps,
        rejected=int(rejected),
        seconds=time.perf_counter() - start,
        u_stop=u_stop,
        states_at=states_at if status == Status.OK else None,
        step_starts=rec_t[:steps],  # a view: the record is not reused
    )
