"""Numba kernels of the geometrically exact beam's residual and tangents.

Imported only by :mod:`spinbeam.reissner`, and only when numba is installed and the compiled
path is enabled (:func:`spinbeam.solvers.kernel.available`). They compute exactly what
:meth:`spinbeam.reissner.ExactEquations.residual` and ``tangents`` compute with NumPy (the
same formulas, loop by loop; under the torque drive they give the elastic rows, with θ̇ and θ̈
taken from the state, and the hub row is added in NumPy); ``tests/test_large_deflection.py``
pins the two together for both drives. Their
point is the per-call cost: the NumPy versions make some 30 small array calls each, and the
implicit stepper calls them 5 to 9 times per step.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["velocity_residual", "velocity_tangents"]


@numba.njit(cache=True, inline="always")
def _point(dw_map, psi_map, dpsi_map, n, ys, q, s):
    """u′, w′, φ at quadrature point ``q`` of column ``s``, with sin φ, cos φ and cos φ − 1
    (written without cancellation)."""
    du = 0.0
    dw = 0.0
    phi = 0.0
    for k in range(n):
        du += dpsi_map[k, q] * ys[2 * n + k, s]
        dw += dw_map[k, q] * ys[k, s]
        phi += psi_map[k, q] * ys[n + k, s]
    half = math.sin(0.5 * phi)
    return du, dw, phi, math.sin(phi), math.cos(phi), -2.0 * half * half


@numba.njit(cache=True)
def velocity_residual(
    mass, stiff, skew, trans, g0, coupling, dw_map, psi_map, dpsi_map, wq, ea, kga, n,
    ys, vs, acc, rate, accel, out,
):  # fmt: skip
    """``M ÿ + K y + f_nl + c θ̈ + (S e) θ̈ + 2θ̇ S ė − θ̇² g(e)`` per column, into ``out``."""
    d, count = ys.shape
    points = wq.size
    for s in range(count):
        for i in range(d):
            r = 0.0
            se = 0.0
            sed = 0.0
            mte = 0.0
            for j in range(d):
                r += mass[i, j] * acc[j, s] + stiff[i, j] * ys[j, s]
                se += skew[i, j] * ys[j, s]
                sed += skew[i, j] * vs[j, s]
                mte += trans[i, j] * ys[j, s]
            out[i, s] = (
                r
                + coupling[i] * accel[s]
                + se * accel[s]
                + 2.0 * rate[s] * sed
                - rate[s] * rate[s] * (g0[i] + mte)
            )
        for q in range(points):
            du, dw, phi, sn, cs, cm1 = _point(dw_map, psi_map, dpsi_map, n, ys, q, s)
            eps_nl = du * cm1 + cm1 + dw * sn
            gam_nl = dw * cm1 - du * sn - (sn - phi)
            eps = du + eps_nl
            gam = dw - phi + gam_nl
            n_ax = ea * eps
            q_sh = kga * gam
            w = wq[q]
            axial = w * (ea * eps_nl * cs + ea * du * cm1 - q_sh * sn)
            transverse = w * (n_ax * sn + kga * gam_nl * cs + kga * (dw - phi) * cm1)
            moment = w * (n_ax * gam - q_sh * eps - kga * gam_nl)
            for k in range(n):
                out[2 * n + k, s] += dpsi_map[k, q] * axial
                out[k, s] += dw_map[k, q] * transverse
                out[n + k, s] += psi_map[k, q] * moment


@numba.njit(cache=True)
def velocity_tangents(
    bend, skew, trans, dw_map, psi_map, dpsi_map, wq, ea, kga, n, ys, rate, accel, out,
):  # fmt: skip
    """``∂f/∂e − θ̇² M_t + θ̈ S`` per column into ``out`` (S, N, N); ``bend`` is the constant
    ``EI`` block ``∫EI Ψ′Ψ′ᵀ`` (added to the rotation rows and columns)."""
    count = ys.shape[1]
    d = ys.shape[0]
    points = wq.size
    # z = (u′, w′, φ): the coordinate block of each local variable (φ′ enters via ``bend``)
    offsets = np.array([2 * n, 0, n])
    hm = np.empty((3, 3))
    vals = np.empty((3, n))
    for s in range(count):
        k_t = out[s]
        for i in range(d):
            for j in range(d):
                k_t[i, j] = accel[s] * skew[i, j] - rate[s] * rate[s] * trans[i, j]
        for i in range(n):
            for j in range(n):
                k_t[n + i, n + j] += bend[i, j]
        for q in range(points):
            du, dw, phi, sn, cs, cm1 = _point(dw_map, psi_map, dpsi_map, n, ys, q, s)
            eps = du + du * cm1 + cm1 + dw * sn
            gam = dw - phi + dw * cm1 - du * sn - (sn - phi)
            n_ax = ea * eps
            q_sh = kga * gam
            one = 1.0 + eps
            w = wq[q]
            hm[0, 0] = w * (ea * cs * cs + kga * sn * sn)
            hm[0, 1] = w * (ea - kga) * sn * cs
            hm[0, 2] = w * (ea * cs * gam + kga * sn * one - n_ax * sn - q_sh * cs)
            hm[1, 1] = w * (ea * sn * sn + kga * cs * cs)
            hm[1, 2] = w * (ea * sn * gam - kga * cs * one + n_ax * cs - q_sh * sn)
            hm[2, 2] = w * (ea * gam * gam + kga * one * one - n_ax * one - q_sh * gam)
            hm[1, 0] = hm[0, 1]
            hm[2, 0] = hm[0, 2]
            hm[2, 1] = hm[1, 2]
            for k in range(n):
                vals[0, k] = dpsi_map[k, q]
                vals[1, k] = dw_map[k, q]
                vals[2, k] = psi_map[k, q]
            for a in range(3):
                oa = offsets[a]
                for b in range(3):
                    ob = offsets[b]
                    h = hm[a, b]
                    for k in range(n):
                        left = vals[a, k] * h
                        for m in range(n):
                            k_t[oa + k, ob + m] += left * vals[b, m]
