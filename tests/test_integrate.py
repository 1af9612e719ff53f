"""The ETD integrator: exactness for linear problems, 4th-order convergence, and agreement
with an independent integrator (SciPy Radau) on the paper's equations."""

import numpy as np
import pytest

from spinbeam import assemble, preset
from spinbeam.eigen import generalized_modes
from spinbeam.equations import EquationsOfMotion
from spinbeam.integrate import integrate_etd, integrate_radau


def _oscillators(omegas):
    k = np.diag(np.asarray(omegas, dtype=float) ** 2)
    return generalized_modes(k, np.eye(len(omegas)))


def test_forced_oscillators_are_integrated_exactly():
    # ẍ + ω²x = a + b t (and a rigid mode ẍ = a + b t): the exact solution is elementary.
    # Huge ω h (stiff modes) is no problem: the linear part is exact.
    omegas = np.array([0.0, 3.0, 4.0e5])
    a, b = 2.0, -1.5

    def force(t, x, v):
        return np.full(3, a + b * t)

    t = np.linspace(0.0, 2.0, 41)
    out = integrate_etd(_oscillators(omegas), force, np.zeros(3), np.zeros(3), t, rtol=1e-6)
    exact_rigid = a * t**2 / 2 + b * t**3 / 6
    w = omegas[1:, None]
    exact = (a + b * t) / w**2 - a / w**2 * np.cos(w * t) - b / w**3 * np.sin(w * t)
    assert out.y[0] == pytest.approx(exact_rigid, rel=1e-12, abs=1e-13)
    assert np.allclose(out.y[1:], exact, rtol=1e-10, atol=1e-14)


def test_fourth_order_in_the_step_size():
    # a time-dependent, nonlinear remainder: ẍ + ω²x = −ε (1 + sin 7t) x³
    omegas = np.array([2.0, 5.0])

    def force(t, x, v):
        return -0.3 * (1.0 + np.sin(7.0 * t)) * x**3

    t = np.linspace(0.0, 4.0, 5)
    x0 = np.array([1.0, 0.5])

    def run(h):
        return integrate_etd(
            _oscillators(omegas),
            force,
            x0,
            np.zeros(2),
            t,
            step=h,
        ).y[:, -1]

    ref = run(1e-4)
    errors = [np.abs(run(h) - ref).max() for h in (0.04, 0.02, 0.01)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 3.7) and np.all(rates < 4.6)


@pytest.mark.slow
@pytest.mark.parametrize(
    "variant, drive", [("paper", "torque"), ("full", "torque"), ("paper", "velocity")]
)
def test_etd_agrees_with_scipy_radau(variant, drive):
    # an independent integrator on the same Ritz equations. The shear-rigid model keeps the
    # highest frequency near 5e3 rad/s so that Radau finishes in seconds (on the Timoshenko
    # model the two also agree, to ~1e-9, but Radau needs minutes: see benchmarks/).
    case = preset("paper-hL0.05").with_model(
        terms=3, variant=variant, drive=drive, shear=False, rotary_inertia=False
    )
    m = assemble(case.beam, case.hub, case.tip, case.model)
    eom = EquationsOfMotion(m, variant, drive, case.maneuver)
    y0, yd0 = eom.initial_state()
    t = np.linspace(0.0, 0.06, 121)
    modes = eom.modes()
    etd = integrate_etd(modes, eom.modal_force(modes), y0, yd0, t, rtol=1e-9)
    radau = integrate_radau(
        eom.accelerations, eom.mass, eom.stiffness, y0, yd0, t, rtol=1e-8, atol=1e-12
    )
    tip = eom.output_row(m.tip_deflection_row)
    a, b = tip @ etd.y, tip @ radau.y
    assert np.abs(a - b).max() < 1e-8 * np.abs(b).max()
