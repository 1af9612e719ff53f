"""The compiled remainder of the small-deflection Ritz equations (numba; imported only when
the compiled integrator runs a case of :class:`~spinbeam.physics.equations.RitzRemainder`).

In modal coordinates ``u = [x; v]`` the remainder is ``r = [0; g]`` with

    g = −θ̇² K_c x                                         (the θ̇² terms)
        − (2θ̇ q + s θ̈) b,   θ̈ = bᵀ(g_a − Λ x − C v) / (1 + s |b|²)   (``full``, free hub)

where ``θ̇ = bᵀv`` under the torque drive (``b`` the hub row of the free-hub modes) or the
prescribed θ̇(t) under the velocity drive, ``s = xᵀA⁻x``, ``q = vᵀA⁻x`` with ``A⁻`` the
deformation-dependent hub inertia in modal coordinates, and ``g_a`` the θ̇² part plus the
applied torque M(t) along ``b`` (the hub row of ``(μ + eᵀAe)θ̈ + 2θ̇eᵀAė + cᵀë = M``).
Where the effective inertia ``1 + s |b|²`` is below its floor
(:data:`spinbeam.physics.equations.HUB_INERTIA_FLOOR`) the remainder is NaN: the equations
are undefined there, and the run stops as diverged.

The solver calls :func:`remainder` through the signature
:data:`spinbeam.solvers._compiled.REMAINDER` with the data :func:`pack` lays out: it knows
nothing of what the numbers mean.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from spinbeam.solvers._compiled import FAST_MATH

__all__ = ["pack", "remainder"]

FloatArray = NDArray[np.float64]

#: ``ints`` layout: the number of modes, three flags, then (start in ``real``, breaks, rows,
#: columns) of the θ̇(t) table and of the M(t) table.
_N, _FREE, _RATE, _FULL, _RATE_TABLE, _TORQUE_TABLE, _INTS = 0, 1, 2, 3, 4, 8, 12


def pack(
    *,
    free_hub: bool,
    has_rate: bool,
    full: bool,
    kc: FloatArray,
    ainv: FloatArray,
    lam2: FloatArray,
    hub: FloatArray,
    hub_norm: float,
    cdiag: FloatArray,
    floor: float,
    rate: tuple[FloatArray, FloatArray],
    torque: tuple[FloatArray, FloatArray],
) -> tuple[FloatArray, NDArray[np.int64]]:
    """The remainder's data as :func:`remainder` reads them: ``(real, ints)``.

    Parameters
    ----------
    free_hub, has_rate, full
        Torque drive (θ̇ from the state); the θ̇² terms act; the deformation-dependent hub
        inertia acts.
    kc, ainv
        (N, N): the modal ``K_c`` and ``A⁻``.
    lam2, hub, cdiag
        (N,): the modal ω², the hub row ``b``, the modal damping's diagonal.
    hub_norm
        ``|b|²``.
    floor
        The smallest effective hub inertia ``1 + s |b|²`` the equations hold for.
    rate, torque
        θ̇(t) and M(t) as piecewise-polynomial ``(breaks, table)`` (rows: the pieces, then
        the tail; ``inf`` breaks: none).
    """
    n = int(lam2.size)
    (rb, rt), (qb, qt) = rate, torque
    parts = (kc, ainv, lam2, hub, [hub_norm], cdiag, [floor])
    head = [np.ravel(np.asarray(a, dtype=float)) for a in parts]
    size = sum(a.size for a in head)
    ints = np.zeros(_INTS, dtype=np.int64)
    ints[:4] = n, free_hub, has_rate, full
    ints[_RATE_TABLE : _RATE_TABLE + 4] = size, rb.size, *rt.shape
    ints[_TORQUE_TABLE : _TORQUE_TABLE + 4] = size + rb.size + rt.size, qb.size, *qt.shape
    tables = [np.ravel(np.asarray(a, dtype=float)) for a in (rb, rt, qb, qt)]
    real = np.concatenate([*head, *tables])
    return np.ascontiguousarray(real), ints


@numba.njit(cache=True)
def _value(real, ints, which, t):
    """A piecewise polynomial's value at ``t`` (as the solver's own evaluation does it): its
    breaks and table (rows: the pieces, then the tail) lie flat in ``real`` where
    ``ints[which:which + 4]`` say."""
    at, breaks, rows, cols = ints[which], ints[which + 1], ints[which + 2], ints[which + 3]
    k = np.searchsorted(real[at : at + breaks], t, side="right") - 1  # last break <= t
    k = min(max(k, 0), rows - 1)
    x = 0.0
    if k < breaks - 1 and math.isfinite(real[at + k]):
        x = t - real[at + k]
    table = at + breaks + k * cols
    acc = 0.0
    for d in range(cols - 1, -1, -1):
        acc = acc * x + real[table + d]
    return acc


@numba.njit(cache=True, fastmath=FAST_MATH)  # typed as REMAINDER when the kernel calls it
def remainder(t, u, g, real, ints, work):
    """The v-part of the remainder into ``g`` (the x-part is zero): module docstring."""
    n = ints[_N]
    for k in range(n):
        g[k] = 0.0
    free_hub, has_rate, full = ints[_FREE] != 0, ints[_RATE] != 0, ints[_FULL] != 0
    if not has_rate and not full:
        return
    kc, ainv = 0, n * n
    lam2, hub = 2 * n * n, 2 * n * n + n
    hub_norm = real[2 * n * n + 2 * n]
    cdiag = 2 * n * n + 2 * n + 1
    floor = real[2 * n * n + 3 * n + 1]
    if free_hub:
        rate = 0.0
        for k in range(n):
            rate += real[hub + k] * u[n + k]
    else:
        rate = _value(real, ints, _RATE_TABLE, t)
    r2 = rate * rate
    if has_rate:
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += real[kc + i * n + j] * u[j]
            g[i] = -r2 * acc
    if full and free_hub:
        s = 0.0
        q = 0.0
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += real[ainv + i * n + j] * u[j]
            s += u[i] * acc
            q += u[n + i] * acc
        torque = _value(real, ints, _TORQUE_TABLE, t)
        num = 0.0
        for k in range(n):
            b = real[hub + k]
            total = g[k] + (torque - 2.0 * rate * q) * b
            num += b * (total - real[lam2 + k] * u[k] - real[cdiag + k] * u[n + k])
        margin = 1.0 + s * hub_norm  # the effective hub inertia over the undeformed one
        accel = num / margin if margin >= floor else math.nan
        for k in range(n):
            g[k] -= (2.0 * rate * q + s * accel) * real[hub + k]
