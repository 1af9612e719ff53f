"""The equations of motion: the modal remainder the integrator sees is the projection of the
physical forcing less the known (exactly integrated) part; batches of mixed variants evaluate
as their cases do; the hub equation of the full variant holds."""

import numpy as np
import pytest

from spinbeam import preset
from spinbeam.core.registry import VARIANTS
from spinbeam.physics.equations import RitzRemainder


def _eom(variant, drive, **model):
    case = preset("paper-hL0.05").with_model(terms=5, variant=variant, drive=drive, **model)
    return VARIANTS.get(variant).equations(case)


def _known(eom, t):
    """The known forcing a(t) F in physical coordinates."""
    vector = np.zeros(eom.size)
    if eom.free_hub:
        vector[0] = eom.maneuver.torque_at(t, eom.mu)
    else:
        vector = -eom.matrices.coupling * eom.maneuver.at(t)[2]
    return vector


@pytest.mark.parametrize("variant", ["linear", "softening", "paper", "full"])
@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_modal_remainder_is_the_projection_of_the_physical_remainder(variant, drive):
    eom = _eom(variant, drive)
    problem, modes, _osc = eom.modal_problem(0.5)
    phi = modes.vectors
    n = phi.shape[1]
    rng = np.random.default_rng(7)
    for t in (0.013, 0.05, 0.2):
        # modal amplitudes of 1e-3: the full variant's effective hub inertia falls to 0.5 of
        # its undeformed value, far into its nonlinear terms (at 1e-2 it would be negative,
        # a state its equations do not describe: the run stops before, HUB_INERTIA_FLOOR)
        x = rng.normal(size=n) * 1e-3
        v = rng.normal(size=n)
        f = eom.force(t, phi @ x, phi @ v) - _known(eom, t)
        expected = np.concatenate([np.zeros(n), phi.T @ f])
        if problem.remainder is None:
            assert np.abs(expected).max() <= 1e-12 * (1 + np.abs(phi.T @ _known(eom, t)).max())
            continue
        got = problem.remainder.evaluate(np.array([t]), np.concatenate([x, v])[:, None], [0])
        assert np.all(np.isfinite(got))
        assert got[:, 0] == pytest.approx(expected, rel=1e-10, abs=1e-10 * np.abs(f).max())


@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_a_stacked_remainder_evaluates_each_case_as_its_own(drive):
    parts, singles = [], []
    for variant in ("linear", "paper", "full", "softening"):
        eom = _eom(variant, drive)
        _problem, modes, osc = eom.modal_problem(0.5)
        parts.append(RitzRemainder.single(eom, modes, osc))
        singles.append(parts[-1])
    stacked = RitzRemainder.stack(parts)
    n = parts[0].kc.shape[1]
    rng = np.random.default_rng(3)
    # amplitudes at which the full variant's hub inertia stays positive (0.73 of its
    # undeformed value for the full case; see above)
    u = rng.normal(size=(2 * n, 4)) * np.concatenate([np.full(n, 5e-4), np.ones(n)])[:, None]
    t = np.array([0.02, 0.03, 0.07, 0.2])
    got = stacked.evaluate(t, u, np.arange(4))
    for b, single in enumerate(singles):
        alone = single.evaluate(t[b : b + 1], u[:, b : b + 1], np.array([0]))
        assert np.all(np.isfinite(alone))
        assert got[:, b] == pytest.approx(alone[:, 0], rel=1e-12, abs=1e-14)


def test_modes_are_mass_normalised_and_the_rigid_mode_is_exact():
    eom = _eom("paper", "torque")
    modes = eom.modes()
    phi = modes.vectors
    assert np.allclose(phi.T @ eom.mass @ phi, np.eye(eom.size), atol=1e-9)
    assert np.allclose(
        phi.T @ eom.stiffness @ phi, np.diag(modes.eigenvalues), atol=1e-9 * modes.eigenvalues.max()
    )
    assert modes.eigenvalues[0] == 0.0 and modes.rigid.sum() == 1
    assert phi[1:, 0] == pytest.approx(0.0)


def test_full_hub_equation_holds_with_the_solved_acceleration():
    # (μ + eᵀAe) θ̈ + 2θ̇ eᵀAė + cᵀë = M must hold for the accelerations returned
    eom = _eom("full", "torque")
    rng = np.random.default_rng(3)
    y, yd = rng.normal(size=eom.size) * 1e-2, rng.normal(size=eom.size)
    t = 0.03
    ydd = eom.accelerations(t, y, yd)
    e, ed, edd = y[1:], yd[1:], ydd[1:]
    a = -eom.centrifugal
    lhs = (eom.mu + e @ a @ e) * ydd[0] + 2 * yd[0] * (e @ a @ ed) + eom.matrices.coupling @ edd
    assert lhs == pytest.approx(eom.maneuver.torque_at(t, eom.mu), rel=1e-10)


def test_variants_differ_only_where_their_objects_say():
    linear, paper, full = (VARIANTS.get(v) for v in ("linear", "paper", "full"))
    assert not linear.rate_terms and paper.rate_terms and full.hub_inertia
    assert linear.conservative and full.conservative and not paper.conservative
    case = preset("paper-hL0.10").with_model(terms=4)
    m = paper.equations(case).matrices
    assert np.array_equal(full.centrifugal(m), paper.centrifugal(m))
    assert not np.any(linear.centrifugal(m))


@pytest.mark.parametrize("damped", [False, True])
@pytest.mark.parametrize("variant", ["linear", "softening", "paper", "full"])
@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_signals_from_modal_coordinates_equal_the_physical_ones(variant, drive, damped):
    """The energy, the velocity drive's cᵀë and the free hub's θ̈, computed without solving
    for ë (in the integrator's modes, where mass and stiffness are diagonal, or by rows), are
    those of the physical equations, to rounding."""
    from dataclasses import replace

    from spinbeam.core.signals import Context
    from spinbeam.inputs.damping import Damping

    case = preset("paper-hL0.05").with_model(terms=5, variant=variant, drive=drive)
    if damped:
        case = replace(case, damping=Damping(modal=(0.02,)))
    eom = VARIANTS.get(variant).equations(case)
    modes = eom.modes()
    n = modes.vectors.shape[1]
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 0.12, 40)
    x = rng.normal(size=(n, t.size)) * 1e-3
    xd = rng.normal(size=(n, t.size)) * 1e-1
    y, yd = modes.vectors @ x, modes.vectors @ xd
    theta, rate, _ = eom.hub_motion(t, y, yd, None)

    def context(modal):
        return Context(t=t, theta=theta, theta_dot=rate, e=eom.elastic(y),
                       e_dot=eom.elastic(yd), rows=eom.matrices.rows, eom=eom,
                       modal=modal)  # fmt: skip

    physical, modal = context(None), context((x, xd))
    h_physical, h_modal = eom.energy(physical), eom.energy(modal)
    assert np.abs(h_modal - h_physical).max() <= 1e-11 * np.abs(h_physical).max()
    if drive == "torque":
        theta_ddot = eom.accelerations(t, y, yd)[0]
        row = eom.hub_acceleration(t, y, yd)
        if variant == "full":  # the deformation-dependent inertia: θ̈ comes with ÿ
            assert row is None
        else:
            assert np.abs(row - theta_ddot).max() <= 1e-11 * np.abs(theta_ddot).max()
        return
    row = eom.matrices.coupling @ eom.accelerations(t, y, yd)
    assert np.abs(eom.outputs.coupling_acceleration(modal) - row).max() <= 1e-11 * np.abs(row).max()


@pytest.mark.parametrize("drive", ["velocity", "torque"])
def test_a_run_reports_the_hub_signals_without_solving_for_the_beam_accelerations(
    monkeypatch, drive
):
    """Under the velocity drive the hub torque needs only cᵀë, which a run (compiled or
    NumPy ETD path) takes from its modal coordinates by rows; under the torque drive θ̈ is
    one row of M₀⁻¹(f − K₀y). Neither solves for ë, and both equal the signals of the
    physical accelerations."""
    import spinbeam
    from spinbeam.physics.equations import RitzEquations

    config = {
        "preset": "paper-hL0.10",
        "model": {"terms": 6, "drive": drive},
        "simulation": {"dt": 2e-4},
    }
    with monkeypatch.context() as patch:
        patch.setattr(RitzEquations, "accelerations", lambda *a: pytest.fail("ë solved for"))
        r = spinbeam.run(config)
    eom = VARIANTS.get("paper").equations(r.case)
    y, yd = r.coordinates.T, r.coordinate_rates.T
    if drive == "torque":
        y = np.vstack([r.theta, y])
        yd = np.vstack([r.theta_dot, yd])
    ydd = eom.accelerations(r.t, y, yd)
    theta_ddot = ydd[0] if drive == "torque" else r.theta_ddot
    torque = eom.mu * theta_ddot + eom.matrices.coupling @ ydd[eom.offset :]
    assert np.abs(r.theta_ddot - theta_ddot).max() <= 1e-9 * np.abs(theta_ddot).max()
    assert np.abs(r.hub_torque - torque).max() <= 1e-9 * np.abs(torque).max()


@pytest.mark.parametrize("size", [3, 4, 5, 6, 7, 100, 101, 5001])
def test_the_work_integral_is_scipys_cumulative_simpson_bit_for_bit(size):
    # signals.cumulative integrates the powers (hub, loads, damping) on every run; on the
    # equally spaced output grid it has its own copy of SciPy's rule, which must be the same
    # numbers, odd and even point counts alike
    from scipy.integrate import cumulative_simpson

    from spinbeam.core.signals import cumulative

    rng = np.random.default_rng(size)
    power = rng.standard_normal(size) * 10.0 ** rng.uniform(-6, 6, size)
    t = np.linspace(0.0, 0.5, size)
    expected = cumulative_simpson(power, dx=float(np.diff(t)[0]), initial=0.0)
    assert np.array_equal(cumulative(t, power), expected)
    uneven = np.cumsum(rng.uniform(0.5, 1.5, size))  # other grids are SciPy's own
    assert np.array_equal(
        cumulative(uneven, power), cumulative_simpson(power, x=uneven, initial=0.0)
    )


@pytest.mark.parametrize("variant", ["linear", "paper", "full", "exact"])
def test_each_drive_is_one_part_of_the_equations(variant):
    """Every ``model.drive`` value has its drive part; the part decides the coordinates and
    the hub row of the mass matrix (``[μ cᵀ]`` for a free hub, none for a prescribed θ)."""
    from spinbeam.inputs.case import DRIVES
    from spinbeam.physics.drive import DRIVE_TYPES

    assert set(DRIVE_TYPES) == set(DRIVES)
    for drive in DRIVES:
        eom = _eom(variant, drive)
        part = eom.hub_drive
        assert part.name == drive and eom.free_hub is part.free_hub
        m = eom.matrices
        assert eom.size == m.size + part.offset
        e = np.arange(1.0, m.size + 1.0)
        y = eom.output_row(e)
        np.testing.assert_array_equal(eom.elastic(y), e)
        if part.free_hub:
            np.testing.assert_allclose(eom.mass[0], np.concatenate([[eom.mu], m.coupling]))
            # a load's moment arm is the hub row of its generalised force
            np.testing.assert_array_equal(part.embed(e, 2.5), np.concatenate([[2.5], e]))
        else:
            np.testing.assert_array_equal(eom.mass, m.mass)
            np.testing.assert_array_equal(part.embed(e, 2.5), e)
