"""Input dataclasses validate their fields and name them as config keys."""

import math
from dataclasses import replace

import pytest

from spinbeam import ConfigError, Hub, ModelOptions, SimulationOptions, Tip
from spinbeam.inputs.presets import paper_beam


def test_rectangular_beam_uses_I_equals_A_h2_over_12():
    beam, tip = paper_beam(0.0725)
    assert beam.area_moment == pytest.approx(3.175e-4 * 0.0725**2 / 12, rel=1e-15)
    assert beam.height == pytest.approx(0.0725, rel=1e-14)
    assert tip.mass == pytest.approx(2753 * 3.175e-4 * 0.725, rel=1e-15)
    assert beam.with_height(0.03625).area_moment == pytest.approx(beam.area_moment / 4)


@pytest.mark.parametrize(
    "field, value",
    [
        ("length", -1.0),
        ("length", 0.0),
        ("youngs_modulus", math.nan),
        ("density", math.inf),
        ("area", "3e-4"),
        ("area_moment", True),
    ],
)
def test_bad_beam_values_name_the_key(field, value):
    beam, _ = paper_beam()
    with pytest.raises(ConfigError, match=rf"^beam\.{field}: expected a finite number > 0"):
        replace(beam, **{field: value})


def test_negative_hub_and_tip_values_are_refused():
    with pytest.raises(ConfigError, match=r"^hub.inertia: "):
        Hub(inertia=-1.0)
    with pytest.raises(ConfigError, match=r"^tip.mass: "):
        Tip(mass=-0.1)
    assert Tip().mass == 0.0 and Hub().radius == 0.0


def test_model_options_validate_choices_and_ranges():
    with pytest.raises(ConfigError, match=r"^model.variant: expected one of 'linear'"):
        ModelOptions(variant="nonlinear")
    with pytest.raises(ConfigError, match=r"^model.terms: expected a whole number from 1 to"):
        ModelOptions(terms=0)
    with pytest.raises(ConfigError, match=r"^model.trial_functions: "):
        ModelOptions(trial_functions="chebyshev")
    with pytest.raises(ConfigError, match=r"^model.shear: expected true or false"):
        ModelOptions(shear="yes")


def test_output_grid_ends_exactly_at_t_end():
    times = SimulationOptions(t_end=0.5, dt=1e-4).output_times()
    assert times.size == 5001 and times[-1] == 0.5 and times[0] == 0.0
    odd = SimulationOptions(t_end=0.25, dt=0.1).output_times()
    assert odd.tolist() == pytest.approx([0.0, 0.1, 0.2, 0.25])
    with pytest.raises(ConfigError, match=r"^simulation.dt: "):
        SimulationOptions(t_end=0.1, dt=0.2)
