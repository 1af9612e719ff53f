"""Maneuver design (``spinbeam.design``, ``spinbeam design``): shapers against closed forms and
an independent oscillator, the profiles, and designs verified by independent runs.

Shaper formulas: Singer & Seering, J. Dyn. Syst. Meas. Control 112 (1990) 76–82 (ZV, ZVD);
Singhose, Seering & Singer, J. Mech. Des. 116 (1994) 654–659 (EI).
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import run_cli

import spinbeam
from spinbeam.analyses.design import Limits, design, verify
from spinbeam.analyses.modal import natural_frequencies
from spinbeam.core.errors import ConfigError
from spinbeam.inputs.config import case_to_dict, load_config
from spinbeam.inputs.maneuvers import Quintic, Table
from spinbeam.inputs.profiles import BangBang, Shaped, Spline, Trapezoid
from spinbeam.inputs.shapers import convolve, design_shaper, vibration
from spinbeam.studies.stiffening import _case_config


# ---------------------------------------------------------------- shapers
def _oscillator_residual(times, amplitudes, omega, zeta):
    """The vibration after the last impulse of ẍ + 2ζωẋ + ω²x = Σ A_i δ(t − t_i), by
    superposing impulse responses, relative to a unit impulse at the last impulse's time:
    both decay alike, so the ratio of their RMS over whole periods (the decay divided out)."""
    wd = omega * math.sqrt(1 - zeta**2)
    t_last = times[-1]
    t = t_last + np.linspace(0.0, 4 * math.pi / wd, 40001)[:-1]  # two whole periods
    x = sum(
        a * np.exp(-zeta * omega * (t - ti)) * np.sin(wd * (t - ti)) / wd
        for ti, a in zip(times, amplitudes, strict=True)
    )
    single = np.exp(-zeta * omega * (t - t_last)) * np.sin(wd * (t - t_last)) / wd
    decay = np.exp(-zeta * omega * (t - t_last))
    return math.sqrt(np.mean((x / decay) ** 2) / np.mean((single / decay) ** 2))


@pytest.mark.parametrize("name", ["zv", "zvd", "zvdd", "ei"])
@pytest.mark.parametrize("zeta", [0.0, 0.03])
def test_shaper_amplitudes_sum_to_one_and_match_the_independent_oscillator(name, zeta):
    s = design_shaper(name, 80.0, zeta, tolerance=0.05)
    assert sum(s.amplitudes) == pytest.approx(1.0, abs=1e-12)
    assert s.times[0] == 0.0 and all(b > a for a, b in zip(s.times, s.times[1:], strict=False))
    for omega in (60.0, 80.0, 95.0):
        independent = _oscillator_residual(s.times, s.amplitudes, omega, zeta)
        assert s.vibration(omega, zeta) == pytest.approx(independent, rel=1e-6, abs=1e-9)
    expected = 0.05 if name == "ei" else 0.0
    assert float(s.vibration(80.0, zeta)) == pytest.approx(expected, abs=1e-9)


def test_zv_and_zvd_closed_forms():
    zeta, omega = 0.05, 50.0
    k = math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    half = math.pi / (omega * math.sqrt(1 - zeta**2))
    zv = design_shaper("zv", omega, zeta)
    assert zv.amplitudes == pytest.approx((1 / (1 + k), k / (1 + k)), rel=1e-14)
    assert zv.times == pytest.approx((0.0, half), rel=1e-14)
    zvd = design_shaper("zvd", omega, zeta)
    assert zvd.amplitudes == pytest.approx(np.array([1, 2 * k, k * k]) / (1 + k) ** 2, rel=1e-14)


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_zvd_has_zero_slope_and_ei_its_hump_at_the_design_frequency(zeta):
    omega, h = 100.0, 1e-3
    zvd = design_shaper("zvd", omega, zeta)
    slope = (zvd.vibration(omega + h, zeta) - zvd.vibration(omega - h, zeta)) / (2 * h)
    assert abs(float(slope)) * omega < 1e-5  # V and V' vanish (V ~ (Δω)²)
    ei = design_shaper("ei", omega, zeta, tolerance=0.05)
    around = ei.vibration(omega * np.linspace(0.97, 1.03, 61), zeta)
    assert float(np.max(around)) == pytest.approx(0.05, abs=1e-6)  # the hump's top
    band = ei.vibration(omega * np.linspace(0.6, 1.4, 4001), zeta)
    assert float(np.min(band)) < 1e-3  # a zero below and above the hump
    # EI tolerates a wider band than ZVD at the 5 % level
    grid = omega * np.linspace(0.5, 1.5, 2001)
    width = {n: np.ptp(grid[design_shaper(n, omega, zeta).vibration(grid, zeta) <= 0.05])
             for n in ("zvd", "ei")}  # fmt: skip
    assert width["ei"] > width["zvd"]


def test_two_mode_shaper_cancels_both_modes():
    s = convolve([design_shaper("zv", 30.0), design_shaper("zv", 200.0)])
    assert len(s.times) == 4 and sum(s.amplitudes) == pytest.approx(1.0)
    assert float(s.vibration(30.0)) < 1e-12 and float(s.vibration(200.0)) < 1e-12
    assert vibration(s.times, s.amplitudes, 30.0) == pytest.approx(s.vibration(30.0))


@pytest.mark.parametrize(
    "kwargs, key",
    [
        ({"name": "zx", "frequency": 10.0}, "design.method"),
        ({"name": "zv", "frequency": -1.0}, "design.frequency"),
        ({"name": "zv", "frequency": 10.0, "damping_ratio": 1.0}, "design.damping_ratio"),
        ({"name": "ei", "frequency": 10.0, "tolerance": 0.0}, "design.tolerance"),
    ],
)
def test_bad_shaper_requests_name_the_key(kwargs, key):
    with pytest.raises(ConfigError, match=f"^{key}: "):
        design_shaper(**kwargs)


# ---------------------------------------------------------------- profiles
@pytest.mark.parametrize(
    "maneuver",
    [
        BangBang(angle=1.2, duration=0.2),
        Trapezoid(angle=1.2, duration=0.2, ramp=0.25),
        Shaped(
            base="trapezoid",
            angle=1.2,
            duration=0.15,
            impulse_times=(0.0, 0.02, 0.05),
            impulse_amplitudes=(0.3, 0.5, 0.2),
        ),
        Spline(angle=1.2, duration=0.2, correction=(0.01, -0.03, 0.02, 0.005)),
    ],
    ids=lambda m: m.profile,
)
def test_rest_to_rest_profiles_are_consistent_and_round_trip(maneuver):
    end = maneuver.active_until
    t = np.linspace(0.0, end, 200001)
    theta, rate, accel = maneuver.kinematics(t)
    assert theta[0] == 0.0 and theta[-1] == pytest.approx(1.2, rel=1e-12)
    assert rate[0] == 0.0 and abs(rate[-1]) < 1e-9
    inner = slice(10, -10)  # (np.gradient is one-sided at the ends)
    assert np.abs(np.gradient(theta, t) - rate)[inner].max() < 1e-5 * np.abs(rate).max()
    breaks = np.asarray(maneuver.breakpoints)
    smooth = np.min(np.abs(t[:, None] - breaks[None, :]), axis=1) > 3 * (t[1] - t[0])
    smooth[:10] = smooth[-10:] = False  # away from θ̈'s jumps (a bang-bang's) and the ends
    assert np.abs(np.gradient(rate, t) - accel)[smooth].max() < 1e-5 * np.abs(accel).max()
    after = maneuver.kinematics(np.array([end + 0.1]))
    assert [float(v[0]) for v in after] == pytest.approx([1.2, 0.0, 0.0])
    # the exact forcing the integrator sees is the same function
    poly = maneuver.acceleration_polynomial()
    assert np.abs(poly(t[:-1]) - accel[:-1]).max() < 1e-9 * np.abs(accel).max()
    config = case_to_dict(load_config({"preset": "paper-hL0.10", "maneuver": maneuver.to_config()}))
    assert load_config(config).maneuver == maneuver


def test_a_shaped_quintic_with_one_impulse_is_the_quintic():
    case = load_config("paper-hL0.10")
    one = Shaped(base="quintic", angle=math.pi / 2, duration=0.1)
    a = spinbeam.run(case)
    b = spinbeam.run(case.__class__(**{**case.__dict__, "maneuver": one}))
    assert np.array_equal(a.tip_deflection, b.tip_deflection)


@pytest.mark.parametrize(
    "maneuver, key",
    [
        ({"profile": "shaped", "impulse_times": [0, 0.01], "impulse_amplitudes": [0.5, 0.6]},
         "maneuver.impulse_amplitudes"),
        ({"profile": "shaped", "impulse_times": [0.01, 0.02], "impulse_amplitudes": [0.5, 0.5]},
         "maneuver.impulse_times"),
        ({"profile": "shaped", "base": "sine"}, "maneuver.base"),
        ({"profile": "trapezoid", "ramp": 0.6}, "maneuver.ramp"),
        ({"profile": "spline", "correction": []}, "maneuver.correction"),
    ],
)  # fmt: skip
def test_bad_profile_keys_are_one_line_errors(maneuver, key):
    with pytest.raises(ConfigError, match=f"^{key}: "):
        load_config({"preset": "paper-hL0.10", "maneuver": maneuver})


# ---------------------------------------------------------------- designs
def _map_case(preset: str, drive: str, ratio: float, w1tc: float) -> dict:
    base = case_to_dict(load_config(preset))
    w1 = float(natural_frequencies(load_config(preset), 0.0, count=1).frequencies[0])
    return _case_config(base, drive, "paper", w1, ratio, w1tc)


@pytest.mark.parametrize(
    "preset, drive, ratio, w1tc",
    [("paper-hL0.10", "velocity", 0.6, 20.0), ("paper-hL0.10", "torque", 0.4, 50.0)],
)
def test_the_optimal_design_leaves_the_stiffened_beam_still(preset, drive, ratio, w1tc, tmp_path):
    # a case of neither the table nor the docs: the design made on `paper`, checked
    # by a run of the written design.toml and of the sampled maneuver.csv as a table
    config = _map_case(preset, drive, ratio, w1tc)
    d = design(config)
    quintic = d.verify_reference("paper").residual_after
    assert d.verify("paper").residual_after <= 1e-3 * quintic
    if drive == "velocity":  # under the velocity drive `full` has the same beam equations
        assert d.verify("full").residual_after <= 1e-3 * quintic
    # the written files, run again
    d.save(tmp_path / "d", variants=("paper",))
    again = load_config(tmp_path / "d" / "design.toml")
    assert again.maneuver == d.maneuver
    # the sampled maneuver (θ̈ interpolated linearly: another code path than the profile's)
    # reproduces the design's residual to 1 %, both runs at a tolerance tight enough that
    # the integrator's error does not count; SciPy's Radau on the table agrees with ETD to
    # 4 digits (measured: 7.586e-8 and 4.456e-4 of the quintic at 4 terms) but takes
    # minutes, so it is not run here
    table = Table.from_csv(tmp_path / "d" / "maneuver.csv",
                           quantity="theta" if drive == "velocity" else "torque")  # fmt: skip
    tight = d.case.with_simulation(rtol=1e-10)
    exact = verify(tight, d.maneuver, "paper")
    sampled = verify(tight, table, "paper")
    scale = max(exact.residual_after, 1e-9 * exact.peak_during)
    assert abs(sampled.residual_after - exact.residual_after) <= 0.01 * scale
    assert sampled.residual_after <= 1e-3 * quintic
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    assert summary["table"]["residual_agreement"] <= 0.01


def test_stiffening_matters_for_design():
    # at θ̇_max/ω₁ = 0.6 a ZV shaper made on the linear clamped frequency leaves ≥ 10 times
    # the residual the design made on the stiffened model leaves in that model
    config = _map_case("paper-hL0.05", "velocity", 0.6, 25.0)
    optimal = design(config)
    zv = design(config, method="zv", design_variant="linear", basis="clamped")
    zvd = design(config, method="zvd", design_variant="linear", basis="clamped")
    mine = optimal.verify("paper").residual_after
    assert zv.verify("paper").residual_after >= 10 * mine
    assert zvd.verify("paper").residual_after >= 10 * mine
    # ... while in the linear model the linear shapers are the ones that work
    assert zv.verify("linear").residual_after < 1e-3 * zv.verify_reference("linear").residual_after


@pytest.mark.slow
def test_a_robust_design_tolerates_a_tip_mass_error_of_ten_per_cent_in_frequency():
    config = _map_case("paper-hL0.05", "velocity", 0.3, 20.0)
    d = design(config, robust=0.1)
    case = load_config(config)
    w0 = natural_frequencies(case, 0.0, count=1).frequencies[0]

    def tip_error(target: float) -> float:  # the tip-mass error that moves ω₁ by `target`
        from scipy.optimize import brentq

        def gap(e: float) -> float:
            tip = dataclasses.replace(case.tip, mass=case.tip.mass * (1 + e))
            c = dataclasses.replace(case, tip=tip)
            return natural_frequencies(c, 0.0, count=1).frequencies[0] / w0 - 1 - target

        return brentq(gap, -0.9, 5.0, xtol=1e-6)

    errors = [tip_error(-0.1), tip_error(-0.05), tip_error(0.05), tip_error(0.1)]
    s = d.sensitivity("tip_mass", errors)
    assert np.all(s.design <= 0.05 * s.reference)
    plain = design(config).sensitivity("tip_mass", errors)
    assert np.max(plain.design / plain.reference) > np.max(s.design / s.reference)


@pytest.mark.slow
def test_limits_are_respected_on_the_verified_run_and_infeasible_ones_refused():
    config = _map_case("paper-hL0.10", "velocity", 0.3, 10.0)
    q = load_config(config).maneuver
    # six coefficients keep the constrained solve to seconds
    free = design(config, coefficients=6).verify("paper").peak_rate  # unconstrained peak rate
    limit = 0.95 * free
    assert limit > q.angle / q.duration  # still above the rigid body's bound
    d = design(config, max_rate=limit, coefficients=6)
    v = d.verify("paper")
    assert v.peak_rate <= limit * 1.001
    assert v.residual_after <= 1e-3 * d.verify_reference("paper").residual_after
    assert d.details["constrained"]
    # below the rigid body's bound (θ_f / t_c): refused, naming the least feasible value
    with pytest.raises(ConfigError, match=r"^design\.max_rate: expected at least [\d.]+ rad/s"):
        design(config, max_rate=0.9 * q.angle / q.duration)
    with pytest.raises(ConfigError, match=r"^design\.max_torque: expected at least"):
        design(config, max_torque=1e-3)


def test_a_shaper_longer_than_the_maneuver_is_refused():
    config = _map_case("paper-hL0.10", "velocity", 0.3, 2.0)  # t_c shorter than T₁/2
    with pytest.raises(ConfigError, match=r"^design\.duration: expected more than the zvd"):
        design(config, method="zvd")


def test_min_time_finds_the_shortest_shaped_maneuver():
    config = _map_case("paper-hL0.10", "velocity", 0.3, 20.0)
    target = 1e-5
    d = design(config, method="zvd", design_variant="linear", min_time=True, residual=target)
    assert d.verify().residual_after <= target
    # the bracket's lower end is infeasible and within 0.1 % of the answer
    below = d.details["infeasible_below_s"]
    assert d.duration * (1 - 1.001e-3) <= below < d.duration
    shorter = design(config, method="zvd", design_variant="linear", duration=below)
    assert shorter.verify().residual_after > target


def test_the_exact_variant_verifies_but_does_not_design():
    # the list of variants that can be designed on comes from the registry
    expected = r"^design\.variant: expected a variant with a modal model to design on \(linear,"
    with pytest.raises(ConfigError, match=expected):
        design("paper-hL0.10", design_variant="exact")


# ---------------------------------------------------------------- the command
def test_design_command_writes_the_files_and_the_toml_runs(tmp_path):
    out = tmp_path / "zv"
    r = run_cli("design", "--preset", "paper-hL0.05", "--method", "zv", "--verify", "linear,paper",
                "--out", out, cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert names == ["design.png", "design.toml", "maneuver.csv", "maneuver.csv.json",
                     "sensitivity.png", "summary.json"]  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == "zv"
    assert set(summary["residual_over_quintic"]) == {"linear", "paper"}
    header = (out / "maneuver.csv").read_text().splitlines()[0]
    assert header == "t,theta,theta_dot,theta_ddot,hub_torque"
    again = run_cli("simulate", "--config", out / "design.toml", "--out", tmp_path / "run.csv",
                    cwd=tmp_path)  # fmt: skip
    assert again.returncode == 0, again.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--method", "zx"], "argument --method: expected one of 'optimal', 'zv'"),
        (["--max-rate", "-3"], "argument --max-rate: expected a finite number > 0"),
        (["--method", "zvd", "--duration", "0.005"], "design.duration: expected more than"),
        (["--max-torque", "1"], "design.max_torque: expected at least"),
        (["--min-time"], "design.residual: expected a residual"),
    ],
)
def test_design_command_bad_input_is_one_line_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "d"
    r = run_cli("design", "--preset", "paper-hL0.10", *args, "--out", out, cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_limits_reject_bad_values():
    with pytest.raises(ConfigError, match=r"^design\.max_rate: "):
        Limits(max_rate=0.0)
    assert Limits(max_torque=5.0).any() and not Limits().any()
    assert Quintic().peak_rate == pytest.approx(1.875 * math.pi / 2 / 0.1)


def test_an_optimal_design_that_did_not_converge_says_so(monkeypatch):
    # measured on the full variant under the torque drive (paper-hL0.05, 0.4, 50): the
    # optimiser stops at 3.2 times the quintic's residual; here an optimiser that returns the
    # quintic itself stands in for it
    import spinbeam.analyses.design as md

    def no_correction(case, variant, angle, duration, **options):
        return Spline(angle=angle, duration=duration, correction=(0.0,) * 4), {}

    monkeypatch.setattr(md, "_optimal", no_correction)
    with pytest.warns(md.DesignWarning, match=r"leaves 1 of the quintic's residual"):
        design(_map_case("paper-hL0.10", "velocity", 0.3, 20.0))
