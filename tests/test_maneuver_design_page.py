"""docs/maneuver-design.md: the page is what its stored data give, and stored rows are what
spinbeam computes today (the shapers' at their stored digits, the optimal designs' against
the figure they must reach, since a residual of 1e-7 of the quintic's is rounding noise)."""

from __future__ import annotations

import importlib.util
import math
import sys
import warnings

import pytest
from conftest import ROOT, assert_printed_equal

_spec = importlib.util.spec_from_file_location(
    "maneuver_design_page", ROOT / "docs" / "maneuver_design.py"
)
assert _spec is not None and _spec.loader is not None
md = importlib.util.module_from_spec(_spec)
sys.modules["maneuver_design_page"] = md
_spec.loader.exec_module(md)


def test_the_page_is_written_from_the_stored_data():
    committed = (ROOT / "docs" / "maneuver-design.md").read_text(encoding="utf-8")
    old, new = committed.splitlines(), md.page(md.load()).splitlines()
    assert len(old) == len(new)
    for a, b in zip(old, new, strict=True):
        assert_printed_equal(a, b)


def test_every_table_has_every_method_and_every_design_verified():
    data = md.load()
    for drive, _ratio, _w1tc, beams in md.CASES:
        for beam in beams:
            rows = [r for r in data["designs"] if r["beam"] == beam and r["drive"] == drive]
            assert [r["method"] for r in rows] == [m[0] for m in md.METHODS]
            quintic = rows[0]
            best = rows[-1]
            assert best["paper_residual"] <= 1e-3 * quintic["paper_residual"]
            if drive == "velocity":
                assert best["full_residual"] <= 1e-3 * quintic["full_residual"]


def _close(fresh: float, stored: float, floor: float) -> bool:
    return math.isclose(fresh, stored, rel_tol=1e-5, abs_tol=floor)


@pytest.mark.parametrize(
    "label", ["quintic", "ZV (linear, clamped ω₁)", "EI 5 % (linear, clamped ω₁)"]
)
def test_a_stored_shaper_row_is_what_spinbeam_computes_today(label):
    beam, drive, ratio, w1tc = "paper-hL0.10", "velocity", 0.5, 30.0
    stored = next(
        r for r in md.load()["designs"]
        if r["beam"] == beam and r["drive"] == drive and r["method"] == label
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fresh = md.design_row(beam, drive, ratio, w1tc, label)
    floor = 1e-6 * stored["paper_residual"]  # far below what the page prints
    assert fresh["duration"] == pytest.approx(stored["duration"], rel=1e-9)
    assert fresh["peak_torque"] == pytest.approx(stored["peak_torque"], rel=1e-5)
    for key in ("peak_during", "linear_residual", "paper_residual", "full_residual"):
        assert _close(fresh[key], stored[key], floor), key


def test_a_stored_threshold_point_is_what_spinbeam_computes_today():
    stored = next(
        r for r in md.load()["threshold"] if r["rate_over_omega1"] == 0.5 and r["omega1_tc"] == 30
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fresh = md.threshold_row(0.5, 30.0)
    for key in ("quintic_paper", "quintic_linear", "zv_paper"):
        assert fresh[key] == pytest.approx(stored[key], rel=1e-5), key
    assert fresh["optimal_paper"] <= 1e-3 * fresh["quintic_paper"]
