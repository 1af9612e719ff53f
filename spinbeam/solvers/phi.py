"""φ-functions of the oscillator blocks: the linear part, given by its complex eigenvalues.

Each mode of the linear part is a damped oscillator ``ẋ = v, v̇ = −ω²x − 2ζωv + g``, the
companion block ``A = [[0, 1], [−ω², −2ζω]]`` with eigenvalues
``λ± = −ζω ± ω√(ζ² − 1)`` (complex for ``ζ < 1``; real for an overdamped mode, ``ζ > 1``;
``ω = 0`` is a rigid-body mode). Any entire function ``F`` of the block is
``F(sA) = a I + b sA`` with the divided difference over the two eigenvalues

    b = (F(sλ₊) − F(sλ₋)) / (sλ₊ − sλ₋),      a = F(sλ₊) − b sλ₊

which for a conjugate pair is ``b = Im F(sλ)/Im(sλ)``, ``a = Re F(sλ) − b Re(sλ)``. Where the
eigenvalues (nearly) coincide (``s = 0``, ``ω = 0``, critical damping ``ζ = 1``) its limit is
used: ``b = F′`` at their mean, with ``φ_j′ = φ_j − j φ_{j+1}``. With ``F = φ_j``,
``φ_j(z) = Σ_m z^m/(m+j)!``, these are the coefficients of the exponential integrators.
For a state packed as ``u = [x; v]`` (modes along the first axis)
``F(sA) u = same * u + cross * u[swap]``, which is what
:func:`block_coefficients` returns. Damping is only a change of λ: nothing else changes.

``φ_j`` is evaluated without cancellation: for ``|z| < 1.5`` by its Taylor series (then the
recurrence ``φ_{j−1} = 1/(j−1)! + z φ_j`` downwards), otherwise from ``e^z`` by
``φ_j = (φ_{j−1} − 1/(j−1)!)/z`` upwards. A stiff mode (``ω s`` of 10⁵ or more) is therefore
integrated exactly, whatever the step.

Examples
--------
>>> import numpy as np
>>> from spinbeam.solvers.phi import phi_functions
>>> [round(float(f[0].real), 12) for f in phi_functions(np.array([0.0 + 0.0j]), 3)]  # 1/j!
[1.0, 1.0, 0.5]
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["block_coefficients", "eigenvalues", "phi_functions"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

_SMALL = 1.5  # |z| below which the Taylor series is used
_TERMS = 26  # Taylor terms: 1.5^26/26! < 1e-21


def phi_functions(z: ArrayLike, count: int) -> list[ComplexArray]:
    """``φ_0(z) … φ_{count-1}(z)`` elementwise (``count ≥ 1``)."""
    z = np.asarray(z, dtype=complex)
    top = count - 1
    out = [np.empty(z.shape, dtype=complex) for _ in range(count)]
    small = np.abs(z) < _SMALL
    if np.any(small):
        zs = z[small]
        phi = np.full(zs.shape, 1.0 / math.factorial(top + _TERMS), dtype=complex)
        for m in range(_TERMS - 1, -1, -1):
            phi = 1.0 / math.factorial(top + m) + zs * phi
        out[top][small] = phi
        for j in range(top, 0, -1):
            phi = 1.0 / math.factorial(j - 1) + zs * phi
            out[j - 1][small] = phi
    big = ~small
    if np.any(big):
        zb = z[big]
        phi = np.exp(zb)
        out[0][big] = phi
        for j in range(1, count):
            phi = (phi - 1.0 / math.factorial(j - 1)) / zb
            out[j][big] = phi
    return out


def eigenvalues(omega: ArrayLike, zeta: ArrayLike) -> ComplexArray:
    """The eigenvalue ``λ₊ = −ζω + ω√(ζ²−1)`` of each oscillator block (``−ζω + iω√(1−ζ²)``
    when underdamped; the other one is ``λ₋ = −2ζω − λ₊``)."""
    omega = np.asarray(omega, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    return -zeta * omega + omega * np.sqrt((zeta * zeta - 1.0).astype(complex))


def block_coefficients(
    omega: ArrayLike, zeta: ArrayLike, s: ArrayLike, count: int
) -> list[tuple[FloatArray, FloatArray]]:
    """``(same, cross)`` of ``φ_0(sA) … φ_{count-1}(sA)`` for packed states ``[x; v]``.

    ``omega`` and ``zeta`` have the modes along their first axis; ``s`` broadcasts against
    the remaining axes (a scalar, or one step per case). Each array returned has twice the
    modes along its first axis.
    """
    omega = np.asarray(omega, dtype=float)
    zeta = np.asarray(zeta, dtype=float)
    return blocks_from(eigenvalues(omega, zeta), omega * omega, 2.0 * zeta * omega, s, count)


def blocks_from(
    lam: ComplexArray, omega2: FloatArray, damping: FloatArray, s: ArrayLike, count: int
) -> list[tuple[FloatArray, FloatArray]]:
    """:func:`block_coefficients` from precomputed ``λ₊``, ``ω²`` and ``2ζω``."""
    s = np.asarray(s, dtype=float)
    z = s * lam
    imag = z.imag
    singular = z == 0.0  # s = 0 or a rigid-body mode: the limit F'(0)
    real_pair = (imag == 0.0) & ~singular  # overdamped (or critically damped) modes
    safe = np.where(singular | real_pair, 1.0, imag)
    sw2 = s * omega2
    sc = s * damping
    phis = [np.exp(z)] if count == 1 else phi_functions(z, count)
    over: list[FloatArray] = []
    if np.any(real_pair):  # overdamped modes: the second (real) eigenvalue's values too
        z1 = z.real[real_pair]
        z2 = np.broadcast_to(-sc - z.real, z.shape)[real_pair]  # sλ₋ = −2ζωs − sλ₊
        gap = z1 - z2
        near = np.abs(gap) < 1e-5 * np.maximum(1.0, np.abs(z1))
        mid = 0.5 * (z1 + z2)
        f1 = phi_functions(z1, count)
        f2 = phi_functions(z2, count)
        fm = phi_functions(mid, count + 1)
        for j in range(count):
            diff = (f1[j].real - f2[j].real) / np.where(near, 1.0, gap)
            slope = fm[j].real - j * fm[j + 1].real
            over.append(np.where(near, slope, diff))
    out = []
    for j, f in enumerate(phis):
        b = np.where(singular, 1.0 / math.factorial(j + 1), f.imag / safe)
        if over:
            b = np.array(b, dtype=float)
            b[real_pair] = over[j]
        bs = b * s
        a = f.real - bs * lam.real
        same = np.concatenate([a, a - sc * b])
        cross = np.concatenate([bs, -b * sw2])
        out.append((same, cross))
    return out
