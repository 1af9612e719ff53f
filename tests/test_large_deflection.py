"""The geometrically exact variant (``variant = "exact"``): derivatives, limits, energy.

Sources: the Simo–Reissner beam (Simo, "A finite strain beam formulation. The three-dimensional
dynamic problem. Part I", Comput. Methods Appl. Mech. Eng. 49, 1985,
doi:10.1016/0045-7825(85)90050-7; Reissner, "On one-dimensional finite-strain beam theory:
the plane problem", ZAMP 23, 1972, doi:10.1007/BF01602645); the axial frequency of a bar with
a tip mass (β tan β = ρAL/m_t, ω = β √(E/ρ)/L, e.g. Meirovitch, Fundamentals of Vibrations,
2001).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize

import spinbeam
from spinbeam.core.errors import ConfigError
from spinbeam.discretisation.matrices import assemble
from spinbeam.inputs.config import load_config
from spinbeam.inputs.presets import preset
from spinbeam.physics.reissner import (
    assemble_exact,
    internal_force_nonlinear,
    internal_tangents,
    strain_energy,
)
from spinbeam.simulation.simulate import equations_of

SLENDER = {"preset": "paper-hL0.10", "beam": {"height": 0.00725}}


def _small(terms: int = 5):
    case = preset("paper-hL0.10")
    return dataclasses.replace(case, model=dataclasses.replace(case.model, terms=terms))


def _fd(f, x, eps):
    eye = np.eye(x.size)
    return np.column_stack(
        [(f(x + eps * eye[i]) - f(x - eps * eye[i])) / (2 * eps) for i in range(x.size)]
    )


def test_the_elastic_force_is_the_gradient_of_the_strain_energy_and_the_tangent_its_derivative():
    case = _small()
    m = assemble_exact(case.beam, case.hub, case.tip, case.model)
    e = np.random.default_rng(1).normal(size=m.size) * 0.3  # rotations of order 0.3 rad

    def force(x):
        return m.stiffness @ x + internal_force_nonlinear(m, x[:, None])[:, 0]

    def energy(x):
        return np.atleast_1d(strain_energy(m, x[:, None]))

    gradient = _fd(energy, e, 1e-7)[0]
    assert np.max(np.abs(gradient - force(e))) <= 1e-8 * np.max(np.abs(force(e)))
    tangent = internal_tangents(m, e[:, None])[0]
    assert np.max(np.abs(_fd(force, e, 1e-7) - tangent)) <= 1e-8 * np.max(np.abs(tangent))


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_newtons_matrix_is_the_derivative_of_the_residual(drive):
    case = load_config({**SLENDER, "model": {"variant": "exact", "drive": drive, "terms": 5}})
    eom = equations_of(case)
    rng = np.random.default_rng(0)
    d = eom.size
    y, v, a = rng.normal(size=d) * 0.05, rng.normal(size=d) * 0.5, rng.normal(size=d)
    t = 0.05

    def residual(y_, v_, a_):
        return eom.residual(np.array([t]), y_[:, None], v_[:, None], a_[:, None])[:, 0]

    m_j, k_t, c_t = eom.tangent(t, y, v, a)
    # central differences are exact for the linear dependence on ÿ and the quadratic one on
    # ẏ, so those steps can be large (and rounding small)
    for numeric, analytic in (
        (_fd(lambda x: residual(x, v, a), y, 1e-6), k_t),
        (_fd(lambda x: residual(y, x, a), v, 1e-2), c_t),
        (_fd(lambda x: residual(y, v, x), a, 1.0), m_j),
    ):
        assert np.max(np.abs(numeric - analytic)) <= 1e-6 * np.max(np.abs(analytic))
    # the residual vanishes at the accelerations of the equations of motion
    assert np.max(np.abs(residual(y, v, eom.accelerations(t, y, v)))) <= 1e-10 * np.max(
        np.abs(eom.stiffness @ y)
    )


def test_linearised_about_the_straight_beam_it_has_the_bending_frequencies_plus_the_axial_ones():
    case = preset("paper-hL0.10")
    exact = assemble_exact(case.beam, case.hub, case.tip, case.model)
    small = assemble(case.beam, case.hub, case.tip, case.model)
    lam_exact = scipy.linalg.eigh(exact.stiffness, exact.mass, eigvals_only=True)
    lam_small = scipy.linalg.eigh(small.stiffness, small.mass, eigvals_only=True)
    n = case.model.terms
    axial = exact.stiffness[2 * n :, 2 * n :], exact.mass[2 * n :, 2 * n :]
    lam_axial = scipy.linalg.eigh(*axial, eigvals_only=True)
    assert np.allclose(
        np.sort(lam_exact), np.sort(np.concatenate([lam_small, lam_axial])), rtol=1e-9
    )
    # the first axial mode: a clamped bar with the tip body, β tan β = ρAL/m_t
    b = case.beam
    ratio = b.mass_per_length * b.length / case.tip.mass
    beta = scipy.optimize.brentq(lambda x: x * math.tan(x) - ratio, 1e-9, math.pi / 2 - 1e-9)
    omega = beta * math.sqrt(b.youngs_modulus / b.density) / b.length
    assert math.sqrt(lam_axial[0]) == pytest.approx(omega, rel=1e-8)


def _run(config, **sim):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return spinbeam.run({**config, "simulation": {**config.get("simulation", {}), **sim}})


@pytest.mark.slow
def test_at_small_amplitude_exact_approaches_full_at_the_rate_of_the_neglected_terms():
    """The small-deflection model drops terms of second order in the deformation (and the
    axial stretch, of order (θ̇/ω_axial)²): scaled-down maneuvers must close the gap like
    amplitude², and a stiffer axial direction must close the stretch part of it."""
    gaps = []
    amplitudes = [1.0, 0.3, 0.1]
    for amp in amplitudes:
        runs = {}
        for variant in ("full", "exact"):
            runs[variant] = _run(
                {
                    "preset": "paper-hL0.10",
                    "model": {"variant": variant},
                    "maneuver": {"angle": 0.5 * math.pi * amp},
                },
                rtol=1e-10,
                t_end=0.15,
            ).tip_deflection
        peak = np.max(np.abs(runs["full"]))
        gaps.append(np.max(np.abs(runs["exact"] - runs["full"])) / peak)
    slope = np.polyfit(np.log(amplitudes), np.log(gaps), 1)[0]
    assert 1.6 < slope < 2.4, (gaps, slope)


@pytest.mark.slow
def test_the_axial_stretch_part_of_the_gap_falls_like_one_over_ea():
    """At a fixed maneuver the gap between the peaks of ``exact`` and ``full`` is a geometric
    part (second order in the deflection, independent of EA) plus the axial stretch, ∝ 1/EA:
    with EA (alone) ten times larger each time, the gap's successive changes shrink tenfold."""
    from spinbeam.core.registry import VARIANTS
    from spinbeam.simulation.simulate import run_case

    case = load_config({"preset": "paper-hL0.10", "simulation": {"rtol": 1e-10, "t_end": 0.15}})
    full = _run_case(
        dataclasses.replace(case, model=dataclasses.replace(case.model, variant="full"))
    )
    peak_full = np.max(np.abs(full.tip_deflection))
    exact_case = dataclasses.replace(case, model=dataclasses.replace(case.model, variant="exact"))
    base = assemble_exact(case.beam, case.hub, case.tip, case.model)
    n = case.model.terms
    gaps = []
    for k in (1.0, 10.0, 100.0):
        stiffness = base.stiffness.copy()
        stiffness[2 * n :, 2 * n :] *= k
        m = dataclasses.replace(
            base,
            stiffness=stiffness,
            quadrature={**base.quadrature, "ea": k * base.quadrature["ea"]},
        )
        eom = VARIANTS.get("exact").equations(exact_case, m)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = run_case(exact_case, eom)
        gaps.append(np.max(np.abs(r.tip_deflection)) / peak_full - 1.0)
    first, second = abs(gaps[1] - gaps[0]), abs(gaps[2] - gaps[1])
    assert 0.05 < second / first < 0.2, gaps


def _run_case(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return spinbeam.run(case)


#: the energy balance the L-stable integrator keeps (docs/numerics.md): under the torque drive
#: the free hub feeds higher modes that steps of an eighth of the first period damp numerically
ENERGY_BALANCE = {"velocity": 1e-3, "torque": 1e-2}


@pytest.mark.slow
@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_energy_changes_only_by_the_hub_work_at_large_amplitude(drive):
    """``exact`` is conservative: E(t) − E(0) = ∫ M θ̇ dt, here with |w(L)| of 0.7 to 0.8 L."""
    r = _run({**SLENDER, "model": {"variant": "exact", "drive": drive, "terms": 8}}, rtol=1e-5)
    assert r.ok
    assert np.max(np.abs(r.tip_deflection)) > 0.65 * r.case.beam.length
    balance = r.energy - r.energy[0] - r.work
    scale = np.max(np.abs(r.energy - r.energy[0]))
    assert np.max(np.abs(balance)) <= ENERGY_BALANCE[drive] * scale


@pytest.mark.slow
def test_the_energy_check_fails_for_the_paper_variant_on_the_same_run():
    """The law above is not a tautology of the bookkeeping: the paper's variant (not a
    Lagrangian model) breaks it on the same maneuver."""
    r = _run({**SLENDER, "model": {"variant": "paper"}})
    balance = r.energy - r.energy[0] - r.work
    scale = np.max(np.abs(r.energy - r.energy[0]))
    assert np.max(np.abs(balance)) > 1e-2 * scale


def test_exact_needs_a_shear_deformable_planar_beam():
    for model, key in (
        ({"shear": False}, "model.shear"),
        ({"bending": "out-of-plane"}, "model.bending"),
        ({"rotary_inertia": False}, "model.rotary_inertia"),
    ):
        with pytest.raises(ConfigError) as info:
            spinbeam.run({"preset": "paper-hL0.10", "model": {"variant": "exact", **model}})
        assert info.value.key == key


def test_outputs_include_the_axial_tip_displacement_and_the_root_axial_force():
    r = _run({**SLENDER, "model": {"variant": "exact", "terms": 6}}, t_end=0.12, rtol=1e-4)
    assert r.ok
    u = r.tip_axial_displacement
    # drawn in by the large bending (u ≈ −½∫w′² < 0), of the size of w²/L
    w = np.max(np.abs(r.tip_deflection))
    assert (
        np.min(u) < 0 and 0.1 * w**2 / r.case.beam.length < -np.min(u) < w**2 / r.case.beam.length
    )
    assert "root_axial_force" in r.signals
    small = _run({"preset": "paper-hL0.10"}, t_end=0.01)
    assert "tip_axial_displacement" not in small.signals


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_the_compiled_kernels_compute_what_the_numpy_reference_computes(drive):
    """The numba residual, tangents and accelerations equal the NumPy ones to rounding (they
    are the same formulas, loop by loop): the kernels of the compiled Newton iteration (the
    whole residual and tangents, the free hub's row and column included) and the compiled
    accelerations the signals use."""
    from spinbeam.physics import _reissner_compiled as kernels_module

    case = load_config({**SLENDER, "model": {"variant": "exact", "terms": 6, "drive": drive}})
    eom = equations_of(case)
    if eom._kernels is None:
        pytest.skip("numba is not installed (or SPINBEAM_COMPILED=0)")
    rng = np.random.default_rng(3)
    d = eom.size
    y, v, a = rng.normal(size=(d, 3)) * 0.3, rng.normal(size=(d, 3)), rng.normal(size=(d, 3))
    t = np.array([0.02, 0.05, 0.08])
    compiled = (eom.residual(t, y, v, a), eom.accelerations(t, y, v))
    kernels, eom._kernels = eom._kernels, None
    try:
        reference = (eom.residual(t, y, v, a), eom.tangents(t, y, v, a), eom.accelerations(t, y, v))
    finally:
        eom._kernels = kernels
    model = eom._kernel_model()
    rate = accel = np.zeros(3)
    if drive == "velocity":
        _, rate, accel = eom._kinematics(t)
    torque = np.asarray(eom.maneuver.torque(t, eom.mu), dtype=float)
    residual = np.empty((d, 3))
    kernels_module._residual(model, eom.free_hub, y, v, a, rate, accel, torque, residual)
    tangents = tuple(np.empty((3, d, d)) for _ in range(3))
    kernels_module._tangents(model, eom.free_hub, y, v, a, rate, accel, *tangents)
    for ours, ref in (
        (compiled[0], reference[0]),
        (compiled[1], reference[2]),
        (residual, reference[0]),
        (tangents[0], reference[1][0]),
        (tangents[1], reference[1][1]),
        (tangents[2], reference[1][2]),
    ):
        assert np.max(np.abs(ours - ref)) <= 1e-12 * np.max(np.abs(ref))


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_the_compiled_newton_iteration_takes_the_steps_of_the_numpy_loop(monkeypatch, drive):
    """The implicit stepper's Newton iteration runs as one numba kernel
    (``ExactEquations.collocation_step``); with it switched off the stepper runs its NumPy
    loop over ``residual`` and ``tangents``. Both take the same steps with the same
    iterations and Newton matrices and give the same response, to rounding: the error
    estimate is a difference of nearly equal terms, so rounding moves the step sizes by
    about 1e-11 and, at a loose tolerance, can change a later decision; at rtol = 1e-6 the
    two agree to 1e-8 of the peak."""
    from spinbeam.physics.reissner import ExactEquations

    cfg = {
        **SLENDER,
        "model": {"variant": "exact", "terms": 6, "drive": drive},
        "simulation": {"t_end": 0.1 if drive == "torque" else 0.15, "rtol": 1e-6},
    }
    if equations_of(load_config(cfg)).collocation_step is None:
        pytest.skip("numba is not installed (or SPINBEAM_COMPILED=0)")
    compiled = _run(cfg)
    monkeypatch.setattr(ExactEquations, "collocation_step", property(lambda self: None))
    reference = _run(cfg)
    keys = ("steps", "rejected", "newton_iterations", "newton_failures")
    for key in keys:  # the same sequence of steps (a flipped decision would move a few)
        assert abs(compiled.stats[key] - reference.stats[key]) <= 0.02 * reference.stats[key] + 1
    peak = np.max(np.abs(reference.tip_deflection))
    assert peak > 0.05 * reference.case.beam.length  # large deflection: the nonlinear terms act
    assert np.max(np.abs(compiled.tip_deflection - reference.tip_deflection)) <= 1e-6 * peak
    assert np.max(np.abs(compiled.theta - reference.theta)) <= 1e-6 * np.max(
        np.abs(reference.theta)
    )


# ---------------------------------------------------------------- damping
#: measured: 6.8e-7 (velocity) and 1e-4 of the energy scale (torque, at rtol 1e-7: the
#: L-stable integrator's own, as undamped)
DAMPED_BALANCE = {"velocity": 1e-5, "torque": 5e-4}


@pytest.mark.parametrize("drive", ["velocity", "torque"])
@pytest.mark.parametrize(
    "damping", [{"modal": 0.05}, {"rayleigh": {"mass": 0.5, "stiffness": 1e-3}}],
    ids=["modal", "rayleigh"],
)  # fmt: skip
def test_damped_exact_balances_energy_with_the_dissipated_work(drive, damping):
    """E(t) − E(0) = ∫ M θ̇ dt − ∫ ėᵀC_e ė dt, C_e of the modes about the undeformed state;
    without the dissipated work the balance fails: the damping is real."""
    r = _run_case({"preset": "paper-hL0.10", "damping": damping,
                   "model": {"variant": "exact", "drive": drive, "terms": 8},
                   "simulation": {"rtol": 1e-7, "t_end": 0.5, "dt": 5e-4}})  # fmt: skip
    assert r.ok
    balance = r.energy - r.energy[0] - r.work + r.dissipated_work
    scale = max(np.abs(r.work).max(), np.abs(r.energy).max())
    assert np.abs(balance).max() <= DAMPED_BALANCE[drive] * scale
    assert r.dissipated_work[-1] > 0.0
    assert np.abs(balance - r.dissipated_work).max() > 10 * np.abs(balance).max()


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_damped_exact_equals_damped_full_at_small_amplitude(drive):
    """At small amplitude the exact beam is the small-deflection one, damping included
    (measured: 3e-7 and 5e-8 of the peaks)."""
    peaks = {}
    for variant in ("full", "exact"):
        r = _run_case({"preset": "paper-hL0.10", "damping": {"modal": 0.05},
                       "model": {"variant": variant, "drive": drive, "terms": 8},
                       "maneuver": {"profile": "quintic", "angle": 0.05, "duration": 0.1},
                       "simulation": {"rtol": 1e-8, "t_end": 0.3, "dt": 2e-4}})  # fmt: skip
        s = r.summary()
        peaks[variant] = np.array([s["peak_tip_deflection_during"], s["peak_tip_deflection_after"]])
    assert np.all(np.abs(peaks["exact"] / peaks["full"] - 1.0) < 1e-5)


# ---------------------------------------------------------------- initial deformation
def _elastica(load: float, ei: float, length: float) -> tuple[float, float]:
    """Euler's elastica of a cantilever under a tip force ``load`` of fixed direction,
    perpendicular to the undeformed axis (inextensible, shear-rigid), by shooting on the root
    curvature: ``θ'' = −(P/EI) cos θ``, ``θ(0) = 0``, ``θ'(L) = 0``. Returns the tip's
    (x, y)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    a = load / ei

    def rhs(s, y):
        return [y[1], -a * np.cos(y[0]), np.cos(y[0]), np.sin(y[0])]

    def end(k0):
        return solve_ivp(rhs, (0, length), [0.0, k0, 0.0, 0.0], rtol=1e-12, atol=1e-14).y[:, -1]

    k0 = brentq(lambda k: end(k)[1], 1e-9, a * length * (1 + 1e-7), xtol=1e-15)
    _, _, x, y = end(k0)
    return float(x), float(y)


def test_the_reference_elastica_gives_the_published_deflection():
    # Bisshopp & Drucker, Q. Appl. Math. 3 (1945) 272-275: PL²/EI = 1 deflects the tip by
    # 0.3017 L
    _x, y = _elastica(1.0, 1.0, 1.0)
    assert round(y, 4) == 0.3017


@pytest.mark.parametrize("fraction", [0.1, 0.3, 0.5])
def test_a_large_static_tip_load_is_the_elastica(fraction):
    """The exact beam's static shape under a tip force (the start ``initial.tip_deflection``
    gives it) against Euler's elastica at the same force: within 1e-4 L in both directions
    (measured 7e-6 to 3.4e-5 L: the Timoshenko beam's shear and stretch, which the elastica
    neglects, on the slender beam h/L = 0.01)."""
    from spinbeam.core.registry import VARIANTS

    case = load_config({"preset": "paper-hL0.10", "beam": {"height": 0.00725},
                        "model": {"variant": "exact", "terms": 8}})  # fmt: skip
    length = case.beam.length
    eom = VARIANTS.get("exact").equations(case)
    e, load = eom.static_tip_load(fraction * length)
    u = float(eom.exact.rows["tip_axial_displacement"] @ e)
    x, y = _elastica(load, case.beam.youngs_modulus * case.beam.area_moment, length)
    assert abs(fraction * length - y) <= 1e-4 * length
    assert abs(u - (x - length)) <= 1e-4 * length


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_released_from_a_large_static_shape_the_exact_beam_conserves_energy(drive):
    r = _run_case({"preset": "paper-hL0.10", "beam": {"height": 0.00725},
                   "maneuver": {"profile": "constant", "rate": 0.0},
                   "initial": {"tip_deflection": 0.3 * 0.725},
                   "model": {"variant": "exact", "drive": drive, "terms": 8},
                   "simulation": {"t_end": 0.1, "dt": 1e-3, "rtol": 1e-7}})  # fmt: skip
    assert r.ok and r.tip_deflection[0] == pytest.approx(0.3 * 0.725, rel=1e-9)
    balance = r.energy - r.energy[0] - r.work
    assert np.abs(balance).max() <= 1e-4 * np.abs(r.energy).max()  # measured 7e-6, 4e-5


@pytest.mark.parametrize("initial", [{"tip_deflection": 1e-4}, {"modal_amplitudes": [1e-4, 2e-5]}])
def test_from_a_small_initial_deformation_exact_follows_full(initial):
    runs = {}
    simulation = {"t_end": 0.05, "dt": 1e-5, "rtol": 1e-8}
    for variant in ("full", "exact"):
        runs[variant] = _run_case({"preset": "paper-hL0.10", "initial": initial,
                                   "maneuver": {"profile": "constant", "rate": 0.0},
                                   "model": {"variant": variant, "drive": "torque", "terms": 8},
                                   "simulation": simulation})  # fmt: skip
    a, b = runs["full"].tip_deflection, runs["exact"].tip_deflection
    assert np.abs(a - b).max() <= 1e-4 * np.abs(a).max()  # measured 2e-5 to 3.4e-5


PD_SLEW = {"preset": "paper-hL0.10", "model": {"drive": "torque", "terms": 8},
           "control": {"law": "pd", "kp": 400.0, "kd": 20.0, "feedforward": False}}  # fmt: skip


def _pd(variant, law=None):
    config = {**PD_SLEW, "model": {**PD_SLEW["model"], "variant": variant}}
    if law is not None:
        config["control"] = {"law": law}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        return spinbeam.run(config)


def test_a_pd_slew_of_the_exact_beam_is_the_small_deflection_one_at_small_amplitude():
    # the paper's beam slewed by a PD law (peak |w(L)| = 0.9 % of L): the exact beam and
    # `paper` agree within the share the small-deflection terms leave out (measured 8e-5
    # of the peak, 2e-5 rad); the closed-loop hub mode rings at the same frequency
    exact, paper = _pd("exact"), _pd("paper")
    assert exact.status == paper.status == "ok"
    peak = float(np.max(np.abs(paper.tip_deflection)))
    assert float(np.max(np.abs(exact.tip_deflection - paper.tip_deflection))) < 3e-4 * peak
    assert float(np.max(np.abs(exact.theta - paper.theta))) < 1e-4
    hub_exact, hub_paper = exact.residual_vibration().hub, paper.residual_vibration().hub
    assert hub_exact and hub_exact[0].frequency_rad_s == pytest.approx(
        hub_paper[0].frequency_rad_s, rel=1e-5
    )
    # the energy changes by the law's work alone (the law is conservative: no damping)
    energy, work = exact.energy, exact.work
    assert float(np.max(np.abs(energy - energy[0] - work))) < 1e-5 * float(np.max(np.abs(work)))


def test_the_pd_law_written_as_a_callable_drives_the_exact_beam_alike():
    def law(t, state):
        return 400.0 * (state.theta_ref - state.theta) + 20.0 * (
            state.theta_dot_ref - state.theta_dot
        )

    built_in, callable_law = _pd("exact"), _pd("exact", law)
    peak = float(np.max(np.abs(built_in.tip_deflection)))
    assert float(np.max(np.abs(callable_law.tip_deflection - built_in.tip_deflection))) < (
        1e-5 * peak
    )
    assert float(np.max(np.abs(callable_law.theta - built_in.theta))) < 1e-6


SLENDER_AT_REST = {"preset": "paper-hL0.10", "beam": {"height": 0.00725},
                   "model": {"variant": "exact", "terms": 8},
                   "maneuver": {"profile": "constant", "rate": 0.0},
                   "damping": {"modal": [0.7]},
                   "simulation": {"t_end": 10.0, "dt": 0.01}}  # fmt: skip


def _elastica_under_weight(length, ei, q, tip):
    """The inextensible, shear-rigid cantilever under a uniform vertical load ``q`` (N/m) and a
    tip load ``tip`` (N), fixed in direction (Euler's elastica, solved as a boundary-value
    problem): tip deflection, tip drawn in ``x(L) − L`` and tip angle."""
    from scipy.integrate import solve_bvp

    def rhs(s, z):
        _x, _y, phi, moment = z
        return np.vstack(
            [np.cos(phi), -np.sin(phi), moment / ei, -(q * (length - s) + tip) * np.cos(phi)]
        )

    def ends(a, b):
        return np.array([a[0], a[1], a[2], b[3]])

    s = np.linspace(0.0, length, 201)
    guess = np.zeros((4, s.size))
    guess[0] = s
    sol = solve_bvp(rhs, ends, s, guess, tol=1e-10, max_nodes=100_000)
    assert sol.status == 0
    x, y, phi, _ = sol.sol(length)
    return y, x - length, phi


def test_the_exact_beam_sags_under_gravity_as_the_elastica_does():
    # the slender beam (h/L = 0.01) under 150 m/s² (its weight and the tip body's): a sag of
    # 0.24 L, settled by damping, against the elastica of the same loads; the exact beam's
    # shear and stretch are of order (h/L)² (measured: 1.8e-5 L, 2.4e-6 L, 1.2e-6 rad)
    config = {**SLENDER_AT_REST, "loads": {"gravity": 150.0}}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        result = spinbeam.run(config)
    case = load_config(config)
    b = case.beam
    w, drawn_in, angle = _elastica_under_weight(
        b.length, b.bending_stiffness, b.mass_per_length * 150.0, case.tip.mass * 150.0
    )
    assert abs(result.tip_deflection[-1] - w) < 1e-4 * b.length
    assert abs(result.tip_axial_displacement[-1] - drawn_in) < 1e-4 * b.length
    assert abs(-result.tip_slope[-1] - angle) < 1e-4


def test_a_large_tip_force_settles_on_the_exact_static_shape():
    # a tip force (fixed in the hub frame) that holds the tip at 0.3 L (static_tip_load, the
    # elastica within 3.4e-5 L): the damped run comes to rest there (measured 3e-5)
    from spinbeam.simulation.simulate import equations_of

    case = load_config(SLENDER_AT_REST)
    target = 0.3 * case.beam.length
    force = equations_of(case).static_tip_load(target)[1]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        result = spinbeam.run({**SLENDER_AT_REST, "loads": {"tip_force": force}})
    assert result.tip_deflection[-1] == pytest.approx(target, rel=1e-4)


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_the_exact_energy_balances_with_the_work_of_every_load(drive):
    # undamped, every kind of load at once on a slender beam slewed to large deflection:
    # E − E₀ = hub work + load work, to the output grid's quadrature (measured ~1e-5)
    config = {"preset": "paper-hL0.10", "beam": {"height": 0.0145},
              "model": {"variant": "exact", "drive": drive, "terms": 6},
              "simulation": {"t_end": 0.2 if drive == "torque" else 0.5},
              "loads": {"tip_force": {"times": [0.0, 0.05, 0.1], "values": [0.0, 5.0, 0.0]},
                        "tip_moment": 0.5, "distributed": [1.0, 2.0], "gravity": 9.81}}  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        result = spinbeam.run(config)
    assert result.status == "ok"
    energy, work, loads = result.energy, result.work, result.load_work
    scale = max(float(np.max(np.abs(work))), float(np.max(np.abs(loads))))
    assert float(np.max(np.abs(loads))) > 1e-3 * scale  # the loads do work here
    assert float(np.max(np.abs(energy - energy[0] - work - loads))) < 1e-4 * scale


def test_small_loads_on_the_exact_beam_act_as_on_the_small_deflection_one():
    # a tip force and gravity during the paper's slew (velocity drive): exact against
    # `paper` within the share the small-deflection terms leave out (measured 1.1e-4)
    out = {}
    for variant in ("paper", "exact"):
        config = {"preset": "paper-hL0.10", "model": {"variant": variant, "terms": 8},
                  "loads": {"tip_force": 20.0, "gravity": 9.81}}  # fmt: skip
        out[variant] = spinbeam.run(config)
    a, b = out["paper"].tip_deflection, out["exact"].tip_deflection
    assert float(np.max(np.abs(a - b))) < 3e-4 * float(np.max(np.abs(a)))
