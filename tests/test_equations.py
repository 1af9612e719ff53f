"""The modal form used by the integrator agrees with the physical equations."""

import numpy as np
import pytest

from spinbeam import assemble, preset
from spinbeam.equations import EquationsOfMotion


def _eom(variant, drive, **model):
    case = preset("paper-hL0.05").with_model(terms=5, variant=variant, drive=drive, **model)
    m = assemble(case.beam, case.hub, case.tip, case.model)
    return EquationsOfMotion(m, variant, drive, case.maneuver)


@pytest.mark.parametrize("variant", ["linear", "softening", "paper", "full"])
@pytest.mark.parametrize("drive", ["torque", "velocity"])
def test_modal_force_is_the_projection_of_the_physical_force(variant, drive):
    eom = _eom(variant, drive)
    modes = eom.modes()
    g = eom.modal_force(modes)
    rng = np.random.default_rng(7)
    for t in (0.013, 0.05, 0.2):
        x = rng.normal(size=eom.size) * 1e-2
        v = rng.normal(size=eom.size)
        f = eom.force(t, modes.vectors @ x, modes.vectors @ v)
        assert np.allclose(
            g(t, x, v), modes.vectors.T @ f, rtol=1e-10, atol=1e-10 * np.abs(f).max()
        )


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
    a = eom.deformation_inertia
    lhs = (eom.mu + e @ a @ e) * ydd[0] + 2 * yd[0] * (e @ a @ ed) + eom.matrices.coupling @ edd
    assert lhs == pytest.approx(eom.maneuver.torque_at(t, eom.mu), rel=1e-10)
