"""Frequency of the dominant oscillation in a sampled signal.

The estimate maximises the periodogram ``|Σ y(t) e^{−iωt}|²`` of the mean-removed signal:
a Hann-windowed, zero-padded FFT locates the peak, and a bounded scalar search refines it
between the neighbouring FFT bins. For a single sinusoid in little noise this is the
maximum-likelihood estimate, accurate far below the FFT bin width.

Examples
--------
>>> import numpy as np
>>> from spinbeam.core.spectral import dominant_frequency
>>> t = np.linspace(0.0, 0.4, 4001)
>>> round(dominant_frequency(t, 0.003 * np.cos(299.087 * t + 0.4)), 2)
299.09
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

__all__ = ["dominant_frequency"]


def dominant_frequency(t: ArrayLike, y: ArrayLike) -> float:
    """Angular frequency (rad/s) of the strongest oscillation of ``y(t)``; NaN if none.

    ``t`` must be uniformly spaced.
    """
    times = np.asarray(t, dtype=float)
    values = np.asarray(y, dtype=float)
    if times.size < 8 or not np.all(np.isfinite(values)):
        return math.nan
    values = values - values.mean()
    if not np.any(values):
        return math.nan
    dt = float(times[1] - times[0])
    window = np.hanning(values.size)
    pad = 1 << math.ceil(math.log2(values.size * 8))
    spectrum = np.abs(np.fft.rfft(values * window, pad))
    spectrum[0] = 0.0
    k = int(np.argmax(spectrum))
    if k == 0:
        return math.nan
    omega_bin = 2.0 * math.pi / (pad * dt)
    tc = times - times[0]

    def negative_power(omega: float) -> float:
        return -abs(np.sum(window * values * np.exp(-1j * omega * tc)))

    lo, hi = max((k - 1) * omega_bin, 0.0), (k + 1) * omega_bin
    best = minimize_scalar(
        negative_power, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * hi}
    )
    return float(best.x)
