"""Feedback torque laws: the PD law from TOML, callables from Python, saturation, failures."""

import dataclasses
import math

import numpy as np
import pytest

import spinbeam
from spinbeam import ConfigError, Control, load_config

BASE = {
    "preset": "paper-hL0.10",
    "model": {"variant": "paper", "drive": "torque", "terms": 6},
    "simulation": {"t_end": 0.3},
}
PD = {"law": "pd", "kp": 200.0, "kd": 20.0}


def test_a_pd_slew_reaches_the_reference_and_reports_its_torque():
    r = spinbeam.run(load_config(BASE | {"control": PD}))
    assert r.status == "ok"
    assert r.theta[-1] == pytest.approx(math.pi / 2, abs=1e-4)
    # the reported hub torque is the law's: M = μ θ̈_ref + kp (θ_ref − θ) + kd (θ̇_ref − θ̇)
    theta, rate, accel = r.case.maneuver.kinematics(r.t)
    mu = r.matrices.rigid_inertia
    law = mu * accel + 200.0 * (theta - r.theta) + 20.0 * (rate - r.theta_dot)
    assert np.allclose(r.hub_torque, law, rtol=0, atol=1e-9 * np.abs(law).max())


def test_the_pd_law_in_the_linear_part_equals_the_same_law_as_a_callable():
    pd = spinbeam.run(load_config(BASE | {"control": PD}).with_simulation(rtol=1e-9))
    mu = pd.matrices.rigid_inertia

    def law(t, s):
        return (
            200.0 * (s.theta_ref - s.theta)
            + 20.0 * (s.theta_dot_ref - s.theta_dot)
            + mu * s.theta_ddot_ref
        )

    case = dataclasses.replace(load_config(BASE | {"control": PD}), control=Control(law=law))
    other = spinbeam.run(case)
    peak = np.abs(pd.tip_deflection).max()
    assert np.abs(other.tip_deflection - pd.tip_deflection).max() < 1e-5 * peak
    assert pd.stats["steps"] < other.stats["steps"]  # the linear part is exact


def test_the_pd_slew_balances_energy_with_the_law_as_hub_work():
    r = spinbeam.run(
        load_config(
            BASE | {"model": {"variant": "full", "drive": "torque", "terms": 6}, "control": PD}
        ).with_simulation(dt=2e-5)
    )
    balance = r.energy - r.energy[0] - r.work
    assert np.abs(balance).max() < 1e-6 * np.abs(r.work).max()


def test_saturation_limits_the_torque():
    r = spinbeam.run(
        load_config(BASE | {"control": PD | {"saturation": 20.0}, "simulation": {"t_end": 0.15}})
    )
    assert np.abs(r.hub_torque).max() <= 20.0 * (1 + 1e-12)
    assert np.abs(r.hub_torque).max() > 19.9  # it is reached: the slew asks for more


def test_the_state_exposes_the_named_signals():
    seen = {}

    def law(t, s):
        if not seen:
            seen.update(
                theta=s.theta,
                tip_deflection=s.tip_deflection,
                root_moment=s.root_moment,
                tip_slope=s.tip_slope,
                root_shear=s.root_shear,
                ref=s.theta_ref,
            )
        return 0.0

    case = dataclasses.replace(load_config(BASE), control=Control(law=law))
    spinbeam.run(case.with_simulation(t_end=1e-3))
    assert set(seen) == {"theta", "tip_deflection", "root_moment", "tip_slope", "root_shear", "ref"}


def test_a_law_returning_nan_or_a_wrong_name_is_a_clear_error():
    case = load_config(BASE)
    with pytest.raises(ConfigError, match=r"control\.law.*nan at t = "):
        spinbeam.run(dataclasses.replace(case, control=Control(law=lambda t, s: math.nan)))
    with pytest.raises(AttributeError, match="no signal 'tip_deflectoin'"):
        spinbeam.run(dataclasses.replace(case, control=Control(law=lambda t, s: s.tip_deflectoin)))
    with pytest.raises(ConfigError, match=r"control\.law"):
        spinbeam.run(dataclasses.replace(case, control=Control(law=lambda t, s: "big")))


@pytest.mark.parametrize(
    ("config", "key"),
    [
        ({"control": PD, "model": {"drive": "velocity"}}, "control.law"),
        ({"control": {"law": "pid", "kp": 1.0}}, "control.law"),
        ({"control": {"law": "pd"}}, "control.kp"),
        ({"control": PD | {"kp": -1.0}}, "control.kp"),
        ({"control": PD | {"saturation": 0.0}}, "control.saturation"),
        ({"control": PD | {"reference": "spin-up"}}, "control.reference"),
        ({"control": PD | {"gain": 1.0}}, "control.gain"),
    ],
)
def test_bad_control_sections_are_refused(config, key):
    merged = BASE | config
    if "model" in config:
        merged["model"] = BASE["model"] | config["model"]
    with pytest.raises(ConfigError) as info:
        load_config(merged)
    assert info.value.key == key, str(info.value)


def test_a_pd_slew_from_a_toml_file_through_the_command_line(tmp_path, cli):
    config = tmp_path / "slew.toml"
    config.write_text(
        'preset = "paper-hL0.10"\n'
        '[model]\ndrive = "torque"\nterms = 6\n'
        '[maneuver]\nprofile = "quintic"\nangle = 1.5707963267948966\nduration = 0.1\n'
        '[control]\nlaw = "pd"\nkp = 200.0\nkd = 20.0\nsaturation = 400.0\nreference = "quintic"\n'
        "[simulation]\nt_end = 0.2\ndt = 1e-3\n"
    )
    out = tmp_path / "slew.csv"
    r = cli("simulate", "--config", config, "--out", out)
    assert r.returncode == 0, r.stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert data["theta"][-1] == pytest.approx(math.pi / 2, abs=1e-3)
    assert np.abs(data["hub_torque"]).max() <= 400.0 * (1 + 1e-12)


def test_the_pd_law_is_the_same_on_the_compiled_and_numpy_paths(monkeypatch):
    # the linear variant with a PD law has no remainder: the compiled kernel integrates the
    # non-classically damped linear part (and its outputs are mapped back from the blocks)
    underdamped = PD | {"kd": 10.0}  # the compiled kernel takes underdamped blocks only
    case = load_config(
        BASE | {"model": {"variant": "linear", "drive": "torque"}, "control": underdamped}
    )
    fast = spinbeam.run(case)
    assert fast.stats["method"] == "etd (compiled)"
    monkeypatch.setenv("SPINBEAM_COMPILED", "0")
    slow = spinbeam.run(case)
    assert slow.stats["method"] == "etd"
    peak = np.abs(slow.tip_deflection).max()
    assert np.abs(fast.tip_deflection - slow.tip_deflection).max() < 1e-6 * peak
    assert fast.theta[-1] == pytest.approx(math.pi / 2, abs=1e-3)


def test_a_sweep_over_gains_damping_and_loads(tmp_path):
    study = spinbeam.sweep(
        base="paper-hL0.10",
        fixed={"model.drive": "torque", "model.terms": 6, "control.law": "pd", "control.kd": 10.0},
        axes={
            "control.kp": [100.0, 400.0],
            "damping.modal": [0.0, 0.02],
            "loads.tip_force": [0.0, 1.0],
        },
        out=tmp_path / "gains.zarr",
        workers=1,
    )
    ds = study.dataset
    assert ds["peak_tip_deflection"].shape == (2, 2, 2)
    assert list(ds["damping.modal"].values) == [0.0, 0.02]
    assert set(np.ravel(ds["status"].values)) == {"ok"}
    one = spinbeam.run(
        BASE
        | {
            "model": {"drive": "torque", "terms": 6},
            "simulation": {},
            "control": {"law": "pd", "kp": 400.0, "kd": 10.0},
            "damping": {"modal": 0.02},
            "loads": {"tip_force": 1.0},
        }
    )
    stored = float(
        ds["peak_tip_deflection"].sel(
            {"control.kp": 400.0, "damping.modal": 0.02, "loads.tip_force": 1.0}
        )
    )
    assert stored == pytest.approx(one.summary()["peak_tip_deflection"], rel=1e-9)


@pytest.mark.parametrize("compiled", ["0", "1"])
def test_a_run_that_diverges_under_a_law_is_diverged_not_the_laws_fault(monkeypatch, compiled):
    """`full` under a slow PD law on a slender beam: its deformation-dependent hub inertia
    collapses and the state turns non-finite. The law, handed that state, gives NaN: that is
    the run's divergence (status and its diagnosis), not a law returning bad torques (a
    ConfigError blamed control.law before)."""
    monkeypatch.setenv("SPINBEAM_COMPILED", compiled)
    config = {
        "preset": "paper-hL0.10",
        "beam": {"height": 0.02},
        "model": {"variant": "full", "drive": "torque", "terms": 6},
        "loads": {"gravity": 9.81, "tip_force": 2.0},
        "control": {"law": "pd", "kp": 50.0, "kd": 5.0},
        "simulation": {"t_end": 0.3},
    }
    with pytest.warns(spinbeam.SimulationWarning):
        result = spinbeam.run(config)
    assert result.status == "diverged"
    assert "the hub's effective inertia fell to 0.001 of its undeformed value" in result.message
