"""The residual vibration means one thing: the beam's modes after the maneuver, with
amplitudes consistent with the after-peak they describe, hub modes apart, the same numbers
for a law however it is written."""

from __future__ import annotations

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
