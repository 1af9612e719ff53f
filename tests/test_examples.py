"""The examples run (so they never rot) and print sensible numbers."""

import importlib.util
from pathlib import Path

import pytest
from conftest import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_tested():
    assert {p.stem for p in EXAMPLES} >= {
        "quickstart", "custom_maneuver", "pd_slew", "lqr_design", "campbell", "sweep_in_xarray",
        "stiffening_of_your_beam", "vibration_free_slew", "animation", "gravity_arm",
        "plant_at_a_state",
    }  # fmt: skip


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(path, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    module = _load(path)
    out = module.main()
    assert out
    if path.stem == "quickstart":
        assert (tmp_path / "quickstart.png").exists()
        assert out["linear"] > out["paper"]  # stiffening lowers the peak (Fig. 9)
    if path.stem == "custom_maneuver":
        assert out["gap"] < 1e-3 * out["peak"]
    if path.stem == "pd_slew":
        assert (tmp_path / "pd_slew.png").exists()
        assert out["pd_angle_error"] < out["open_loop_angle_error"]  # feedback corrects it
    if path.stem == "lqr_design":
        assert out["closed_loop_stable"] == 1.0
        assert out["prediction_gap"] < 1e-4  # python-control's prediction = spinbeam's run
        assert out["lqr_late_residual"] < 0.5 * out["open_loop_late_residual"]
    if path.stem == "campbell":
        assert (tmp_path / "campbell.png").exists()
        assert out["spinning"] > out["at_rest"]  # geometric stiffening
    if path.stem == "sweep_in_xarray":
        assert (tmp_path / "sweep.png").exists() and out["cases"] == 12
    if path.stem == "stiffening_of_your_beam":
        assert (tmp_path / "stiffening.png").exists() and out["omega1"] > 0
    if path.stem == "vibration_free_slew":
        assert out["optimal on paper"] <= 1e-3 * out["quintic"]
        assert out["ZV on linear"] >= 10 * out["optimal on paper"]
    if path.stem == "gravity_arm":
        assert (tmp_path / "gravity_arm.png").exists()
        assert out["exact_peak"] > 0.4 * 0.725  # far beyond small deflection
        assert out["deflection_error"] > 0.03  # what the small-deflection model gets wrong
    if path.stem == "animation":
        assert (tmp_path / "slew.gif").exists() and out["bytes"] > 0
    if path.stem == "plant_at_a_state":
        assert (tmp_path / "plant_at_a_state.png").exists()
        # the free hub keeps the spin-up's momentum: 30 rad/s less the stretch's inertia
        assert 29.99 < out["spin_rate"] < 30.0
        assert out["omega1_spinning"] > 1.1 * out["omega1_rest"]  # centrifugal stiffening
