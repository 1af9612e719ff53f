"""Trial functions from the closed-form non-rotating modes of the clamped beam with its tip body."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from spinbeam.core.registry import FAMILIES
from spinbeam.discretisation.basis.base import FloatArray, Problem, TrialFunctions
from spinbeam.discretisation.closed_form import ClosedFormModes, clamped_modes

__all__ = ["ExactModeFunctions"]


class ExactModeFunctions(TrialFunctions):
    """``W_k``, ``Ψ_k``: deflection and rotation of the k-th exact clamped mode.

    With independent coordinates ``p`` and ``q`` (``docs/model.md``) the first ``n`` exact
    modes lie in the trial space, so the Ritz model reproduces the first ``n`` non-rotating
    frequencies exactly (and for the shear-rigid beam, where ``ψ = w'``, the same holds with
    ``W`` alone).
    """

    name = "modes"

    def __init__(self, n: int, problem: Problem) -> None:
        super().__init__(n, problem.shear)
        self.modes: ClosedFormModes = clamped_modes(
            problem.beam, problem.tip, n, shear=problem.shear, rotary_inertia=problem.rotary_inertia
        )
        self.length = problem.beam.length

    def _scaled(self, values: FloatArray) -> FloatArray:
        # d/dξ = L d/dx
        scale = self.length ** np.arange(values.shape[0])
        return values * scale[:, None, None]

    def w(self, xi: ArrayLike, order: int) -> FloatArray:
        x = np.atleast_1d(np.asarray(xi, dtype=float)) * self.length
        return self._scaled(self.modes.w(x, order))

    def psi(self, xi: ArrayLike, order: int) -> FloatArray:
        x = np.atleast_1d(np.asarray(xi, dtype=float)) * self.length
        # scale ψ by L so that both families are dimensionless and of similar size
        return self._scaled(self.modes.psi(x, order)) * self.length


FAMILIES.register("modes", ExactModeFunctions)
