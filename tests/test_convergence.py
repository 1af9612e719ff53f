"""``spinbeam converge`` (:func:`spinbeam.analyses.convergence.convergence_study`): its
references fit the variant's modes, and a run that stops is reported, not read as a peak."""

from __future__ import annotations

import math

import pytest

import spinbeam
from spinbeam.analyses import convergence
from spinbeam.analyses.convergence import convergence_study


def test_the_exact_variants_frequencies_are_measured_against_its_bending_and_axial_modes():
    # its third mode at rest is the rod's first (5766 rad/s), not the third bending one
    config = {"preset": "paper-hL0.10", "model": {"variant": "exact"}}
    study = convergence_study(config, [8], ["legendre"], response=False)
    assert "axial" in study.reference_kind
    row = study.rows[0]
    assert all(row[f"frequency_error_{k}"] < 1e-8 for k in (1, 2, 3)), row


def test_the_exact_variants_response_reference_is_its_own_stepper_at_1e_8():
    config = {"preset": "paper-hL0.10", "model": {"variant": "exact"}}
    config["simulation"] = {"t_end": 0.03}
    study = convergence_study(config, [4], ["legendre"])
    assert "response reference: 12 legendre terms, rtol = 1e-8" in study.notes
    assert study.rows[0]["response_error"] < 1e-3


def test_the_exact_variant_at_spin_is_refused_in_one_line():
    config = {"preset": "paper-hL0.10", "model": {"variant": "exact"}}
    with pytest.raises(spinbeam.ConfigError, match=r"^spin_rate: expected 0 for variant") as info:
        convergence_study(config, [4], ["legendre"], spin_rate=100.0, response=False)
    assert "\n" not in str(info.value)


def test_a_run_that_stops_has_no_peak_and_a_note_says_why(monkeypatch):
    real = convergence.simulate

    def simulate(case):  # the n = 4 run stops early: a real divergence stop
        if case.model.terms == 4:
            case = case.with_simulation(divergence_limit=1e-6)
        return real(case)

    monkeypatch.setattr(convergence, "simulate", simulate)
    config = {"preset": "paper-hL0.10", "simulation": {"t_end": 0.05}}
    study = convergence_study(config, [4, 6], ["legendre"])
    stopped, ran = study.rows
    assert math.isnan(stopped["peak_tip_deflection"]) and math.isnan(stopped["response_error"])
    assert ran["peak_tip_deflection"] > 0.0 and ran["response_error"] < 1e-3
    assert any(n.startswith("legendre, n = 4: the run diverged") for n in study.notes)
