"""TOML/dict configs: presets, overrides, alternatives, and one-line errors naming keys."""

import math
from pathlib import Path

import numpy as np
import pytest

import spinbeam
from spinbeam import ConfigError, load_config
from spinbeam.inputs.config import case_to_dict

ROOT = Path(__file__).resolve().parents[1]

FULL = """
name = "my beam"
[beam]
length = 0.725
youngs_modulus = 6.5e10
shear_modulus = 2.8e10
shear_coefficient = 0.8333333333333334
density = 2753
area = 3.175e-4
height = 0.0725
[hub]
inertia = 1.25e-3
radius = 0.0
[tip]
mass_ratio = 1.0
rotary_inertia = 1.25e-3
[model]
variant = "paper"
drive = "torque"
terms = 8
trial_functions = "legendre"
[maneuver]
profile = "quintic"
angle = 1.5707963267948966
duration = 0.1
[simulation]
t_end = 0.5
dt = 1e-4
"""


def test_a_full_file_equals_the_preset(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(FULL)
    case = load_config(path)
    ref = spinbeam.preset("paper-hL0.10").with_model(drive="torque", terms=8)
    assert case.beam == ref.beam and case.hub == ref.hub and case.maneuver == ref.maneuver
    assert case.tip.mass == pytest.approx(ref.tip.mass, rel=1e-15)
    assert case.model == ref.model and case.name == "my beam"


def test_preset_overrides_and_alternative_keys():
    case = load_config(
        {"preset": "paper-hL0.10", "beam": {"area_moment": 1e-9}, "tip": {"mass_ratio": 0.5}}
    )
    assert case.beam.area_moment == 1e-9
    assert case.tip.mass == pytest.approx(0.5 * case.beam.mass)
    case = load_config(
        {"preset": "paper-hL0.10"},
        overrides={"model": {"variant": "linear"}, "simulation": {"dt": 1e-3}},
    )
    assert case.model.variant == "linear" and case.simulation.dt == 1e-3
    # a new maneuver profile discards the preset's maneuver keys
    case = load_config(
        {"preset": "paper-hL0.10", "maneuver": {"profile": "constant", "rate": 10.0}}
    )
    assert case.maneuver == spinbeam.ConstantRate(rate=10.0)


def test_case_to_dict_round_trips():
    for name in spinbeam.preset_names():
        case = spinbeam.preset(name)
        again = load_config(case_to_dict(case))
        assert again == case


@pytest.mark.parametrize(
    "config, message",
    [
        ({"beem": {}}, "^beem: expected one of the sections .*did you mean 'beam'"),
        # "nonlinear" is the paper's name of the variant paper, not a misspelt "linear"
        ({"model": {"variant": "nonlinear"}}, r"^model\.variant: .*for 'nonlinear' use 'paper'"),
        ({"model": {"variant": "Stiffened"}}, r"\(for 'Stiffened' use 'paper'\)"),
        ({"preset": "paper-hL0.10", "beam": {"lenght": 1}}, r"^beam\.lenght: .*did you mean"),
        (
            {"preset": "paper-hL0.10", "beam": {"length": "long"}},
            r"^beam\.length: expected a "
            "finite number > 0 \\(m\\), got 'long'",
        ),
        ({"preset": "paper-hL0.10", "beam": {"density": math.nan}}, r"^beam\.density: "),
        ({"preset": "paper-hL0.10", "beam": {"youngs_modulus": -1}}, r"^beam\.youngs_modulus: "),
        (
            {
                "beam": {
                    "length": 1,
                    "youngs_modulus": 1,
                    "shear_modulus": 1,
                    "density": 1,
                    "area": 1,
                }
            },
            r"^beam\.height: expected beam\.height .* or beam\.area_moment",
        ),
        ({"beam": {"length": 1}}, r"^beam\.youngs_modulus: expected a value .*missing"),
        ({"preset": "paper-hL0.10", "model": {"terms": 12.0}}, r"^model\.terms: expected a whole"),
        ({"preset": "paper-hL0.10", "model": {"variant": "nonlinear"}}, r"^model\.variant: "),
        ({"preset": "paper-hL0.10", "model": {"shear": 1}}, r"^model\.shear: expected true or "),
        (
            {"preset": "paper-hL0.10", "maneuver": {"profile": "quintic", "rate": 3}},
            r"^maneuver\.rate: expected a key of profile 'quintic' \(it takes angle, duration\)",
        ),
        (
            {"preset": "paper-hL0.10", "maneuver": {"profile": "spin-up", "rate": 3}},
            r"^maneuver\.duration: expected a value",
        ),
        (
            {
                "beam": {
                    "length": 1,
                    "youngs_modulus": 1,
                    "density": 1,
                    "area": 1,
                    "area_moment": 1,
                },
                "model": {"shear": False},
                "maneuver": {"angle": 3},
            },
            r"^maneuver\.profile: ",
        ),
        ({"preset": "paper-hL0.10", "simulation": {"dt": 0}}, r"^simulation\.dt: "),
        ({"preset": "nope"}, "^preset: expected one of"),
        ({"preset": "paper-hL0.10", "beam": 3}, "^beam: expected a table"),
        (
            {
                "preset": "paper-hL0.10",
                "model": {"shear": True},
                "beam": {"height": 1.0, "area_moment": 1.0},
            },
            "^beam.height: expected either",
        ),
    ],
)
def test_bad_configs_name_the_key(config, message):
    with pytest.raises(ConfigError, match=message) as info:
        load_config(config)
    assert "\n" not in str(info.value)


def test_toml_syntax_errors_are_reported(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[beam\nlength = 1\n")
    with pytest.raises(ConfigError, match=r"bad.toml: expected valid TOML"):
        load_config(path)


def test_table_maneuver_file_is_relative_to_the_config(tmp_path):
    t = np.linspace(0.0, 0.1, 101)
    q = spinbeam.Quintic()
    (tmp_path / "profile.csv").write_text(
        "t,torque\n"
        + "".join(f"{a},{b}\n" for a, b in zip(t, 0.4469 * q.kinematics(t)[2], strict=True))
    )
    (tmp_path / "case.toml").write_text(
        'preset = "paper-hL0.10"\n[model]\ndrive = "torque"\n'
        '[maneuver]\nprofile = "table"\nfile = "profile.csv"\n'
    )
    case = load_config(tmp_path / "case.toml")
    assert isinstance(case.maneuver, spinbeam.Table) and case.maneuver.quantity == "torque"
    with pytest.raises(ConfigError, match=r"maneuver.file: expected a 'theta' column"):
        load_config(tmp_path / "case.toml", overrides={"model": {"drive": "velocity"}})


def test_callable_maneuver_in_a_dict_config():
    case = load_config(
        {
            "preset": "paper-hL0.10",
            "model": {"drive": "torque"},
            "maneuver": {"profile": "callable", "function": lambda t: 0.0 * t + 1.0},
        }
    )
    assert case.maneuver.torque(0.3, 1.0) == 1.0


def _generated_blocks():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "config_reference", ROOT / "docs" / "config_reference.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.BLOCKS


@pytest.mark.parametrize(
    "page, markers, make", _generated_blocks(), ids=lambda v: v if isinstance(v, str) else ""
)
def test_generated_blocks_in_docs_are_current(page, markers, make):
    # the key reference (config.md), the variants and signals (model.md), the summary values
    # (sweeps.md) and the accuracy table (numerics.md) are made from the registries:
    # regenerate with `python docs/config_reference.py`
    begin, end = markers
    text = (ROOT / "docs" / page).read_text(encoding="utf-8")
    assert text.count(begin) == 1 and text.count(end) == 1
    embedded = text.split(begin, 1)[1].split(end, 1)[0]
    assert embedded.strip() == make().strip()
