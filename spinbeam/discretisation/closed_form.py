"""Exact natural frequencies and mode shapes of the non-rotating clamped beam with a tip body.

This is the non-Ritz reference of spinbeam: the closed-form solution of the uniform
Timoshenko (or Euler–Bernoulli, or Rayleigh) beam equations, clamped at ``x = 0`` and carrying
at ``x = L`` a rigid body of mass ``m_t`` and rotary inertia ``J_t`` centred at the tip
(no first moment). It is independent of the Rayleigh–Ritz machinery and serves as

* a check of the Ritz frequencies (``docs/validation.md``: the paper's beams, the
  Euler–Bernoulli and tip-mass cantilevers, the Timoshenko tip-body table), and
* the source of the ``modes`` trial functions (the paper's basis).

Method
------
Harmonic motion ``e^{iωt}`` turns the field equations

    κGA (w'' − ψ') + ρA ω² w = 0,      EI ψ'' + κGA (w' − ψ) + ρI ω² ψ = 0

into constant-coefficient ODEs whose solutions are ``e^{s x}`` with ``z = s²`` a root of

    κGA·EI z² + (κGA·ρIω² + ρAω²·EI) z − ρAω² (κGA − ρIω²) = 0

(the Euler–Bernoulli/Rayleigh limit ``κGA → ∞``: ``EI z² + ρIω² z − ρAω² = 0``). Both roots
are real. Each root contributes two solutions written with the entire functions
``C_z(x) = cosh(√z x)`` and ``S_z(x) = sinh(√z x)/√z`` (cos/sin for ``z < 0``), which stay
regular as a root passes through zero at the Timoshenko transition frequency
``√(κGA/ρI)``; a large positive root uses ``e^{−√z x}`` and ``e^{−√z (L−x)}`` instead so that
nothing overflows. The four boundary conditions

    w(0) = 0,  ψ(0) = 0,
    κGA (w' − ψ)(L) = m_t ω² w(L),  EI ψ'(L) = J_t ω² ψ(L)

give a 4×4 matrix whose determinant (rows and columns scaled to unit norm) vanishes at a
natural frequency. Roots are bracketed on a grid fine enough that the phase of every
solution advances by less than 0.1 rad per step, refined by Brent's method and kept only if
the scaled matrix is singular to 1e-7 (this rejects the sign jumps where the representation
changes). Two roots closer than a grid step (just above the transition frequency) are split
by minimising the signed determinant wherever ``|det|`` has a local minimum.

Examples
--------
>>> from spinbeam.inputs.presets import paper_beam
>>> from spinbeam.discretisation.closed_form import clamped_frequencies
>>> beam, tip = paper_beam(0.0725)
>>> [round(float(w), 3) for w in clamped_frequencies(beam, tip, 3)]
[299.087, 2823.002, 7364.963]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import brentq, minimize_scalar

from spinbeam.inputs.case import Beam, Tip

__all__ = ["ClosedFormModes", "axial_frequencies", "clamped_frequencies", "clamped_modes"]

FloatArray = NDArray[np.float64]

_PHASE_STEP = 0.1  # rad of phase advance per grid step
_SWITCH = 3.0  # a positive root with √z L above this uses exponentials
_SINGULAR = 1e-7  # relative smallest singular value accepted as a root


@dataclass(frozen=True)
class _Section:
    length: float
    ei: float
    kga: float  # math.inf for shear-rigid beams
    rho_a: float
    rho_i: float  # 0 without rotary inertia
    tip_mass: float
    tip_inertia: float

    @property
    def shear(self) -> bool:
        return math.isfinite(self.kga)


def _section(beam: Beam, tip: Tip, shear: bool, rotary_inertia: bool) -> _Section:
    return _Section(
        length=beam.length,
        ei=beam.bending_stiffness,
        kga=beam.shear_stiffness if shear else math.inf,
        rho_a=beam.mass_per_length,
        rho_i=beam.rotary_inertia_per_length if rotary_inertia else 0.0,
        tip_mass=tip.mass,
        tip_inertia=tip.rotary_inertia,
    )


def _roots(sec: _Section, omega: float) -> tuple[float, float]:
    """Both roots ``z = s²`` of the characteristic equation, larger first."""
    m = sec.rho_a * omega**2
    r = sec.rho_i * omega**2
    if sec.shear:
        a, b, c = sec.kga * sec.ei, sec.kga * r + m * sec.ei, -m * (sec.kga - r)
    else:
        a, b, c = sec.ei, r, -m
    disc = math.sqrt(max(b * b - 4.0 * a * c, 0.0))
    q = -0.5 * (b + math.copysign(disc, b))
    z1, z2 = q / a, (c / q if q != 0.0 else 0.0)
    return (z1, z2) if z1 >= z2 else (z2, z1)


def _pair(
    z: float, x: FloatArray, order: int, length: float
) -> tuple[FloatArray, FloatArray, bool]:
    """Derivatives ``0..order`` of the two solutions belonging to root ``z``.

    Returns ``(f1, f2, exponential)`` with ``f[d]`` the d-th derivative at ``x``.
    """
    d = np.arange(order + 1)[:, None]
    if z > 0.0 and math.sqrt(z) * length > _SWITCH:
        a = math.sqrt(z)
        em = np.exp(-a * x)[None, :] * (-a) ** d
        ep = np.exp(-a * (length - x))[None, :] * a**d
        return em, ep, True
    if z > 0.0:
        sq = math.sqrt(z)
        c, s = np.cosh(sq * x), np.sinh(sq * x) / sq
    elif z < 0.0:
        sq = math.sqrt(-z)
        c, s = np.cos(sq * x), np.sin(sq * x) / sq
    else:
        c, s = np.ones_like(x), x.copy()
    cd = np.empty((order + 1, x.size))
    sd = np.empty((order + 1, x.size))
    for k in range(order + 1):
        if k % 2 == 0:
            cd[k], sd[k] = z ** (k // 2) * c, z ** (k // 2) * s
        else:
            cd[k], sd[k] = z ** ((k + 1) // 2) * s, z ** ((k - 1) // 2) * c
    return cd, sd, False


def _functions(
    sec: _Section, omega: float, x: FloatArray, order: int
) -> tuple[FloatArray, FloatArray]:
    """The four solutions at frequency ``omega``: ``(w, psi)``, each (4, order+1, len(x)).

    For shear-rigid beams ``psi`` is ``w'``.
    """
    x = np.asarray(x, dtype=float)
    m = sec.rho_a * omega**2
    ws, ps = [], []
    for z in _roots(sec, omega):
        f1, f2, expo = _pair(z, x, order + 1, sec.length)
        if not sec.shear:
            ws += [f1[:-1], f2[:-1]]
            ps += [f1[1:], f2[1:]]
            continue
        g = z + m / sec.kga
        if expo:
            a = math.sqrt(z)
            ws += [f1[:-1], f2[:-1]]
            ps += [-(g / a) * f1[:-1], (g / a) * f2[:-1]]
        else:
            # (w, ψ) = (C, g S) and (z S, g C); derivatives follow from C' = zS, S' = C.
            c, s = f1, f2
            ws += [c[:-1], z * s[:-1]]
            ps += [g * s[:-1], g * c[:-1]]
    return np.array(ws), np.array(ps)


def _bc_matrix(sec: _Section, omega: float) -> FloatArray:
    """Boundary-condition matrix: rows = conditions, columns = the four solutions."""
    x = np.array([0.0, sec.length])
    w, p = _functions(sec, omega, x, 3)
    w2 = omega**2
    if sec.shear:
        rows = [
            w[:, 0, 0],
            p[:, 0, 0] * sec.length,
            sec.kga * (w[:, 1, 1] - p[:, 0, 1]) - sec.tip_mass * w2 * w[:, 0, 1],
            sec.ei * p[:, 1, 1] - sec.tip_inertia * w2 * p[:, 0, 1],
        ]
    else:
        rows = [
            w[:, 0, 0],
            w[:, 1, 0] * sec.length,
            -sec.ei * w[:, 3, 1] - sec.rho_i * w2 * w[:, 1, 1] - sec.tip_mass * w2 * w[:, 0, 1],
            sec.ei * w[:, 2, 1] - sec.tip_inertia * w2 * w[:, 1, 1],
        ]
    return np.array(rows)


def _scaled(b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Columns, then rows, scaled to unit norm; returns (matrix, column scales)."""
    cs = np.linalg.norm(b, axis=0)
    cs[cs == 0.0] = 1.0
    b = b / cs
    rs = np.linalg.norm(b, axis=1)
    rs[rs == 0.0] = 1.0
    return b / rs[:, None], cs


def _det(sec: _Section, omega: float) -> float:
    return float(np.linalg.det(_scaled(_bc_matrix(sec, omega))[0]))


def _phase(sec: _Section, omega: float) -> float:
    z1, z2 = _roots(sec, omega)
    return sec.length * math.sqrt(max(abs(z1), abs(z2)))


def _refine(sec: _Section, lo: float, hi: float, found: list[float]) -> None:
    """Add the root in ``[lo, hi]`` (a sign change) if the matrix is truly singular there."""
    root = brentq(
        lambda w: _det(sec, w), lo, hi, xtol=1e-15 * hi, rtol=4 * np.finfo(float).eps, maxiter=200
    )
    sv = np.linalg.svd(_scaled(_bc_matrix(sec, root))[0], compute_uv=False)
    if sv[-1] < _SINGULAR * sv[0] and all(abs(root - f) > 1e-12 * root for f in found):
        found.append(float(root))


@lru_cache(maxsize=64)
def _find(sec: _Section, count: int) -> tuple[float, ...]:
    """The first ``count`` roots of the frequency equation, ascending.

    A root pair closer than one grid step (it happens just above the transition
    frequency, where a new family of solutions starts) gives no sign change; it shows as
    a local minimum of ``|det|`` between two values of the same sign, where the signed
    determinant is minimised to split the pair.
    """
    scale = math.sqrt(sec.ei / (sec.rho_a * sec.length**4))
    grid = [1e-6 * scale]
    values = [_det(sec, grid[0])]
    found: list[float] = []
    while len(found) < count:
        if len(grid) > 2_000_000:
            raise RuntimeError("closed-form frequency search did not find the requested roots")
        omega = grid[-1]
        nxt = omega * (1.0 + min(0.05, _PHASE_STEP / max(_phase(sec, omega), 1e-12)))
        value = _det(sec, nxt)
        grid.append(nxt)
        values.append(value)
        a, b = values[-2], values[-1]
        if a == 0.0 or b == 0.0 or (a < 0.0) != (b < 0.0):
            _refine(sec, grid[-2], grid[-1], found)
        elif len(values) >= 3:
            c = values[-3]
            if (c < 0.0) == (a < 0.0) and abs(a) < abs(c) and abs(a) < abs(b):
                sign = 1.0 if a > 0.0 else -1.0
                lo, hi = grid[-3], grid[-1]
                best = minimize_scalar(
                    lambda w, s=sign: s * _det(sec, w),
                    bounds=(lo, hi),
                    method="bounded",
                    options={"xatol": 1e-13 * hi},
                )
                if best.fun < 0.0:
                    _refine(sec, lo, float(best.x), found)
                    _refine(sec, float(best.x), hi, found)
        found.sort()
    return tuple(found[:count]) if len(found) >= count else tuple(found)


def clamped_frequencies(
    beam: Beam,
    tip: Tip | None = None,
    count: int = 3,
    *,
    shear: bool = True,
    rotary_inertia: bool = True,
) -> FloatArray:
    """First ``count`` natural frequencies (rad/s) of the non-rotating clamped beam.

    Parameters
    ----------
    beam, tip
        The beam and the tip body (``None``: no tip body).
    count
        How many frequencies, lowest first.
    shear
        Timoshenko shear deformation (``False``: Euler–Bernoulli/Rayleigh beam).
    rotary_inertia
        Rotary inertia ``ρI`` of the sections.
    """
    sec = _section(beam, tip or Tip(), shear, rotary_inertia)
    return np.array(_find(sec, int(count)))


def axial_frequencies(beam: Beam, tip: Tip | None = None, count: int = 3) -> FloatArray:
    """First ``count`` natural frequencies (rad/s) of the beam's axial (stretching) motion,
    clamped at ``x = 0`` with the tip body's mass at ``x = L``: the roots of

        x tan x = ρAL / m_t,      ω = (x / L) √(E/ρ),

    one in each interval ``((k − 1)π, (k − ½)π)`` (``x = (k − ½)π`` without a tip mass).
    The geometrically exact beam's modes about the straight, non-rotating state are these and
    the bending ones of :func:`clamped_frequencies` (the two motions decouple there).

    Parameters
    ----------
    beam, tip
        The beam and the tip body (``None``: no tip body; its rotary inertia plays no part).
    count
        How many frequencies, lowest first.

    Returns
    -------
    numpy.ndarray
        The frequencies (rad/s).

    Examples
    --------
    >>> from spinbeam.inputs.presets import paper_beam
    >>> beam, tip = paper_beam(0.0725)
    >>> [round(float(w), 1) for w in axial_frequencies(beam, tip, 2)]
    [5766.1, 22959.1]
    """
    mass = 0.0 if tip is None else float(tip.mass)
    speed = math.sqrt(beam.youngs_modulus / beam.density) / beam.length
    ratio = beam.density * beam.area * beam.length / mass if mass > 0.0 else math.inf

    def equation(x: float) -> float:  # x sin x − ratio cos x: one sign change an interval
        return x * math.sin(x) - ratio * math.cos(x)

    roots = []
    for k in range(1, int(count) + 1):
        lo, hi = (k - 1) * math.pi, (k - 0.5) * math.pi
        roots.append(hi if mass <= 0.0 else brentq(equation, lo, hi, xtol=1e-15))
    return np.array(roots) * speed


@dataclass(frozen=True)
class ClosedFormModes:
    """Closed-form natural frequencies and mode shapes of the clamped beam with tip body.

    Shapes are scaled to unit root-mean-square deflection over ``0 ≤ x ≤ L`` and signed so
    that the tip deflection is positive (the deflection at its largest point if the tip
    does not move). ``psi`` has the same scale as ``w`` (it is the section rotation of the
    same mode); for shear-rigid beams ``psi = w'``.
    """

    section: _Section
    frequencies: tuple[float, ...]
    coefficients: tuple[tuple[float, ...], ...]

    def _evaluate(self, x: ArrayLike, order: int, field: int) -> FloatArray:
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.empty((order + 1, len(self.frequencies), x.size))
        for k, (omega, coef) in enumerate(zip(self.frequencies, self.coefficients, strict=True)):
            funcs = _functions(self.section, omega, x, order)[field]
            out[:, k, :] = np.tensordot(np.asarray(coef), funcs, axes=(0, 0))
        return out

    def w(self, x: ArrayLike, order: int = 0) -> FloatArray:
        """Deflection shapes and x-derivatives: array ``(order+1, modes, len(x))``."""
        return self._evaluate(x, order, 0)

    def psi(self, x: ArrayLike, order: int = 0) -> FloatArray:
        """Section-rotation shapes and x-derivatives: array ``(order+1, modes, len(x))``."""
        return self._evaluate(x, order, 1)


@lru_cache(maxsize=64)
def _modes(sec: _Section, count: int) -> ClosedFormModes:
    freqs = _find(sec, count)
    xq, wq = np.polynomial.legendre.leggauss(80)
    xq = (xq + 1.0) * sec.length / 2.0
    coefs = []
    for omega in freqs:
        # coefficients in the null space of the two root conditions (exactly clamped),
        # then the null vector of the two tip conditions within it
        bs, cs = _scaled(_bc_matrix(sec, omega))
        root_null = np.linalg.svd(bs[:2])[2][2:].T  # 4×2
        tip = bs[2:] @ root_null
        v = root_null @ np.linalg.svd(tip)[2][-1] / cs
        w = np.tensordot(v, _functions(sec, omega, xq, 0)[0][:, 0, :], axes=(0, 0))
        rms = math.sqrt(float(np.sum(wq * w * w)) / 2.0)
        wl = float(
            np.tensordot(
                v, _functions(sec, omega, np.array([sec.length]), 0)[0][:, 0, 0], axes=(0, 0)
            )
        )
        ref = wl if abs(wl) > 1e-6 * rms else float(w[np.argmax(np.abs(w))])
        coefs.append(tuple(float(c) for c in v * (math.copysign(1.0, ref) / rms)))
    return ClosedFormModes(section=sec, frequencies=freqs, coefficients=tuple(coefs))


def clamped_modes(
    beam: Beam,
    tip: Tip | None = None,
    count: int = 3,
    *,
    shear: bool = True,
    rotary_inertia: bool = True,
) -> ClosedFormModes:
    """Closed-form frequencies and mode shapes of the first ``count`` modes (see
    :class:`ClosedFormModes`). Results are cached per beam, so repeated calls are cheap.

    Parameters
    ----------
    beam, tip
        The beam and its tip body (``None``: none).
    count
        How many modes.
    shear, rotary_inertia
        Keep Timoshenko shear deformation and the sections' rotary inertia.

    Returns
    -------
    ClosedFormModes
        Frequencies (rad/s) and mode shapes of the non-rotating clamped beam."""
    return _modes(_section(beam, tip or Tip(), shear, rotary_inertia), int(count))


#: The former name of :class:`ClosedFormModes` (before "exact" came to mean only the
#: geometrically exact variant).
ExactModes = ClosedFormModes
