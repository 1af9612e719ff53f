"""Peaks between samples: the Hermite interpolants' accuracy against closed forms, the
compiled search pinned to the NumPy reference, and the windows up to their ends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from spinbeam.outputs import summary
from spinbeam.solvers import kernel


def _wave(samples_per_period: float, phase: float = 0.3):
    w = 2.0 * math.pi
    t = np.linspace(0.0, 3.0, int(3 * samples_per_period) + 1)
    return t, np.cos(w * t + phase), -w * np.sin(w * t + phase), -w * w * np.cos(w * t + phase)


@pytest.mark.parametrize("samples", [4, 8, 16])
def test_the_interpolants_meet_their_error_bounds_on_a_sinusoid(samples):
    t, y, v, a = _wave(samples)
    h = 2.0 * math.pi / samples  # ω h
    quintic = summary.quintic_peak(t, y, v, a)
    cubic = summary.hermite_peak(t, y, v)
    assert 1.0 - quintic <= h**6 / 46080.0 * 1.01 + 1e-12
    assert 1.0 - cubic <= h**4 / 384.0 * 1.01 + 1e-12
    assert quintic <= 1.0 + 1e-12 and cubic <= 1.0 + 1e-9


@pytest.mark.skipif(not kernel.available(), reason="SPINBEAM_COMPILED=0")
def test_the_compiled_search_is_the_numpy_reference(monkeypatch):
    rng = np.random.default_rng(7)
    for trial in range(40):
        n = int(rng.integers(3, 400))
        t = np.sort(rng.uniform(0.0, 1.0, n))
        y, v, a = (rng.normal(size=n) for _ in range(3))
        lo, hi = sorted(rng.uniform(-0.1, 1.1, 2))
        for acceleration in (a, None):
            compiled = summary.peak(t, y, rate=v, acceleration=acceleration, window=(lo, hi))
            monkeypatch.setenv("SPINBEAM_COMPILED", "0")
            reference = summary.peak(t, y, rate=v, acceleration=acceleration, window=(lo, hi))
            monkeypatch.delenv("SPINBEAM_COMPILED")
            if math.isnan(reference):
                assert math.isnan(compiled), trial
            else:
                assert compiled == pytest.approx(reference, rel=1e-12), trial


def test_a_window_reaches_its_ends_between_samples():
    # |y| decreasing after t = 0.5: the window [0.52, 1] is largest at its start, between
    # two samples
    t = np.linspace(0.0, 1.0, 11)
    y, v = 1.0 - t**2, -2.0 * t
    a = np.full_like(t, -2.0)
    expected = 1.0 - 0.52**2
    assert summary.peak(t, y, rate=v, acceleration=a, window=(0.52, 1.0)) == pytest.approx(
        expected, rel=1e-12
    )
    assert summary.peak(t, y, window=(0.52, 1.0)) == pytest.approx(1.0 - 0.6**2)  # samples
    assert math.isnan(summary.peak(t, y, rate=v, acceleration=a, window=(2.0, 3.0)))


def test_the_output_step_resolves_the_modes_that_ring():
    omega = np.array([100.0, 1000.0, 10000.0])
    # a mode of a millionth of the peak needs no resolving: twice its amplitude is within
    # the budget whatever the step
    step = summary.peak_step(omega, np.array([1.0, 0.1, 1e-7]), 1.0)
    assert step == pytest.approx((46080.0 * 1e-5 / 2 / 0.1) ** (1 / 6) / 1000.0)
    assert summary.peak_step(omega, np.zeros(3), 1.0) == math.inf
