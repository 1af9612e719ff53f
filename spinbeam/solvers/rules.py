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
  (:data:`spinbeam.solvers.etd.NEGLIGIBLE_REMAINDER`);
* :func:`etdrk4_weights` and :func:`dense_stages`: the scheme itself, its weights on the
  stages' remainders and its dense output's coefficients (plain arithmetic: they apply to
  numbers and to arrays alike).

>>> from spinbeam.solvers.rules import on_ladder, step_factor
>>> round(on_ladder(1e-3) / 1e-3, 4), step_factor(0.0), round(step_factor(8.0), 4)
(0.9766, 4.0, 0.45)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "GROW",
    "LADDER",
    "REJECT",
    "SAFETY",
    "SHRINK",
    "dense_stages",
    "error_ratio",
    "etdrk4_weights",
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


def etdrk4_weights(p1: Any, p2: Any, p3: Any) -> tuple[Any, Any, Any, Any]:
    """ETDRK4's weights from ``φ₁, φ₂, φ₃`` (of the whole step): on ``r_u``, on
    ``r_a + r_b`` (in the step and in the error), on ``r_c``, and the error's on
    ``r_u + r_c``::

        u⁺ − E u − Q = h [(φ₁ − 3φ₂ + 4φ₃) r_u + (2φ₂ − 4φ₃)(r_a + r_b) + (4φ₃ − φ₂) r_c]
        error        = h [(4φ₃ − 2φ₂)(r_u + r_c) + (2φ₂ − 4φ₃)(r_a + r_b)]
    """
    return p1 - 3.0 * p2 + 4.0 * p3, 2.0 * p2 - 4.0 * p3, 4.0 * p3 - p2, 4.0 * p3 - 2.0 * p2


def dense_stages(r_u: Any, r_ab: Any, r_c: Any) -> tuple[Any, Any]:
    """The dense output's ``c₁, c₂`` (``c₀ = r_u``): the quadratic in ``θ = s/h`` through
    ``r_u``, ``(r_a + r_b)/2`` and ``r_c`` is ``c₀ + θ c₁ + θ² c₂``, with ``r_ab = r_a + r_b``."""
    return -3.0 * r_u + 2.0 * r_ab - r_c, 2.0 * r_u - 2.0 * r_ab + 2.0 * r_c


def per_case(rule: Callable[..., float], *args: object) -> NDArray[np.float64]:
    """``rule`` applied case by case: array arguments (one value per case) are walked
    together, scalars are shared. The NumPy reference's form of a rule."""
    arrays = [np.asarray(a) for a in args]
    count = max((a.size for a in arrays if a.ndim), default=1)
    cols = [a.tolist() if a.ndim else [a.item()] * count for a in arrays]
    return np.array([rule(*row) for row in zip(*cols, strict=True)], dtype=float)
