"""The linear part in oscillator form: undamped modes plus a modal damping matrix.

Given the mass-normalised modes of ``(M₀, K₀)`` (frequencies ``ω``) and the damping matrix
projected on them, ``C̃ = Φᵀ C Φ``, the linear part ``ẍ + C̃ ẋ + Ω² x = g`` is written as
independent damped oscillators:

* **classical damping** (``C̃`` diagonal: modal or Rayleigh damping in the modes that are
  integrated, e.g. the velocity drive): ``ζ_k = C̃_kk / (2 ω_k)`` and the coordinates stay
  the undamped modal ones;
* **non-classical damping** (e.g. a beam damped in its clamped modes on a free hub): the
  first-order system ``[[0, I], [−Ω², −C̃]]`` is diagonalised; each complex pair
  ``σ ± iω_d`` (and each two real eigenvalues λ₁, λ₂ of overdamped modes) spans a real
  invariant plane, in which a basis is chosen so that the block is the companion
  ``[[0, 1], [−λ₁λ₂, λ₁ + λ₂]]``. ``transform`` maps these coordinates to the modal
  ``[x; v]``, ``inverse`` back.

Overdamped blocks (``ζ ≥ 1``, e.g. the stiff shear modes under stiffness-proportional
Rayleigh damping) are integrated exactly too (:mod:`spinbeam.solvers.phi`).

Rigid-body modes (``ω = 0``) stay undamped and untouched: the damping of internal
deformation cannot act on a rigid rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError

__all__ = ["Oscillators", "oscillators"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Oscillators:
    """``omega``, ``zeta`` per block; ``transform``/``inverse`` (2N × 2N) or ``None``."""

    omega: FloatArray
    zeta: FloatArray
    rigid: NDArray[np.bool_]
    transform: FloatArray | None = None
    inverse: FloatArray | None = None


def oscillators(
    omega: FloatArray, rigid: NDArray[np.bool_], damping: FloatArray | None
) -> Oscillators:
    """The oscillator blocks of ``ẍ + C̃ẋ + diag(ω²) x = g`` (``damping`` is ``C̃`` or None)."""
    n = omega.size
    if damping is None or not np.any(damping):
        return Oscillators(omega=omega, zeta=np.zeros(n), rigid=rigid)
    c = 0.5 * (damping + damping.T)
    scale = max(float(np.abs(np.diag(c)).max()), 1e-300)
    off = c - np.diag(np.diag(c))
    if float(np.abs(off).max()) <= 1e-12 * scale:
        with np.errstate(divide="ignore", invalid="ignore"):
            zeta = np.where(rigid, 0.0, np.diag(c) / (2.0 * np.where(omega > 0, omega, 1.0)))
        _check(zeta)
        return Oscillators(omega=omega, zeta=zeta, rigid=rigid)
    # non-classical: scaled first-order form y = [Ω x; v] of the elastic modes
    elastic = np.flatnonzero(~rigid)
    if np.any(np.abs(c[np.ix_(rigid, rigid | ~rigid)]) > 1e-12 * scale):
        raise ConfigError("damping", "damping that does not act on the rigid-body motion")
    we = omega[elastic]
    ce = c[np.ix_(elastic, elastic)]
    m = elastic.size
    a = np.zeros((2 * m, 2 * m))
    a[:m, m:] = np.diag(we)
    a[m:, :m] = -np.diag(we)
    a[m:, m:] = -ce
    lam, vec = np.linalg.eig(a)
    pairs = _pairs(lam)
    blocks = np.zeros((2 * m, 2 * m))  # columns: [b1 of each block, then b2 of each block]
    omega_b = np.empty(m)
    zeta_b = np.empty(m)
    for j, (i1, i2) in enumerate(pairs):
        # the real plane of eigenvalues λ₁, λ₂ (a conjugate pair or two reals) in companion
        # coordinates: A b1 = −λ₁λ₂ b2, A b2 = b1 + (λ₁+λ₂) b2, i.e. b2 = q₁ + q₂ and
        # b1 = −λ₂ q₁ − λ₁ q₂ (real for both kinds of pair)
        l1, l2 = lam[i1], lam[i2]
        q1, q2 = vec[:, i1], vec[:, i2]
        if i1 == i2:  # a conjugate pair stored once: q₂ = conj(q₁)
            l2, q2 = np.conj(l1), np.conj(q1)
        v2 = (q1 + q2).real
        v1 = (-l2 * q1 - l1 * q2).real
        norm = np.linalg.norm(v2)
        blocks[:, j] = v1 / norm
        blocks[:, m + j] = v2 / norm
        omega_b[j] = math.sqrt(max((l1 * l2).real, 0.0))
        zeta_b[j] = -(l1 + l2).real / (2.0 * omega_b[j])
    _check(zeta_b)
    # blocks maps companion coordinates [x_c; v_c] to the scaled [Ω x; v]
    scale_back = np.concatenate([1.0 / we, np.ones(m)])
    t_elastic = scale_back[:, None] * blocks
    transform = np.eye(2 * n)
    inverse = np.eye(2 * n)
    rows = np.concatenate([elastic, n + elastic])
    transform[np.ix_(rows, rows)] = t_elastic
    inverse[np.ix_(rows, rows)] = np.linalg.inv(t_elastic)
    omega_all = omega.copy()
    zeta_all = np.zeros(n)
    omega_all[elastic] = omega_b
    zeta_all[elastic] = zeta_b
    return Oscillators(
        omega=omega_all, zeta=zeta_all, rigid=rigid, transform=transform, inverse=inverse
    )


def _pairs(lam: NDArray[np.complex128]) -> list[tuple[int, int]]:
    """The eigenvalues of a real first-order system of even size grouped into real planes:
    each conjugate pair (its upper member, twice) and the real eigenvalues two by two (in
    order of magnitude: an overdamped mode's slow and fast roots need not be found as
    partners; any two distinct real eigenvalues span a real invariant plane)."""
    scale = max(float(np.abs(lam).max()), 1e-300)
    real = np.abs(lam.imag) <= 1e-12 * scale
    upper = [int(i) for i in np.flatnonzero(~real & (lam.imag > 0))]
    reals = sorted((int(i) for i in np.flatnonzero(real)), key=lambda i: abs(lam[i]))
    if len(reals) % 2:
        raise ConfigError("damping", "damping that leaves no real eigenvalue unpaired")
    pairs = [(i, i) for i in upper] + [(reals[k], reals[k + 1]) for k in range(0, len(reals), 2)]
    return sorted(pairs, key=lambda p: abs(lam[p[0]] * lam[p[1]]))


def _check(zeta: FloatArray) -> None:
    if np.any(zeta < 0.0) or not np.all(np.isfinite(zeta)):
        raise ConfigError(
            "damping",
            "damping that removes energy from every mode (a negatively damped mode was "
            f"found: ζ = {float(np.min(zeta)):.3g})",
        )
