"""Implicit collocation (Radau IIA) for ``M ÿ = f(t, y, ẏ)``: the stepper of the geometrically
exact variant.

Why not the exponential integrator: its linear part is fixed, and the exact beam's stiff
directions (axial stretch and shear, 10⁴ to 10⁶ rad/s) turn with the sections. At large
rotation the remainder then carries stiffness of the size of ``EA`` and ``κGA`` and an explicit
treatment of it needs steps shorter than the stiff periods. An implicit method does not care:
the three-stage Radau IIA method (order 5, L-stable: the unresolved stiff oscillations are
damped, not carried) takes steps set by the accuracy of the slow response. (Gauss–Legendre,
symplectic but not damping, was tried: its undamped stiff oscillations stall Newton's
iteration.) The price of L-stability is numerical damping of modes the steps do not resolve
(``ωh ≳ 1``); :mod:`spinbeam.physics.reissner` caps the step at an eighth of the first elastic
period.

One step from ``(y₀, v₀)`` solves for the stage accelerations ``Aᵢ``:

    Yᵢ = y₀ + cᵢ h v₀ + h² Σⱼ āᵢⱼ Aⱼ,   Vᵢ = v₀ + h Σⱼ aᵢⱼ Aⱼ,
    Rᵢ = M₀ Aᵢ + K₀ Yᵢ − f(t₀ + cᵢh, Yᵢ, Vᵢ) = 0,

(``a`` the Butcher matrix, ``ā = a²``), by Newton's method with the iteration matrix
``δᵢⱼ M_J + h² āᵢⱼ K_T + h aᵢⱼ C_T`` built from each stage's own tangent (rebuilt whenever an
iteration contracts by less than a factor of ten). Then ``y₁ = y₀ + h v₀ + h² Σ b̄ᵢ Aᵢ``,
``v₁ = v₀ + h Σ bᵢ Aᵢ``.

The error estimate compares ``y₁`` with an embedded formula of lower order that also uses the
acceleration at the step's start, ``ŷ₁ = y₀ + h v₀ + h² (γ̂₀ a₀ + Σ β̂ᵢ Aᵢ)``, measured on the
outputs that matter (the tip deflection, and the hub angle when the hub is free) relative to
``rtol`` times their size. Dense output is the quintic Hermite interpolant in
``(y, v, a)`` at both ends. The stepper controls its own steps (it returns only accepted ones,
like Radau) and runs in the shared driver (:mod:`.driver`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgetrf as _getrf
from scipy.linalg.lapack import dgetrs as _getrs

from spinbeam.solvers.etd import Attempt

__all__ = ["TABLEAUS", "CollocationStepper", "SecondOrderSystem", "Tableau"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Tableau:
    """A collocation method: ``a`` (s × s), ``b``, ``c``; the Nyström weights ``ā = a²`` and
    ``b̄ = bᵀa``; and the embedded displacement formula ``(γ̂₀, β̂)`` (one order lower in
    ``y``, using the acceleration at the step's start) that estimates the error."""

    name: str
    a: FloatArray
    b: FloatArray
    c: FloatArray
    order: int

    @property
    def abar(self) -> FloatArray:
        return self.a @ self.a

    @property
    def bbar(self) -> FloatArray:
        return self.b @ self.a

    def embedded(self) -> tuple[float, FloatArray]:
        s = self.c.size
        g0 = 1.0 / 12.0
        mat = np.vstack([self.c**k for k in range(s)])
        rhs = np.array([1.0 / math.factorial(k + 2) * math.factorial(k) for k in range(s)])
        rhs[0] -= g0
        return g0, np.linalg.solve(mat, rhs)


def _radau3() -> Tableau:
    a = np.array([[5.0 / 12.0, -1.0 / 12.0], [0.75, 0.25]])
    return Tableau("radau iia (3)", a, a[-1].copy(), np.array([1.0 / 3.0, 1.0]), 3)


def _radau5() -> Tableau:
    r6 = math.sqrt(6.0)
    a = np.array(
        [
            [(88 - 7 * r6) / 360, (296 - 169 * r6) / 1800, (-2 + 3 * r6) / 225],
            [(296 + 169 * r6) / 1800, (88 + 7 * r6) / 360, (-2 - 3 * r6) / 225],
            [(16 - r6) / 36, (16 + r6) / 36, 1.0 / 9.0],
        ]
    )
    return Tableau(
        "radau iia (5)", a, a[-1].copy(), np.array([(4 - r6) / 10, (4 + r6) / 10, 1.0]), 5
    )


TABLEAUS = {"radau3": _radau3(), "radau5": _radau5()}
#: rebuild Newton's matrix when an iteration contracts by less than this factor
REFRESH = 0.3
#: The most memory the accepted steps' dense output is kept in (for
#: :meth:`CollocationStepper.states_at`); a longer run keeps none.
KEEP_BYTES = 64 * 2**20


class SecondOrderSystem(Protocol):
    """What :class:`CollocationStepper` integrates: ``M₀ ÿ + K₀ y = f(t, y, ẏ)``.

    A system may also offer ``collocation_step(times, h, y0, v0, a0, tableau, rows, scale,
    rtol, refresh)``: Newton's iteration of :meth:`CollocationStepper._solve` compiled for
    it, returning ``(stages or None, iterations, newton_matrices, end_acceleration)`` (the
    last: ``accelerations`` at the step's end); the stepper then uses it instead of its own
    loop (the exact beam's numba kernel, :mod:`spinbeam.physics._reissner_compiled`).
    """

    mass: FloatArray
    stiffness: FloatArray

    def force(self, t: Any, y: FloatArray, yd: FloatArray) -> FloatArray: ...

    def accelerations(self, t: Any, y: FloatArray, yd: FloatArray) -> FloatArray: ...

    def tangents(
        self, t: FloatArray, y: FloatArray, yd: FloatArray, ydd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]: ...


class CollocationStepper:
    """Self-controlled implicit collocation stepper for one case (module docstring).

    Parameters
    ----------
    system
        The equations (:class:`SecondOrderSystem`).
    rows, floors
        The error is measured on ``rows @ y`` (k × d), relative to ``rtol`` times the larger of
        each output's largest size so far and its ``floor``.
    rtol
        Relative accuracy of those outputs.
    first, longest
        The first step and the longest step (s).
    """

    error_order = 3

    def __init__(
        self,
        system: SecondOrderSystem,
        rows: FloatArray,
        floors: FloatArray,
        *,
        rtol: float,
        first: float,
        longest: float,
        method: str = "radau5",
    ) -> None:
        self.tableau = TABLEAUS[method]
        self._abar, self._bbar = self.tableau.abar, self.tableau.bbar
        self._g0, self._beta = self.tableau.embedded()
        self.system = system
        self.rows = np.atleast_2d(np.asarray(rows, dtype=float))
        self.peaks = np.asarray(floors, dtype=float).copy()
        self.rtol = float(rtol)
        self.h = float(first)
        self.longest = float(longest)
        self.d = int(system.mass.shape[0])
        self.rejected = 0
        self.newton_failures = 0
        self._newton_cap = math.inf
        self.iterations = 0
        self.evaluations = 0
        self.jacobians = 0
        self._accel: tuple[float, FloatArray] | None = None
        #: ÿ at the end of the last step solved, when the system's compiled iteration gives it
        self._end_accel: FloatArray | None = None
        #: the accepted steps: (start, dense-output data), for :meth:`states_at`; ``None``
        #: once they would take more than :data:`KEEP_BYTES`
        self.taken: list[tuple[float, tuple[Any, ...]]] | None = []

    # ------------------------------------------------------------------ one step
    def _acceleration(self, t: float, y: FloatArray, v: FloatArray) -> FloatArray:
        cached = self._accel
        if cached is not None and cached[0] == t:
            return cached[1]
        self.evaluations += 1
        return np.asarray(self.system.accelerations(t, y, v))

    def _jacobian(
        self, h: float, times: FloatArray, ys: FloatArray, vs: FloatArray, stages: FloatArray
    ) -> Any:
        """LU factors of the Newton matrix, with the tangent of each stage in its rows."""
        d, tab = self.d, self.tableau
        ns = tab.c.size
        m_j, k_t, c_t = self.system.tangents(times, ys, vs, stages)
        self.jacobians += 1
        # block (i, j) = δᵢⱼ M_J(i) + h² āᵢⱼ K_T(i) + h aᵢⱼ C_T(i): stage i's tangent in row i
        blocks = (h * h) * self._abar[:, :, None, None] * k_t[:, None]
        blocks = blocks + h * tab.a[:, :, None, None] * c_t[:, None]
        index = np.arange(ns)
        blocks[index, index] += m_j
        jac = blocks.transpose(0, 2, 1, 3).reshape(ns * d, ns * d)
        lu, piv, info = _getrf(jac, overwrite_a=True)  # LAPACK directly: no wrapper checks
        if info != 0:
            raise np.linalg.LinAlgError("singular Newton matrix")
        return lu, piv

    def _solve(
        self, t0: float, h: float, y0: FloatArray, v0: FloatArray, a0: FloatArray
    ) -> tuple[FloatArray, FloatArray] | None:
        """The stage accelerations ``(d, s)`` and stage times, or ``None`` if Newton fails.

        Newton's matrix is rebuilt from the stages' own tangents whenever an iteration
        contracts by less than a factor of five: with stiff constraints (``EA``, ``κGA``)
        the tangent of the step's start is not good enough for the soft directions.
        """
        d = self.d
        sys = self.system
        tab = self.tableau
        ns = tab.c.size
        abar, a, c = self._abar, tab.a, tab.c
        times = t0 + c * h
        scale = self._scale()
        compiled = getattr(sys, "collocation_step", None)
        if compiled is not None:  # the same iteration, compiled (the system's own kernel)
            stages, iterations, jacobians, end = compiled(
                times, h, y0, v0, a0, tab, self.rows, scale, self.rtol, REFRESH
            )
            self.iterations += iterations
            self.jacobians += jacobians
            self.evaluations += ns * iterations
            self._end_accel = end
            return None if stages is None else (stages, times)
        stages = np.repeat(a0[:, None], ns, axis=1)
        base_y = y0[:, None] + np.outer(v0, c * h)
        residual = getattr(sys, "residual", None)
        ys = base_y + (h * h) * stages @ abar.T
        vs = v0[:, None] + h * stages @ a.T
        try:
            lu = self._jacobian(h, times, ys, vs, stages)
        except (ValueError, np.linalg.LinAlgError):
            return None
        floor = 1e-13 * max(float(np.max(np.abs(y0))), 1e-300)
        last = math.inf
        for _ in range(12):
            self.iterations += 1
            self.evaluations += ns
            if residual is not None:
                resid = residual(times, ys, vs, stages)
            else:
                resid = sys.mass @ stages + sys.stiffness @ ys - sys.force(times, ys, vs)
            delta = _getrs(lu[0], lu[1], -resid.T.reshape(-1))[0]
            delta = delta.reshape(ns, d).T
            if not np.all(np.isfinite(delta)):
                return None
            stages = stages + delta
            moved = (h * h) * delta @ abar.T
            ys = ys + moved
            vs = vs + h * delta @ a.T
            change = float(np.max(np.abs(moved)))
            size = float(np.max(np.abs(self.rows @ moved) / scale[:, None]))
            # converged: the outputs have settled far below the tolerance and every coordinate
            # to near rounding (the stiff ones, though small, carry EA and κGA forces)
            if (size <= 1e-3 * self.rtol and change <= 1e-9 * float(np.max(np.abs(ys)))) or (
                change <= floor
            ):
                return stages, times
            rate = change / last
            if rate > 2.0 and last < math.inf:
                return None  # diverging
            if rate > REFRESH:
                try:
                    lu = self._jacobian(h, times, ys, vs, stages)
                except (ValueError, np.linalg.LinAlgError):
                    return None
            last = change
        return None

    def _scale(self) -> FloatArray:
        return np.maximum(self.peaks, 1e-300)

    def attempt(
        self,
        cases: Any,
        t: FloatArray,
        u: FloatArray,
        h: FloatArray,
        exact: Any,
        target: FloatArray,
    ) -> Attempt:
        """One accepted step from ``t`` towards (at most) ``target``."""
        d = self.d
        t0, bound = float(t[0]), float(target[0])
        y0, v0 = u[:d, 0], u[d:, 0]
        a0 = self._acceleration(t0, y0, v0)
        while True:
            step = min(self.h, self.longest, self._newton_cap, bound - t0)
            if step <= 1e-14 * max(abs(t0), 1.0):
                return Attempt.failed(cases, t, h, u, f"step size underflow at t = {t0:.6g} s")
            solved = self._solve(t0, step, y0, v0, a0)
            if solved is None:
                self.rejected += 1
                self.newton_failures += 1
                self.h = 0.25 * step
                self._newton_cap = 0.8 * step  # Newton's reach: grow back slowly
                continue
            stages, _times = solved
            y1 = y0 + step * v0 + (step * step) * (stages @ self._bbar)
            v1 = v0 + step * (stages @ self.tableau.b)
            err_y = (step * step) * (stages @ (self._bbar - self._beta) - self._g0 * a0)
            ratio = float(np.max(np.abs(self.rows @ err_y) / (self.rtol * self._scale())))
            if not np.all(np.isfinite(y1)) or not np.all(np.isfinite(v1)):
                ratio = math.inf
            factor = 0.9 * ratio ** (-1.0 / self.tableau.order) if ratio > 0.0 else 4.0
            if ratio <= 1.0:
                proposed = step * min(4.0, max(0.2, factor))
                if step < self.h * (1.0 - 1e-9):  # a short step that landed on the bound
                    self.h = max(self.h, proposed) if factor >= 1.0 else min(self.h, proposed)
                else:
                    self.h = proposed
                break
            self.rejected += 1
            self.h = step * min(0.9, max(0.2, factor))
        t1 = t0 + step
        self._newton_cap *= 1.02
        a1 = self._end_accel  # from a compiled iteration, or:
        if a1 is None:
            a1 = np.asarray(self.system.accelerations(t1, y1, v1))
        self.evaluations += 1
        self._accel = (t1, a1)
        self.peaks = np.maximum(self.peaks, np.abs(self.rows @ y1))
        new = np.concatenate([y1, v1])[:, None]
        interpolant = (step, y0, v0, a0, y1, v1, a1)
        if self.taken is not None:
            self.taken.append((t0, interpolant))
            if len(self.taken) * 6 * d * 8 > KEEP_BYTES:  # a long run: no resampling
                self.taken = None
        return Attempt.step_taken(cases, t, u, t1, new, interpolant)

    # ------------------------------------------------------------------ dense output
    def dense_block(self, att: Attempt, cols: Any) -> tuple[Any, int]:
        return (att.interpolant, len(cols))

    def evaluate(self, blocks: list[tuple[Any, int]], s: FloatArray) -> FloatArray:
        """States at offsets ``s`` from each block's step start (quintic Hermite)."""
        steps = [b for b, _count in blocks]
        which = np.repeat(np.arange(len(blocks)), [count for _b, count in blocks])
        return _hermite5(s, steps, which)

    def states_at(self, times: FloatArray, t_stop: float) -> FloatArray:
        """``[y; ẏ]`` at the sorted ``times`` (within ``[t₀, t_stop]``) from the steps taken:
        each time from the step that ends at or after it, as the driver's outputs are (a
        step ends where the next begins; the last at ``t_stop``)."""
        if not self.taken:
            raise ValueError("states_at: the steps were not kept (none taken, or too many)")
        starts = np.array([start for start, _ in self.taken])
        ends = np.append(starts[1:], t_stop)
        index = np.minimum(np.searchsorted(ends, times, side="left"), starts.size - 1)
        offset = np.clip(times - starts[index], 0.0, (ends - starts)[index])
        out = _hermite5(offset, [step for _start, step in self.taken], index)
        first = times <= starts[0]  # the initial state itself, as the driver hands it on
        if np.any(first):
            _step, y0, v0 = self.taken[0][1][:3]
            out[:, first] = np.concatenate([y0, v0])[:, None]
        return out


def _hermite5(s: FloatArray, steps: list[tuple[Any, ...]], which: Any) -> FloatArray:
    """``[y; v]`` at offsets ``s`` into the steps ``steps[which]`` (one step per offset), each
    step given by its length and end values ``(h, y0, v0, a0, y1, v1, a1)``."""
    h = np.array([step[0] for step in steps])[which]
    x = np.clip(s / h, 0.0, 1.0)
    ends = np.stack([np.stack(step[1:]) for step in steps])  # (K, 6, d): per step
    x2, x3 = x * x, x * x * x
    x4, x5 = x3 * x, x3 * x2
    basis = np.empty((12, x.size))
    # the six quintic Hermite functions (values), then their derivatives (rates)
    basis[0] = 1 - 10 * x3 + 15 * x4 - 6 * x5
    basis[1] = h * (x - 6 * x3 + 8 * x4 - 3 * x5)
    basis[2] = (0.5 * h * h) * (x2 - 3 * x3 + 3 * x4 - x5)
    basis[3] = 10 * x3 - 15 * x4 + 6 * x5
    basis[4] = h * (-4 * x3 + 7 * x4 - 3 * x5)
    basis[5] = (0.5 * h * h) * (x3 - 2 * x4 + x5)
    basis[6] = (-30 * x2 + 60 * x3 - 30 * x4) / h
    basis[7] = 1 - 18 * x2 + 32 * x3 - 15 * x4
    basis[8] = (0.5 * h) * (2 * x - 9 * x2 + 12 * x3 - 5 * x4)
    basis[9] = -basis[6]
    basis[10] = -12 * x2 + 28 * x3 - 15 * x4
    basis[11] = (0.5 * h) * (3 * x2 - 8 * x3 + 5 * x4)
    d = ends.shape[2]
    out = np.zeros((x.size, 2 * d))  # (P, [y, v]); one end value at a time keeps it small
    for j in range(6):
        at = ends[which, j]
        out[:, :d] += at * basis[j][:, None]
        out[:, d:] += at * basis[6 + j][:, None]
    return np.ascontiguousarray(out.T)
