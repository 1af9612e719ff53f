"""No silently wrong numbers: ill-conditioned models, unstable equilibria, runaway hub
equations and oversize requests are reported, with their cause, before or instead of a result."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import spinbeam
from spinbeam.analyses.modal import natural_frequencies


def _slender(height, **model):
    return {"preset": "paper-hL0.10", "beam": {"height": height}, "model": model}


def test_rounding_of_the_eigenproblem_is_estimated_and_bounded():
    # the estimate brackets the true error (against the exact frequency equation) from
    # slenderness 35 to 2500; beyond 1 % the model is refused with the way out
    for height in (0.0725, 0.00725, 0.002, 0.001):
        config = _slender(height)
        case = spinbeam.load_config(config)
        exact = spinbeam.clamped_frequencies(case.beam, case.tip, 1)[0]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", spinbeam.AccuracyWarning)
            ritz = natural_frequencies(config, count=1).frequencies[0]
        from spinbeam.discretisation.eigen import generalized_modes
        from spinbeam.discretisation.matrices import assemble

        m = assemble(case.beam, case.hub, case.tip, case.model)
        bound = 0.5 * generalized_modes(m.stiffness, m.mass).rounding[0]
        assert abs(ritz / exact - 1.0) <= max(bound, 1e-11), height
    with pytest.warns(spinbeam.AccuracyWarning, match="slenderness"):
        natural_frequencies(_slender(0.001), count=1)
    with pytest.raises(spinbeam.ConfigError, match=r"^model\.shear: .*use model\.shear = false"):
        spinbeam.run(_slender(2.5e-4))
    # the way out works: Euler–Bernoulli is well conditioned at any slenderness
    eb = natural_frequencies(_slender(2.5e-4, shear=False), count=1).frequencies[0]
    case = spinbeam.load_config(_slender(2.5e-4, shear=False))
    exact = spinbeam.clamped_frequencies(case.beam, case.tip, 1, shear=False)[0]
    assert eb == pytest.approx(exact, rel=1e-9)


def test_spinning_above_the_critical_rate_is_not_a_quiet_zero():
    # velocity drive at a constant 400 rad/s, above the 'softening' variant's 299 rad/s:
    # nothing excites the beam, so the computed response is exactly zero, and unstable
    config = {
        "preset": "paper-hL0.10",
        "model": {"variant": "softening"},
        "maneuver": {"profile": "constant", "rate": 400.0},
        "simulation": {"t_end": 0.05, "dt": 1e-3},
    }
    with pytest.warns(spinbeam.SimulationWarning, match="unstable"):
        r = spinbeam.run(config)
    assert r.status == "diverged" and "critical rate 299.1 rad/s" in r.message
    assert np.all(r.tip_deflection == 0.0)  # the quiet zero it would have returned
    config["model"]["variant"] = "paper"  # stiffened: stable, and stays ok
    assert spinbeam.run(config).ok


@pytest.mark.parametrize("rate", [250.0, 299.0, 299.2, 350.0])
def test_the_instability_check_reaches_the_same_verdict_with_or_without_the_critical_rate(rate):
    # the check first tries a Cholesky factor of K + θ̇²_max K_c (positive definite exactly
    # below the critical rate, 299.1 rad/s here) and solves for the critical rate only when
    # that fails; with the rate already known (a batch shares it) it compares directly
    from spinbeam.simulation.simulate import _instability, equations_of

    case = spinbeam.load_config(
        {
            "preset": "paper-hL0.10",
            "model": {"variant": "softening"},
            "maneuver": {"profile": "constant", "rate": rate},
            "simulation": {"t_end": 0.05, "dt": 1e-3},
        }
    )
    t = case.simulation.output_times()
    rates = np.full(t.shape, rate)
    fresh, known = equations_of(case), equations_of(case)
    known.critical_rate()
    verdict = _instability(case, fresh, t, rates)
    assert verdict == _instability(case, known, t, rates)
    assert (verdict[0] == "ok" and not verdict[2]) == (rate < known.critical_rate())
    assert "_critical_rate" not in fresh.__dict__ or rate > known.critical_rate()


SLENDER_FULL = {
    "preset": "paper-hL0.10",
    "beam": {"height": 0.00725},
    "model": {"variant": "full", "drive": "torque"},
}


def test_the_full_variant_names_its_hub_equation_when_it_runs_away():
    # a slender beam on the paper's light hub: the deformation-dependent inertia cancels the
    # hub's (also on the Kane spin-up, at 0.006 L: a slower run of the NumPy path)
    with pytest.warns(spinbeam.SimulationWarning):
        r = spinbeam.run(SLENDER_FULL)
    assert r.status == "diverged"
    assert "hub's effective inertia fell to" in r.message and "heavier hub" in r.message


def test_oversize_requests_are_refused_before_they_start():
    with pytest.raises(spinbeam.ConfigError, match=r"^simulation\.dt: .*GiB"):
        spinbeam.run({"preset": "paper-hL0.10", "simulation": {"t_end": 1e6, "dt": 0.02}})
    with pytest.raises(spinbeam.ConfigError, match=r"^simulation\.max_steps: .*steps"):
        spinbeam.run(
            {
                "preset": "paper-hL0.10",
                "model": {"drive": "torque"},
                "simulation": {"t_end": 1e4, "dt": 1.0},
            }
        )
    # the limits are the user's to raise or lower
    tight = {"preset": "paper-hL0.10", "simulation": {"dt": 1e-3, "memory_limit": 1e-4}}
    with pytest.raises(spinbeam.ConfigError, match=r"memory_limit = 0\.0001 GiB"):
        spinbeam.run(tight)
    tight["simulation"]["memory_limit"] = 1.0
    assert spinbeam.run(tight).ok


def test_numpy_warnings_do_not_leak(recwarn):
    with pytest.warns(spinbeam.SimulationWarning):
        spinbeam.run(SLENDER_FULL)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_check_estimates_the_error_it_reports():
    # torque drive, 4 terms: the rerun with 6 is far closer to the converged answer (24 terms)
    # than the 4-term result, so the estimate is the true error to within a factor of 2
    coarse = {"preset": "paper-hL0.10", "model": {"drive": "torque", "terms": 4}}
    r = spinbeam.run(coarse, check=True)
    report = r.check_report
    truth = spinbeam.run({**coarse, "model": {"drive": "torque", "terms": 24}}).summary()
    actual = abs(
        r.summary()["peak_tip_deflection_during"] / truth["peak_tip_deflection_during"] - 1
    )
    estimate = report.changes["peak_tip_deflection_during"]
    assert report.refined_terms == 6 and 0.5 * actual < estimate < 2.0 * actual
    assert report.energy_error is None  # 'paper' does not conserve the Jacobi integral
    full = spinbeam.check(spinbeam.run({"preset": "paper-hL0.10", "model": {"variant": "full"}}))
    assert full.energy_error is not None and full.energy_error < 1e-4
    assert "estimated relative error" in str(full) and full.worst < 1e-3


def test_simulate_check_prints_the_estimate(cli, tmp_path):
    r = cli(
        "simulate",
        "--preset",
        "paper-hL0.10",
        "--dt",
        "1e-3",
        "--check",
        "--out",
        tmp_path / "o.csv",
    )
    assert r.returncode == 0 and "check: rerun with 18 terms" in r.stdout
    assert "peak_tip_deflection_during" in r.stdout
