"""Time integration in parts, as SciPy's ``OdeSolver`` and diffrax split theirs.

==================  ============================================================================
:mod:`.phi`         the linear part, given by complex eigenvalues: φ-functions of oscillator blocks
:mod:`.linear`      undamped modes + modal damping → oscillator blocks (and, if needed, a transform)
:mod:`.problem`     what is integrated: a batch of modal problems (linear part, known forcing,
                    remainder)
:mod:`.etd`         the step: ETDRK4 with exact polynomial forcing, error estimate, dense output
:mod:`.controller`  the step-size controller
:mod:`.radau`       SciPy Radau as a stepper (for cross-checks)
:mod:`.implicit`    implicit Radau IIA collocation for ``M ÿ = f`` (the geometrically exact beam)
:mod:`.driver`      the driver shared by both: stop times, output, divergence monitor, status
==================  ============================================================================
"""

from __future__ import annotations

from spinbeam.solvers.controller import StepController
from spinbeam.solvers.driver import (
    GUARD_PREFIX,
    Solution,
    Status,
    Trajectory,
    integrate,
    integrate_states,
    row_monitor,
)
from spinbeam.solvers.etd import ETDRK4, MAX_STEP_PERIODS, first_step, max_step
from spinbeam.solvers.problem import KnownForcing, ModalProblem
from spinbeam.solvers.radau import RadauStepper

__all__ = [
    "ETDRK4",
    "GUARD_PREFIX",
    "MAX_STEP_PERIODS",
    "KnownForcing",
    "ModalProblem",
    "RadauStepper",
    "Solution",
    "Status",
    "StepController",
    "Trajectory",
    "first_step",
    "integrate",
    "integrate_states",
    "max_step",
    "row_monitor",
]
