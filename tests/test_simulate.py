"""Physics checks of whole simulations: energy balances, limits, stability, determinism,
and convergence in the number of Ritz terms."""

import math
import warnings

import numpy as np
import pytest

import spinbeam
from spinbeam import SmallDeflectionWarning


def _run(preset="paper-hL0.05", **sections):
    return spinbeam.run({"preset": preset, **sections})


@pytest.mark.parametrize("drive", ["torque", "velocity"])
@pytest.mark.parametrize(
    "variant, conserves", [("linear", True), ("full", True), ("paper", False), ("softening", False)]
)
def test_jacobi_integral_balances_the_hub_work(drive, variant, conserves):
    # h − h(0) = ∫ M θ̇ dt holds exactly for the linear and full variants (docs/model.md; issue
    # item 11); paper and softening drop terms of the Lagrangian, so they must not balance.
    r = _run(
        model={"drive": drive, "variant": variant, "terms": 6},
        simulation={"t_end": 0.15, "dt": 1e-5, "rtol": 1e-9},
    )
    imbalance = np.abs(r.energy - r.energy[0] - r.work).max() / np.abs(r.work).max()
    if conserves:
        assert imbalance < 1e-8
    else:
        assert imbalance > 1e-5


def test_softening_loses_stability_above_the_first_frequency():
    # Kane, Ryan & Banerjee (1987): without stiffening the spin-up diverges once Ω passes
    # ω₁ ≈ 3.80 rad/s
    with pytest.warns(spinbeam.SimulationWarning, match="diverged at t ="):
        r = _run("spin-up", model={"variant": "softening"})
    assert r.status == "diverged"
    first = spinbeam.clamped_frequencies(r.case.beam, None, 1, shear=False, rotary_inertia=False)[0]
    assert first == pytest.approx(3.80, abs=0.005)
    crossing = r.t[np.argmax(r.theta_dot > first)]
    assert r.t[-1] > crossing  # it diverged after θ̇ crossed ω₁ ...
    assert r.theta_dot[-1] > first  # ... while spinning faster than ω₁
    assert "softening" in r.message and "first bending frequency" in r.message
    assert np.abs(r.tip_deflection).max() > 10 * r.case.beam.length


def test_stiffened_spin_up_stays_bounded_and_settles():
    # Kane, Ryan & Banerjee (1987): with geometric stiffening the tip deflection stays well
    # under L/10 and
    # returns to a small residual oscillation after the spin-up
    r = _run("spin-up")
    L = r.case.beam.length
    assert r.ok
    assert np.abs(r.tip_deflection).max() < 0.1 * L
    after = r.t > 16.0
    assert np.abs(r.tip_deflection[after]).max() < 0.01 * np.abs(r.tip_deflection).max()


def test_heavy_hub_torque_drive_tends_to_the_velocity_drive():
    # limit I_h → ∞: the torque μ θ̈_ref then drives the hub along θ_ref exactly; the gap
    # (a frequency shift of the hub-free modes, then phase drift) falls like 1/I_h
    gaps = []
    for inertia in (1e5, 1e7):
        heavy = {"hub": {"inertia": inertia}}
        torque = _run(model={"drive": "torque"}, **heavy)
        velocity = _run(model={"drive": "velocity"}, **heavy)
        peak = np.abs(velocity.tip_deflection).max()
        gaps.append(np.abs(torque.tip_deflection - velocity.tip_deflection).max() / peak)
        assert np.abs(torque.theta - velocity.theta).max() < 1e-3 / inertia**0.5
    assert gaps[1] < 2e-5
    assert gaps[0] / gaps[1] == pytest.approx(100.0, rel=0.1)


def test_slow_maneuver_makes_paper_and_linear_agree():
    # limit Ω → 0: the θ̇² terms vanish quadratically with the maneuver's speed
    gaps = []
    for angle in (0.2, 0.1):
        runs = [
            _run(model={"variant": v}, maneuver={"profile": "quintic", "angle": angle})
            for v in ("linear", "paper")
        ]
        gap = np.abs(runs[0].tip_deflection - runs[1].tip_deflection).max()
        gaps.append(gap / np.abs(runs[0].tip_deflection).max())
    assert gaps[0] / gaps[1] == pytest.approx(4.0, rel=0.02)  # relative gap ∝ θ_f ∝ θ̇²/θ̇


def test_tip_mass_to_zero_is_continuous():
    base = {"tip": {"mass": 0.0, "rotary_inertia": 0.0}}
    zero = _run(**base)
    tiny = _run(tip={"mass": 1e-9, "rotary_inertia": 1e-12})
    assert np.allclose(
        tiny.tip_deflection,
        zero.tip_deflection,
        rtol=0,
        atol=1e-6 * np.abs(zero.tip_deflection).max(),
    )


def test_same_inputs_give_the_same_numbers():
    a = _run(model={"drive": "torque"})
    b = _run(model={"drive": "torque"})
    for name in ("tip_deflection", "theta_dot", "root_moment", "hub_torque"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_velocity_drive_follows_the_prescribed_kinematics():
    r = _run(simulation={"dt": 5e-4})
    theta, rate, accel = r.case.maneuver.kinematics(r.t)
    assert np.array_equal(r.theta, theta) and np.array_equal(r.theta_dot, rate)
    assert np.array_equal(r.theta_ddot, accel)


@pytest.mark.parametrize(
    "drive, tolerances", [("velocity", (1e-4, 1e-7, 2e-9)), ("torque", (5e-3, 5e-5, 1e-6))]
)
def test_hub_equilibrium_converges(drive, tolerances):
    # continuum identity (R = 0, linear model): M − I_h θ̈ = −EI ψ'(0). The Ritz hub torque
    # (μθ̈ + cᵀë) and the Ritz root moment are computed independently; their gap must
    # vanish as n grows. (The paper variant's θ̇² beam terms have no counterpart in its
    # hub equation, so there the identity fails by design during the maneuver.)
    for n, tol in zip((6, 12, 24), tolerances, strict=True):
        r = _run(model={"terms": n, "variant": "linear", "drive": drive}, simulation={"dt": 5e-4})
        gap = r.hub_torque - r.case.hub.inertia * r.theta_ddot + r.root_moment
        assert np.abs(gap).max() < tol * np.abs(r.hub_torque).max()


def test_root_loads_agree_with_the_deformed_shape():
    r = _run(simulation={"dt": 1e-3})
    x = np.array([0.0, r.case.beam.length])
    w = r.deflection(x)
    assert np.allclose(w[:, 0], 0.0, atol=1e-15)
    assert np.allclose(w[:, 1], r.tip_deflection, rtol=1e-12, atol=1e-16)
    psi = r.section_rotation(x)
    assert np.allclose(psi[:, 1], r.tip_slope, rtol=1e-12, atol=1e-16)
    # quasi-static check during the maneuver: the root moment has the sign of −θ̈
    mid = (r.t > 0.01) & (r.t < 0.04)
    assert np.all(r.root_moment[mid] < 0)


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["paper-hL0.10", "paper-hL0.05"])
@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_convergence_in_ritz_terms(preset, drive):
    # docs/numerics.md: the velocity drive converges fast in n, the torque drive more slowly; the
    # default n = 12 is within 1e-4 of the converged (n = 24) peak-relative response.
    runs = {
        n: _run(preset, model={"drive": drive, "terms": n}, simulation={"dt": 2e-4, "rtol": 1e-9})
        for n in (4, 8, 12, 24)
    }
    ref = runs[24].tip_deflection
    peak = np.abs(ref).max()
    errors = {n: np.abs(runs[n].tip_deflection - ref).max() / peak for n in (4, 8, 12)}
    assert errors[4] > errors[8] > errors[12]
    assert errors[12] < 1e-4
    if drive == "velocity":
        assert errors[8] < 1e-6
    else:
        assert errors[8] > 1e-5  # the torque drive needs more terms (hub–root coupling)


def test_small_deflection_warning():
    with pytest.warns(SmallDeflectionWarning, match=r"small-deflection"):
        r = _run(beam={"height": 0.003625})  # the caption's h/L = 0.005
    assert r.ok and r.warnings and np.abs(r.tip_deflection).max() > 0.1 * r.case.beam.length
    with warnings.catch_warnings():
        warnings.simplefilter("error", SmallDeflectionWarning)
        assert not _run().warnings


def test_divergence_returns_the_part_computed():
    with pytest.warns(spinbeam.SimulationWarning):
        r = _run("spin-up", model={"variant": "softening"}, simulation={"divergence_limit": 1.0})
    assert r.status == "diverged" and not r.ok
    assert 0 < r.t[-1] < 20.0 and r.t.size == r.tip_deflection.size
    assert all(np.all(np.isfinite(getattr(r, n))) for n in ("tip_deflection", "theta_dot"))
    assert "diverged at t = " in r.message and math.isfinite(r.stats["seconds"])


def test_a_runaway_free_hub_stops_at_four_times_the_critical_rate():
    # the paper's beam under a 0.01 s torque slew: `paper` blows up in finite time (ETD and
    # Radau agree), and used to follow the blow-up to a non-finite state, 43 000 steps, four
    # fifths of them past the critical rate. It now stops at 4 × that rate with the same
    # status and explanation (the NumPy driver applies the same guard: same steps, same
    # message, checked by hand; 8 s of NumPy steps are not worth a place in the suite)
    import warnings

    from spinbeam.physics.equations import CRITICAL_RATE_MARGIN

    config = {"preset": "paper-hL0.10", "model": {"drive": "torque"},
              "maneuver": {"duration": 0.01}}  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        result = spinbeam.run(config)
    assert result.status == "diverged"
    assert f"the hub rate exceeded {CRITICAL_RATE_MARGIN:g} × the critical rate" in result.message
    assert "beyond 9543 rad/s, above which the 'paper' stiffness" in result.message
    assert result.stats["steps"] < 20_000
    assert 0.0075 <= result.t[-1] < 0.0078  # the outputs stop where the run stopped
    # `full`'s runaway is its hub inertia's collapse: it is not cut short, and says so
    full = {**config, "model": {"drive": "torque", "variant": "full", "terms": 6}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        collapsed = spinbeam.run(full)
    assert collapsed.status == "diverged"
    assert "the hub's effective inertia fell to" in collapsed.message


@pytest.mark.parametrize(
    "model",
    [
        {"variant": "paper", "drive": "torque"},
        {"variant": "paper", "drive": "velocity"},
        {"variant": "exact", "drive": "torque", "terms": 6},
    ],
)
def test_a_run_resampled_from_its_steps_equals_one_integrated_at_those_outputs(model):
    """The outputs a run's steps give at other times (``Trajectory.resample``, what a run
    sampled finer for its peaks uses) are those of integrating again at those times: the
    steps do not depend on the outputs."""
    from spinbeam.inputs.config import load_config
    from spinbeam.simulation.simulate import equations_of, integrate_case

    case = load_config(
        {"preset": "paper-hL0.05", "model": model,
         "simulation": {"t_end": 0.2, "rtol": 1e-3 if model["variant"] == "exact" else 1e-6}}
    )  # fmt: skip
    eom = equations_of(case)
    coarse = np.linspace(0.0, 0.2, 11)
    fine = np.linspace(0.0, 0.2, 2001)
    out = integrate_case(case, eom, coarse)
    assert out.resample is not None
    resampled = out.resample(fine)
    direct = integrate_case(case, eom, fine)
    np.testing.assert_array_equal(resampled.t, direct.t)
    for a, b in ((resampled.y, direct.y), (resampled.yd, direct.yd)):
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-12 * np.max(np.abs(b)))
    assert resampled.stats["steps"] == direct.stats["steps"]


def test_a_run_sampled_finer_for_its_peaks_is_not_integrated_again(monkeypatch):
    # the slender torque case on the exact beam rings in modes the default outputs do not
    # resolve: its peaks come from 17 579 outputs, taken from the one integration's steps
    from spinbeam.simulation import simulate

    calls = []
    integrate = simulate.integrate_case

    def counted(case, eom, t_out=None):
        calls.append(None if t_out is None else t_out.size)
        return integrate(case, eom, t_out)

    monkeypatch.setattr(simulate, "integrate_case", counted)
    resolving = []
    step_of = simulate.resolving_step
    monkeypatch.setattr(
        simulate,
        "resolving_step",
        lambda eom, out: resolving.append(step_of(eom, out)) or resolving[-1],
    )
    result = spinbeam.run(
        {"preset": "paper-hL0.10", "beam": {"height": 0.00725},
         "model": {"variant": "exact", "drive": "torque", "terms": 8},
         "simulation": {"rtol": 1e-3}}
    )  # fmt: skip
    assert result.status == "ok" and len(calls) == 1
    assert resolving[0] < 0.8 * 1e-4  # finer than the outputs' 0.1 ms: it was resampled


def test_a_run_too_long_to_keep_its_steps_is_integrated_again(monkeypatch):
    # the exact stepper keeps its steps within a memory budget; past it the finer outputs
    # come from a second integration, with the same peaks
    from spinbeam.simulation import simulate
    from spinbeam.solvers import implicit

    config = {
        "preset": "paper-hL0.10", "beam": {"height": 0.00725},
        "model": {"variant": "exact", "drive": "torque", "terms": 8},
        "simulation": {"rtol": 1e-3},
    }  # fmt: skip
    kept = spinbeam.run(config).summary()
    calls = []
    integrate = simulate.integrate_case
    monkeypatch.setattr(simulate, "integrate_case", lambda *a: calls.append(1) or integrate(*a))
    monkeypatch.setattr(implicit, "KEEP_BYTES", 10_000)
    again = spinbeam.run(config).summary()
    assert len(calls) == 2
    for name in ("peak_tip_deflection_during", "peak_tip_deflection_after"):
        assert again[name] == pytest.approx(kept[name], rel=1e-12)
