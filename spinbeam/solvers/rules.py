"""The step-size rules, written once for both implementations of the step.

Plain scalar functions of ``math`` and arithmetic: :mod:`spinbeam.solvers._compiled`
compiles them with numba for its kernel, and the NumPy reference (:mod:`.controller`,
:mod:`.driver`, :mod:`.etd`) applies them case by case (:func:`per_case`). A rule changed
here changes both, with the same rounding.

* :func:`on_ladder`: step sizes are powers of ``2^(1/8)``, so that they repeat and the
  step's coefficients can be cached per size;
* :func:`error_ratio`: the embedded error over the tolerance, relative to the larger of the
  new state's norm and ``floor`` times the peak norm so far (elastic and rigid coordinates
  apart);
* :func:`step_factor` and :func:`next_step`: the controller (a factor ``0.9 r^(-1/(p+1))``
  kept within [0.2, 4], on the ladder; a step that landed on a stop does not shorten the
  next one unless its error asks for it);
* :func:`relaxed_cap`: the step cap while the remainder is negligible
  (:data:`spinbeam.solvers.etd.NEGLIGIBLE_REMAINDER`).

>>> from spinbeam.solvers.rules import on_ladder, step_factor
>>> round(on_ladder(1e-3) / 1e-3, 4), step_factor(0.0), round(step_factor(8.0), 4)
(0.9766, 4.0, 0.45)
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "GROW",
    "LADDER",
    "REJECT",
    "SAFETY",
    "SHRINK",
    "error_ratio",
    "next_step",
    "on_ladder",
    "per_case",
    "relaxed_cap",
    "step_factor",
]

#: The step-size ladder's rung: ``log 2^(1/8)``.
LADDER = math.log(2.0**0.125)
#: The controller's safety factor and its limits on the factor per step.
SAFETY, GROW, SHRINK = 0.9, 4.0, 0.2
#: The most a rejected step's successor may be, as a share of it.
REJECT = 0.9
#: A ratio that stands for a non-finite error.
_NONFINITE = 1e10


def on_ladder(h: float) -> float:
    """``h`` rounded down to a power of ``2^(1/8)``."""
    return math.exp(math.floor(math.log(h) / LADDER) * LADDER)


def error_ratio(
    err_el: float, err_rig: float, new_el: float, new_rig: float,
    pk_el: float, pk_rig: float, rtol: float, floor: float,
) -> float:  # fmt: skip
    """The error over the tolerance (the larger of the elastic and the rigid part; a
    non-finite one becomes a large ratio)."""
    el = err_el / (rtol * max(floor * pk_el, new_el) + 1e-300)
    rig = err_rig / (rtol * max(floor * pk_rig, new_rig) + 1e-300)
    ratio = max(el, rig)
    if not math.isfinite(ratio):
        return _NONFINITE
    return ratio


def step_factor(
    ratio: float, exponent: float = -1.0 / 3.0, safety: float = SAFETY,
    grow: float = GROW, shrink: float = SHRINK,
) -> float:  # fmt: skip
    """The factor on the step size after a step with error ratio ``ratio``
    (``exponent = −1/(p + 1)`` for an error estimate of order ``p``)."""
    if ratio == 0.0:
        return grow
    return min(grow, max(shrink, safety * ratio**exponent))


def next_step(h: float, size: float, factor: float, accept: bool, landing: bool) -> float:
    """The next step size on the ladder after an attempt of ``size`` (the controller had
    proposed ``h``; ``landing``: the attempt was cut short to land on a stop)."""
    if not accept:
        return on_ladder(size * min(factor, REJECT))
    proposed = on_ladder(size * factor)
    if not landing or size >= h:
        return proposed
    if factor < 1.0:
        return min(h, proposed)
    return h


def relaxed_cap(
    hmax: float, longest: float, share: float, rtol: float, floor: float,
    pk_el: float, new_el: float, pk_rig: float, new_rig: float, r_el: float, r_rig: float,
) -> float:  # fmt: skip
    """The step cap after an accepted step: ``hmax``, or longer while the remainder's whole
    contribution over the step (its largest sampled norm ``r`` times the step) stays below
    ``share`` of the tolerance."""
    allowed = longest
    if r_el > 0.0:
        allowed = min(allowed, share * rtol * max(floor * pk_el, new_el) / r_el)
    if r_rig > 0.0:
        allowed = min(allowed, share * rtol * max(floor * pk_rig, new_rig) / r_rig)
    if allowed <= hmax:
        return hmax
    return on_ladder(allowed)


def per_case(rule: Callable[..., float], *args: object) -> NDArray[np.float64]:
    """``rule`` applied case by case: array arguments (one value per case) are walked
    together, scalars are shared. The NumPy reference's form of a rule."""
    arrays = [np.asarray(a) for a in args]
    count = max((a.size for a in arrays if a.ndim), default=1)
    cols = [a.tolist() if a.ndim else [a.item()] * count for a in arrays]
    return np.array([rule(*row) for row in zip(*cols, strict=True)], dtype=float)
