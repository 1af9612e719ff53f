"""The stiffening map: its definition checked against an independent single run, its files,
and the command."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from conftest import assert_printed_equal

import spinbeam
from spinbeam.studies.stiffening import stiffening_map


@pytest.fixture(scope="module")
def small_map():
    return stiffening_map("paper-hL0.10", rate_ratios=[0.05, 0.5], omega1_tc=[3.0, 30.0], workers=0)


def _independent(small_map, drive, variant, ratio, w1tc, samples=4000):
    """The map's case run on its own at a fine output step (``samples`` per first period)."""
    omega1 = small_map.omega1
    tc = w1tc / omega1
    period = 2 * math.pi / omega1
    return spinbeam.run(
        {
            "preset": "paper-hL0.10",
            "model": {"drive": drive, "variant": variant},
            "maneuver": {
                "profile": "quintic",
                "angle": ratio * omega1 * tc / 1.875,
                "duration": tc,
            },
            "simulation": {"t_end": tc + 10 * period, "dt": period / samples},
        }
    )


@pytest.mark.parametrize("drive", ["velocity", "torque"])
@pytest.mark.parametrize("ratio, w1tc", [(0.05, 30.0), (0.5, 30.0), (0.05, 3.0)])
def test_every_peak_of_the_map_is_a_single_run_at_a_fine_output_step(small_map, drive, ratio, w1tc):
    # the map samples 16 points per first period and refines from the modes that ring: its
    # peaks are those of a run sampled 4000 times per period, to 1e-4 (the old map sampled
    # 64 per period and refined as if the first mode dominated: 0.35 % and 3 % off at
    # ω₁t_c = 3 under the torque drive)
    point = small_map.dataset.sel(drive=drive, rate_ratio=ratio, omega1_tc=w1tc)
    tc = w1tc / small_map.omega1
    for variant in ("linear", "paper"):
        r = _independent(small_map, drive, variant, ratio, w1tc)
        assert r.case.maneuver.peak_rate == pytest.approx(ratio * small_map.omega1, rel=1e-12)
        w = np.abs(r.tip_deflection)
        fine = {"during": w[r.t <= tc].max(), "after": w[r.t >= tc].max()}
        summary = r.summary()
        for window in ("during", "after"):
            stored = float(point[f"peak_{window}_{variant}"])
            assert stored == pytest.approx(fine[window], rel=1e-4), (variant, window)
            assert stored == pytest.approx(summary[f"peak_tip_deflection_{window}"], rel=1e-4)
    assert str(point["status"].values) == "ok"


def test_a_difference_below_its_uncertainty_is_stored_as_unresolved(small_map):
    ds = small_map.dataset
    for window in ("during", "after"):
        diff = np.asarray(ds[f"relative_difference_{window}"].values)
        unc = np.asarray(ds[f"uncertainty_{window}"].values)
        resolved = np.asarray(ds[f"resolved_{window}"].values)
        assert np.all(np.isnan(diff[~resolved]))
        assert np.all(np.isfinite(diff[resolved]))
        raw = (ds[f"peak_{window}_linear"].values - ds[f"peak_{window}_paper"].values) / ds[
            f"peak_{window}_paper"
        ].values
        ok = np.isfinite(raw)
        # resolved exactly where the uncertainty is at most a tenth of the difference and 1e-3
        expected = ok & (unc <= 0.1 * np.abs(raw)) & (unc <= 1e-3)
        assert np.array_equal(resolved, expected)
    # the slow maneuver's stiffening effect during it (a few 1e-5) is below the peaks'
    # accuracy: unresolved, not a number on a contour
    slow = ds.sel(drive="velocity", rate_ratio=0.05, omega1_tc=30.0)
    assert not bool(slow["resolved_during"]) and np.isnan(float(slow["relative_difference_during"]))


def test_a_diverged_point_is_marked_as_the_single_run_reports_it(small_map):
    # a 10 ms slew on the light hub: the hub overshoots the reference rate fourfold and the
    # non-conservative paper variant diverges afterwards; the linear one deflects 0.73 L
    point = small_map.dataset.sel(drive="torque", rate_ratio=0.5, omega1_tc=3.0)
    with pytest.warns(spinbeam.SimulationWarning, match="diverged"):
        single = _independent(small_map, "torque", "paper", 0.5, 3.0)
    assert str(point["status"].values) == "paper: diverged" == f"paper: {single.status}"
    assert np.isnan(float(point["peak_during_paper"]))
    assert float(point["max_tip_over_length"]) > 0.5


def test_faster_spin_makes_stiffening_matter_more(small_map):
    ds = small_map.dataset.sel(drive="velocity")
    raw = np.abs((ds["peak_during_linear"] - ds["peak_during_paper"]) / ds["peak_during_paper"])
    assert np.all(raw.values[1] > raw.values[0])  # rate ratio 0.5 beats 0.05 at both ω₁t_c
    assert raw.values[0].max() < 0.01  # slow: the linear model is within 1 %


def test_files_and_thresholds(small_map, tmp_path):
    files = small_map.save(tmp_path)
    assert [f.name for f in files] == ["stiffening.nc", "stiffening.png", "stiffening.txt"]
    ds = xr.open_dataset(tmp_path / "stiffening.nc", engine="h5netcdf")
    assert list(ds["relative_difference_after"].dims) == ["drive", "rate_ratio", "omega1_tc"]
    assert list(ds["drive"].values) == ["velocity", "torque"]
    assert (tmp_path / "stiffening.png").read_bytes()[:4] == b"\x89PNG"
    rows = small_map.thresholds()
    assert {r["drive"] for r in rows} == {"velocity", "torque"} and len(rows) == 2 * 2 * 2
    assert "ratio @ 1 %" in (tmp_path / "stiffening.txt").read_text()


def test_the_command(cli, tmp_path):
    r = cli(
        "stiffening-map", "--preset", "paper-hL0.05", "--out", tmp_path / "map",
        "--rate-ratio", "0.05,0.8", "--omega1-tc", "5:20:2", "--workers", "0",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "ω₁ = 150" in r.stdout and (tmp_path / "map" / "stiffening.nc").exists()
    r = cli(
        "stiffening-map",
        "--preset",
        "paper-hL0.05",
        "--out",
        tmp_path / "m",
        "--rate-ratio",
        "0:1:3",
    )
    assert r.returncode == 2 and "--rate-ratio" in r.stderr
    r = cli("stiffening-map", "--preset", "paper-hL0.5", "--out", tmp_path / "p")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "preset: expected one of 'paper-hL0.10'" in r.stderr and "got 'paper-hL0.5'" in r.stderr
    assert not (tmp_path / "p").exists()


# ---------------------------------------------------------------- the stored maps of the docs
DOCS = Path(__file__).resolve().parents[1] / "docs"


def _stiffening_docs():
    sys.path.insert(0, str(DOCS))
    try:
        import stiffening as page  # docs/stiffening.py
    finally:
        sys.path.pop(0)
    return page


@pytest.mark.parametrize(
    "name, drive, ratio_index, w1tc_index",
    [
        ("paper-hL0.10", "velocity", 20, 14),
        ("paper-hL0.05", "torque", 12, 25),
        ("slender-hL0.01", "torque", 5, 8),
    ],
)
def test_points_of_the_stored_maps_are_what_spinbeam_computes_today(
    name, drive, ratio_index, w1tc_index
):
    docs = _stiffening_docs()
    stored = docs.load(name).dataset
    ratio = float(stored["rate_ratio"].values[ratio_index])
    w1tc = float(stored["omega1_tc"].values[w1tc_index])
    config = next(c for n, c, _ in docs.BEAMS if n == name)
    fresh = stiffening_map(config, rate_ratios=[ratio], omega1_tc=[w1tc], workers=0).dataset
    # Regenerated with `python docs/stiffening.py`. The tolerances are the integration's, not
    # rounding's: a new LAPACK moves ω₁ of the slender beam by 5e-8 (and with it every
    # maneuver time of its map), and rounding can tip a step decision at rtol = 1e-6, which
    # moves a peak by up to ~1e-6 of the run's largest (numpy 2.4.6 / scipy 1.17.1 against the
    # maps of the builds before: 3e-6 of an "after" peak, 2.7e-6 in its relative difference).
    assert stored.attrs["omega1_rad_s"] == pytest.approx(fresh.attrs["omega1_rad_s"], rel=1e-6)
    peaks = ("peak_during_paper", "peak_after_linear", "peak_after_paper", "max_tip_over_length")
    for var in peaks:
        a = float(stored[var].sel(drive=drive).values[ratio_index, w1tc_index])
        b = float(fresh[var].sel(drive=drive).values[0, 0])
        assert a == pytest.approx(b, rel=1e-5), (name, var)
    for window in ("during", "after"):
        var = f"relative_difference_{window}"
        a = float(stored[var].sel(drive=drive).values[ratio_index, w1tc_index])
        b = float(fresh[var].sel(drive=drive).values[0, 0])
        uncertainty = stored[f"uncertainty_{window}"].sel(drive=drive).values
        assert math.isnan(a) == math.isnan(b), (name, var)  # resolved in both or in neither
        if math.isnan(a):
            continue
        uncertainty = float(uncertainty[ratio_index, w1tc_index])
        assert abs(a - b) <= uncertainty, (name, var)


def test_the_page_is_written_from_the_stored_maps():
    # python docs/stiffening.py --page regenerates it; python docs/stiffening.py the maps too
    docs = _stiffening_docs()
    committed = (DOCS / "stiffening.md").read_text(encoding="utf-8")
    old, new = committed.splitlines(), (docs.page() + "\n").splitlines()
    assert len(old) == len(new)
    for a, b in zip(old, new, strict=True):  # its fits: compared at their printed digits
        assert_printed_equal(a, b)


def test_a_small_difference_is_resolved_within_its_uncertainty():
    # the torque drive's residual after a long, slow maneuver (under 2 % of the peak during
    # it): stiffening changes it by 0.83 % (single runs sampled 4000 times per period at
    # rtol = 1e-11: 1.312205e-5 and 1.323203e-5 m). The map at the default tolerance and at
    # rtol = 1e-11
    # agree within the uncertainty it states, which is dominated by the integration's error
    # relative to the peak during the maneuver (the old map, sampling 64 points per period,
    # reported -0.35 %)
    kwargs = {"rate_ratios": [0.033], "omega1_tc": [100.0], "workers": 0}
    default = stiffening_map("paper-hL0.10", **kwargs).dataset.sel(drive="torque")
    tight = stiffening_map(
        {"preset": "paper-hL0.10", "simulation": {"rtol": 1e-11}}, **kwargs
    ).dataset.sel(drive="torque")
    a = float(default["relative_difference_after"].values[0, 0])
    b = float(tight["relative_difference_after"].values[0, 0])
    assert b == pytest.approx((1.312205e-5 - 1.323203e-5) / 1.323203e-5, rel=1e-3)
    assert abs(a - b) <= float(default["uncertainty_after"].values[0, 0])
    assert bool(default["resolved_after"].values[0, 0])


@pytest.mark.parametrize(
    "argument, value, expected",
    [
        ("workers", -1, "workers: expected a whole number of worker processes"),
        ("workers", "2", "workers: expected a whole number of worker processes"),
        ("batch", 0, "batch: expected a whole number of cases of at least 1"),
        ("rate_ratios", "0.1", "--rate-ratio: expected one or more positive numbers"),
        ("rate_ratios", ["a"], "--rate-ratio: expected one or more positive numbers"),
        ("omega1_tc", [30.0, 3.0], "--omega1-tc: expected increasing values"),
    ],
)
def test_bad_arguments_of_the_api_are_named(argument, value, expected):
    # checked before the first frequency is computed: a ConfigError naming the argument
    kwargs = {"rate_ratios": [0.1], "omega1_tc": [3.0], argument: value}
    with pytest.raises(spinbeam.ConfigError) as error:
        stiffening_map("paper-hL0.10", **kwargs)
    assert str(error.value).startswith(expected)
