"""SciPy's Radau IIA as a stepper of the shared driver (one case, physical coordinates).

The first-order state is ``z = [y; ẏ]``; the Jacobian given to SciPy is that of the linear
model, and the solver's Newton iteration absorbs the rest. SciPy controls its own steps: each
attempt is one accepted :meth:`scipy.integrate.Radau.step`, whose dense output gives the
outputs. A new solver starts at every stop time (breakpoints of the forcing).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.solvers.etd import Attempt

__all__ = ["RadauStepper"]

FloatArray = NDArray[np.float64]


class RadauStepper:
    """Self-controlled stepper around ``scipy.integrate.Radau`` (``B = 1``)."""

    error_order = 5

    def __init__(
        self,
        accelerations: Callable[[float, FloatArray, FloatArray], FloatArray],
        mass: FloatArray,
        stiffness: FloatArray,
        damping: FloatArray | None,
        *,
        rtol: float,
        atol: float,
    ) -> None:
        d = mass.shape[0]
        jac = np.zeros((2 * d, 2 * d))
        jac[:d, d:] = np.eye(d)
        jac[d:, :d] = -np.linalg.solve(mass, stiffness)
        if damping is not None:
            jac[d:, d:] = -np.linalg.solve(mass, damping)
        self.jac = jac
        self.d = d
        self.rtol = rtol
        self.atol = atol
        self.accelerations = accelerations
        self.solver: Any = None
        self.evaluations = 0

    def _rhs(self, t: float, z: FloatArray) -> FloatArray:
        self.evaluations += 1
        d = self.d
        return np.concatenate([z[d:], self.accelerations(t, z[:d], z[d:])])

    def attempt(
        self,
        cases: Any,
        t: FloatArray,
        u: FloatArray,
        h: FloatArray,
        exact: Any,
        target: FloatArray,
    ) -> Attempt:
        from scipy.integrate import Radau  # start-up

        t0, bound = float(t[0]), float(target[0])
        s = self.solver
        if s is None or s.t != t0 or s.t_bound != bound:
            s = self.solver = Radau(
                self._rhs, t0, u[:, 0].copy(), bound, rtol=self.rtol, atol=self.atol, jac=self.jac
            )
        message = s.step()
        if s.status == "failed":
            return Attempt.failed(cases, t, h, u, f"Radau failed at t = {t0:.6g} s: {message}")
        return Attempt.step_taken(cases, t, u, s.t, s.y[:, None].copy(), s.dense_output())

    def dense_block(self, att: Attempt, cols: Any) -> tuple[Any, int]:
        return (att.interpolant, len(cols))

    def evaluate(self, blocks: list[tuple[Any, int]], s: FloatArray) -> FloatArray:
        """States at the absolute times ``s`` (offsets are taken from each block's start)."""
        out = []
        start = 0
        for interp, count in blocks:
            times = interp.t_old + s[start : start + count]
            out.append(np.asarray(interp(times)).reshape(2 * self.d, -1))
            start += count
        return np.concatenate(out, axis=1)
