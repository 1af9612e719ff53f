"""The compiled peak search of :mod:`spinbeam.outputs.summary` (numba): one pass over the intervals.

It does what :func:`spinbeam.outputs.summary._interpolated_peak` does for a time window, without the
dozens of small array operations that make the NumPy version cost 0.2 ms a call: intervals
whose interpolant cannot exceed the best sample are skipped by the same bound, the others
are searched on 65 points of the cubic or quintic Hermite interpolant and the best point is
refined by a parabola. ``tests/test_summary.py`` pins the two to each other.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["window_peak"]


@numba.njit(cache=True)
def window_peak(t, y, v, a, quintic, lo, hi):
    """The largest ``|p(t)|`` over [lo, hi] of the Hermite interpolant of (y, v[, a]); NaN if
    the window holds no sample and no interval."""
    n = t.size
    best = -1.0
    for i in range(n):
        if t[i] >= lo and t[i] <= hi:
            value = abs(y[i])
            if value != value:  # NaN
                return value
            if value > best:
                best = value
    if n < 2:
        return best if best >= 0.0 else math.nan
    found = best
    for k in range(n - 1):
        t0, t1 = t[k], t[k + 1]
        if not (t1 > lo and t0 < hi):
            continue
        h = t1 - t0
        if not h > 0.0:
            continue
        y0, y1 = y[k], y[k + 1]
        d0, d1 = v[k] * h, v[k + 1] * h
        q0 = a[k] * h * h if quintic else 0.0
        q1 = a[k + 1] * h * h if quintic else 0.0
        reach = max(abs(y0), abs(y1)) + (4.0 / 27.0) * (abs(d0) + abs(d1))
        if quintic:
            reach += (abs(q0) + abs(q1)) / 54.0
        if reach < found:
            continue
        delta = y1 - y0
        if quintic:
            c2 = 0.5 * q0
            c3 = 10.0 * delta - 6.0 * d0 - 4.0 * d1 - 1.5 * q0 + 0.5 * q1
            c4 = -15.0 * delta + 8.0 * d0 + 7.0 * d1 + 1.5 * q0 - q1
            c5 = 6.0 * delta - 3.0 * d0 - 3.0 * d1 - 0.5 * q0 + 0.5 * q1
        else:
            c2 = 3.0 * delta - 2.0 * d0 - d1
            c3 = d0 + d1 - 2.0 * delta
            c4 = 0.0
            c5 = 0.0
        s_lo = min(max((lo - t0) / h, 0.0), 1.0)
        s_hi = min(max((hi - t0) / h, 0.0), 1.0)
        step = (s_hi - s_lo) / 64.0
        previous2 = -1.0
        previous = -1.0
        for j in range(65):
            s = s_lo + step * j
            p = y0 + s * (d0 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
            value = abs(p)
            if j >= 2 and previous >= previous2 and previous >= value:
                curvature = previous2 - 2.0 * previous + value
                if curvature < 0.0:
                    refined = previous - (value - previous2) ** 2 / (8.0 * curvature)
                    if refined > found:
                        found = refined
            if value > found:
                found = value
            previous2 = previous
            previous = value
    return found if found >= 0.0 else math.nan


def warm() -> None:
    """Compile (or load) the kernel for float arrays."""
    x = np.zeros(3)
    window_peak(x, x, x, x, True, 0.0, 1.0)
