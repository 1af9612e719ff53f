"""Structural damping: exact in the linear part, in the energy balance, in the modal analysis.

Physics checks: the Jacobi integral changes by the hub work minus the dissipated work (and
the check fails without the dissipated term); a released first mode decays with the
logarithmic decrement 2πζ/√(1−ζ²) (Meirovitch, *Fundamentals of Vibrations*, 2001, §2.9);
Rayleigh damping that overdamps the stiff shear modes is integrated exactly (checked against
SciPy's Radau on the full system); the modal ratios come back from the damped eigenproblem.
"""

import numpy as np
import pytest
import scipy.linalg
from scipy.signal import find_peaks

import spinbeam
from spinbeam import ConfigError, load_config
from spinbeam.analyses.modal import natural_frequencies

PLUCK = {
    "preset": "paper-hL0.10",
    "model": {"variant": "paper"},
    "maneuver": {"profile": "constant", "rate": 0.0},
    "simulation": {"t_end": 0.2, "dt": 1e-5},
}


def _imbalance(r, dissipated=True, loads=True):
    balance = r.energy - r.energy[0] - r.work
    if dissipated and "dissipated_work" in r.signals:
        balance = balance + r.dissipated_work
    if loads and "load_work" in r.signals:
        balance = balance - r.load_work
    scale = max(np.abs(r.work).max(), np.abs(r.energy).max())
    return float(np.abs(balance).max() / scale)


@pytest.mark.parametrize(
    "model",
    [{"variant": "full", "drive": "torque"}, {"variant": "linear", "drive": "velocity"}],
    ids=["full-torque", "linear-velocity"],
)
def test_energy_balance_includes_the_dissipated_work(model):
    case = load_config(
        {
            "preset": "paper-hL0.10",
            "model": model,
            "damping": {"modal": 0.05},
            "simulation": {"dt": 2e-5, "t_end": 0.3},
        }
    )
    r = spinbeam.run(case)
    work = r.dissipated_work  # non-decreasing (to the accuracy of Simpson's rule)
    assert work[-1] > 0.0 and np.all(np.diff(work) >= -1e-7 * work[-1])
    assert _imbalance(r) < 1e-6
    # the same balance without the dissipated term is violated: the damping is real
    assert _imbalance(r, dissipated=False) > 1e3 * _imbalance(r)


def test_logarithmic_decrement_of_a_released_mode():
    zeta = 0.02
    r = spinbeam.run(
        load_config(PLUCK | {"initial": {"modal_amplitudes": [0.005]}, "damping": {"modal": zeta}})
    )
    w = r.tip_deflection
    peaks, _ = find_peaks(w)
    decrement = np.log(w[peaks[:-1]] / w[peaks[1:]])
    expected = 2 * np.pi * zeta / np.sqrt(1 - zeta**2)
    assert np.allclose(decrement, expected, rtol=1e-2)
    assert abs(decrement.mean() / expected - 1.0) < 1e-4  # in fact much closer than 1 %


def test_per_mode_ratios_reach_the_modes_they_name():
    case = load_config({"preset": "paper-hL0.10", "damping": {"modal": [0.01, 0.03]}})
    modal = natural_frequencies(case, count=4)
    assert np.allclose(modal.damping_ratios, [0.01, 0.03, 0.03, 0.03], atol=1e-12)
    lam = modal.complex_eigenvalues
    omega = modal.frequencies
    assert np.allclose(lam.real, -modal.damping_ratios * omega, rtol=1e-10)
    assert np.allclose(lam.imag, omega * np.sqrt(1 - modal.damping_ratios**2), rtol=1e-10)


def test_damped_eigenvalues_at_spin_match_a_direct_quadratic_eigensolve():
    case = load_config(
        {
            "preset": "paper-hL0.10",
            "model": {"terms": 6},
            "damping": {"rayleigh": {"mass": 5.0, "stiffness": 1e-5}},
        }
    )
    spin = 80.0
    modal = natural_frequencies(case, spin_rate=spin)
    m = spinbeam.assemble(case.beam, case.hub, case.tip, case.model)
    k = m.stiffness + spin**2 * m.centrifugal("paper")
    c = 5.0 * m.mass + 1e-5 * m.stiffness
    n = m.size
    a = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m.mass, k), -np.linalg.solve(m.mass, c)]]
    )
    direct = scipy.linalg.eigvals(a)
    ours = modal.complex_eigenvalues
    for lam in ours[:4]:  # the underdamped ones: each is an eigenvalue of the direct problem
        assert np.min(np.abs(direct - lam)) < 1e-8 * abs(lam)


def test_free_hub_damping_is_non_classical_and_still_exact():
    case = load_config(
        {"preset": "paper-hL0.10", "model": {"terms": 6}, "damping": {"modal": 0.02}}
    )
    modal = natural_frequencies(case, free_hub=True, count=3)
    assert modal.damping_ratios[0] == 0.0  # the rigid rotation is not damped
    # the free-hub modes mix the clamped ones: their ratios are not the clamped 0.02
    assert not np.allclose(modal.damping_ratios[1:], 0.02, atol=1e-3)
    m = spinbeam.assemble(case.beam, case.hub, case.tip, case.model)
    n = m.size
    mass = np.block(
        [[np.array([[m.rigid_inertia]]), m.coupling[None]], [m.coupling[:, None], m.mass]]
    )
    stiff = np.zeros((n + 1, n + 1))
    stiff[1:, 1:] = m.stiffness
    modes_c = scipy.linalg.eigh(m.stiffness, m.mass)
    mp = m.mass @ modes_c[1]
    damp = np.zeros((n + 1, n + 1))
    damp[1:, 1:] = (mp * (2 * 0.02 * np.sqrt(modes_c[0]))) @ mp.T
    a = np.block(
        [
            [np.zeros((n + 1, n + 1)), np.eye(n + 1)],
            [-np.linalg.solve(mass, stiff), -np.linalg.solve(mass, damp)],
        ]
    )
    direct = scipy.linalg.eigvals(a)
    for lam in modal.complex_eigenvalues[1:]:
        assert np.min(np.abs(direct - lam)) < 1e-8 * abs(lam)


def test_rayleigh_damping_with_overdamped_shear_modes_matches_radau():
    # β = 2e-5 overdamps every mode above 1e5 rad/s (the shear modes): they are integrated
    # exactly by the exponential integrator; SciPy's Radau on the full system agrees
    base = {
        "preset": "paper-hL0.10",
        "model": {"variant": "paper", "drive": "torque", "terms": 5},
        "damping": {"rayleigh": {"mass": 2.0, "stiffness": 2e-5}},
        "simulation": {"t_end": 0.15, "dt": 1e-4},
    }
    case = load_config(base)
    modal = natural_frequencies(case)
    assert np.max(modal.damping_ratios) > 1.0  # some modes are overdamped
    etd = spinbeam.run(case)
    # Radau at rtol = 1e-7 is within 3e-10 of the peak of an ETD run at rtol = 1e-11, and
    # takes 9 s (7500 steps) where rtol = 1e-9 took 113 s for an accuracy this check cannot use
    radau = spinbeam.run(case.with_simulation(method="radau", rtol=1e-7))
    peak = np.abs(radau.tip_deflection).max()
    assert np.abs(etd.tip_deflection - radau.tip_deflection).max() < 1e-7 * peak  # 2.6e-9
    assert _imbalance(etd) < 2e-5  # Simpson's rule of the fast decays on the output grid


def test_damping_removes_the_residual_vibration():
    plain = spinbeam.run({"preset": "paper-hL0.10"})
    damped = spinbeam.run({"preset": "paper-hL0.10", "damping": {"modal": 0.05}})
    late = plain.t > 0.4
    ratio = np.abs(damped.tip_deflection[late]).max() / np.abs(plain.tip_deflection[late]).max()
    omega = natural_frequencies({"preset": "paper-hL0.10"}, count=1).frequencies[0]
    decay = np.exp(-0.05 * omega * 0.3)  # the first mode's envelope over 0.3 s
    assert 0.5 * decay < ratio < 2.0 * decay


def test_compiled_and_numpy_paths_agree_with_damping(monkeypatch):
    case = load_config(
        {"preset": "paper-hL0.10", "damping": {"modal": 0.03}, "model": {"variant": "paper"}}
    )
    fast = spinbeam.run(case)
    monkeypatch.setenv("SPINBEAM_COMPILED", "0")
    slow = spinbeam.run(case)
    assert slow.stats["method"] == "etd"
    peak = np.abs(slow.tip_deflection).max()
    assert np.abs(fast.tip_deflection - slow.tip_deflection).max() < 1e-6 * peak


def test_batched_damped_cases_agree_with_single_runs():
    cases = [
        {"preset": "paper-hL0.10", "damping": {"modal": z}, "model": {"variant": v}}
        for z in (0.01, 0.04)
        for v in ("linear", "paper")
    ]
    batch = spinbeam.run_batch(cases, keep_results=True)
    for config, outcome in zip(cases, batch, strict=True):
        peak = spinbeam.run(config).summary()["peak_tip_deflection"]
        assert abs(outcome.values["peak_tip_deflection"] - peak) < 1e-6 * peak


@pytest.mark.parametrize(
    ("damping", "key"),
    [
        ({"modal": -0.01}, "damping.modal"),
        ({"modal": 1.0}, "damping.modal"),
        ({"modal": [0.01, 1.5]}, "damping.modal"),
        ({"modal": []}, "damping.modal"),
        ({"modal": "a lot"}, "damping.modal"),
        ({"rayleigh": {"mass": -1.0}}, "damping.rayleigh.mass"),
        ({"rayleigh": {"mas": 1.0}}, "damping.rayleigh.mas"),
        ({"rayleigh": 0.1}, "damping.rayleigh"),
        ({"modal": 0.01, "rayleigh": {"mass": 1.0}}, "damping.modal"),
        ({"material": 1e-4, "modal": 0.01}, "damping.modal"),
        ({"material": -1e-4}, "damping.material"),
        ({"ratio": 0.01}, "damping.ratio"),
    ],
)
def test_bad_damping_is_refused_naming_the_key(damping, key):
    with pytest.raises(ConfigError) as info:
        load_config({"preset": "paper-hL0.10", "damping": damping})
    assert info.value.key == key, str(info.value)


def test_the_exact_variant_takes_damping_loads_and_control_together():
    # each alone is checked in tests/test_large_deflection.py (energy, small amplitude,
    # elastica); together, under a PD law, the energy balance holds with every work term
    config = {"preset": "paper-hL0.10",
              "model": {"variant": "exact", "drive": "torque", "terms": 6},
              "damping": {"modal": 0.01}, "loads": {"tip_force": 1.0, "gravity": 9.81},
              "control": {"kp": 400.0, "kd": 20.0}, "simulation": {"t_end": 0.15}}  # fmt: skip
    result = spinbeam.run(config)
    assert result.status == "ok"
    energy = result.energy
    budget = result.work + result.load_work - result.dissipated_work
    scale = float(np.max(np.abs(result.work)))
    assert float(np.max(np.abs(result.dissipated_work))) > 0.0
    assert float(np.max(np.abs(energy - energy[0] - budget))) < 1e-4 * scale


def test_the_check_counts_the_dissipated_and_the_load_work():
    case = load_config(
        {
            "preset": "paper-hL0.10",
            "model": {"variant": "full", "drive": "torque", "terms": 6},
            "damping": {"modal": 0.05},
            "loads": {"tip_force": {"times": [0.0, 0.05], "values": [0.0, 3.0]}},
            "simulation": {"dt": 2e-5, "t_end": 0.2},
        }
    )
    report = spinbeam.check(spinbeam.run(case))
    assert report.energy_error is not None and report.energy_error < 1e-5


# ------------------------------------------------------------------ material damping
SLENDER = {"preset": "paper-hL0.10", "beam": {"height": 0.00725},
           "model": {"variant": "exact", "terms": 8}, "simulation": {"rtol": 1e-6}}  # fmt: skip


def test_material_damping_is_the_material_tangent_times_the_rates_and_never_gains_energy():
    from spinbeam.physics.reissner import internal_tangents, material_damping_force
    from spinbeam.simulation.simulate import equations_of

    eom = equations_of(load_config(SLENDER))
    m = eom.exact
    rng = np.random.default_rng(7)
    e = 0.05 * rng.standard_normal((m.mass.shape[0], 3))  # large rotations of the sections
    ed = rng.standard_normal(e.shape)
    force = material_damping_force(m, e, ed, 1e-3)
    tangent = internal_tangents(m, e, stresses=False)  # JᵀDJ, the material part
    for k in range(3):
        assert np.allclose(force[:, k], 1e-3 * tangent[k] @ ed[:, k], rtol=1e-10, atol=0.0)
        assert ed[:, k] @ force[:, k] > 0.0


def test_material_damping_is_beta_k_in_the_small_deflection_variants():
    base = {"preset": "paper-hL0.10", "simulation": {"t_end": 0.2}}
    material = spinbeam.run({**base, "damping": {"material": 2e-4}})
    rayleigh = spinbeam.run({**base, "damping": {"rayleigh": {"stiffness": 2e-4}}})
    assert np.array_equal(material.tip_deflection, rayleigh.tip_deflection)


def test_exact_material_damping_balances_the_energy_at_large_deflection():
    result = spinbeam.run({**SLENDER, "damping": {"material": 2e-3}})
    assert result.status == "ok" and result.summary()["max_tip_over_length"] > 0.5
    assert float(result.dissipated_work[-1]) > 0.0
    # (the dissipated work is the trapezoidal sum of its power at the outputs, 1e-4 s apart)
    assert _imbalance(result) < 5e-4
    assert _imbalance(result, dissipated=False) > 1e-2  # the dissipated work is not small


def test_exact_material_damping_follows_the_deformed_beam_where_rayleigh_does_not():
    # at small deflection (h/L = 0.1, |w(L)| = 0.014 L) material damping and Rayleigh βK of
    # the straight beam agree; at 0.8 L (h/L = 0.01) βK damps the linear axial strain u′,
    # which foreshortening drives, and cuts the peak by two thirds, while the damping of the
    # true strain rates (ε̇ ≈ 0 for a nearly inextensible beam) leaves it within 1 %
    def peak(config, damping):
        run = spinbeam.run({**config, "damping": damping} if damping else config)
        return run.summary()["peak_tip_deflection_during"]

    small = {**SLENDER, "beam": {"height": 0.0725}}
    agree = peak(small, {"material": 2e-4}) / peak(small, {"rayleigh": {"stiffness": 2e-4}})
    assert abs(agree - 1.0) < 5e-3
    free = peak(SLENDER, None)
    assert abs(peak(SLENDER, {"material": 1e-4}) / free - 1.0) < 1e-2
    assert peak(SLENDER, {"rayleigh": {"stiffness": 1e-4}}) < 0.5 * free
