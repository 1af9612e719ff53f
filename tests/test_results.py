"""Result objects: CSV, DataFrame, plot, save/load, summaries."""

import csv

import numpy as np
import pytest

import spinbeam
from spinbeam.outputs.results import COLUMNS as ALL_COLUMNS

# the small-deflection variants have no axial signals (those are the exact variant's)
#: columns only some runs have: the exact variant's, and those of loads and damping
CONDITIONAL = ("tip_axial_displacement", "root_axial_force", "load_work", "dissipated_work")
COLUMNS = tuple(c for c in ALL_COLUMNS if c not in CONDITIONAL)


@pytest.fixture(scope="module")
def result():
    return spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 1e-3}})


def test_named_outputs_and_csv(result, tmp_path):
    path = result.to_csv(tmp_path / "out.csv")
    with open(path) as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == COLUMNS
    assert rows[0][:9] == [
        "t",
        "theta",
        "theta_dot",
        "theta_ddot",
        "hub_torque",
        "tip_deflection",
        "tip_slope",
        "root_moment",
        "root_shear",
    ]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (result.t.size, len(COLUMNS))
    assert np.array_equal(data[:, 5], result.tip_deflection)  # full precision


def test_dataframe(result):
    frame = result.to_dataframe()
    assert list(frame.columns) == list(COLUMNS[1:])
    assert frame.index.name == "t"
    assert np.array_equal(frame["tip_deflection"].to_numpy(), result.tip_deflection)


def test_plot_returns_the_axes(result):
    import matplotlib

    matplotlib.use("Agg")
    from spinbeam.outputs.plotting import figure

    _fig, ax = figure()
    assert result.plot("root_moment", ax=ax) is ax
    assert ax.get_ylabel().startswith("root bending moment")
    with pytest.raises(ValueError, match=r"signal"):
        result.plot("nonsense", ax=ax)


def test_save_and_load(result, tmp_path):
    path = result.save(tmp_path / "run")
    assert path.suffix == ".npz"
    again = spinbeam.load_result(path)
    assert np.array_equal(again.tip_deflection, result.tip_deflection)
    assert again.case == result.case and again.status == "ok"
    assert np.allclose(again.deflection([0.725]), result.deflection([0.725]))


def test_summary_reports_peaks_and_residual_frequency(result):
    s = result.summary()
    sampled = np.abs(result.tip_deflection).max()
    # refined between 1 ms samples, the peak is 10x closer to the sampled peak of a 0.01 ms
    # output than the sampled peak of the 1 ms output is
    fine = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 1e-5}})
    fine_peak = np.abs(fine.tip_deflection).max()
    assert sampled < fine_peak
    assert abs(s["peak_tip_deflection"] - fine_peak) < 0.1 * (fine_peak - sampled)
    # the residual vibration after a velocity maneuver is the clamped first mode
    assert s["residual_frequency_rad_s"] == pytest.approx(299.087, rel=1e-3)
    assert s["peak_tip_deflection_after"] < s["peak_tip_deflection_during"]


def test_signals_are_computed_when_first_read_and_the_same_in_any_order():
    """``run`` computes a signal when it is first read, not before (a script that reads the
    tip deflection never pays for the energy); the values do not depend on the order in
    which they are read (under the torque drive θ̈ can come from the hub row alone or with
    ë), and a pickled result carries every signal."""
    import pickle

    from spinbeam.core.signals import SIGNALS, Signal, register

    calls = []
    register(Signal("counted_tip", "m", "the tip deflection, counted",
                    compute=lambda ctx: calls.append(1) or ctx.get("tip_deflection")))  # fmt: skip
    try:
        config = {"preset": "paper-hL0.10", "model": {"drive": "torque"}}
        first = spinbeam.run(config)
        assert calls == []  # not computed by the run
        assert first.tip_deflection.size == first.t.size and calls == []
        assert np.array_equal(first.counted_tip, first.tip_deflection) and calls == [1]
        forward = {name: np.array(first.signals[name]) for name in first.signals}
        assert calls == [1]  # computed once
        second = spinbeam.run(config)
        backward = {name: np.array(second.signals[name]) for name in reversed(list(SIGNALS))
                    if name in second.signals}  # fmt: skip
        assert forward.keys() == backward.keys() and "theta_ddot" in forward
        for name, value in forward.items():
            assert np.array_equal(value, backward[name]), name
        copy = pickle.loads(pickle.dumps(spinbeam.run(config)))
        assert isinstance(copy.signals, dict) and copy.signals.keys() == forward.keys()
    finally:
        SIGNALS.pop("counted_tip", None)
