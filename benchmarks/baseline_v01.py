"""The v0.1 integrator, kept as the benchmarks' baseline ("the current integrator" of the
issue that replaced it): adaptive ETDRK4 in the modes of the linear model, with every step
shortened to land on each output time and the forcing sampled at the stages.

This is the code of ``spinbeam/integrate.py`` at commit efa84d8 (``integrate_etd`` and the
φ-function helpers it needs, unchanged), fed by today's equations through
:func:`modal_force`. It is used only by ``bench_paper.py`` and ``bench_sweep.py``, so that the
speed-up is measured against it in the same run.
"""

# ruff: noqa
# mypy: ignore-errors
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray


__all__ = ["IntegrationOutput", "Monitor", "integrate_etd", "integrate_radau"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Monitor:
    """Stop when ``|row · y|`` exceeds ``limit`` (or the state is not finite)."""

    row: FloatArray
    limit: float


@dataclass
class IntegrationOutput:
    """States at the output times reached, and how the integration ended.

    ``status`` is ``"ok"``, ``"diverged"`` (the monitor tripped at ``t_stop``) or
    ``"failed"`` (step limit or solver failure; ``message`` says why).
    """

    t: FloatArray
    y: FloatArray  # (D, T)
    yd: FloatArray  # (D, T)
    status: str = "ok"
    message: str = ""
    t_stop: float | None = None
    stats: dict[str, Any] = field(default_factory=dict)


# ---------------------------------------------------------------------------- φ-functions
_SERIES = 20  # Taylor terms of φ_3 for |ω h| < 1: the remainder is below 1e-21


def _phis(y: FloatArray) -> list[NDArray[np.complex128]]:
    """``φ_0..φ_3`` at ``z = i y`` (elementwise), without cancellation for small ``y``.

    For ``|y| < 1``: φ_3 by its Taylor series, then the backward recurrence
    ``φ_{k−1} = 1/(k−1)! + z φ_k``; otherwise ``φ_0 = e^z`` and the forward recurrence
    ``φ_k = (φ_{k−1} − 1/(k−1)!)/z``.
    """
    z = 1j * y
    small = np.abs(y) < 1.0
    out = [np.empty(y.shape, dtype=complex) for _ in range(4)]
    if np.any(small):
        zs = z[small]
        phi = np.full(zs.shape, 1.0 / math.factorial(3 + _SERIES), dtype=complex)
        for m in range(_SERIES - 1, -1, -1):
            phi = 1.0 / math.factorial(3 + m) + zs * phi
        out[3][small] = phi
        for k in (3, 2, 1):
            phi = 1.0 / math.factorial(k - 1) + zs * phi
            out[k - 1][small] = phi
    big = ~small
    if np.any(big):
        zb = z[big]
        phi = np.exp(zb)
        out[0][big] = phi
        for k in (1, 2, 3):
            phi = (phi - 1.0 / math.factorial(k - 1)) / zb
            out[k][big] = phi
    return out


@dataclass(frozen=True)
class _Coefficients:
    """Everything one ETDRK4 step of size ``h`` needs, for the packed state ``[x; v]``.

    A block function ``F(hA)`` of the oscillator ``A = [[0, 1], [−ω², 0]]`` acts on
    ``[x; v]`` as ``[Re F·x + (h Im F/y)·v; −ω²(h Im F/y)·x + Re F·v]`` with ``y = ωh``, and
    on a forcing ``[0; g]`` as ``[h (Im F/y) g; Re F g]``.
    """

    half_same: FloatArray  # E(h/2) acting on [x; v]: same-position factors
    half_cross: FloatArray  # ... and factors on the swapped [v; x]
    full_same: FloatArray
    full_cross: FloatArray
    a: FloatArray  # (h/2) φ1(hA/2) on [0; g]
    f1: FloatArray  # h f_j(hA) on [0; g] (ETDRK4 weights)
    f2: FloatArray
    f3: FloatArray
    l1: FloatArray  # the embedded 2nd-order weights
    l2: FloatArray


def _coefficients(omega: FloatArray, h: float) -> _Coefficients:
    w2 = omega * omega

    def parts(
        phi: NDArray[np.complex128], y: FloatArray, hh: float
    ) -> tuple[FloatArray, FloatArray]:
        # Re φ(iy) and hh·Im φ(iy)/y (the limit hh·φ'(0) at y = 0 is handled by _phis).
        safe = np.where(y == 0.0, 1.0, y)
        im_over_y = np.where(y == 0.0, 0.0, phi.imag / safe)
        return phi.real, hh * im_over_y

    def propagator(
        hh: float, phi0: NDArray[np.complex128], y: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        c, s = parts(phi0, y, hh)
        s = np.where(y == 0.0, hh, s)  # sin(ωh)/ω → h
        return np.concatenate([c, c]), np.concatenate([s, -w2 * s])

    yh, yf = omega * 0.5 * h, omega * h
    ph, pf = _phis(yh), _phis(yf)
    half_same, half_cross = propagator(0.5 * h, ph[0], yh)
    full_same, full_cross = propagator(h, pf[0], yf)

    def forcing(
        phi: NDArray[np.complex128], y: FloatArray, hh: float, lead: float, zero_limit: float
    ) -> FloatArray:
        # lead · F(hh A) [0; g] = lead · [hh (Im F / y) g; Re F g]
        c, s = parts(phi, y, hh)
        s = np.where(y == 0.0, hh * zero_limit, s)
        return lead * np.concatenate([s, c])

    # φ_j'(0) = 1/(j+1)!  gives the y → 0 limit of Im φ_j(iy)/y
    d1, d2, d3 = 1.0 / 2.0, 1.0 / 6.0, 1.0 / 24.0
    return _Coefficients(
        half_same=half_same,
        half_cross=half_cross,
        full_same=full_same,
        full_cross=full_cross,
        a=forcing(ph[1], yh, 0.5 * h, 0.5 * h, d1),
        f1=forcing(pf[1] - 3 * pf[2] + 4 * pf[3], yf, h, h, d1 - 3 * d2 + 4 * d3),
        f2=forcing(pf[2] - 2 * pf[3], yf, h, h, d2 - 2 * d3),
        f3=forcing(4 * pf[3] - pf[2], yf, h, h, 4 * d3 - d2),
        l1=forcing(pf[1] - pf[2], yf, h, h, d1 - d2),
        l2=forcing(pf[2], yf, h, h, d2),
    )


class _CoefficientCache:
    """Coefficients per step size; keys are rounded to 12 digits so that steps that differ
    only by rounding (landing on an output time) share one entry."""

    def __init__(self, omega: FloatArray, size: int = 64) -> None:
        self.omega = omega
        self.size = size
        self.store: dict[float, _Coefficients] = {}
        self.misses = 0

    def __call__(self, h: float) -> _Coefficients:
        coef = self.store.get(h)
        if coef is not None:
            return coef
        key = float(f"{h:.12e}")
        coef = self.store.get(key)
        if coef is None:
            self.misses += 1
            coef = _coefficients(self.omega, key)
        if len(self.store) >= self.size:
            self.store.pop(next(iter(self.store)))
        self.store[h] = self.store[key] = coef
        return coef


_LADDER = 2.0**0.125  # adaptive steps are powers of this factor (cache-friendly)


def _on_ladder(h: float) -> float:
    return _LADDER ** math.floor(math.log(h) / math.log(_LADDER))


# ---------------------------------------------------------------------------- ETD driver
def _stop_times(t_out: FloatArray, breakpoints: tuple[float, ...]) -> FloatArray:
    t_end = float(t_out[-1])
    extra = [b for b in breakpoints if 0.0 < b < t_end]
    times = np.union1d(t_out, np.asarray(extra, dtype=float))
    return times[times > 0.0]


def integrate_etd(
    modes: Modes,
    force: ModalForce,
    y0: FloatArray,
    yd0: FloatArray,
    t_out: FloatArray,
    *,
    rtol: float = 1e-6,
    breakpoints: tuple[float, ...] = (),
    monitor: Monitor | None = None,
    max_steps: int = 2_000_000,
    step: float | None = None,
) -> IntegrationOutput:
    """Integrate with adaptive ETDRK4 in the modal coordinates of ``modes``.

    Parameters
    ----------
    modes
        Mass-normalised modes of the linear model ``(M₀, K₀)``.
    force
        ``g(t, x, v)``: the remainder in modal coordinates.
    y0, yd0
        Initial physical state.
    t_out
        Increasing output times, starting at the initial time.
    rtol
        Error per step relative to the largest solution norm seen so far.
    breakpoints
        Times where the forcing is not smooth; steps end on them.
    monitor
        Divergence check applied after every accepted step.
    max_steps
        Step budget.
    step
        Fixed step size without error control (for convergence studies); steps still end
        on output times and breakpoints.
    """
    start = time.perf_counter()
    omega = modes.omega
    nm = omega.size
    rigid = modes.rigid
    elastic = ~rigid
    omega_ref = float(np.min(omega[elastic])) if np.any(elastic) else 1.0
    weight = np.where(rigid, omega_ref, np.maximum(omega, omega_ref))
    weight2 = np.concatenate([weight * weight, np.ones(nm)])
    group_el = np.concatenate([elastic, elastic])
    weight_el = np.where(group_el, weight2, 0.0)
    weight_rig = np.where(group_el, 0.0, weight2)
    has_rigid = bool(np.any(rigid))
    swap = np.concatenate([np.arange(nm, 2 * nm), np.arange(nm)])
    phi = modes.vectors
    u = np.concatenate([modes.to_modal(y0), modes.to_modal(yd0)])
    monitor_row = None if monitor is None else phi.T @ monitor.row
    limit = math.inf if monitor is None else monitor.limit

    out_u = np.empty((2 * nm, t_out.size))
    out_u[:, 0] = u
    stops = _stop_times(t_out, breakpoints)
    is_output = np.isin(stops, t_out)
    coefficients = _CoefficientCache(omega)

    def norms(du: FloatArray) -> tuple[float, float]:
        e = du * du
        rig = math.sqrt(float(weight_rig @ e)) if has_rigid else 0.0
        return math.sqrt(float(weight_el @ e)), rig

    def g2(t: float, state: FloatArray) -> FloatArray:
        g = force(t, state[:nm], state[nm:])
        return np.concatenate([g, g])

    t = float(t_out[0])
    h = _on_ladder(0.02 / omega_ref) if step is None else float(step)
    peak_el, peak_rig = norms(u)
    steps = rejected = 0
    status, message, t_stop = "ok", "", None
    k_out = 1
    for target, output in zip(stops, is_output, strict=True):
        while t < target:
            if steps + rejected >= max_steps:
                status = "failed"
                message = f"step limit of {max_steps} reached at t = {t:.6g} s"
                break
            remaining = target - t
            landing = h >= remaining * (1.0 - 1e-9)
            size = remaining if landing else h
            co = coefficients(size)
            gu = g2(t, u)
            half = co.half_same * u + co.half_cross * u[swap]
            a = half + co.a * gu
            ga = g2(t + 0.5 * size, a)
            b = half + co.a * ga
            gb = g2(t + 0.5 * size, b)
            c = co.half_same * a + co.half_cross * a[swap] + co.a * (2.0 * gb - gu)
            gc = g2(t + size, c)
            full = co.full_same * u + co.full_cross * u[swap]
            new = full + co.f1 * gu + co.f2 * (2.0 * (ga + gb)) + co.f3 * gc
            low = full + co.l1 * gu + co.l2 * gc
            err_el, err_rig = norms(new - low)
            new_el, new_rig = norms(new)
            ratio = max(
                err_el / (rtol * max(peak_el, new_el) + 1e-300),
                err_rig / (rtol * max(peak_rig, new_rig) + 1e-300),
            )
            if not math.isfinite(new_el + new_rig):
                if size <= 1e-12 * max(abs(t), 1.0) or step is not None:
                    status, t_stop = "diverged", t  # the state itself blows up
                    message = f"the state became non-finite at t = {t:.6g} s"
                    break
                rejected += 1
                h = _on_ladder(size * 0.2)
                continue
            if not math.isfinite(ratio):
                ratio = 1e10
            if ratio <= 1.0 or step is not None or size <= 1e-14 * max(abs(t), 1.0):
                t = float(target) if landing else t + size
                u = new
                peak_el, peak_rig = max(peak_el, new_el), max(peak_rig, new_rig)
                steps += 1
                if step is None:
                    grow = 4.0 if ratio == 0.0 else max(0.2, min(4.0, 0.9 * ratio ** (-1 / 3)))
                    if not landing or size >= h:
                        h = _on_ladder(size * grow)
                    elif grow < 1.0:  # a step shortened to land on a stop time
                        h = min(h, _on_ladder(size * grow))
                if monitor_row is not None:
                    value = float(monitor_row @ u[:nm])
                    if not math.isfinite(value) or abs(value) > limit:
                        status, t_stop = "diverged", t
                        break
            else:
                rejected += 1
                h = _on_ladder(size * max(0.2, 0.9 * ratio ** (-1.0 / 3.0)))
        if status != "ok":
            break
        if output:
            out_u[:, k_out] = u
            k_out += 1
    y = phi @ out_u[:nm, :k_out]
    yd = phi @ out_u[nm:, :k_out]
    stats = {
        "method": "etd",
        "steps": steps,
        "rejected": rejected,
        "force_evaluations": 4 * (steps + rejected),
        "coefficient_sets": coefficients.misses,
        "modes": int(nm),
        "highest_frequency": float(np.max(omega)),
        "seconds": time.perf_counter() - start,
    }
    return IntegrationOutput(
        t=t_out[:k_out].copy(),
        y=y,
        yd=yd,
        status=status,
        message=message,
        t_stop=t_stop,
        stats=stats,
    )


def modal_force(eom):
    """``g(t, x, v)``, the v0.1 modal remainder, from today's equations: the known forcing
    (the maneuver's θ̈ or torque, sampled) plus the remainder's velocity part."""
    problem, modes, osc = eom.modal_problem(eom.case.simulation.t_end)
    n = modes.vectors.shape[1]
    vector = problem.forcing[0].vectors[n:, 0]
    maneuver, mu = eom.maneuver, eom.mu
    remainder = problem.data["ritz_remainder"]
    active = remainder.active
    cases = np.array([0])
    if eom.free_hub:

        def scalar(t):
            return maneuver.torque_at(t, mu)

    else:

        def scalar(t):
            return maneuver.at(t)[2]

    def force(t, x, v):
        g = scalar(t) * vector
        if active:
            u = np.concatenate([x, v])[:, None]
            g = g + remainder.evaluate(np.array([t]), u, cases)[n:, 0]
        return g

    return modes, force


def run(case):
    """The tip deflection of ``case`` by the v0.1 integrator (and its statistics)."""
    from spinbeam.core.registry import VARIANTS

    eom = VARIANTS.get(case.model.variant).equations(case)
    modes, force = modal_force(eom)
    y0, yd0 = eom.initial_state()
    t = case.simulation.output_times()
    row = eom.output_row(eom.matrices.rows["tip_deflection"])
    out = integrate_etd(
        modes,
        force,
        y0,
        yd0,
        t,
        rtol=case.simulation.rtol,
        breakpoints=case.maneuver.breakpoints,
        monitor=Monitor(row=row, limit=case.simulation.divergence_limit * case.beam.length),
    )
    return row @ out.y, out.stats
