"""Operating points from a run: ``linearize`` and ``natural_frequencies`` about the steady
state a run passes through at a time t.

Physics checks: under the torque drive the spin rate is the one that holds the run's
angular momentum, which the free hub conserves once the torque is off (so it equals the
maneuver's final rigid-body rate, H/μ, for the small-deflection model, and solves
m(e*) Ω = H with the stretched beam's inertia for the exact one); the loads and gravity act
at their values and hub angle at t (the model equals steady spin with those loads held
constant, and differs from the one with the loads of t = 0); under gravity only a hub at
rest is an operating point.
"""

import json

import numpy as np
import pytest

import spinbeam
from spinbeam import ConfigError, linearize, natural_frequencies
from spinbeam.simulation.simulate import equations_of

SLENDER = {"preset": "paper-hL0.10", "beam": {"height": 0.00725}}
FINAL_RATE = 30.0  # rad/s: the spin-up's rigid-body rate from t = 0.2 s on


def _spin_up(variant):
    return {
        **SLENDER,
        "model": {"drive": "torque", "variant": variant, "terms": 6},
        "maneuver": {"profile": "spin-up", "rate": FINAL_RATE, "duration": 0.2},
        "simulation": {"t_end": 0.4, "dt": 0.001, "rtol": 1e-5},
    }


@pytest.fixture(scope="module")
def spin_ups():
    with pytest.warns(spinbeam.SmallDeflectionWarning):  # paper, past 0.15 L: the point
        paper = spinbeam.run(_spin_up("paper"))
    return {"paper": paper, "exact": spinbeam.run(_spin_up("exact"))}


@pytest.mark.parametrize("variant", ["paper", "exact"])
def test_a_torque_run_linearises_about_the_rate_its_angular_momentum_holds(spin_ups, variant):
    run = spin_ups[variant]
    model = linearize(run, time=0.4)
    point = model.point
    assert point.source == "run at t = 0.4 s" and point.time == pytest.approx(0.4)
    eom = equations_of(run.case)
    held = FINAL_RATE * eom.mu  # ∫M dt of the spin-up: the momentum the free hub keeps
    if variant == "paper":  # H/μ: the maneuver's final rate (momentum conserved to 1e-9)
        assert point.spin_rate == pytest.approx(FINAL_RATE, rel=1e-9)
    else:  # m(e*) Ω = H, with the stretched beam's larger inertia: a little below 30
        e = eom.spin_equilibrium(point.spin_rate, loaded=True)
        m = eom.exact
        inertia = eom.mu + 2.0 * float(m.first_moment @ e) + float(e @ m.translational @ e)
        assert inertia * point.spin_rate == pytest.approx(held, rel=1e-6)
        assert 29.99 < point.spin_rate < FINAL_RATE
    # the rate the jittering hub turns at on average once the torque is off
    tail = run.t > 0.25
    assert np.mean(run.theta_dot[tail]) == pytest.approx(point.spin_rate, rel=1e-3)
    # and the model is the steady-spin model at that rate, for linearize and for modes
    steady = linearize(_spin_up(variant), point.spin_rate)
    np.testing.assert_allclose(model.A, steady.A, rtol=1e-9, atol=1e-12 * np.abs(steady.A).max())
    modes = natural_frequencies(run, time=0.4, free_hub=True, count=3)
    expected = natural_frequencies(_spin_up(variant), point.spin_rate, free_hub=True, count=3)
    np.testing.assert_allclose(modes.frequencies, expected.frequencies, rtol=1e-9)
    assert "about the run at t = 0.4 s" in repr(modes)


GRAVITY_RUN = {
    **SLENDER,
    "model": {"drive": "velocity", "variant": "exact", "terms": 6},
    "maneuver": {"profile": "quintic", "angle": 0.5 * np.pi, "duration": 0.2},
    "loads": {"gravity": 9.81, "tip_force": {"times": [0.0, 0.2], "values": [0.0, 20.0]}},
    "simulation": {"t_end": 0.3, "dt": 0.002, "rtol": 1e-4},
}


@pytest.fixture(scope="module")
def raised():
    return spinbeam.run(GRAVITY_RUN)


def test_the_loads_and_the_hub_angle_are_the_runs_at_that_time(raised):
    # raised to vertical: at t = 0.3 s the hub is at rest at π/2 under gravity and the
    # 20 N tip force the ramp reached; the model is the one of those loads held constant
    model = linearize(raised, time=0.3)
    assert model.point.spin_rate == 0.0 and model.point.angle == pytest.approx(0.5 * np.pi)
    held = {**GRAVITY_RUN, "initial": {"angle": 0.5 * np.pi},
            "loads": {"gravity": 9.81, "tip_force": 20.0}}  # fmt: skip
    steady = linearize(held)
    np.testing.assert_allclose(model.A, steady.A, rtol=1e-9, atol=1e-12 * np.abs(steady.A).max())
    # not the loads of t = 0 (no tip force) nor gravity at the initial angle
    unloaded = linearize({**held, "loads": {"gravity": 9.81}})
    horizontal = linearize({**held, "initial": {"angle": 0.0}})
    for other in (unloaded, horizontal):
        assert np.max(np.abs(other.frequencies()[1:3] / model.frequencies()[1:3] - 1)) > 1e-3
    modes = natural_frequencies(raised, time=0.3, count=2)
    expected = natural_frequencies(held, count=2)
    np.testing.assert_allclose(modes.frequencies, expected.frequencies, rtol=1e-9)


def test_under_gravity_only_a_hub_at_rest_is_an_operating_point(raised):
    with pytest.raises(ConfigError, match=r"^time: expected a time the hub is at rest"):
        linearize(raised, time=0.1)  # mid-slew


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda r: linearize(r), r"^time: expected the time \(s\) of the run's state"),
        (lambda r: linearize(r, 3.0, time=0.1), r"^spin_rate: expected no spin rate with a run"),
        (lambda r: linearize(r, time=0.5), r"^time: expected a time within the run, 0 to 0.3 s"),
        (lambda r: linearize(r, time=float("nan")), r"^time: expected a time within the run"),
        (lambda r: linearize(r, time="0.1"), r"^time: expected a time within the run"),
        (lambda r: linearize(GRAVITY_RUN, time=0.1), r"^time: expected a run's result"),
        (lambda r: natural_frequencies(r, time=-1.0), r"^time: expected a time within the run"),
    ],
)
def test_bad_operating_point_arguments_are_one_line(raised, call, message):
    with pytest.raises(ConfigError, match=message):
        call(raised)


def test_spinbeam_linearize_and_modes_take_a_saved_run(tmp_path, cli):
    run = tmp_path / "run.npz"
    r = cli("simulate", "--preset", "paper-hL0.10", "--drive", "torque", "--out", run)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "m.npz"
    r = cli("linearize", "--result", run, "--time", "0.05", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "about the run at t = 0.05 s" in r.stdout
    result = spinbeam.load_result(run)
    expected = linearize(result, time=0.05)
    with np.load(out) as data:
        np.testing.assert_array_equal(data["A"], expected.A)
        point = json.loads(str(data["operating_point"]))
    assert point["source"] == "run at t = 0.05 s"
    assert point["spin_rate"] == pytest.approx(expected.spin_rate, rel=1e-12)
    csv = tmp_path / "modes.csv"
    r = cli("modes", "--result", run, "--time", "0.05", "--count", "2", "--out", csv)
    assert r.returncode == 0, r.stderr
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("spin_rate,mode,frequency_rad_s") and len(rows) == 1 + 3


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["linearize", "--result", "RUN", "--out", "m.npz"], "--time: expected the time"),
        (
            ["linearize", "--preset", "paper-hL0.10", "--time", "0.1", "--out", "m.npz"],
            "--time: expected --result FILE.npz too",
        ),
        (
            ["linearize", "--result", "RUN", "--time", "9", "--out", "m.npz"],
            "--time: expected a time within the run",
        ),
        (
            ["linearize", "--result", "RUN", "--time", "0.1", "--spin-rate", "2", "--out", "m.npz"],
            "--spin-rate: expected no spin rate with --result",
        ),
        (
            ["modes", "--result", "RUN", "--time", "0.1", "--plot", "c.png"],
            "--plot: expected --spin-rate",
        ),
        (
            ["modes", "--preset", "paper-hL0.10", "--out", "c.csv"],
            "--spin-rate: expected spin rates",
        ),
        (
            ["modes", "--result", "RUN", "--time", "9", "--out", "c.csv"],
            "--time: expected a time within the run",
        ),
    ],
)
def test_bad_run_state_options_are_one_line(tmp_path, cli, args, message):
    run = tmp_path / "run.npz"
    spinbeam.run({"preset": "paper-hL0.10", "simulation": {"t_end": 0.2}}).save(run)
    outputs = ("m.npz", "c.csv", "c.png")
    args = [str(run) if a == "RUN" else str(tmp_path / a) if a in outputs else a for a in args]
    r = cli(*args)
    assert r.returncode == 2
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not any(p.name in outputs for p in tmp_path.iterdir())
