"""Initial conditions and external loads.

Checks: a released first mode rings at the first frequency of the modal analysis and keeps
its amplitude (undamped); the pluck starts from the static tip-load shape; static
deflections under a tip force, a distributed load and gravity equal the Timoshenko
cantilever formulas (e.g. Timoshenko & Gere, *Mechanics of Materials*; the tip-load shear
term F L/κGA); the hub torque balances the loads' moment; energy balances with the loads'
work; a pendulum under gravity swings symmetrically about the vertical.
"""

import math

import numpy as np
import pytest

import spinbeam
from spinbeam import ConfigError, load_config
from spinbeam.analyses.modal import natural_frequencies
from spinbeam.simulation.simulate import equations_of

PLUCK = {
    "preset": "paper-hL0.10",
    "model": {"variant": "paper"},
    "maneuver": {"profile": "constant", "rate": 0.0},
    "simulation": {"t_end": 0.2, "dt": 1e-5},
}
HELD = {
    "preset": "paper-hL0.10",
    "model": {"variant": "linear"},
    "maneuver": {"profile": "constant", "rate": 0.0},
    "damping": {"modal": 0.3},
    "simulation": {"t_end": 0.3, "dt": 1e-4},
}


def _balance(r):
    balance = r.energy - r.energy[0] - r.work
    if "dissipated_work" in r.signals:
        balance = balance + r.dissipated_work
    if "load_work" in r.signals:
        balance = balance - r.load_work
    scale = max(np.abs(r.energy).max(), np.abs(r.signals.get("load_work", r.work)).max())
    return float(np.abs(balance).max() / scale)


@pytest.mark.parametrize("bending", ["in-plane", "out-of-plane"])
def test_a_released_first_mode_rings_at_the_first_frequency(bending):
    config = PLUCK | {"model": {"variant": "paper", "bending": bending}}
    omega = natural_frequencies(load_config(config), count=1).frequencies[0]
    r = spinbeam.run(load_config(config | {"initial": {"modal_amplitudes": [0.004]}}))
    assert r.stats["modes"] > 1
    # w(L) = a cos(ω₁ t) exactly: the frequency to 1e-6 and the amplitude kept
    assert np.abs(r.tip_deflection - 0.004 * np.cos(omega * r.t)).max() < 1e-6 * 0.004


def test_modal_velocities_start_a_sine():
    case = load_config(PLUCK | {"initial": {"modal_velocities": [0.0, 1.0]}})
    shapes, omega = equations_of(case).clamped_mode_shapes()
    r = spinbeam.run(case)
    tip = r.matrices.rows["tip_deflection"] @ shapes[:, 1]  # mode 2 at the tip (max |w| = 1)
    expected = tip * np.sin(omega[1] * r.t) / omega[1]
    assert np.abs(r.tip_deflection - expected).max() < 1e-6 * np.abs(expected).max()


def test_the_pluck_starts_from_the_static_tip_load_shape():
    r = spinbeam.run(load_config(PLUCK | {"initial": {"tip_deflection": 0.005}}))
    assert r.tip_deflection[0] == pytest.approx(0.005, rel=1e-12)
    m = r.matrices
    shape = np.linalg.solve(m.stiffness, m.rows["tip_deflection"])
    assert np.allclose(r.coordinates[0], shape * 0.005 / (m.rows["tip_deflection"] @ shape))
    assert np.abs(r.tip_deflection).max() <= 0.005 * (1 + 1e-9)  # released at its largest
    assert _balance(r) < 1e-7


def test_hub_angle_and_rate_start_a_free_hub():
    config = {
        "preset": "paper-hL0.10",
        "model": {"variant": "linear", "drive": "torque"},
        "maneuver": {"profile": "constant", "rate": 0.0},
        "initial": {"angle": 0.3, "rate": 2.0},
        "simulation": {"t_end": 0.1},
    }
    r = spinbeam.run(config)
    assert np.allclose(r.theta, 0.3 + 2.0 * r.t, atol=1e-12)  # no torque, no deformation
    assert np.abs(r.tip_deflection).max() < 1e-12


@pytest.mark.parametrize(
    ("initial", "model", "key"),
    [
        ({"rate": 1.0}, {"drive": "velocity"}, "initial.rate"),
        ({"modal_amplitudes": [0.1] * 30}, {"terms": 6}, "initial.modal_amplitudes"),
        ({"tip_deflection": 0.01, "modal_amplitudes": [0.01]}, {}, "initial.tip_deflection"),
        ({"angle": "up"}, {}, "initial.angle"),
        ({"modal_velocities": [math.nan]}, {}, "initial.modal_velocities"),
        ({"pluck": 1.0}, {}, "initial.pluck"),
    ],
)
def test_bad_initial_conditions_are_refused(initial, model, key):
    with pytest.raises(ConfigError) as info:
        spinbeam.run(load_config({"preset": "paper-hL0.10", "model": model, "initial": initial}))
    assert info.value.key == key, str(info.value)


def test_static_tip_force():
    r = spinbeam.run(load_config(HELD | {"loads": {"tip_force": 10.0}}))
    b = r.case.beam
    length = b.length
    static = 10 * length**3 / (3 * b.bending_stiffness) + 10 * length / b.shear_stiffness
    assert r.tip_deflection[-1] == pytest.approx(static, rel=1e-6)
    assert r.hub_torque[-1] == pytest.approx(-10 * length, rel=1e-6)  # the hub holds it
    assert _balance(r) < 1e-5


def test_static_distributed_load_and_its_time_factor():
    config = HELD | {
        "loads": {"distributed": [2.0], "distributed_time": {"times": [0, 0.05], "values": [0, 1]}}
    }
    r = spinbeam.run(load_config(config))
    b = r.case.beam
    length, q = b.length, 2.0
    static = q * length**4 / (8 * b.bending_stiffness) + q * length**2 / (2 * b.shear_stiffness)
    assert r.tip_deflection[-1] == pytest.approx(static, rel=1e-6)
    assert r.hub_torque[-1] == pytest.approx(-q * length**2 / 2, rel=1e-6)


def test_gravity_sag_of_a_horizontal_beam_with_its_tip_mass():
    r = spinbeam.run(load_config(HELD | {"loads": {"gravity": 9.81}}))
    b, tip = r.case.beam, r.case.tip
    length, m, g = b.length, b.mass_per_length, 9.81
    ei, kga = b.bending_stiffness, b.shear_stiffness
    static = -g * (
        m * length**4 / (8 * ei) + tip.mass * length**3 / (3 * ei)
        + m * length**2 / (2 * kga) + tip.mass * length / kga
    )  # fmt: skip
    assert r.tip_deflection[-1] == pytest.approx(static, rel=1e-6)
    assert r.hub_torque[-1] == pytest.approx(g * (m * length**2 / 2 + tip.mass * length), rel=1e-6)


def test_gravity_stiffens_a_hanging_beam_in_the_stiffening_variants():
    # hanging down (θ = −π/2 with gravity −π/2): tension raises the frequency for 'paper',
    # not for 'linear'
    def frequency(variant):
        config = PLUCK | {
            "model": {"variant": variant},
            "initial": {"angle": -math.pi / 2, "modal_amplitudes": [1e-4]},
            "loads": {"gravity": 9.81},
        }
        r = spinbeam.run(load_config(config))
        crossings = np.flatnonzero(np.diff(np.sign(r.tip_deflection)) != 0)
        return np.pi * (crossings.size - 1) / (r.t[crossings[-1]] - r.t[crossings[0]])

    assert frequency("paper") > frequency("linear") * (1 + 1e-5)


def test_a_pendulum_under_gravity_conserves_energy():
    config = {
        "preset": "paper-hL0.10",
        "model": {"variant": "paper", "drive": "torque"},
        "maneuver": {"profile": "constant", "rate": 0.0},
        "initial": {"angle": -1.0},
        "loads": {"gravity": 9.81},
        "simulation": {"t_end": 1.5, "dt": 2e-4},
    }
    r = spinbeam.run(load_config(config))
    assert r.theta.min() == pytest.approx(-math.pi + 1.0, abs=2e-4)  # symmetric about −π/2
    assert _balance(r) < 1e-6


def test_timed_tip_loads_on_a_free_hub_balance_energy_and_a_callable_matches_the_table():
    table = {"times": [0.0, 0.01, 0.02], "values": [0.0, 5.0, 0.0]}
    config = {
        "preset": "paper-hL0.10",
        "model": {"variant": "full", "drive": "torque"},
        "maneuver": {"profile": "constant", "rate": 0.0},
        "loads": {"tip_force": table, "tip_moment": 0.5},
        "simulation": {"t_end": 0.1, "dt": 2e-5},
    }
    r = spinbeam.run(load_config(config))
    assert _balance(r) < 1e-6
    assert r.stats["method"] == "etd (compiled)"  # tables and constants are exact forcing
    from spinbeam.inputs.loads import Loads

    case = load_config(config)
    import dataclasses

    callable_case = dataclasses.replace(
        case,
        loads=Loads(tip_force=lambda t: float(np.interp(t, table["times"], table["values"])),
                    tip_moment=0.5),
    )  # fmt: skip
    other = spinbeam.run(callable_case)
    peak = np.abs(r.tip_deflection).max()
    assert np.abs(other.tip_deflection - r.tip_deflection).max() < 1e-5 * peak


def test_loads_make_out_of_plane_runs_meaningful():
    config = HELD | {"model": {"variant": "paper", "bending": "out-of-plane"}}
    r = spinbeam.run(load_config(config | {"loads": {"distributed": [-5.0]}}))
    assert r.tip_deflection[-1] < 0.0
    assert r.hub_torque[-1] == pytest.approx(0.0, abs=1e-12)  # no moment about the spin axis


@pytest.mark.parametrize(
    ("loads", "model", "key"),
    [
        ({"gravity": 9.81}, {"bending": "out-of-plane"}, "loads.gravity"),
        ({"tip_force": "strong"}, {}, "loads.tip_force"),
        ({"tip_force": {"times": [0, 1]}}, {}, "loads.tip_force.values"),
        ({"tip_force": {"times": [0, 1], "values": [1]}}, {}, "loads.tip_force.values"),
        ({"tip_force": {"times": [1, 0], "values": [1, 2]}}, {}, "loads.tip_force.times"),
        ({"tip_force": {"time": [0], "values": [1]}}, {}, "loads.tip_force.time"),
        ({"distributed": []}, {}, "loads.distributed"),
        ({"gravity": -9.81}, {}, "loads.gravity"),
        ({"wind": 1.0}, {}, "loads.wind"),
    ],
)
def test_bad_loads_are_refused(loads, model, key):
    with pytest.raises(ConfigError) as info:
        load_config({"preset": "paper-hL0.10", "model": model, "loads": loads})
    assert info.value.key == key, str(info.value)


def test_a_load_function_that_returns_nan_is_an_error():
    import dataclasses

    from spinbeam.inputs.loads import Loads

    case = load_config(HELD)
    bad = dataclasses.replace(case, loads=Loads(tip_force=lambda t: math.nan))
    with pytest.raises(ConfigError, match=r"loads\.tip_force"):
        spinbeam.run(bad)


def test_new_sections_round_trip_through_the_config_dict():
    config = {
        "preset": "paper-hL0.10",
        "model": {"drive": "torque"},
        "initial": {"angle": 0.1, "modal_amplitudes": [0.001]},
        "loads": {"tip_force": {"times": [0, 0.1], "values": [1, 0]}, "gravity": 9.81},
        "damping": {"rayleigh": {"mass": 1.0, "stiffness": 1e-6}},
        "control": {"law": "pd", "kp": 100.0, "kd": 5.0, "saturation": 50.0},
    }
    case = load_config(config)
    again = load_config(spinbeam.case_to_dict(case))
    assert spinbeam.case_to_dict(again) == spinbeam.case_to_dict(case)
    assert again.control.saturation == 50.0 and again.damping.rayleigh_stiffness == 1e-6
