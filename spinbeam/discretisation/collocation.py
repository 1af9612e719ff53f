"""Independent reference for *rotating* beams: Chebyshev collocation of the strong form.

The Ritz model discretises the energy (weak form) with polynomials on the whole beam. This
module discretises the field equations and boundary conditions themselves (strong form) at
Chebyshev–Gauss–Lobatto points. It shares nothing with :mod:`spinbeam.discretisation.matrices` but
the
inputs, so agreement between the two is a genuine check, including for cases without
published tables (hub radius, tip bodies, slenderness, either bending plane).

Free vibration about steady spin Ω with the hub held (``e^{iωt}``), ``s = 1`` in-plane and
``0`` out-of-plane, ``σ(x)`` the axial force per Ω², ``ρI`` zero without rotary inertia:

Timoshenko::

    (κGA(w' − ψ))' + Ω²(σ w')' + ρA (ω² + sΩ²) w = 0
    (EI ψ')' + κGA(w' − ψ) + ρI (ω² + Ω²) ψ = 0
    w(0) = ψ(0) = 0
    κGA(w' − ψ) + Ω²σ(L) w' = m_t (ω² + sΩ²) w,   EI ψ' = J_t (ω² + Ω²) ψ   at x = L

Euler–Bernoulli (ψ = w')::

    (EI w'')'' − Ω²(σ w')' + ρI(ω² + Ω²) w'' − ρA (ω² + sΩ²) w = 0
    w(0) = w'(0) = 0
    EI w'' = J_t (ω² + Ω²) w',
    −EI w''' + Ω²σ(L) w' − ρI(ω² + Ω²) w' = m_t (ω² + sΩ²) w          at x = L

Both are solved in mixed form, with the shear force (Timoshenko) or the bending moment
(Euler–Bernoulli) as an extra unknown. No derivative matrix beyond D² appears, and the
shear–bending contrast of slender beams does not cost digits. Boundary rows replace the
collocation rows at the ends. The generalised eigenproblem
``A u = ω² B u`` (``B`` singular) is solved by QZ, and the finite eigenvalues are kept. Only the
lowest modes are resolved to full accuracy. :func:`rotating_frequencies` therefore solves at two
resolutions and refuses to answer for modes on which they disagree.

Examples
--------
>>> from spinbeam import Beam
>>> from spinbeam.discretisation.collocation import rotating_frequencies
>>> beam = Beam(length=1, youngs_modulus=1, shear_modulus=None, density=1, area=1,
...             area_moment=1)
>>> [round(float(w), 6) for w in rotating_frequencies(beam, spin_rate=12.0, count=3,
...  shear=False, rotary_inertia=False, bending="out-of-plane")]
[13.17015, 37.603112, 79.614478]
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from spinbeam.discretisation.matrices import axial_force_coefficient
from spinbeam.inputs.case import Beam, Hub, Tip

__all__ = ["rotating_frequencies"]

FloatArray = NDArray[np.float64]


def _chebyshev(n: int, length: float) -> tuple[FloatArray, FloatArray]:
    """Gauss–Lobatto points on [0, L] and the first-derivative matrix (Trefethen, cheb)."""
    k = np.arange(n + 1)
    s = np.cos(np.pi * k / n)  # 1 .. −1
    c = np.where((k == 0) | (k == n), 2.0, 1.0) * (-1.0) ** k
    ds = s[:, None] - s[None, :]
    d = np.outer(c, 1.0 / c) / (ds + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))
    # map s ∈ [1, −1] to x = L(1 − s)/2 ∈ [0, L]: d/dx = −(2/L) d/ds
    return length * (1.0 - s) / 2.0, -2.0 / length * d


def _operators(
    beam: Beam,
    hub: Hub,
    tip: Tip,
    spin_rate: float,
    n: int,
    *,
    bending: str,
    shear: bool,
    rotary_inertia: bool,
) -> tuple[FloatArray, FloatArray]:
    """The pencil ``A u = Λ B u`` in dimensionless form: ``ξ = x/L``, ``w = L w̃``,
    ``Λ = ω² ρAL⁴/EI``, ``λ² = Ω² ρAL⁴/EI``; forces and moments scaled by ``EI/L²`` and
    ``EI/L``. Every coefficient is then O(1) except ``ε = EI/(κGA L²)``, so QZ loses no
    digits to scaling."""
    length = beam.length
    xi, d = _chebyshev(n, 1.0)
    eye = np.eye(n + 1)
    z = np.zeros((n + 1, n + 1))
    d2 = d @ d
    lam2 = spin_rate * spin_rate / beam.frequency_scale**2
    soft = 1.0 if bending == "in-plane" else 0.0
    scale_sigma = beam.mass_per_length * length**2
    sigma = axial_force_coefficient(beam, hub, tip, xi * length) / scale_sigma
    dsigma = -(hub.radius / length + xi)  # dσ̃/dξ
    tension = lam2 * (np.diag(dsigma) @ d + np.diag(sigma) @ d2)  # λ² (σ̃ w̃')'
    sigma_tip = float(sigma[-1])
    r = (
        beam.rotary_inertia_per_length / (beam.mass_per_length * length**2)
        if rotary_inertia
        else 0.0
    )  # 1/S²
    mt = tip.mass / beam.mass
    jt = tip.rotary_inertia / (beam.mass * length**2)
    last = n
    if shear:
        # unknowns w̃, ψ, q with q the shear force κGA(w' − ψ) over EI/L²:
        #   q' + λ²(σ̃w̃')' + (Λ + sλ²) w̃ = 0,   ψ'' + q + r(Λ + λ²) ψ = 0,
        #   ε q − (w̃' − ψ) = 0
        eps = beam.bending_stiffness / (beam.shear_stiffness * length**2)
        a = np.block(
            [
                [-(tension + soft * lam2 * eye), z, -d],
                [z, -(d2 + r * lam2 * eye), -eye],
                [-d, eye, eps * eye],
            ]
        )
        b = np.block([[eye, z, z], [z, r * eye, z], [z, z, z]])
        wi, pi, qi = 0, n + 1, 2 * (n + 1)
        for row in (wi, wi + last, pi, pi + last):
            a[row] = 0.0
            b[row] = 0.0
        a[wi, wi] = 1.0  # w(0) = 0
        a[pi, pi] = 1.0  # ψ(0) = 0
        # tip shear: q + λ²σ̃_L w̃' − μ_t sλ² w̃ = Λ μ_t w̃
        a[wi + last, qi + last] = 1.0
        a[wi + last, wi : wi + n + 1] = lam2 * sigma_tip * d[last]
        a[wi + last, wi + last] -= mt * soft * lam2
        b[wi + last, wi + last] = mt
        # tip moment: ψ' − j λ² ψ = Λ j ψ
        a[pi + last, pi : pi + n + 1] = d[last]
        a[pi + last, pi + last] -= jt * lam2
        b[pi + last, pi + last] = jt
        return a, b
    # unknowns w̃ and m (the bending moment over EI/L):
    #   m'' − λ²(σ̃w̃')' + r(Λ + λ²) w̃'' − (Λ + sλ²) w̃ = 0,   m − w̃'' = 0
    a = np.block([[-tension + r * lam2 * d2 - soft * lam2 * eye, d2], [-d2, eye]])
    b = np.block([[eye - r * d2, z], [z, z]])
    wi, mi = 0, n + 1
    for row in (wi, wi + last, mi, mi + last):
        a[row] = 0.0
        b[row] = 0.0
    a[wi, wi] = 1.0  # w(0) = 0
    a[mi, wi : wi + n + 1] = d[0]  # w'(0) = 0
    # tip moment: m − j λ² w̃' = Λ j w̃'
    a[mi + last, mi + last] = 1.0
    a[mi + last, wi : wi + n + 1] = -jt * lam2 * d[last]
    b[mi + last, wi : wi + n + 1] = jt * d[last]
    # tip shear: −m' + (λ²σ̃_L − rλ²) w̃' − μ_t sλ² w̃ = Λ (r w̃' + μ_t w̃)
    a[wi + last, mi : mi + n + 1] = -d[last]
    a[wi + last, wi : wi + n + 1] = (lam2 * sigma_tip - r * lam2) * d[last]
    a[wi + last, wi + last] -= mt * soft * lam2
    b[wi + last, wi : wi + n + 1] = r * d[last]
    b[wi + last, wi + last] += mt
    return a, b


def _eigenvalues(a: FloatArray, b: FloatArray) -> FloatArray:
    alpha, beta = scipy.linalg.eig(a, b, right=False, homogeneous_eigvals=True)
    finite = np.abs(beta) > 1e-12 * np.abs(alpha)
    lam = alpha[finite] / beta[finite]
    lam = lam[np.abs(lam.imag) <= 1e-6 * np.abs(lam)].real
    return np.sort(lam)


def rotating_frequencies(
    beam: Beam,
    hub: Hub | None = None,
    tip: Tip | None = None,
    *,
    spin_rate: float = 0.0,
    count: int = 3,
    bending: str = "in-plane",
    shear: bool = True,
    rotary_inertia: bool = True,
    points: int | None = None,
) -> FloatArray:
    """Lowest ``count`` natural frequencies (rad/s) of the rotating clamped beam.

    Unstable modes (ω² < 0) are returned as NaN. The solve is repeated with ``points``
    (default 40) and ``points + 16`` collocation points; a :class:`RuntimeError` reports modes
    on which the two disagree by more than 1e-7. Typical agreement with the exact and Ritz
    solutions is 1e-10 to 1e-9; rounding grows with the spin parameter λ (3e-8 at λ ≈ 36).
    """
    hub = hub or Hub()
    tip = tip or Tip()
    base = points or 40
    resolutions = (base, base + 16)
    tolerance = 1e-7
    runs = []
    for n in resolutions:
        a, b = _operators(
            beam,
            hub,
            tip,
            float(spin_rate),
            n,
            bending=bending,
            shear=shear,
            rotary_inertia=rotary_inertia,
        )
        lam = _eigenvalues(a, b)
        if lam.size < count:
            raise RuntimeError(f"collocation resolved only {lam.size} modes")
        runs.append(lam[:count])
    gap = np.abs(runs[0] - runs[1]) / np.maximum(np.abs(runs[1]), 1e-300)
    if np.any(gap > tolerance):
        raise RuntimeError(
            "collocation did not converge for mode(s) "
            + ", ".join(str(k + 1) for k in np.flatnonzero(gap > tolerance))
            + f" (relative change {gap.max():.1e}); change points"
        )
    lam = runs[1] * beam.frequency_scale**2
    with np.errstate(invalid="ignore"):
        return np.where(lam >= 0.0, np.sqrt(np.abs(lam)), math.nan)
