"""The strong-form collocation solver: against exact tables and against Ritz."""

import numpy as np
import pytest

import spinbeam
from spinbeam import Beam, Hub, Tip
from spinbeam.analyses.modal import natural_frequencies
from spinbeam.core.references import FLAPWISE_EXACT
from spinbeam.discretisation.collocation import rotating_frequencies


def unit_beam() -> Beam:
    """ρA = EI = L = 1, so that ω̄ = ω and λ = Ω."""
    return Beam(length=1, youngs_modulus=1, shear_modulus=None, density=1, area=1, area_moment=1)


@pytest.mark.parametrize("lam", [0, 4, 12])
def test_flapwise_exact_table(lam):
    # the exact flapwise table (Wright et al. 1982, J. Appl. Mech. 49, 197–202)
    got = rotating_frequencies(
        unit_beam(),
        spin_rate=float(lam),
        count=3,
        bending="out-of-plane",
        shear=False,
        rotary_inertia=False,
    )
    assert got == pytest.approx(FLAPWISE_EXACT[lam], rel=5e-9)


@pytest.mark.parametrize("height", [0.0725, 0.003625])
def test_non_rotating_timoshenko_equals_the_frequency_equation(height):
    beam, tip = spinbeam.inputs.presets.paper_beam(height)
    assert rotating_frequencies(beam, tip=tip, count=3) == pytest.approx(
        spinbeam.clamped_frequencies(beam, tip, 3), rel=3e-9
    )


@pytest.mark.parametrize("bending", ["in-plane", "out-of-plane"])
@pytest.mark.parametrize("omega", [30.0, 300.0])
def test_rotating_ritz_agrees_with_collocation(bending, omega):
    # two independent discretisations of the same model (weak form vs strong form)
    case = spinbeam.load_config({"preset": "paper-hL0.05", "hub": {"radius": 0.1}})
    ref = rotating_frequencies(
        case.beam, case.hub, case.tip, spin_rate=omega, count=3, bending=bending
    )
    ritz = natural_frequencies(case, omega, count=3, bending=bending, terms=16)
    assert ritz.frequencies == pytest.approx(ref, rel=1e-8)


def test_unstable_modes_are_nan():
    beam = Beam(length=1, youngs_modulus=1, shear_modulus=None, density=1, area=1, area_moment=1)
    # softening alone is not in the strong form; in-plane rotary softening of a huge tip
    # inertia makes the stiffened model itself unstable at high spin
    w = rotating_frequencies(
        beam,
        Hub(),
        Tip(rotary_inertia=10.0),
        spin_rate=2.0,
        count=2,
        shear=False,
        rotary_inertia=False,
    )
    assert np.isnan(w[0]) and np.isfinite(w[1])
