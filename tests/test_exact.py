"""The exact (non-Ritz) solver against the paper's beams and published tables."""

import numpy as np
import pytest
from scipy.linalg import eigh

import spinbeam
from spinbeam import Beam, Tip, assemble, clamped_frequencies, clamped_modes, preset
from spinbeam.inputs.presets import paper_beam


@pytest.mark.parametrize(
    "height, expected",
    [
        (0.0725, [299.087, 2823.002, 7364.963]),
        (0.03625, [150.000, 1442.986, 3827.430]),
        (0.00725, [30.029, 290.704, 775.651]),
        (0.003625, [15.015, 145.385, 387.988]),
    ],
)
def test_the_paper_beams_frequencies(height, expected):
    # the paper's Table 1 beams: exact Timoshenko frequency equation with tip mass and
    # rotary inertia (spinbeam.core.references.PAPER_BEAMS)
    beam, tip = paper_beam(height)
    assert clamped_frequencies(beam, tip, 3) == pytest.approx(expected, abs=6e-4)


def _unit_beam(slenderness=None, shear_ratio=3.12):
    # ρA = EI = L = 1 so that ω̄ = ω; E/(κG) = shear_ratio
    area_moment = 1.0 if slenderness is None else 1.0 / slenderness**2
    area = 1.0
    youngs = 1.0 / area_moment
    return Beam(
        length=1.0,
        youngs_modulus=youngs,
        shear_modulus=youngs / shear_ratio / (5 / 6),
        density=1.0,
        area=area,
        area_moment=area_moment,
    )


def test_euler_bernoulli_cantilever_thomson():
    # Thomson, Theory of Vibration with Applications, App. D; exact 3.51601527, 22.0344916,
    # 61.6972144
    w = clamped_frequencies(_unit_beam(), None, 3, shear=False, rotary_inertia=False)
    assert w == pytest.approx([3.51601527, 22.0344916, 61.6972144], abs=6e-8)


def test_tip_mass_cantilever_hindawi():
    # Math. Probl. Eng. 2017, article 1568019, Table 1 (μ_t = 1), published to 7 digits
    w = clamped_frequencies(_unit_beam(), Tip(mass=1.0), 5, shear=False, rotary_inertia=False)
    assert w == pytest.approx([1.557298, 16.25009, 50.89584, 105.1983, 179.2320], rel=6e-7)


@pytest.mark.parametrize(
    "mass, inertia, expected",
    [
        (0.0, 0.0, [3.22713, 14.46893, 31.50254]),
        (1.0, 0.0, [1.47862, 11.59590, 27.61922]),
        (1.0, 0.1, [1.37615, 5.50489, 15.54014]),
    ],
)
def test_timoshenko_tip_body_table(mass, inertia, expected):
    # exact Timoshenko tip-body table: S = 10, E/(κG) = 3.12, rotary inertia included (6 digits)
    beam = _unit_beam(slenderness=10.0)
    w = clamped_frequencies(beam, Tip(mass=mass, rotary_inertia=inertia), 3)
    assert w / beam.frequency_scale == pytest.approx(expected, abs=6e-6)


@pytest.mark.parametrize("height", [0.0725, 0.00725])
def test_no_root_is_missed_up_to_thirty_modes(height):
    # every exact frequency lies at or below the fine Ritz one (Rayleigh bound), and the
    # Ritz frequencies converge onto them: a missed root would shift the pairing. The bound
    # holds to rounding: with 60 terms the mass matrix's condition number is about 4e13 and
    # the Ritz frequencies move by a few 1e-9 with the LAPACK build (numpy 2.4.6 with scipy
    # 1.17.1 put the third one 1.6e-9 below the exact root), so 1e-8 is the margin; a missed
    # root would be off by a whole mode spacing.
    case = preset("paper-hL0.10")
    beam, tip = paper_beam(height)
    exact = clamped_frequencies(beam, tip, 30)
    m = assemble(beam, case.hub, tip, case.with_model(terms=60).model)
    ritz = np.sqrt(eigh(m.stiffness, m.mass, eigvals_only=True))[:30]
    assert np.all(np.diff(exact) > 0)
    assert np.all(exact <= ritz * (1 + 1e-8))
    assert ritz[:20] == pytest.approx(exact[:20], rel=1e-6)


def test_mode_shapes_satisfy_the_boundary_conditions():
    beam, tip = paper_beam(0.03625)
    modes = clamped_modes(beam, tip, 4)
    L = beam.length
    w = modes.w([0.0, L], 1)
    p = modes.psi([0.0, L], 1)
    for k, omega in enumerate(modes.frequencies):
        scale = np.abs(w[0, k]).max() + 1.0
        assert abs(w[0, k, 0]) < 1e-10 * scale and abs(p[0, k, 0]) < 1e-10 * scale * 10
        shear = beam.shear_stiffness * (w[1, k, 1] - p[0, k, 1])
        assert shear == pytest.approx(tip.mass * omega**2 * w[0, k, 1], rel=1e-7)
        moment = beam.bending_stiffness * p[1, k, 1]
        assert moment == pytest.approx(tip.rotary_inertia * omega**2 * p[0, k, 1], rel=1e-6)


def test_the_axial_frequencies_in_their_limits():
    """Without a tip mass the clamped-free rod's ω_k = (k − ½)π c/L; under a heavy tip mass
    the first tends to the spring-mass √(EA/(L m_t))."""
    from spinbeam.discretisation.closed_form import axial_frequencies

    beam = _unit_beam()
    speed = np.sqrt(beam.youngs_modulus / beam.density) / beam.length
    free = axial_frequencies(beam, None, 3)
    assert free == pytest.approx([(k - 0.5) * np.pi * speed for k in (1, 2, 3)], rel=1e-14)
    heavy = 1e6 * beam.density * beam.area * beam.length
    spring = np.sqrt(beam.youngs_modulus * beam.area / (beam.length * heavy))
    assert axial_frequencies(beam, Tip(mass=heavy), 1)[0] == pytest.approx(spring, rel=1e-6)


def test_the_exact_variant_has_the_closed_form_axial_frequencies_among_its_modes():
    """About the straight beam at rest the geometrically exact beam's axial and bending
    motions decouple: its Ritz frequencies are the closed-form bending and axial ones."""
    from spinbeam.analyses.modal import natural_frequencies
    from spinbeam.discretisation.closed_form import axial_frequencies

    case = spinbeam.load_config("paper-hL0.10", {"model": {"variant": "exact", "terms": 12}})
    ritz = natural_frequencies(case, 0.0, count=4).frequencies
    bending = clamped_frequencies(case.beam, case.tip, 3)
    axial = axial_frequencies(case.beam, case.tip, 1)
    expected = np.sort(np.concatenate([bending, axial]))
    assert ritz == pytest.approx(expected, rel=1e-9)
