"""Batched integration: every case of a mixed batch equals its single run; a bad case is
reported and does not stop the batch. Both the compiled and the NumPy batch engines."""

from __future__ import annotations

import numpy as np
import pytest

import spinbeam
from spinbeam.simulation.batch import run_batch


def _mixed():
    cases = []
    for drive in ("velocity", "torque"):
        for variant in ("linear", "softening", "paper", "full"):
            for height, duration, angle in ((0.0725, 0.1, 1.2), (0.03625, 0.07, 0.8)):
                cases.append(
                    {
                        "preset": "paper-hL0.10",
                        "beam": {"height": height},
                        "tip": {"mass_ratio": 0.5 if variant == "full" else 1.0},
                        "model": {"drive": drive, "variant": variant, "terms": 8},
                        "maneuver": {"profile": "quintic", "angle": angle, "duration": duration},
                        "simulation": {"t_end": 0.25, "dt": 2.5e-4},
                    }
                )
    return cases


@pytest.mark.parametrize(
    "compiled",
    ["1", pytest.param("0", marks=pytest.mark.slow)],  # the NumPy batch: 10 s
    ids=["compiled", "numpy-batch"],
)
def test_every_batched_case_equals_its_single_run(monkeypatch, compiled):
    monkeypatch.setenv("SPINBEAM_COMPILED", compiled)
    cases = _mixed()
    outcomes = run_batch(cases, histories=("tip_deflection", "hub_torque"))
    assert [o.status for o in outcomes] == ["ok"] * len(cases)
    if compiled == "0":
        assert all(o.values and o.t is not None for o in outcomes)
    for config, outcome in zip(cases, outcomes, strict=True):
        single = spinbeam.run(config)
        for name in ("tip_deflection", "hub_torque"):
            ref = getattr(single, name)
            assert np.abs(outcome.histories[name] - ref).max() <= 1e-6 * np.abs(ref).max(), name
        summary = single.summary()
        assert summary.pop("status") == outcome.status
        for key, value in summary.items():
            assert outcome.values[key] == pytest.approx(value, rel=1e-6, abs=1e-12), key


def test_a_bad_case_is_reported_and_the_batch_goes_on():
    cases = [
        {"preset": "paper-hL0.10", "beam": {"height": -1.0}},
        {"preset": "paper-hL0.10", "simulation": {"t_end": 0.15}},
        {"preset": "spin-up", "model": {"variant": "softening"}},
    ]
    outcomes = run_batch(cases)
    assert outcomes[0].status == "invalid" and "beam.height" in outcomes[0].message
    assert np.isnan(outcomes[0].values["peak_tip_deflection"])
    assert outcomes[1].status == "ok" and outcomes[1].values["peak_tip_deflection"] > 0
    assert outcomes[2].status == "diverged" and "first bending frequency" in outcomes[2].message


def test_cases_of_one_model_share_its_modes_and_give_the_numbers_of_their_single_runs():
    """A sweep over maneuver times solves the eigenproblem (and its rounding check and the
    critical rate) once per model; the numbers are those of separate runs, bit for bit. A PD
    law, whose gain is part of the linear model, keeps its own modes."""
    from spinbeam.inputs.config import load_config
    from spinbeam.simulation.simulate import SharedModels

    base = {"preset": "paper-hL0.10", "model": {"variant": "paper", "terms": 6}}
    cases = [
        {**base, "maneuver": {"duration": d}, "simulation": {"t_end": 0.2}}
        for d in (0.06, 0.1, 0.15)
    ]
    models = SharedModels()
    eoms = [models.equations(load_config(c)) for c in cases]
    assert eoms[1].modes() is eoms[0].modes() and eoms[2].modes() is eoms[0].modes()
    assert eoms[1].critical_rate() == eoms[0].critical_rate()
    thinner = models.equations(load_config({**cases[0], "beam": {"height": 0.05}}))
    assert thinner.modes() is not eoms[0].modes()
    controlled = {**base, "model": {**base["model"], "drive": "torque"}}
    pd = [
        models.equations(load_config({**controlled, "control": {"law": "pd", "kp": kp}}))
        for kp in (50.0, 80.0)
    ]
    assert pd[0].modes() is not pd[1].modes()
    for config, outcome in zip(cases, run_batch(cases), strict=True):
        summary = spinbeam.run(config).summary()
        summary.pop("status")
        assert {k: outcome.values[k] for k in summary} == summary


def test_single_runs_of_one_model_share_its_modes_and_keep_only_the_recent_models():
    """``run`` shares what only the model decides with the previous runs of that model (a
    script's loop over maneuvers), with the same numbers as a fresh model, and keeps the
    models of a few recent cases only."""
    from spinbeam.inputs.config import load_config
    from spinbeam.simulation.simulate import SharedModels, equations_of, run_case

    base = {"preset": "paper-hL0.10", "model": {"variant": "paper", "terms": 6},
            "simulation": {"t_end": 0.2}}  # fmt: skip
    first = spinbeam.run({**base, "maneuver": {"duration": 0.08}})
    again = spinbeam.run({**base, "maneuver": {"duration": 0.12}})
    assert again.linear_modes is first.linear_modes and again.matrices is first.matrices
    case = load_config({**base, "maneuver": {"duration": 0.12}})
    fresh = run_case(case, equations_of(case))  # its own matrices and modes
    assert fresh.matrices is not again.matrices
    for name in again.signals:
        assert np.array_equal(fresh.signals[name], again.signals[name]), name
    recent = SharedModels(limit=2)
    heights = (0.05, 0.06, 0.07)
    for h in heights:
        recent.equations(load_config({**base, "beam": {"height": h}}))
    assert len(recent.models) == 2
    assert [key[0].height for key in recent.models] == list(heights[1:])


@pytest.mark.parametrize(
    "argument, value, expected",
    [
        ("histories", ["tip_deflexion"], "histories: expected signal names (did you mean"),
        ("histories", "tip_deflection", "histories: expected a list of signal names"),
        ("progress", 3, "progress: expected a function progress(cases_done), or None"),
        ("keep_results", "yes", "keep_results: expected True or False"),
    ],
)
def test_bad_arguments_are_named_before_any_case_runs(argument, value, expected):
    with pytest.raises(spinbeam.ConfigError) as error:
        run_batch([{"preset": "paper-hL0.10"}], **{argument: value})
    assert str(error.value).startswith(expected)
