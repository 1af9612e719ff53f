"""Ritz natural frequencies against the exact solution, and their convergence in n."""

import numpy as np
import pytest
from scipy.linalg import eigh

from spinbeam import assemble, clamped_frequencies, preset
from spinbeam.inputs.presets import paper_beam


def _ritz(height, family, n, **options):
    case = preset("paper-hL0.10").with_model(terms=n, trial_functions=family, **options)
    beam, tip = paper_beam(height)
    m = assemble(beam, case.hub, tip, case.model)
    return np.sqrt(eigh(m.stiffness, m.mass, eigvals_only=True))


@pytest.mark.parametrize(
    "family, n, tol", [("legendre", 12, 3e-8), ("modes", 3, 3e-8), ("monomial", 10, 1e-6)]
)
@pytest.mark.parametrize("height", [0.0725, 0.03625, 0.00725, 0.003625])
def test_the_paper_beams_with_each_family(family, n, tol, height):
    # the paper's beams to the digits printed (and far beyond). Rounding limits the agreement: at
    # slenderness S ≈ 700 the shear and bending stiffnesses differ by 1e5 and the Ritz
    # eigenvalues carry ~1e-8 relative error (the exact solver agrees with 50-digit
    # arithmetic to 4e-12); monomials lose more to their conditioning. How much depends on
    # the LAPACK build: at h = 0.003625 (S ≈ 700) 12 Legendre terms give 7e-8 with
    # numpy 1.24 / scipy 1.12 (the oldest releases spinbeam supports), below 3e-8 with 2.x.
    if height < 0.005:
        tol = max(tol, 1e-7)
    exact = clamped_frequencies(*paper_beam(height), 3)
    assert _ritz(height, family, n)[:3] == pytest.approx(exact, rel=tol)


def test_two_legendre_terms_overestimate_by_fourteen_percent():
    # docs/numerics.md: with two terms each, the basis overestimates the first frequency by ~14 %
    exact = clamped_frequencies(*paper_beam(0.0725), 1)[0]
    assert _ritz(0.0725, "legendre", 2)[0] / exact - 1 == pytest.approx(0.143, abs=0.005)


def test_modes_basis_is_exact_for_the_modes_it_contains():
    # with n exact modes in the trial space their frequencies are reproduced exactly
    exact = clamped_frequencies(*paper_beam(0.03625), 5)
    for n in (1, 2, 5):
        assert _ritz(0.03625, "modes", n)[:n] == pytest.approx(exact[:n], rel=1e-10)


@pytest.mark.parametrize("shear", [True, False])
def test_convergence_in_ritz_terms_is_monotone_and_fast(shear):
    # Rayleigh–Ritz: upper bounds that decrease with n (nested polynomial spaces)
    exact = clamped_frequencies(*paper_beam(0.03625), 3, shear=shear)
    errors = np.array(
        [
            (_ritz(0.03625, "legendre", n, shear=shear)[:3] - exact) / exact
            for n in (3, 4, 5, 6, 7, 8)
        ]
    )
    assert np.all(errors > -1e-10)  # upper bounds, up to rounding once converged
    assert np.all(np.diff(errors[:, 2]) < 0)
    assert errors[-1, 2] < 1e-4 * errors[0, 2]  # third mode: ≥ 4 decades from n = 3 to 8


def test_shear_rigid_is_the_limit_of_stiff_shear():
    # Timoshenko → Euler–Bernoulli as κGA → ∞, with an error ∝ 1/G (exact EB as reference)
    from dataclasses import replace

    case = preset("paper-hL0.10").with_model(terms=16)
    beam, tip = paper_beam(0.03625)
    exact_eb = clamped_frequencies(beam, tip, 3, shear=False)
    eb = assemble(beam, case.hub, tip, case.with_model(terms=16, shear=False).model)
    assert np.sqrt(eigh(eb.stiffness, eb.mass, eigvals_only=True))[:3] == pytest.approx(
        exact_eb, rel=1e-9
    )
    diffs = []
    for factor in (10.0, 100.0):
        stiff = replace(beam, shear_modulus=beam.shear_modulus * factor)
        m = assemble(stiff, case.hub, tip, case.model)
        diffs.append(
            np.abs(np.sqrt(eigh(m.stiffness, m.mass, eigvals_only=True))[:3] / exact_eb - 1)
        )
    ratio = diffs[0] / diffs[1]
    assert np.all((ratio > 9.0) & (ratio < 11.0))  # the shear correction ∝ 1/G


def test_timoshenko_without_rotary_inertia_is_condensed_exactly():
    # ρI off: the rotations are massless except through J_t; static condensation is exact,
    # so the Ritz frequencies converge to the exact solver's (rotary_inertia=False)
    for tip_inertia in (1.25e-3, 0.0):
        beam, tip = paper_beam(0.0725)
        from dataclasses import replace

        tip = replace(tip, rotary_inertia=tip_inertia)
        case = preset("paper-hL0.10").with_model(terms=14, rotary_inertia=False)
        m = assemble(beam, case.hub, tip, case.model)
        assert m.size == 14 + (1 if tip_inertia else 0)
        exact = clamped_frequencies(beam, tip, 3, rotary_inertia=False)
        ritz = np.sqrt(eigh(m.stiffness, m.mass, eigvals_only=True))[:3]
        assert ritz == pytest.approx(exact, rel=1e-9)
