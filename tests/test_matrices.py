"""Ritz matrices: the paper's block definitions, written out literally here, and their
properties."""

from dataclasses import replace

import numpy as np
import pytest
from numpy.polynomial import legendre as leg

from spinbeam import Hub, assemble, preset
from spinbeam.discretisation.matrices import axial_force_coefficient, rigid_inertia


def _spec_blocks(beam, hub, tip, n):
    """The block matrices as docs/model.md writes them: W = Ψ = integrated Legendre, Gauss
    quadrature with 60 points."""
    L, R = beam.length, hub.radius
    xg, wg = leg.leggauss(60)
    x, wq = (xg + 1) * L / 2, wg * L / 2
    W, dW = np.zeros((n, 60)), np.zeros((n, 60))
    WL = np.zeros(n)
    for k in range(n):
        c = np.zeros(k + 1)
        c[-1] = 1.0
        ci = leg.legint(c, lbnd=-1) / 2
        W[k], dW[k], WL[k] = leg.legval(xg, ci), leg.legval(xg, c) / L, leg.legval(1.0, ci)
    rA, rI = beam.density * beam.area, beam.density * beam.area_moment
    kGA = beam.shear_coefficient * beam.shear_modulus * beam.area
    EI = beam.youngs_modulus * beam.area_moment
    mt, Jt = tip.mass, tip.rotary_inertia
    sigma = mt * (R + L) + 0.5 * rA * ((R + L) ** 2 - (R + x) ** 2)
    integral = lambda f, g, wt: (f * wq * wt) @ g.T  # noqa: E731
    M_ww, M_pp = integral(W, W, rA), integral(W, W, rI)
    M_zW, M_psi = (W * wq * rA * (R + x)).sum(1), (W * wq * rI).sum(1)
    K_ww, K_wp, K_pp = integral(dW, dW, kGA), integral(dW, W, kGA), integral(W, W, kGA)
    K_pdpd, K_s = integral(dW, dW, EI), integral(dW, dW, sigma)
    M_p, M_q = M_ww + mt * np.outer(WL, WL), M_pp + Jt * np.outer(WL, WL)
    Z = np.zeros((n, n))
    return {
        "K": np.block([[K_ww, -K_wp], [-K_wp.T, K_pp + K_pdpd]]),
        "M": np.block([[M_p, Z], [Z, M_q]]),
        "Kc": -np.block([[M_p - K_s, Z], [Z, M_q]]),
        "c": np.concatenate([M_zW + mt * (R + L) * WL, M_psi + Jt * WL]),
        "mu": hub.inertia + rA * ((R + L) ** 3 - R**3) / 3 + rI * L + mt * (R + L) ** 2 + Jt,
    }


@pytest.mark.parametrize("radius", [0.0, 0.3])
def test_assembly_equals_the_spec_definitions(radius):
    case = preset("paper-hL0.05")
    hub = replace(case.hub, radius=radius)
    m = assemble(case.beam, hub, case.tip, case.with_model(terms=7).model)
    ref = _spec_blocks(case.beam, hub, case.tip, 7)
    for got, want in (
        (m.stiffness, ref["K"]),
        (m.mass, ref["M"]),
        (m.centrifugal("paper"), ref["Kc"]),
    ):
        assert np.allclose(got, want, rtol=1e-12, atol=1e-13 * np.abs(want).max())
    assert np.allclose(m.coupling, ref["c"], rtol=1e-12, atol=1e-15)
    assert m.rigid_inertia == pytest.approx(ref["mu"], rel=1e-14)


def test_variants_select_the_centrifugal_terms():
    case = preset("paper-hL0.10")
    m = assemble(case.beam, case.hub, case.tip, case.with_model(terms=4).model)
    assert not np.any(m.centrifugal("linear"))
    assert np.array_equal(m.centrifugal("softening"), -m.mass)
    assert np.array_equal(m.centrifugal("full"), m.centrifugal("paper"))
    assert np.allclose(m.centrifugal("paper"), m.geometric - m.mass)


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"shear": False},
        {"bending": "out-of-plane"},
        {"rotary_inertia": False, "trial_functions": "modes"},
    ],
)
def test_matrices_are_symmetric_and_definite(options):
    case = preset("paper-hL0.10").with_model(terms=6, **options)
    m = assemble(case.beam, case.hub, case.tip, case.model)
    for a in (m.mass, m.stiffness, m.geometric):
        assert np.array_equal(a, a.T)
    assert np.linalg.eigvalsh(m.mass).min() > 0
    assert np.linalg.eigvalsh(m.stiffness).min() > 0
    assert np.linalg.eigvalsh(m.geometric).min() > -1e-12 * np.abs(m.geometric).max()


def test_axial_force_and_rigid_inertia_formulas():
    case = preset("paper-hL0.10")
    b, t = case.beam, case.tip
    hub = Hub(inertia=0.01, radius=0.2)
    # σ(L) is the tip body's centrifugal force per θ̇²; σ(0) adds the whole beam's
    assert axial_force_coefficient(b, hub, t, b.length) == pytest.approx(t.mass * 0.925)
    total = t.mass * 0.925 + b.mass_per_length * b.length * (0.2 + b.length / 2)
    assert axial_force_coefficient(b, hub, t, 0.0) == pytest.approx(total)
    # in-plane μ: I_h + ∫ρA(R+x)² + ρIL + m_t(R+L)² + J_t
    expected = (
        0.01
        + b.mass_per_length * (0.925**3 - 0.2**3) / 3
        + b.rotary_inertia_per_length * b.length
        + t.mass * 0.925**2
        + t.rotary_inertia
    )
    assert rigid_inertia(b, hub, t) == pytest.approx(expected, rel=1e-14)


def test_out_of_plane_has_no_hub_coupling():
    case = preset("paper-hL0.10").with_model(terms=4, bending="out-of-plane")
    m = assemble(case.beam, case.hub, case.tip, case.model)
    assert not np.any(m.coupling)


def test_deflection_shape_recovers_the_tip_and_root():
    case = preset("paper-hL0.10").with_model(terms=5)
    m = assemble(case.beam, case.hub, case.tip, case.model)
    e = np.random.default_rng(1).normal(size=m.size)
    w = m.deflection([0.0, case.beam.length], e)
    assert w[0] == pytest.approx(0.0, abs=1e-14)
    assert w[1] == pytest.approx(m.tip_deflection_row @ e, rel=1e-13)
