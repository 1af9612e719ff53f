"""The residual vibration means one thing: the beam's modes after the maneuver, with
amplitudes consistent with the after-peak they describe, hub modes apart, the same numbers
for a law however it is written."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import spinbeam

PD = {"law": "pd", "kp": 400.0, "kd": 20.0}


def _run(config):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        return spinbeam.run(config)


def _after_peak(result):
    """The largest |w(L) − w_eq| sampled after the maneuver (fine outputs)."""
    vibration = result.residual_vibration()
    w = result.tip_deflection[result.t >= vibration.time] - vibration.static_tip
    return float(np.max(np.abs(w)))


CASES = {
    "velocity": {"preset": "paper-hL0.10"},
    "torque": {"preset": "paper-hL0.10", "model": {"drive": "torque"}},
    "torque, paper-hL0.05": {"preset": "paper-hL0.05", "model": {"drive": "torque"}},
    "spin-up to 600 rad/s": {
        "preset": "paper-hL0.10",
        "maneuver": {"profile": "spin-up", "rate": 600.0, "duration": 0.2},
        "simulation": {"t_end": 0.4},
    },
    "PD law": {"preset": "paper-hL0.10", "model": {"drive": "torque"}, "control": PD},
    "tip force": {
        "preset": "paper-hL0.10",
        "model": {"drive": "torque"},
        "loads": {"tip_force": 20.0},
    },
}


@pytest.mark.parametrize("name", list(CASES))
def test_the_amplitudes_bound_the_after_peak_and_none_exceeds_it(name):
    config = {**CASES[name]}
    config["simulation"] = {**config.get("simulation", {}), "dt": 2e-5}
    result = _run(config)
    vibration = result.residual_vibration()
    assert vibration.beam and not vibration.note
    peak = _after_peak(result)
    beam = [m.tip_amplitude for m in vibration.beam]
    hub = [m.tip_amplitude for m in vibration.hub]
    # all the modes together bound the vibration about the static deflection ...
    assert sum(beam) + sum(hub) >= peak * (1.0 - 1e-4)
    # ... and the largest of them does not exceed it (undamped: they keep their amplitude)
    assert max(beam + hub) <= peak * (1.0 + 1e-4)
    # the residual frequency of the summary is the beam mode that rings most
    summary = result.summary()
    assert summary["residual_frequency_rad_s"] == vibration.beam[0].frequency_rad_s
    assert all(m.kind == "beam" for m in vibration.beam)


def test_the_spin_up_rings_at_the_stiffened_frequency():
    # 600 rad/s stiffens the first mode from 299.09 to 374.6 rad/s: what the run rings at
    result = _run({**CASES["spin-up to 600 rad/s"], "model": {"terms": 8}})
    t, w = result.t, result.tip_deflection
    after = t > 0.2
    ww = w[after] - np.mean(w[after])
    crossings = np.flatnonzero(np.diff(np.sign(ww)) != 0)
    measured = np.pi / np.mean(np.diff(t[after][crossings]))
    frequency = result.residual(1)[0].frequency_rad_s
    assert frequency == pytest.approx(measured, rel=2e-3)
    assert frequency == pytest.approx(374.587, rel=1e-5)


def test_a_pd_law_and_the_same_law_as_a_callable_give_the_same_residual():
    def law(t, s):
        return (
            PD["kp"] * (s.theta_ref - s.theta)
            + PD["kd"] * (s.theta_dot_ref - s.theta_dot)
            + (s.theta_ddot_ref * 0.0)
        )

    base = {"preset": "paper-hL0.10", "model": {"drive": "torque"}}
    built_in = _run({**base, "control": {**PD, "feedforward": False}})
    as_callable = _run({**base, "control": {"law": law}})
    a, b = built_in.residual_vibration(), as_callable.residual_vibration()
    # the closed-loop hub mode is reported apart, not as the residual frequency
    assert [m.kind for m in a.hub] == ["hub"] and a.hub[0].frequency_rad_s < 100.0
    assert a.beam[0].frequency_rad_s > 1000.0
    for x, y in ((a.beam, b.beam), (a.hub, b.hub)):
        # the modes that matter (the smallest are at the integration's rounding, in any order)
        largest = x[0].tip_amplitude
        mine = {m.mode: m for m in x if m.tip_amplitude > 1e-3 * largest}
        theirs = {m.mode: m for m in y}
        for mode, m in mine.items():
            n = theirs[mode]
            # eigenvalues of the same closed-loop matrices, formed by two paths: equal far
            # beyond the printed digits, not to the last bit (numpy 1.24 differs at ~2e-9)
            assert m.frequency_rad_s == pytest.approx(n.frequency_rad_s, rel=1e-7)
            assert m.damping_ratio == pytest.approx(n.damping_ratio, rel=1e-7)
            # the two runs integrate the law by different paths (the linear part, the
            # remainder): their states differ by ~1e-6 of the hub mode's motion
            assert m.tip_amplitude == pytest.approx(n.tip_amplitude, rel=2e-3)
    assert built_in.residual_lines() == as_callable.residual_lines()


def test_the_exact_variant_says_why_it_gives_no_amplitudes():
    result = _run(
        {"preset": "paper-hL0.10", "beam": {"height": 0.00725}, "model": {"variant": "exact",
                                                                         "terms": 8}}
    )  # fmt: skip
    vibration = result.residual_vibration()
    assert not vibration.beam and "small-deflection limit" in vibration.note
    assert np.isnan(result.summary()["residual_frequency_rad_s"])
    assert "not given (no modal amplitudes for variant 'exact'" in result.residual_lines()[0]


def test_a_result_read_back_rebuilds_the_same_residual(tmp_path):
    result = _run(CASES["PD law"])
    back = spinbeam.load_result(result.save(tmp_path / "run"))
    a, b = result.residual_vibration(), back.residual_vibration()
    assert [m.frequency_rad_s for m in a.beam] == pytest.approx([m.frequency_rad_s for m in b.beam])
    assert [m.tip_amplitude for m in a.beam] == pytest.approx([m.tip_amplitude for m in b.beam])


def _ringing(result, guess):
    """The frequency and amplitude the tip rings at after the maneuver, measured: a
    least-squares fit of ``a + b cos ωt + c sin ωt`` to the sampled ``w(L)`` (independent
    of any linearisation)."""
    from scipy.optimize import least_squares

    after = result.t > result.maneuver_end + 1e-12
    t = result.t[after] - result.t[after][0]
    w = result.tip_deflection[after]

    def basis(omega):
        return np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])

    def misfit(p):
        a = basis(p[0])
        return a @ np.linalg.lstsq(a, w, rcond=None)[0] - w

    omega = float(least_squares(misfit, [guess]).x[0])
    coefficients = np.linalg.lstsq(basis(omega), w, rcond=None)[0]
    return omega, float(np.hypot(coefficients[1], coefficients[2]))


# a slender beam spun up to 60 rad/s and left spinning, and the Kane spin-up beam to 15 rad/s
SPINNING = {
    "torque": {"preset": "paper-hL0.10", "beam": {"height": 0.0145},
               "maneuver": {"profile": "spin-up", "rate": 60.0, "duration": 0.1},
               "model": {"variant": "exact", "drive": "torque"}, "simulation": {"t_end": 0.4}},
    "velocity": {"preset": "spin-up", "maneuver": {"profile": "spin-up", "rate": 15.0,
                                                  "duration": 6.0},
                 "model": {"variant": "exact", "shear": True, "rotary_inertia": True},
                 "simulation": {"t_end": 9.0}},
}  # fmt: skip


@pytest.mark.parametrize("drive", list(SPINNING))
def test_the_exact_residual_is_what_the_spinning_beam_rings_at(drive):
    # linearised about the stretched equilibrium at the final rate (Coriolis coupling and,
    # for a free hub, the deformed inertia included): the frequency is the measured one to
    # 1e-5 (the straight, unstretched beam's would be 40 % low on the spin-up beam) and the
    # amplitude the fitted one within the nonlinear terms' share (0.04 % torque, 1.1 %
    # velocity: the spin-up beam rings at 0.7 % of its length)
    result = _run(SPINNING[drive])
    vibration = result.residual_vibration()
    assert not vibration.note and vibration.beam
    mode = vibration.beam[0]
    omega, amplitude = _ringing(result, mode.frequency_rad_s)
    assert mode.frequency_rad_s == pytest.approx(omega, rel=1e-5)
    assert mode.tip_amplitude == pytest.approx(amplitude, rel=0.02 if drive == "velocity" else 2e-3)
    summary = result.summary()
    assert summary["residual_frequency_rad_s"] == mode.frequency_rad_s
    if drive == "torque":  # the free hub's rate from its angular momentum, stretch included
        assert 59.9 < vibration.spin_rate < 60.0
    else:
        assert vibration.spin_rate == 15.0


def test_the_exact_linearisation_about_spin_reduces_to_the_stiffened_beam():
    # to first order in (Ω/ω_axial)² the exact beam's tangent about its stretched
    # equilibrium is paper's K + Ω²(K_σ − M_e): equal frequencies within that order
    from spinbeam.simulation.simulate import equations_of

    case = spinbeam.load_config(
        {"preset": "paper-hL0.10", "model": {"variant": "exact", "terms": 8}}
    )
    exact = equations_of(case)
    paper = equations_of(spinbeam.load_config({"preset": "paper-hL0.10",
                                               "model": {"terms": 8}}))  # fmt: skip
    at_rest = exact.about_spin(0.0)
    assert at_rest.damping is None and np.all(exact.spin_equilibrium(0.0) == 0.0)
    for rate in (100.0, 300.0):
        mine = np.sort(np.abs(_eigenvalues(exact.about_spin(rate))))[::2][:2]
        theirs = paper.about_spin(rate).modes().omega[:2]
        axial = 1.5708 * math.sqrt(case.beam.youngs_modulus / case.beam.density) / case.beam.length
        np.testing.assert_allclose(mine, theirs, rtol=20 * (rate / axial) ** 2 + 1e-3)


def _eigenvalues(system):
    n = system.mass.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    damping = np.zeros((n, n)) if system.damping is None else system.damping
    a[n:] = -np.linalg.solve(system.mass, np.hstack([system.stiffness, damping]))
    return np.linalg.eigvals(a)


def test_the_static_deflection_is_the_equilibrium_the_run_settles_to():
    """A PD law too slow to track the maneuver leaves the hub turning at 12 rad/s when it
    ends: the linear projection of that state alone put the equilibrium off by more than
    the static deflection itself, and the hub mode of the two variants 10x apart. The
    equilibrium is found from the equations: it is where the damped run settles, and the
    variants agree on the hub mode."""
    hub = {}
    for variant in ("paper", "exact"):
        config = {
            "preset": "paper-hL0.10",
            "beam": {"height": 0.02},
            "model": {"variant": variant, "drive": "torque", "terms": 6},
            "loads": {"gravity": 9.81, "tip_force": 2.0},
            "control": {"law": "pd", "kp": 50.0, "kd": 5.0},
            "simulation": {"t_end": 0.3},
        }
        vibration = _run(config).residual_vibration()
        settled = _run({**config, "simulation": {"t_end": 3.0}}).tip_deflection[-1]
        assert abs(settled) > 1e-4  # a static deflection of 0.42 mm
        assert vibration.static_tip == pytest.approx(settled, rel=1e-4), variant
        (hub[variant],) = vibration.hub
    assert hub["exact"].tip_amplitude == pytest.approx(hub["paper"].tip_amplitude, rel=0.05)


def test_the_undamped_static_deflection_under_gravity_is_the_equilibrium():
    """Undamped and open loop (the real-mode path): gravity's stiffening is not in the
    linear model, so the projection alone put the static deflection of the slewed beam off
    (paper: -0.2545 mm where it settles at -0.2603 mm). The equilibrium from the equations
    is where a heavily damped run of the same case settles."""
    for variant in ("paper", "exact"):
        config = {
            "preset": "paper-hL0.05",
            "model": {"variant": variant, "terms": 6},
            "loads": {"gravity": 9.81},
            "maneuver": {"angle": 1.0},
        }
        vibration = _run(config).residual_vibration()
        damped = {**config, "damping": {"modal": 0.3}, "simulation": {"t_end": 1.0}}
        settled = _run(damped).tip_deflection[-1]
        assert abs(settled) > 1e-4  # 0.26 mm
        assert vibration.static_tip == pytest.approx(settled, rel=1e-5), variant
