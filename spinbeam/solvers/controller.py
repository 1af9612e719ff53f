"""The step-size controller: accept or reject a step, and choose the next size.

The error of a step is measured in the modal energy norm ``√Σ(ω̂_k² Δx_k² + Δv_k²)``, with
rigid-body and elastic modes in separate groups, against ``rtol`` times the larger of the
solution's current norm and a tenth of its largest norm so far (per group): the error is
controlled relative to the response itself, so a small residual vibration after a large
maneuver is computed as accurately as the maneuver (a tenth of the peak keeps the control
from chasing rounding when the response passes near zero). A step is accepted when the
ratio is at most one; the next
size is ``h · clip(0.9 ratio^(−1/(p+1)), 0.2, 4)`` for an error estimate of order ``p``,
rounded down to a power of ``2^(1/8)`` so that sizes repeat and their coefficients can be
reused. All arrays hold one entry per case. The rules themselves are written once, in
:mod:`spinbeam.solvers.rules`, for this reference and the compiled kernel alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from spinbeam.solvers import rules

__all__ = ["StepController", "on_ladder"]

FloatArray = NDArray[np.float64]


def on_ladder(h: FloatArray) -> FloatArray:
    """``h`` rounded down to a power of ``2^(1/8)`` (:func:`spinbeam.solvers.rules.on_ladder`
    per case)."""
    return rules.per_case(rules.on_ladder, h)


@dataclass(frozen=True)
class StepController:
    """Error-per-step control relative to the peak norm (see the module docstring)."""

    rtol: float = 1e-6
    floor: float = 0.1
    order: int = 2
    safety: float = rules.SAFETY
    grow: float = rules.GROW
    shrink: float = rules.SHRINK

    def ratio(
        self,
        error: tuple[FloatArray, FloatArray],
        size: tuple[FloatArray, FloatArray],
        peak: tuple[FloatArray, FloatArray],
    ) -> FloatArray:
        """Error over tolerance per case (NaN and infinity become a large ratio)."""
        return rules.per_case(
            rules.error_ratio, error[0], error[1], size[0], size[1], peak[0], peak[1],
            self.rtol, self.floor,
        )  # fmt: skip

    def factor(self, ratio: FloatArray) -> FloatArray:
        """The factor on the step size after a step with error ratio ``ratio``."""
        exponent = -1.0 / (self.order + 1)
        return rules.per_case(
            rules.step_factor, ratio, exponent, self.safety, self.grow, self.shrink
        )

    def next_step(
        self, h: FloatArray, size: FloatArray, factor: FloatArray,
        accept: NDArray[np.bool_], landing: NDArray[np.bool_],
    ) -> FloatArray:  # fmt: skip
        """The next step size per case (:func:`spinbeam.solvers.rules.next_step`)."""
        return rules.per_case(rules.next_step, h, size, factor, accept, landing)
