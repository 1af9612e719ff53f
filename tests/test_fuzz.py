"""Property-based fuzzing of every input surface: config dicts, command lines, study files.

Every example must end in a result with a status (finite wherever the status is ``ok``) or in
a :class:`spinbeam.ConfigError` that names a key or argument; never another exception, never a
NaN in a result marked ``ok``, never a traceback from the command line.

The examples are derandomised (the same every run). The default budget is about 1000 examples
in all; a longer hunt::

    SPINBEAM_FUZZ_EXAMPLES=20000 python -m pytest tests/test_fuzz.py -p no:randomly
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import spinbeam
from spinbeam.inputs.config import dotted_keys
from spinbeam.inputs.presets import preset_names
from spinbeam.studies.study import load_study

pytestmark = pytest.mark.slow

BUDGET = int(os.environ.get("SPINBEAM_FUZZ_EXAMPLES", "1000"))
FUZZ = settings(
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
KEYS = {k: p for k, p in dotted_keys().items() if k not in ("maneuver.function",)}
SECTIONS = {"beam", "hub", "tip", "model", "maneuver", "simulation", "damping"}

HOSTILE = st.sampled_from(
    [
        0,
        -1,
        -0.0,
        1e-300,
        1e300,
        10**400,
        math.nan,
        math.inf,
        -math.inf,
        True,
        "",
        "abc",
        "\x1b[31m\n",
        [],
        [1, 2],
        {},
        {"a": 1},
        None,
    ]
)


#: Physically sensible ranges for the keys whose valid values would make runs long or
#: inconsistent (the hostile and boundary values still reach them).
RANGES = {
    "simulation.t_end": (1e-3, 0.05),
    "simulation.dt": (1e-5, 1e-2),
    "simulation.max_steps": (10, 20_000),
    "model.terms": (1, 10),
    "model.quadrature_points": (4, 60),
    "maneuver.duration": (1e-3, 0.2),
}


def _number(p, key=""):
    lo, hi = RANGES.get(key, (max(p.minimum, 1e-6) if p.kind == "number" else -1e3, 1e6))
    valid = st.floats(min_value=lo, max_value=hi, allow_nan=False)
    boundary = st.sampled_from([p.minimum, 1e-30, 1e30, 1e31])
    return st.one_of(valid, valid, valid, valid, boundary, HOSTILE)


def _value(p, key=""):
    if p.kind in ("number", "finite"):
        return _number(p, key)
    if p.kind == "int":
        lo, hi = RANGES.get(key, (int(p.minimum), min(int(p.maximum or 100), 10)))
        top = int(p.maximum or 100)
        valid = st.integers(int(lo), int(hi))
        return st.one_of(valid, valid, valid, st.sampled_from([top, top + 1]), HOSTILE)
    if p.kind == "bool":
        return st.one_of(st.booleans(), st.booleans(), HOSTILE)
    if p.kind == "choice":
        valid = st.sampled_from(p.choice_list() or ("x",))
        return st.one_of(valid, valid, valid, HOSTILE)
    if p.kind == "numbers":
        return st.one_of(
            st.lists(st.floats(-10, 10, allow_nan=False), min_size=0, max_size=6), HOSTILE
        )
    return st.one_of(st.text(max_size=12), HOSTILE)


@st.composite
def configs(draw):
    config: dict = {"preset": draw(st.sampled_from([*preset_names() * 4, "no-such"]))}
    for key in draw(st.lists(st.sampled_from(sorted(KEYS)), max_size=4, unique=True)):
        value = draw(_value(KEYS[key], key))
        if "." not in key:
            config[key] = value
            continue
        section, name = key.split(".", 1)
        table = config.setdefault(section, {})
        if isinstance(table, dict):
            table[name] = value
    if draw(st.integers(0, 4)) == 4:  # (hypothesis favours 0)
        config[draw(st.sampled_from(["beam", "sim", "extra"]))] = draw(HOSTILE)
    # keep runs short: a small span and step budget unless the example set them itself. The
    # slowest examples (Radau on a full paper case, spin-ups at rtol = 1e-13) run into any
    # budget and end "failed"; the budget is as small as leaves every example's outcome what
    # it is with 20 000 steps (compared example by example): 10 000 (spin-ups that end "ok"
    # take up to 8552 attempts), and 2000 for Radau (about a millisecond a step; the one
    # example it finishes takes 631 steps)
    sim = config.setdefault("simulation", {})
    if isinstance(sim, dict):
        sim.setdefault("t_end", 0.02)
        sim.setdefault("dt", 1e-3)
        sim.setdefault("max_steps", 2_000 if sim.get("method") == "radau" else 10_000)
    return config


@settings(FUZZ, max_examples=max(1, BUDGET * 6 // 10))
@given(configs())
def test_any_config_gives_a_result_or_a_named_error(config):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = spinbeam.run(config)
        except spinbeam.ConfigError as exc:
            message = str(exc)
            assert "\n" not in message and ":" in message
            assert message.split(":", 1)[0], message
            event("ConfigError")
            return
    event(f"status {result.status}")
    assert result.status in ("ok", "diverged", "failed")
    if result.ok:
        for name, values in result.signals.items():
            assert np.all(np.isfinite(values)), (name, config)
        summary = result.summary()
        assert summary["status"] == "ok"
        # NaN only for what a run may not have: an "after" window (it ended during the
        # maneuver) and a residual frequency
        optional = (
            "peak_tip_deflection_after",
            "residual_frequency_rad_s",
            "residual_frequency_hz",
        )
        assert all(
            math.isfinite(v) or k in optional for k, v in summary.items() if k != "status"
        ), summary


FLAGS = {
    "simulate": [
        "--preset",
        "--config",
        "--drive",
        "--variant",
        "--terms",
        "--t-end",
        "--dt",
        "--out",
        "--plot",
        "--signals",
        "--trial-functions",
        "--bending",
        "--no-shear",
        "--quiet",
    ],
    "modes": ["--preset", "--spin-rate", "--count", "--hub", "--out", "--terms", "--variant"],
    "converge": ["--preset", "--terms-list", "--families", "--drive", "--out"],
    "presets": [],
    "stiffening-map": ["--preset", "--rate-ratio", "--omega1-tc", "--out", "--workers"],
}
ARGUMENTS = st.sampled_from(
    [
        "paper-hL0.10",
        "spin-up",
        "nope",
        "torque",
        "velocity",
        "full",
        "4",
        "0",
        "-3",
        "1e400",
        "nan",
        "0.01",
        "1e-3",
        "0:100:3",
        "0:1:0",
        "2,4",
        "x.csv",
        "x.png",
        "x.txt",
        "dir/",
        "",
        "\x1b[2J",
        "in-plane",
        "legendre",
        "free",
    ]
)


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(sorted(FLAGS)))
    argv = [command]
    for flag in draw(st.lists(st.sampled_from(FLAGS[command] or ["--help"]), max_size=5)):
        argv.append(flag)
        if flag not in ("--no-shear", "--quiet", "--help") and draw(st.integers(0, 9)) > 0:
            argv.append(draw(ARGUMENTS))
    if command in ("simulate", "modes", "converge") and draw(st.booleans()):
        argv += ["--preset", "paper-hL0.10", "--out", "o.csv"]
    if command == "simulate":
        argv += ["--t-end", "0.01"]  # keep them short (a later flag wins)
    if command == "stiffening-map":
        argv += ["--rate-ratio", "0.1", "--omega1-tc", "10", "--workers", "0"]
    return argv


@settings(FUZZ, max_examples=max(1, BUDGET * 25 // 100))
@given(argv=command_lines())
def test_any_command_line_exits_cleanly(argv, tmp_path_factory):
    from spinbeam.cli import main

    folder = tmp_path_factory.mktemp("cli")
    old = os.getcwd()
    out, err = io.StringIO(), io.StringIO()
    os.chdir(folder)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    finally:
        os.chdir(old)
    event(f"exit {code}")
    assert code in (0, 2, 3), (argv, code, err.getvalue())
    if code == 2:
        errors = [line for line in err.getvalue().splitlines() if "error" in line]
        assert errors and "Traceback" not in err.getvalue(), (argv, err.getvalue())


@st.composite
def studies(draw):
    study: dict = {"base": draw(st.sampled_from(["paper-hL0.10", "spin-up", "nope", 3]))}
    axes = {}
    for key in draw(st.lists(st.sampled_from(sorted(KEYS)), max_size=3, unique=True)):
        axes[key] = draw(
            st.one_of(
                st.lists(_value(KEYS[key], key), max_size=3),
                st.fixed_dictionaries(
                    {
                        "start": _number(KEYS[key], key),
                        "stop": _number(KEYS[key], key),
                        "num": st.one_of(st.integers(-1, 5), HOSTILE),
                    },
                    optional={"scale": st.sampled_from(["log", "linear", "cubic"])},
                ),
                HOSTILE,
            )
        )
    study["axes"] = axes
    if draw(st.booleans()):
        study[draw(st.sampled_from(["set", "simulation", "output", "extra"]))] = draw(
            st.one_of(st.dictionaries(st.sampled_from(sorted(KEYS)), HOSTILE, max_size=2), HOSTILE)
        )
    return study


@settings(FUZZ, max_examples=max(1, BUDGET * 15 // 100))
@given(studies())
def test_any_study_file_loads_or_names_its_error(study):
    try:
        loaded = load_study(study, max_cases=10_000)
    except spinbeam.ConfigError as exc:
        assert "\n" not in str(exc) and ":" in str(exc)
        return
    assert loaded.size >= 1
    for index in list(loaded.indices())[:3]:  # each case builds, or is an invalid case
        try:
            loaded.case(index)
        except spinbeam.ConfigError:
            pass
