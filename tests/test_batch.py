"""Batched integration: every case of a mixed batch equals its single run; a bad case is
reported and does not stop the batch. Both the compiled and the NumPy batch engines."""

from __future__ import annotations

import numpy as np
import pytest

import spinbeam
from spinbeam.batch import run_batch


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
