"""Trial functions: clamped conditions, derivatives, registry, conditioning errors."""

import numpy as np
import pytest

from spinbeam import ConfigError, preset
from spinbeam.discretisation.basis import Problem, build, family_names
from spinbeam.discretisation.basis.polynomial import IntegratedLegendre


@pytest.fixture(scope="module")
def problem():
    case = preset("paper-hL0.10")
    return Problem(beam=case.beam, tip=case.tip)


@pytest.mark.parametrize("family", ["legendre", "modes", "monomial"])
@pytest.mark.parametrize("shear", [True, False])
def test_clamped_at_the_root_and_derivatives_match_finite_differences(problem, family, shear):
    f = build(family, 5, Problem(problem.beam, problem.tip, shear=shear))
    w0 = f.w([0.0], 2)
    assert np.allclose(w0[0], 0.0, atol=1e-12)
    if not shear:
        assert np.allclose(w0[1], 0.0, atol=1e-9)
    else:
        assert np.allclose(f.psi([0.0], 0)[0], 0.0, atol=1e-12)
    xi = np.linspace(0.1, 0.9, 9)
    h = 1e-6
    for j in range(2):
        fd = (f.w(xi + h, j)[j] - f.w(xi - h, j)[j]) / (2 * h)
        assert np.allclose(f.w(xi, j + 1)[j + 1], fd, rtol=1e-5, atol=1e-5 * np.abs(fd).max())


def test_integrated_legendre_vanish_at_tip_except_the_first():
    w = IntegratedLegendre(6, shear=True).w([1.0], 0)[0][:, 0]
    assert w == pytest.approx([1.0, 0, 0, 0, 0, 0], abs=1e-13)


def test_an_unknown_family_is_refused_naming_the_key(problem):
    # registering a family end to end (TOML → CLI → saved result): tests/test_extension.py
    with pytest.raises(ConfigError, match=r"^model.trial_functions: expected one of"):
        build("no-such-family", 3, problem)
    assert family_names()[:3] == ("legendre", "monomial", "modes")


def test_derivatives_of_any_order_are_exact():
    # the 4th and higher derivatives of the polynomials are computed, not assumed zero
    f = IntegratedLegendre(6, shear=True)
    xi = np.linspace(0.1, 0.9, 7)
    fourth = f.w(xi, 4)[4]
    h = 1e-4
    third = lambda x: f.w(x, 3)[3]  # noqa: E731
    fd = (third(xi + h) - third(xi - h)) / (2 * h)
    assert np.allclose(fourth, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
    assert np.abs(fourth).max() > 1.0 and not np.any(f.w(xi, 7)[7])


def test_monomials_fail_clearly_when_numerically_dependent():
    import spinbeam

    with pytest.raises(ConfigError, match=r"numerically independent"):
        spinbeam.run(
            {"preset": "paper-hL0.10", "model": {"trial_functions": "monomial", "terms": 14}}
        )
