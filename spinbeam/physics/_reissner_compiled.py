"""Numba kernels of the geometrically exact beam: residual, tangents and the whole Newton
iteration of one implicit step, for both drives.

Imported only by :mod:`spinbeam.physics.reissner`, and only when numba is installed and the compiled
path is enabled (:func:`spinbeam.solvers.kernel.available`). :func:`velocity_residual` and
:func:`velocity_tangents` compute exactly what
:meth:`spinbeam.physics.reissner.ExactEquations.residual` and ``tangents`` compute with NumPy for
the
elastic rows (θ̇ and θ̈ from the maneuver, or, under the torque drive, from the state);
:func:`_residual` and :func:`_tangents` add the free hub's row and column. :func:`collocation`
is :meth:`spinbeam.solvers.implicit.CollocationStepper._solve`, statement by statement, with
LAPACK's LU from SciPy's Cython interface. ``tests/test_large_deflection.py`` pins the kernels
to the NumPy reference for both drives, and the compiled iteration to the NumPy loop (the same
steps and the same response to rounding). Their point is the per-call cost: the NumPy versions
make some 30 small array calls each, and the implicit stepper calls them 5 to 9 times per step.
The tangents and Newton's matrix are compiled with the solver's floating-point licence
(:data:`spinbeam.solvers._compiled.FAST_MATH`: sums reassociated, so that their quadrature
loops vectorise, twice as fast): they steer Newton's iteration and never enter its answer,
which the residual, compiled without it, decides.
"""

from __future__ import annotations

import ctypes
import functools
import math

import numba
import numpy as np
from numba.extending import get_cython_function_address

from spinbeam.solvers._compiled import FAST_MATH

__all__ = ["COMPILE_SECONDS", "collocation", "lapack", "velocity_residual", "velocity_tangents"]

#: Measured time to compile these kernels from a cold cache (2-core host, s).
COMPILE_SECONDS = 19.0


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


@numba.njit(cache=True, fastmath=FAST_MATH)  # Newton's matrix only
def velocity_tangents(
    bend, skew, trans, dw_map, psi_map, dpsi_map, wq, ea, kga, n, ys, rate, accel, out,
):  # fmt: skip
    """``∂f/∂e − θ̇² M_t + θ̈ S`` per column into ``out`` (S, N, N); ``bend`` is the constant
    ``EI`` block ``∫EI Ψ′Ψ′ᵀ`` (added to the rotation rows and columns).

    The strain-energy Hessian is ``Σ_q Vᵀ_q H_q V_q`` with ``V_q`` the values of the trial
    functions of ``z = (u′, w′, φ)`` at point ``q`` and ``H_q`` the 3 × 3 second derivative
    of the energy density there; it is summed block by block (``H`` symmetric: six blocks,
    the lower ones mirrored), the sum over the points innermost."""
    count = ys.shape[1]
    d = ys.shape[0]
    points = wq.size
    hs = np.empty((6, points))
    tmp = np.empty(points)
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
            hs[0, q] = w * (ea * cs * cs + kga * sn * sn)  # (u′, u′)
            hs[1, q] = w * (ea - kga) * sn * cs  # (u′, w′)
            hs[2, q] = w * (ea * cs * gam + kga * sn * one - n_ax * sn - q_sh * cs)  # (u′, φ)
            hs[3, q] = w * (ea * sn * sn + kga * cs * cs)  # (w′, w′)
            hs[4, q] = w * (ea * sn * gam - kga * cs * one + n_ax * cs - q_sh * sn)  # (w′, φ)
            hs[5, q] = w * (ea * gam * gam + kga * one * one - n_ax * one - q_sh * gam)  # (φ, φ)
        block = 0
        for a in range(3):
            va = dpsi_map if a == 0 else (dw_map if a == 1 else psi_map)
            oa = 2 * n if a == 0 else (0 if a == 1 else n)
            for b in range(a, 3):
                vb = dpsi_map if b == 0 else (dw_map if b == 1 else psi_map)
                ob = 2 * n if b == 0 else (0 if b == 1 else n)
                for k in range(n):
                    for q in range(points):
                        tmp[q] = va[k, q] * hs[block, q]
                    for m in range(n):
                        acc = 0.0
                        for q in range(points):
                            acc += tmp[q] * vb[m, q]
                        k_t[oa + k, ob + m] += acc
                        if a != b:
                            k_t[ob + m, oa + k] += acc
                block += 1


# ---------------------------------------------------------------------- one collocation step
@functools.cache
def lapack() -> tuple[object, object]:
    """LAPACK's ``dgetrf`` and ``dgetrs`` from SciPy's Cython interface as ctypes function
    pointers (the ones SciPy itself calls), to be passed to :func:`collocation`:
    passed as arguments, not read as globals, they leave the kernel cacheable."""
    void = ctypes.c_void_p
    getrf = ctypes.CFUNCTYPE(None, *(void,) * 6)(
        get_cython_function_address("scipy.linalg.cython_lapack", "dgetrf")
    )
    getrs = ctypes.CFUNCTYPE(None, *(void,) * 9)(
        get_cython_function_address("scipy.linalg.cython_lapack", "dgetrs")
    )
    return getrf, getrs


@numba.njit(cache=True)
def _residual(model, free_hub, ys, vs, acc, rate, accel, torque, out):
    """The residual of the stage states (columns) into ``out``: under the velocity drive
    the elastic rows at the maneuver's ``rate``, ``accel``; under the torque drive (a free
    hub, coordinate 0) the elastic rows at the state's θ̇, θ̈ and the hub row
    ``(μ + δ(e)) θ̈ + (c + S e)·ë + 2θ̇ g(e)·ė − M``, ``δ = 2 m₁·e + e·M_t e``,
    ``g = m₁ + M_t e`` (:meth:`spinbeam.physics.reissner.ExactEquations.residual`)."""
    mass, stiff, skew, trans, g0, coupling, dw, psi, dpsi, wq, _bend, ea, kga, n, _m0, mu = model
    if not free_hub:
        velocity_residual(
            mass, stiff, skew, trans, g0, coupling, dw, psi, dpsi, wq, ea, kga, n,
            ys, vs, acc, rate, accel, out,
        )  # fmt: skip
        return
    velocity_residual(
        mass, stiff, skew, trans, g0, coupling, dw, psi, dpsi, wq, ea, kga, n,
        ys[1:], vs[1:], acc[1:], vs[0], acc[0], out[1:],
    )  # fmt: skip
    d = ys.shape[0]
    for s in range(ys.shape[1]):
        theta_dot = vs[0, s]
        theta_ddot = acc[0, s]
        delta = 0.0
        hub = 0.0
        for i in range(1, d):
            se = 0.0
            g = g0[i - 1]
            te = 0.0
            for j in range(1, d):
                se += skew[i - 1, j - 1] * ys[j, s]
                te += trans[i - 1, j - 1] * ys[j, s]
            g += te
            delta += 2.0 * g0[i - 1] * ys[i, s] + ys[i, s] * te
            hub += (coupling[i - 1] + se) * acc[i, s] + 2.0 * theta_dot * g * vs[i, s]
        out[0, s] = (mu + delta) * theta_ddot + hub - torque[s]


@numba.njit(cache=True, fastmath=FAST_MATH)  # Newton's matrix only
def _tangents(model, free_hub, ys, vs, acc, rate, accel, m_j, k_t, c_t):
    """``(M_J, K_T, C_T)`` of every stage, each (s, d, d): the derivatives of
    :func:`_residual` with respect to ``ÿ``, ``y`` and ``ẏ``
    (:meth:`spinbeam.physics.reissner.ExactEquations.tangents`)."""
    mass, _stiff, skew, trans, g0, _c, dw, psi, dpsi, wq, bend, ea, kga, n, _m0, _mu = model
    ns = ys.shape[1]
    d = ys.shape[0]
    if not free_hub:
        velocity_tangents(bend, skew, trans, dw, psi, dpsi, wq, ea, kga, n, ys, rate, accel, k_t)
        for s in range(ns):
            for p in range(d):
                for q in range(d):
                    m_j[s, p, q] = mass[p, q]
                    c_t[s, p, q] = 2.0 * rate[s] * skew[p, q]
        return
    size = d - 1
    elastic = np.empty((ns, size, size))
    velocity_tangents(
        bend, skew, trans, dw, psi, dpsi, wq, ea, kga, n, ys[1:], vs[0], acc[0], elastic
    )
    g = np.empty(size)
    _hub_mass(model, ys, m_j)
    for s in range(ns):
        theta_dot = vs[0, s]
        theta_ddot = acc[0, s]
        gdot = 0.0
        for i in range(size):
            te = 0.0
            s_ee = 0.0
            t_ed = 0.0
            s_ed = 0.0
            for j in range(size):
                te += trans[i, j] * ys[1 + j, s]
                s_ee += skew[i, j] * acc[1 + j, s]
                t_ed += trans[i, j] * vs[1 + j, s]
                s_ed += skew[i, j] * vs[1 + j, s]
            g[i] = g0[i] + te
            gdot += g[i] * vs[1 + i, s]
            # the hub row's dependence on e (the mass matrix's own included)
            k_t[s, 0, 1 + i] = 2.0 * g[i] * theta_ddot - s_ee + 2.0 * theta_dot * t_ed
            c_t[s, 1 + i, 0] = 2.0 * s_ed - 2.0 * theta_dot * g[i]
        k_t[s, 0, 0] = 0.0
        c_t[s, 0, 0] = 2.0 * gdot
        for i in range(size):
            k_t[s, 1 + i, 0] = 0.0
            c_t[s, 0, 1 + i] = 2.0 * theta_dot * g[i]
            for j in range(size):
                k_t[s, 1 + i, 1 + j] = elastic[s, i, j]
                c_t[s, 1 + i, 1 + j] = 2.0 * theta_dot * skew[i, j]


@numba.njit(cache=True)
def _hub_mass(model, ys, m_j):
    """``M_J`` of every column under the torque drive: ``M₀`` with ``δ(e)`` added to the hub
    entry and ``S e`` to the hub row and column."""
    _mass, _stiff, skew, trans, g0, _c, _dw, _psi, _dpsi, _wq, _b, _ea, _kga, _n, m0, _mu = model
    d = ys.shape[0]
    for s in range(ys.shape[1]):
        for p in range(d):
            for q in range(d):
                m_j[s, p, q] = m0[p, q]
        delta = 0.0
        for i in range(d - 1):
            se = 0.0
            te = 0.0
            for j in range(d - 1):
                se += skew[i, j] * ys[1 + j, s]
                te += trans[i, j] * ys[1 + j, s]
            delta += 2.0 * g0[i] * ys[1 + i, s] + ys[1 + i, s] * te
            m_j[s, 0, 1 + i] += se
            m_j[s, 1 + i, 0] += se
        m_j[s, 0, 0] += delta


@numba.njit(cache=True, fastmath=FAST_MATH)  # Newton's matrix only
def _newton_matrix(m_j, k_t, c_t, a, abar, h, jac):
    """``δᵢⱼ M_J(i) + h² āᵢⱼ K_T(i) + h aᵢⱼ C_T(i)``, stage i's tangents in block row i,
    written transposed: the C-ordered ``jac`` is the matrix in LAPACK's column order."""
    ns = a.shape[0]
    d = m_j.shape[1]
    for i in range(ns):
        for j in range(ns):
            hk = h * h * abar[i, j]
            hc = h * a[i, j]
            for p in range(d):
                row = i * d + p
                for q in range(d):
                    v = hk * k_t[i, p, q] + hc * c_t[i, p, q]
                    if i == j:
                        v += m_j[i, p, q]
                    jac[j * d + q, row] = v


@numba.njit(cache=True)
def _factor(getrf, jac, piv, ints):
    """LU factors in place (LAPACK ``dgetrf``); ``False`` when singular or not finite."""
    for v in jac.ravel():
        if not math.isfinite(v):
            return False
    ints[0] = jac.shape[0]
    ints[2] = 0
    size, info = ints[0:].ctypes, ints[2:].ctypes
    getrf(size, size, jac.ctypes, size, piv.ctypes, info)
    return ints[2] == 0


@numba.njit(cache=True)
def _solve(getrs, lu, piv, ints, rhs):
    """``rhs`` overwritten by the solution with the factors of :func:`_factor`."""
    no_transpose = np.array([78], dtype=np.uint8)  # "N"
    ints[0] = lu.shape[0]
    ints[1] = 1
    size = ints[0:].ctypes
    getrs(no_transpose.ctypes, size, ints[1:].ctypes, lu.ctypes, size, piv.ctypes, rhs.ctypes,
          size, ints[2:].ctypes)  # fmt: skip


@numba.njit(cache=True)
def _refresh(model, free_hub, ys, vs, acc, rate, accel, a, abar, h, work, jac, piv, ints, getrf):
    """Newton's matrix at the stages, factored; ``False`` when singular."""
    m_j, k_t, c_t = work
    _tangents(model, free_hub, ys, vs, acc, rate, accel, m_j, k_t, c_t)
    _newton_matrix(m_j, k_t, c_t, a, abar, h, jac)
    return _factor(getrf, jac, piv, ints)


@numba.njit(cache=True)
def _end_acceleration(
    model, free_hub, h, y0, v0, a, abar, rate, accel, torque, stages, inverse, end, getrf, getrs
):  # fmt: skip
    """``ÿ`` at the end of a converged step: ``y₁ = y₀ + h v₀ + h² Σ b̄ⱼAⱼ``,
    ``v₁ = v₀ + h Σ bⱼAⱼ`` (``b``, ``b̄`` the last rows of ``a``, ``ā``: ``c_s = 1``), then
    the solution of ``M_J(y₁) ÿ = −r(t₁, y₁, v₁, 0)`` (the residual is affine in ``ÿ``;
    under the velocity drive ``M_J`` is the constant mass, ``inverse`` its inverse)."""
    d = y0.size
    last = a.shape[0] - 1
    y1 = np.empty((d, 1))
    v1 = np.empty((d, 1))
    zero = np.zeros((d, 1))
    r = np.empty((d, 1))
    for k in range(d):
        sy = 0.0
        sv = 0.0
        for j in range(a.shape[0]):
            sy += stages[k, j] * abar[last, j]
            sv += stages[k, j] * a[last, j]
        y1[k, 0] = y0[k] + h * v0[k] + h * h * sy
        v1[k, 0] = v0[k] + h * sv
    _residual(model, free_hub, y1, v1, zero, rate[last:], accel[last:], torque[last:], r)
    if not free_hub:
        for i in range(d):
            acc = 0.0
            for k in range(d):
                acc -= inverse[i, k] * r[k, 0]
            end[i] = acc
        return
    m_j = np.empty((1, d, d))
    _hub_mass(model, y1, m_j)
    lu = m_j[0]  # symmetric: its own transpose
    piv = np.empty(d, dtype=np.int32)
    ints = np.zeros(4, dtype=np.int32)
    for k in range(d):
        end[k] = -r[k, 0]
    if not _factor(getrf, lu, piv, ints):
        for k in range(d):
            end[k] = math.nan
        return
    _solve(getrs, lu, piv, ints, end)


@numba.njit(cache=True)
def collocation(
    model, free_hub, h, y0, v0, a0, c, a, abar, rate, accel, torque, rows, scale, rtol,
    refresh, stages, counts, inverse, end, getrf, getrs,
):  # fmt: skip
    """Newton's iteration of one collocation step: the loop of
    :meth:`spinbeam.solvers.implicit.CollocationStepper._solve`, statement by statement,
    with :func:`_residual`, :func:`_tangents` and LAPACK's LU (:func:`lapack`). ``model``
    holds the matrices and quadrature (:meth:`spinbeam.physics.reissner.ExactEquations`); ``rate``,
    ``accel`` are the maneuver's at the stages (velocity drive), ``torque`` the hub torque
    there (torque drive). The stage accelerations end in ``stages`` (d, s); ``counts``
    gains the iterations and Newton matrices. ``True`` when it converged; then ``end`` holds
    the acceleration at the step's end (:func:`_end_acceleration`)."""
    d = y0.size
    ns = c.size
    size = ns * d
    ys = np.empty((d, ns))
    vs = np.empty((d, ns))
    resid = np.empty((d, ns))
    work = (np.empty((ns, d, d)), np.empty((ns, d, d)), np.empty((ns, d, d)))
    jac = np.empty((size, size))
    piv = np.empty(size, dtype=np.int32)
    ints = np.zeros(4, dtype=np.int32)  # n, nrhs, info
    rhs = np.empty(size)
    moved = np.empty((d, ns))
    for k in range(d):
        for i in range(ns):
            stages[k, i] = a0[k]
    for k in range(d):
        for i in range(ns):
            yy = y0[k] + v0[k] * c[i] * h
            vv = v0[k]
            for j in range(ns):
                yy += h * h * stages[k, j] * abar[i, j]
                vv += h * stages[k, j] * a[i, j]
            ys[k, i] = yy
            vs[k, i] = vv
    counts[1] += 1
    if not _refresh(model, free_hub, ys, vs, stages, rate, accel, a, abar, h, work, jac, piv,
                    ints, getrf):  # fmt: skip
        return False
    top = 0.0
    for k in range(d):
        top = max(top, abs(y0[k]))
    floor = 1e-13 * max(top, 1e-300)
    last = math.inf
    for _ in range(12):
        counts[0] += 1
        _residual(model, free_hub, ys, vs, stages, rate, accel, torque, resid)
        for i in range(ns):
            for k in range(d):
                rhs[i * d + k] = -resid[k, i]
        _solve(getrs, jac, piv, ints, rhs)
        for j in range(size):
            if not math.isfinite(rhs[j]):
                return False
        change = 0.0
        biggest = 0.0
        for k in range(d):
            for i in range(ns):
                stages[k, i] += rhs[i * d + k]
                mv = 0.0
                dv = 0.0
                for j in range(ns):
                    mv += rhs[j * d + k] * abar[i, j]
                    dv += rhs[j * d + k] * a[i, j]
                mv *= h * h
                moved[k, i] = mv
                ys[k, i] += mv
                vs[k, i] += h * dv
                change = max(change, abs(mv))
                biggest = max(biggest, abs(ys[k, i]))
        worst = 0.0
        for r in range(rows.shape[0]):
            for i in range(ns):
                acc = 0.0
                for k in range(d):
                    acc += rows[r, k] * moved[k, i]
                worst = max(worst, abs(acc) / scale[r])
        if (worst <= 1e-3 * rtol and change <= 1e-9 * biggest) or change <= floor:
            _end_acceleration(model, free_hub, h, y0, v0, a, abar, rate, accel, torque, stages,
                              inverse, end, getrf, getrs)  # fmt: skip
            return True
        ratio = change / last
        if ratio > 2.0 and last < math.inf:
            return False
        if ratio > refresh:
            counts[1] += 1
            if not _refresh(model, free_hub, ys, vs, stages, rate, accel, a, abar, h, work, jac,
                            piv, ints, getrf):  # fmt: skip
                return False
        last = change
    return False
