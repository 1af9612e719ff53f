"""Numba-compiled kernels of the fast path (imported only by :mod:`spinbeam.solvers.kernel`).

They implement, for one case, exactly what the NumPy reference does (:mod:`.etd`,
:mod:`.controller`, :mod:`.driver`): the ETDRK4 step with exact polynomial forcing and its
embedded error estimate, the local error control on the step-size ladder, stops, the
divergence monitor, and the dense output. The step's rules (the ladder, the error ratio,
the controller's factor and next size, the relaxed cap, ETDRK4's weights and the dense
output's coefficients) are not copied: they are :mod:`.rules`' functions, which the
reference applies too, compiled here. The remainder is the physics side's compiled
function of signature :data:`REMAINDER`, called with its own data
(:class:`~spinbeam.solvers.problem.CompiledRemainder`): nothing here knows what it computes;
one without a compiled form is called back in Python (:func:`python_remainder`).
``tests/test_kernel.py`` pins the two to agree.

:func:`advance` takes its arguments packed (the oscillators, the forcing, the remainder, the
settings, the step record); :func:`ready` compiles it once for :data:`ADVANCE` and loads it
from numba's cache afterwards (a function argument must be typed as a first-class function
for the kernel to be cached).
"""

from __future__ import annotations

import hashlib
import math
import types

import numba
import numpy as np
from numba import types as nt

from spinbeam.solvers import rules

_SMALL = 1.5
_TERMS = 26
#: ``|sλ|`` below which the dense output takes φ_j from a Taylor series; above it from
#: ``e^{sλ}`` upwards, which there loses at most a few units in the 14th digit of φ₃ (the
#: outputs are not fed back into the steps, which use :data:`_SMALL`).
_DENSE_SMALL = 0.5
#: Step lengths whose ``e^{−λh}`` the dense output keeps (the ladder's sizes repeat).
_BACK_SLOTS = 16

OK, DIVERGED, NONFINITE, STEP_LIMIT, GUARDED, FULL = 0, 1, 2, 3, 4, 9

#: Floating-point licence for the inner loops (sums may be reassociated and multiply-adds
#: fused, so that LLVM vectorises them); no assumption about NaN or infinity, which the
#: divergence checks rely on.
_FAST = {"reassoc", "contract"}
#: The same licence, for the physics side's compiled remainders.
FAST_MATH = _FAST

_F1, _F2, _F3 = nt.float64[::1], nt.float64[:, ::1], nt.float64[:, :, ::1]
_I1 = nt.int64[::1]
#: A compiled remainder: ``remainder(t, u, g, real, ints, work)`` writes the velocity part
#: ``g`` (N,) of ``r = [0; g]`` at time ``t`` and state ``u`` (2N,), from its data ``real``
#: and ``ints`` and a scratch array ``work``.
REMAINDER = nt.void(nt.float64, _F1, _F1, _F1, _I1, _F1)
#: :func:`advance`'s signature (its argument groups are described there).
ADVANCE = nt.Tuple((nt.int64, nt.int64, nt.int64, nt.float64))(
    nt.UniTuple(_F1, 4),  # modes: ω, ζ and the error weights (elastic, rigid)
    _F1,  # u0
    nt.Tuple((_F2, _F2, _F3, _I1)),  # forcing: vectors, breaks, tables, degrees
    nt.FunctionType(REMAINDER),  # the remainder
    nt.Tuple((_F1, _I1, _F1)),  # its data: real, ints, work
    _F1,  # stops (the last is t_end)
    nt.UniTuple(_F1, 2),  # the monitor and guard rows
    _F1,  # settings (SETTINGS)
    nt.Tuple((_F1, _F1, _F2, nt.boolean[::1], _F3, _F3)),  # record: t, h, u, staged, c, tay
    _F1,  # resume
    _F1,  # u_resume
)
#: The order of :func:`advance`'s ``settings``.
SETTINGS = (
    "zero_after", "limit", "guard_limit", "rtol", "floor", "max_steps", "h0", "hmax",
    "longest", "share", "top",
)  # fmt: skip


def _compile_rules(names):
    """The rules of :mod:`.rules` (shared with the NumPy reference), compiled; a
    rule that calls another sees its compiled form (the names in dependency order)."""
    done = {}
    for name in names:
        f = getattr(rules, name)
        scope = {**f.__globals__, **done}
        done[name] = numba.njit(cache=True)(
            types.FunctionType(f.__code__, scope, name, f.__defaults__)
        )
    return done


_RULES = _compile_rules(
    ("on_ladder", "error_ratio", "step_factor", "next_step", "relaxed_cap", "etdrk4_weights",
     "dense_stages")
)  # fmt: skip
_on_ladder = _RULES["on_ladder"]
_error_ratio = _RULES["error_ratio"]
_step_factor = _RULES["step_factor"]
_next_step = _RULES["next_step"]
_relaxed_cap = _RULES["relaxed_cap"]
_etdrk4_weights = _RULES["etdrk4_weights"]
_dense_stages = _RULES["dense_stages"]


@numba.njit(cache=True)
def _factorials(n):
    out = np.empty(n)
    f = 1.0
    for k in range(n):
        out[k] = f
        f *= k + 1
    return out


@numba.njit(cache=True)
def _phis(z, top, fact, out):
    """φ_0(z) … φ_top(z) into out[0..top]."""
    if abs(z) < _SMALL:
        phi = complex(1.0 / fact[top + _TERMS])
        for m in range(_TERMS - 1, -1, -1):
            phi = 1.0 / fact[top + m] + z * phi
        out[top] = phi
        for j in range(top, 0, -1):
            phi = 1.0 / fact[j - 1] + z * phi
            out[j - 1] = phi
    else:
        phi = np.exp(z)
        out[0] = phi
        for j in range(1, top + 1):
            phi = (phi - 1.0 / fact[j - 1]) / z
            out[j] = phi


@numba.njit(cache=True)
def _blocks(lam, s, top, fact, co, work):
    """co[j, k, 0] = a_j, co[j, k, 1] = b_j s for φ_j(sA) of every mode k."""
    n = lam.size
    for k in range(n):
        z = s * lam[k]
        _phis(z, top, fact, work)
        im = z.imag
        for j in range(top + 1):
            f = work[j]
            if im == 0.0:
                b = 1.0 / fact[j + 1]
            else:
                b = f.imag / im
            bs = b * s
            co[j, k, 0] = f.real - bs * lam[k].real
            co[j, k, 1] = bs


@numba.njit(cache=True, fastmath=_FAST)
def _apply(co, j, w2, c2, w, out, scale):
    """out += scale · φ_j(sA) w (w packed [x; v])."""
    n = w2.size
    for k in range(n):
        a = co[j, k, 0]
        bs = co[j, k, 1]
        x = w[k]
        v = w[n + k]
        out[k] += scale * (a * x + bs * v)
        out[n + k] += scale * (-bs * w2[k] * x + (a - c2[k] * bs) * v)


@numba.njit(cache=True, fastmath=_FAST)
def _apply_v(co, j, c2, g, out, scale):
    """out += scale · φ_j(sA) [0; g] (a remainder acts on the velocities only)."""
    n = c2.size
    for k in range(n):
        bs = co[j, k, 1]
        out[k] += scale * (bs * g[k])
        out[n + k] += scale * ((co[j, k, 0] - c2[k] * bs) * g[k])


@numba.njit(cache=True, fastmath=_FAST)
def _forcing_vectors(co, w2, c2, fvec, pdeg, out):
    """out[f, m] = φ_{m+1}(sA) fvec_f for every forcing f and Taylor term m: fixed per step
    size, so made once per cached size."""
    n = w2.size
    for f in range(fvec.shape[0]):
        for m in range(pdeg[f] + 1):
            for k in range(n):
                x = fvec[f, k]
                v = fvec[f, n + k]
                a = co[m + 1, k, 0]
                bs = co[m + 1, k, 1]
                out[f, m, k] = a * x + bs * v
                out[f, m, n + k] = -bs * w2[k] * x + (a - c2[k] * bs) * v


@numba.njit(cache=True, fastmath=_FAST)
def _apply_forcing(vectors, tay, pdeg, size, out, acc):
    """out += Q = Σ_f Σ_m tay[f, m] size^(m+1) φ_{m+1}(sA) fvec_f, with the vectors of
    :func:`_forcing_vectors`."""
    d = out.size
    for f in range(pdeg.size):  # (the cache keeps a row even without forcing)
        for i in range(d):
            acc[i] = 0.0
        power = size
        for m in range(pdeg[f] + 1):
            c = tay[f, m] * power
            power *= size
            if c != 0.0:
                for i in range(d):
                    acc[i] += c * vectors[f, m, i]
        for i in range(d):
            out[i] += acc[i]


@numba.njit  # not cached on its own: it calls a rule (see advance)
def _combine(co, c2, comb):
    """The step's final weights on [0; g], as (bs, a − c2 bs) per mode:
    comb[0] = φ₁ − 3φ₂ + 4φ₃ (on r_u), comb[1] = 2φ₂ − 4φ₃ (on r_a + r_b, in the step and
    in the error), comb[2] = 4φ₃ − φ₂ (on r_c), comb[3] = 4φ₃ − 2φ₂ (error, on r_u + r_c)."""
    n = c2.size
    for q in range(2):  # 0: a, 1: bs (linear in φ_j)
        for k in range(n):
            w = _etdrk4_weights(co[1, k, q], co[2, k, q], co[3, k, q])
            comb[0, k, q] = w[0]
            comb[1, k, q] = w[1]
            comb[2, k, q] = w[2]
            comb[3, k, q] = w[3]
    for c in range(4):
        for k in range(n):
            comb[c, k, 0] = comb[c, k, 0] - c2[k] * comb[c, k, 1]


@numba.njit(cache=True)
def _poly(breaks, table, t, order, out):
    """Derivatives 0..order of a piecewise polynomial (rows: pieces then the tail)."""
    rows = table.shape[0]
    k = np.searchsorted(breaks, t, side="right") - 1
    if k < 0:
        k = 0
    if k > rows - 1:
        k = rows - 1
    x = 0.0
    if k < breaks.size - 1 and math.isfinite(breaks[k]):
        x = t - breaks[k]
    width = table.shape[1]
    for m in range(order + 1):
        acc = 0.0
        if m < width:
            for d in range(width - 1, m - 1, -1):
                perm = 1.0
                for q in range(m):
                    perm *= d - q
                acc = acc * x + table[k, d] * perm
        out[m] = acc


@numba.njit(cache=True, fastmath=_FAST)
def _norms(d, wel, wrig):
    el = 0.0
    rig = 0.0
    for i in range(d.size):
        sq = d[i] * d[i]
        el += wel[i] * sq
        rig += wrig[i] * sq
    return math.sqrt(el), math.sqrt(rig)


@numba.njit(cache=True)
def _remainder_rate(gu, ga, gb, gc, n, wel, wrig):
    """The largest norms (elastic, rigid) of the remainder ``[0; g]`` at a step's samples:
    ``r_u``, the midpoint mean ``(r_a + r_b)/2`` and ``r_c`` (the dense output's values)."""
    top_el = 0.0
    top_rig = 0.0
    for which in range(3):
        el = 0.0
        rig = 0.0
        for i in range(n):
            if which == 0:
                v = gu[i]
            elif which == 1:
                v = 0.5 * (ga[i] + gb[i])
            else:
                v = gc[i]
            sq = v * v
            el += wel[n + i] * sq
            rig += wrig[n + i] * sq
        top_el = max(top_el, math.sqrt(el))
        top_rig = max(top_rig, math.sqrt(rig))
    return top_el, top_rig


@numba.njit(cache=True)
def _lookup(cache_h, cache_n, h):
    for c in range(cache_n[0]):
        if cache_h[c] == h:
            return c
    return -1


@numba.njit  # cached as advance, whose key holds the rules' digest
def _advance(modes, u0, forcing, remainder, rdata, stops, rows, settings, record, resume, u_resume):
    """Integrate one case from 0 through ``stops`` (the last is t_end); record every
    accepted step. Returns (status, steps, rejected, t reached).

    When the record is full (status FULL) the state before the step that did not fit goes
    to ``resume`` (t, h, the two peak norms, steps, rejected, the next stop, 1 and the step
    cap then in force) and
    ``u_resume``; called again with these (``u0 = u_resume``) and a larger record holding
    the rows so far, it goes on exactly as if the record had been large enough. ``resume``
    all zeros is a fresh start. A run that stops early (non-finite, past the divergence
    limit, or guarded) leaves the state where it stopped in ``u_resume``."""
    omega, zeta, wel, wrig = modes
    fvec, pbreaks, ptable, pdeg = forcing
    rreal, rints, rwork = rdata
    mon, guard = rows
    rec_t, rec_h, rec_u, rec_staged, rec_c, rec_tay = record
    zero_after, limit, guard_limit = settings[0], settings[1], settings[2]
    rtol, floor, max_steps, h0 = settings[3], settings[4], int(settings[5]), settings[6]
    hmax, longest, share, top = settings[7], settings[8], settings[9], int(settings[10])
    n = omega.size
    d = 2 * n
    nf = fvec.shape[0]
    fact = _factorials(top + _TERMS + 3)
    lam = np.empty(n, np.complex128)
    w2 = omega * omega
    c2 = 2.0 * zeta * omega
    for k in range(n):
        lam[k] = complex(-zeta[k] * omega[k], omega[k] * math.sqrt(1.0 - zeta[k] * zeta[k]))
    work = np.empty(top + 1, np.complex128)
    cap_cache = 48
    cache_h = np.empty(cap_cache)
    cache_half = np.empty((cap_cache, top + 1, n, 2))
    cache_full = np.empty((cap_cache, top + 1, n, 2))
    cache_comb = np.empty((cap_cache, 4, n, 2))
    width = max(top, 1)
    cache_fhalf = np.empty((cap_cache, max(nf, 1), width, d))  # read where written
    cache_ffull = np.empty((cap_cache, max(nf, 1), width, d))
    forcing_sum = np.zeros(d)
    cache_n = np.zeros(1, np.int64)
    cache_next = 0
    u = u0.copy()
    hmax = _on_ladder(hmax)
    cap_now = hmax
    if resume[7] != 0.0:
        cap_now = resume[8]
    if resume[7] == 0.0:  # a fresh start at t = 0 from u0
        t = 0.0
        h = _on_ladder(min(h0, hmax))
        pk_el, pk_rig = _norms(u, wel, wrig)
        steps = 0
        rejected = 0
        istop = 0
    else:  # where a full record stopped: u0 is the state there
        t = resume[0]
        h = resume[1]
        pk_el = resume[2]
        pk_rig = resume[3]
        steps = int(resume[4])
        rejected = int(resume[5])
        istop = int(resume[6])
    nstops = stops.size
    t_end = stops[nstops - 1]
    tay = np.zeros((nf, 8))
    tay_mid = np.zeros((nf, 8))
    tmp1 = np.zeros(8)
    gu = np.zeros(n)
    ga = np.zeros(n)
    gb = np.zeros(n)
    gc = np.zeros(n)
    g = np.zeros(n)
    full_u = np.zeros(d)
    half_u = np.zeros(d)
    a = np.zeros(d)
    b = np.zeros(d)
    c = np.zeros(d)
    new = np.zeros(d)
    err = np.zeros(d)
    while True:
        if steps + rejected >= max_steps:
            return STEP_LIMIT, steps, rejected, t
        target = stops[istop]
        remaining = target - t
        exact = t >= zero_after
        if h > cap_now:
            h = cap_now
        landing = exact or h >= remaining * (1.0 - 1e-9)
        size = remaining if landing else h
        # coefficients (cached per size)
        slot = _lookup(cache_h, cache_n, size)
        if slot < 0:
            slot = cache_next
            cache_next = (cache_next + 1) % cap_cache
            if cache_n[0] < cap_cache:
                cache_n[0] += 1
            cache_h[slot] = size
            _blocks(lam, 0.5 * size, top, fact, cache_half[slot], work)
            _blocks(lam, size, top, fact, cache_full[slot], work)
            _combine(cache_full[slot], c2, cache_comb[slot])
            _forcing_vectors(cache_half[slot], w2, c2, fvec, pdeg, cache_fhalf[slot])
            _forcing_vectors(cache_full[slot], w2, c2, fvec, pdeg, cache_ffull[slot])
        half = cache_half[slot]
        fullc = cache_full[slot]
        comb = cache_comb[slot]
        fhalf = cache_fhalf[slot]
        ffull = cache_ffull[slot]
        for f in range(nf):
            _poly(pbreaks[f], ptable[f], t, pdeg[f], tmp1)
            for m in range(pdeg[f] + 1):
                tay[f, m] = tmp1[m]
        # E(h) u + Q(t, h)
        for i in range(d):
            full_u[i] = 0.0
        _apply(fullc, 0, w2, c2, u, full_u, 1.0)
        _apply_forcing(ffull, tay, pdeg, size, full_u, forcing_sum)
        staged = not exact
        if staged:
            hh = 0.5 * size
            tm = t + hh
            for i in range(d):
                half_u[i] = 0.0
            _apply(half, 0, w2, c2, u, half_u, 1.0)
            _apply_forcing(fhalf, tay, pdeg, hh, half_u, forcing_sum)
            # the stages (the remainder acts on the velocities only: r = [0; g])
            remainder(t, u, gu, rreal, rints, rwork)
            for i in range(d):
                a[i] = half_u[i]
            _apply_v(half, 1, c2, gu, a, hh)
            remainder(tm, a, ga, rreal, rints, rwork)
            for i in range(d):
                b[i] = half_u[i]
            _apply_v(half, 1, c2, ga, b, hh)
            remainder(tm, b, gb, rreal, rints, rwork)
            for f in range(nf):
                _poly(pbreaks[f], ptable[f], tm, pdeg[f], tmp1)
                for m in range(pdeg[f] + 1):
                    tay_mid[f, m] = tmp1[m]
            for i in range(d):
                c[i] = 0.0
            for i in range(n):
                g[i] = 2.0 * gb[i] - gu[i]
            _apply(half, 0, w2, c2, a, c, 1.0)
            _apply_forcing(fhalf, tay_mid, pdeg, hh, c, forcing_sum)
            _apply_v(half, 1, c2, g, c, hh)
            remainder(t + size, c, gc, rreal, rints, rwork)
            # u⁺ = E(h)u + Q + h[(φ₁ − 3φ₂ + 4φ₃) r_u + (2φ₂ − 4φ₃)(r_a + r_b) + (4φ₃ − φ₂) r_c]
            # error = h[(4φ₃ − 2φ₂)(r_u + r_c) + (2φ₂ − 4φ₃)(r_a + r_b)]
            for k in range(n):
                g_ab = ga[k] + gb[k]
                g_uc = gu[k] + gc[k]
                new[k] = full_u[k] + size * (
                    comb[0, k, 1] * gu[k] + comb[1, k, 1] * g_ab + comb[2, k, 1] * gc[k]
                )
                new[n + k] = full_u[n + k] + size * (
                    comb[0, k, 0] * gu[k] + comb[1, k, 0] * g_ab + comb[2, k, 0] * gc[k]
                )
                err[k] = size * (comb[3, k, 1] * g_uc + comb[1, k, 1] * g_ab)
                err[n + k] = size * (comb[3, k, 0] * g_uc + comb[1, k, 0] * g_ab)
            err_el, err_rig = _norms(err, wel, wrig)
        else:
            for i in range(d):
                new[i] = full_u[i]
            err_el = 0.0
            err_rig = 0.0
        new_el, new_rig = _norms(new, wel, wrig)
        finite = math.isfinite(new_el) and math.isfinite(new_rig)
        tiny = size <= 1e-14 * max(abs(t), 1.0)
        forced = exact or tiny
        if finite:
            ratio = _error_ratio(err_el, err_rig, new_el, new_rig, pk_el, pk_rig, rtol, floor)
        else:
            ratio = 1e10
        if not finite and forced:
            for i in range(d):  # the last finite state, for the diagnosis
                u_resume[i] = u[i]
            return NONFINITE, steps, rejected, t
        accept = finite and (ratio <= 1.0 or forced)
        if accept:
            if steps >= rec_t.size:  # the state before this step, to go on from
                resume[0] = t
                resume[1] = h
                resume[2] = pk_el
                resume[3] = pk_rig
                resume[4] = steps
                resume[5] = rejected
                resume[6] = istop
                resume[7] = 1.0
                resume[8] = cap_now
                for i in range(d):
                    u_resume[i] = u[i]
                return FULL, steps, rejected, t
            rec_t[steps] = t
            rec_h[steps] = size
            rec_staged[steps] = staged
            for i in range(d):
                rec_u[steps, i] = u[i]
            if staged:
                for i in range(n):
                    rec_c[steps, 0, i] = 0.0
                    rec_c[steps, 1, i] = 0.0
                    rec_c[steps, 2, i] = 0.0
                    ab = ga[i] + gb[i]
                    rec_c[steps, 0, n + i] = gu[i]
                    s1, s2 = _dense_stages(gu[i], ab, gc[i])
                    rec_c[steps, 1, n + i] = s1
                    rec_c[steps, 2, n + i] = s2
            for f in range(nf):
                for m in range(pdeg[f] + 1):
                    rec_tay[steps, f, m] = tay[f, m]
            steps += 1
            t = target if landing else t + size
            for i in range(d):
                u[i] = new[i]
            pk_el = max(pk_el, new_el)
            pk_rig = max(pk_rig, new_rig)
            if staged:
                r_el, r_rig = _remainder_rate(gu, ga, gb, gc, n, wel, wrig)
                cap_now = _relaxed_cap(
                    hmax, longest, share, rtol, floor, pk_el, new_el, pk_rig, new_rig, r_el, r_rig
                )
            value = 0.0
            rate = 0.0
            for i in range(d):
                value += mon[i] * u[i]
                rate += guard[i] * u[i]
            past = not math.isfinite(value) or abs(value) > limit
            if past or abs(rate) > guard_limit:
                for i in range(d):  # where it stopped, for the diagnosis
                    u_resume[i] = u[i]
                return (DIVERGED if past else GUARDED), steps, rejected, t
            if landing:
                istop += 1
                if target >= t_end:
                    return OK, steps, rejected, t
        else:
            rejected += 1
        if not exact:
            h = _next_step(h, size, _step_factor(ratio), accept, landing)


def rules_digest():
    """The SHA-256 of :mod:`.rules`' source. numba's cache checks only the file of the
    function it caches, and the rules are compiled into the kernel from another file: the
    digest, a closure constant of :func:`advance`, is part of its cache's key, so a change of
    the rules compiles the kernel anew instead of loading one with the old rules."""
    with open(rules.__file__, "rb") as source:
        return hashlib.sha256(source.read()).hexdigest()


def _keyed(digest):
    @numba.njit(cache=True)
    def advance(modes, u0, forcing, remainder, rdata, stops, rows, settings, record, resume,
                u_resume):  # fmt: skip
        digest  # noqa: B018 (in the cache's key, see rules_digest)
        return _advance(
            modes, u0, forcing, remainder, rdata, stops, rows, settings, record, resume, u_resume
        )

    advance.__doc__ = _advance.__doc__
    return advance


#: :func:`_advance` behind its cache key (:func:`rules_digest`): the kernel's entry point.
advance = _keyed(rules_digest())
_ADVANCE = advance  # the dispatcher itself (a test may wrap the module's name)


def ready() -> None:
    """Compile :func:`advance` for :data:`ADVANCE` (or load it from numba's cache), once;
    further types are refused rather than compiled, so that a remainder function is always
    passed as a first-class function, which keeps the kernel cacheable."""
    if not _ADVANCE.signatures:
        _ADVANCE.compile(ADVANCE)
        _ADVANCE.disable_compile()


class _Addressed(nt.WrapperAddressProtocol):
    """A remainder function as :func:`advance` takes it: its compiled wrapper's address for
    :data:`REMAINDER`, looked up once (numba looks a dispatcher's up on every call)."""

    def __init__(self, dispatcher):
        dispatcher.compile(REMAINDER)
        result = dispatcher.get_compile_result(REMAINDER)
        name = result.fndesc.llvm_cfunc_wrapper_name
        self._address = result.library.get_pointer_to_function(name)
        self._dispatcher = dispatcher  # keeps the compiled code alive

    def __wrapper_address__(self):
        return self._address

    def signature(self):
        return REMAINDER


_ADDRESSED = {}


def addressed(dispatcher):
    """The remainder function ``dispatcher`` (of signature :data:`REMAINDER`) by its
    address, made once per function."""
    out = _ADDRESSED.get(dispatcher)
    if out is None:
        out = _ADDRESSED[dispatcher] = _Addressed(dispatcher)
    return out


@numba.njit(cache=True)  # typed as REMAINDER when advance calls it
def zero_remainder(t, u, g, real, ints, work):
    """The remainder of a problem without one (never called: such problems take exact
    steps)."""
    for k in range(g.size):
        g[k] = 0.0


#: The Python remainders :func:`python_remainder` calls, by key (``ints[0]``): each
#: ``f(t, u, g)`` writes ``g`` in place. Registered for one run (:func:`calling_python`).
PYTHON_REMAINDERS = {}


def _call_python(key, t, u, g):
    """Call the Python remainder ``key``. An exception cannot cross the compiled call back
    into the kernel: the first is kept (with :func:`calling_python`) and the remainder made
    non-finite from then on, which stops the run; the caller raises it."""
    entry = PYTHON_REMAINDERS[key]
    if entry[1] is None:
        try:
            entry[0](t, u, g)
            return
        except BaseException as exc:
            entry[1] = exc
    g[:] = np.nan


@numba.njit(cache=True)  # typed as REMAINDER when advance calls it
def python_remainder(t, u, g, real, ints, work):
    """A remainder written in Python, called back from the kernel (object mode, about 15 µs
    a call): the function registered in :data:`PYTHON_REMAINDERS` under ``ints[0]``."""
    key = ints[0]
    with numba.objmode():
        _call_python(key, t, u, g)


class calling_python:
    """Register ``function(t, u, g)`` for :func:`python_remainder` for the ``with`` block
    (``.key`` is its ``ints[0]``); on leaving, an exception it raised is raised."""

    def __init__(self, function):
        self.key = id(self)
        self._entry = [function, None]

    def __enter__(self):
        PYTHON_REMAINDERS[self.key] = self._entry
        return self

    def __exit__(self, *exc_info):
        PYTHON_REMAINDERS.pop(self.key, None)
        raised = self._entry[1]
        if raised is not None and exc_info[0] is None:
            raise raised
        return False


@numba.njit(cache=True)
def _taylor_radii(top, fact):
    """radii[m]: the largest ``|z|`` for which m Taylor terms give φ_top to 1e-17 relative."""
    radii = np.empty(_TERMS + 1)
    radii[0] = 0.0
    for m in range(1, _TERMS + 1):
        radii[m] = (1e-17 * fact[top + m] / fact[top]) ** (1.0 / m)
    return radii


@numba.njit(cache=True)
def _phis_short(z, top, terms, inv_fact, out):
    """φ_0(z) … φ_top(z) by a Taylor series of ``terms`` terms (``|z|`` below
    :data:`_DENSE_SMALL`, the dense output's radius; :func:`_taylor_radii`); ``inv_fact``
    holds 1/k! (the same numbers as dividing here, without the divisions)."""
    phi = complex(inv_fact[top + terms])
    for m in range(terms - 1, -1, -1):
        phi = inv_fact[top + m] + z * phi
    out[top] = phi
    for j in range(top, 0, -1):
        phi = inv_fact[j - 1] + z * phi
        out[j - 1] = phi


@numba.njit(cache=True, fastmath=_FAST)
def dense(
    omega, zeta, fvec, pdeg, top, rec_t, rec_h, rec_u, rec_staged, rec_c, rec_tay,
    index, offset, out, first,
):  # fmt: skip
    """The state at each output: step index[p], offset[p] into it, written to column
    ``first + p`` of out (2N, first + P).

    Per output and mode this is φ_0 … φ_need of sλ applied to vectors fixed per step:
    ``u(s) = φ_0 u_i + Σ_j s^j φ_j V_j`` with ``V_j`` the forcing's Taylor coefficients and
    the remainder's stage combinations (weights 1, 1/h, 2/h² for j = 1, 2, 3), formed once
    per step. ``e^{sλ}`` is advanced along equally spaced outputs of a step by one complex
    multiplication per mode, ``e^{λ(s+δ)} = e^{λs} e^{λδ}``, and into the next step by
    ``e^{−λh}`` too, kept per step length (recomputed exactly every 256 outputs); the φ_j
    follow from it by their recurrence, or, for ``|sλ|`` < :data:`_DENSE_SMALL`, from a
    Taylor series with as many terms as ``|sλ|`` needs.
    """
    n = omega.size
    nf = fvec.shape[0]
    fact = _factorials(top + _TERMS + 3)
    radii = _taylor_radii(top, fact)
    work = np.empty(top + 1, np.complex128)
    lam = np.empty(n, np.complex128)
    lam_inv = np.zeros(n, np.complex128)
    im_inv = np.zeros(n)
    w2 = np.empty(n)
    c2 = np.empty(n)
    for k in range(n):
        lam[k] = complex(-zeta[k] * omega[k], omega[k] * math.sqrt(1.0 - zeta[k] * zeta[k]))
        if lam[k] != 0.0:
            lam_inv[k] = 1.0 / lam[k]
        if lam[k].imag != 0.0:
            im_inv[k] = 1.0 / lam[k].imag
        w2[k] = omega[k] * omega[k]
        c2[k] = 2.0 * zeta[k] * omega[k]
    vec = np.zeros((top + 1, 2 * n))
    spow = np.empty(top + 1)
    inv_fact = np.empty(fact.size)
    for j in range(fact.size):
        inv_fact[j] = 1.0 / fact[j]
    ecur = np.empty(n, np.complex128)
    estep = np.empty(n, np.complex128)
    eback = np.zeros(n, np.complex128)
    back_h = np.full(_BACK_SLOTS, -1.0)
    back_e = np.zeros((_BACK_SLOTS, n), np.complex128)
    back_next = 0
    back_length = -1.0
    prev_step = -1
    prev_s = 0.0
    delta = 0.0
    run = 0
    need = 0
    for p in range(index.size):
        i = index[p]
        s = offset[p]
        if i != prev_step:
            # the vectors φ_j acts on in this step (per unit s^j)
            need = 0
            for f in range(nf):
                for m in range(pdeg[f] + 1):
                    if rec_tay[i, f, m] != 0.0 and m + 1 > need:
                        need = m + 1
            staged = rec_staged[i]
            if staged and need < 3:
                need = 3
            h = rec_h[i]
            for j in range(1, need + 1):
                m = j - 1
                for q in range(2 * n):
                    vec[j, q] = 0.0
                for f in range(nf):
                    if m <= pdeg[f]:
                        coef = rec_tay[i, f, m]
                        if coef != 0.0:
                            for q in range(2 * n):
                                vec[j, q] += coef * fvec[f, q]
                if staged and j <= 3 and h > 0.0:
                    if j == 1:
                        weight = 1.0
                    elif j == 2:
                        weight = 1.0 / h
                    else:
                        weight = 2.0 / (h * h)
                    for q in range(2 * n):
                        vec[j, q] += weight * rec_c[i, j - 1, q]
        # e^{sλ} for every mode: exact at the first output, then advanced by e^{λδ} while
        # the spacing δ stays, and into the next step by e^{λδ} e^{−λh} (h: the step's
        # length; e^{−λh} is made once per length, and the steps mostly repeat theirs);
        # exact again every 256 outputs, and for a mode whose decay over h is large
        spacing = s - prev_s
        advanced = False
        if run >= 1 and run % 256 != 0 and delta > 0.0:
            if i == prev_step:
                if abs(spacing - delta) <= 1e-9 * delta:
                    for k in range(n):
                        ecur[k] = ecur[k] * estep[k]
                    advanced = True
            elif i == prev_step + 1:
                length = rec_t[i] - rec_t[prev_step]
                if abs(s + length - prev_s - delta) <= 1e-9 * delta:
                    # e^{−λ length} = e^{−λh} (1 − λε): h the step's size, ε = length − h
                    # the rounding of t + h (|λε| < 1e-10, so the product is exact to it)
                    hb = rec_h[prev_step]
                    eps = length - hb
                    if abs(eps) > 1e-12 * hb:
                        hb = length
                        eps = 0.0
                    if hb != back_length:
                        back_length = hb
                        slot = -1
                        for q in range(_BACK_SLOTS):
                            if back_h[q] == hb:
                                slot = q
                                break
                        if slot < 0:
                            slot = back_next
                            back_next = (back_next + 1) % _BACK_SLOTS
                            back_h[slot] = hb
                            for k in range(n):
                                if -lam[k].real * hb <= 30.0:
                                    back_e[slot, k] = np.exp(-hb * lam[k])
                                else:
                                    back_e[slot, k] = 0.0  # marks: exact
                        for k in range(n):
                            eback[k] = back_e[slot, k]
                    for k in range(n):
                        if eback[k] != 0.0:
                            ecur[k] = ecur[k] * estep[k] * eback[k] * (1.0 - eps * lam[k])
                        else:
                            ecur[k] = np.exp(s * lam[k])
                    advanced = True
        if advanced:
            run += 1
        else:
            if i == prev_step and run >= 1 and spacing > 0.0:
                if not (delta > 0.0 and abs(spacing - delta) <= 1e-9 * delta):
                    delta = spacing
                    for k in range(n):
                        estep[k] = np.exp(delta * lam[k])
                run += 1
            else:
                run = 1
            for k in range(n):
                ecur[k] = np.exp(s * lam[k])
        prev_step = i
        prev_s = s
        power = 1.0
        for j in range(need + 1):
            spow[j] = power
            power *= s
        if need == 0:
            # the free response φ_0(sA) u_i alone (no forcing in this step): e^{sλ} as
            # a I + b sA on each oscillator block, from the advanced exponential
            for k in range(n):
                f_0 = ecur[k]
                if lam[k].imag != 0.0 and s != 0.0:
                    bs = f_0.imag * im_inv[k]
                else:
                    bs = s
                aa = f_0.real - bs * lam[k].real
                wx = rec_u[i, k]
                wv = rec_u[i, n + k]
                out[k, first + p] = aa * wx + bs * wv
                out[n + k, first + p] = -bs * w2[k] * wx + (aa - c2[k] * bs) * wv
            continue
        inv_s = 1.0 / s if s > 0.0 else 0.0
        for k in range(n):
            z = s * lam[k]
            az = abs(z)
            if az == 0.0:
                for j in range(need + 1):
                    work[j] = inv_fact[j]
            elif az < _DENSE_SMALL:
                terms = 1
                while terms < _TERMS and radii[terms] < az:
                    terms += 1
                _phis_short(z, need, terms, inv_fact, work)
            else:
                zinv = inv_s * lam_inv[k]
                phi = ecur[k]
                work[0] = phi
                for j in range(1, need + 1):
                    phi = (phi - inv_fact[j - 1]) * zinv
                    work[j] = phi
            re_lam = lam[k].real
            ox = 0.0
            ov = 0.0
            for j in range(need + 1):
                f_j = work[j]
                # φ_j(sA) = a I + b sA on the oscillator block, from φ_j(sλ)
                if z.imag == 0.0:
                    bs = inv_fact[j + 1] * s
                else:
                    bs = f_j.imag * im_inv[k]
                aa = f_j.real - bs * re_lam
                if j == 0:
                    wx = rec_u[i, k]
                    wv = rec_u[i, n + k]
                else:
                    wx = spow[j] * vec[j, k]
                    wv = spow[j] * vec[j, n + k]
                ox += aa * wx + bs * wv
                ov += -bs * w2[k] * wx + (aa - c2[k] * bs) * wv
            out[k, first + p] = ox
            out[n + k, first + p] = ov
