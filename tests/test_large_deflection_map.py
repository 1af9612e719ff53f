"""docs/large-deflection.md: the map of paper vs exact, its page, and the warning threshold."""

from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pytest
from conftest import ROOT, assert_printed_equal

from spinbeam.inputs.case import SimulationOptions

_spec = importlib.util.spec_from_file_location(
    "large_deflection", ROOT / "docs" / "large_deflection.py"
)
assert _spec is not None and _spec.loader is not None
ld = importlib.util.module_from_spec(_spec)
sys.modules["large_deflection"] = ld
_spec.loader.exec_module(ld)


def test_the_page_is_written_from_the_stored_map():
    rows = ld.load()
    assert len(rows) == len(ld.SLENDERNESS) * len(ld.RATES)
    # the page's fits are computed from the stored map: compared at their printed digits
    committed = (ROOT / "docs" / "large-deflection.md").read_text(encoding="utf-8")
    old, new = committed.splitlines(), ld.page(rows).splitlines()
    assert len(old) == len(new)
    for a, b in zip(old, new, strict=True):
        assert_printed_equal(a, b)


def test_the_default_warning_limit_is_the_measured_threshold_rounded_down():
    _, threshold = ld.fit(ld.load())
    limit = SimulationOptions().small_deflection_limit
    assert limit <= threshold < limit + 0.01
    assert math.floor(threshold * 100) / 100 == pytest.approx(limit)


@pytest.mark.slow
def test_a_stored_point_is_what_spinbeam_computes_today():
    stored = next(r for r in ld.load() if r["h_over_L"] == 0.1 and r["rate_over_omega1"] == 0.2)
    fresh = ld.point(0.1, 0.2)
    for key in ("paper_during", "paper_after", "exact_during", "exact_after"):
        assert fresh[key] == pytest.approx(stored[key], rel=1e-6)


def test_the_two_drive_map_is_complete_and_on_the_page():
    # the stored output of one `spinbeam stiffening-map --variants paper,exact` command:
    # both drives over at least 20 × 20 points, every case computed
    xr = pytest.importorskip("xarray")
    data = xr.open_dataset(ld.FULL / "stiffening.nc")
    assert data.attrs["variants"] == "paper,exact"
    assert data.sizes["rate_ratio"] >= 20 and data.sizes["omega1_tc"] >= 20
    assert list(data["drive"].values) == ["velocity", "torque"]
    # exact never diverges; paper does under the torque drive's fastest maneuvers
    statuses = set(np.unique(data["status"].values))
    assert statuses <= {"ok", "paper: diverged"} and "ok" in statuses
    page = (ROOT / "docs" / "large-deflection.md").read_text(encoding="utf-8")
    assert ld.TWO_DRIVES in page


@pytest.mark.slow
def test_a_point_of_the_two_drive_map_is_what_spinbeam_computes_today():
    xr = pytest.importorskip("xarray")
    from spinbeam.studies.stiffening import stiffening_map

    data = xr.open_dataset(ld.FULL / "stiffening.nc")
    rate = float(data["rate_ratio"].values[12])
    w1tc = float(data["omega1_tc"].values[4])
    fresh = stiffening_map(
        {"preset": "paper-hL0.10", "model": {"terms": 8}},
        rate_ratios=[rate], omega1_tc=[w1tc], variants=("paper", "exact"), workers=0,
    ).dataset  # fmt: skip
    stored = data.sel(rate_ratio=[rate], omega1_tc=[w1tc])
    for name in ("peak_during_paper", "peak_during_exact", "peak_after_paper",
                 "peak_after_exact"):  # fmt: skip
        np.testing.assert_allclose(fresh[name].values, stored[name].values, rtol=1e-6)
