"""Files carry their provenance; results display briefly in a notebook; --config-out
reproduces a run exactly."""

import json

import numpy as np
import pandas as pd
import pytest

import spinbeam
from spinbeam import load_config
from spinbeam.analyses.convergence import convergence_study
from spinbeam.analyses.modal import campbell, natural_frequencies
from spinbeam.inputs.config import case_to_dict, case_to_toml


@pytest.fixture(scope="module")
def result():
    return spinbeam.run({"preset": "paper-hL0.10", "model": {"terms": 6}})


def test_csv_sidecar_records_version_and_the_resolved_config(result, tmp_path):
    path = result.to_csv(tmp_path / "run.csv")
    info = json.loads((tmp_path / "run.csv.json").read_text())
    assert info["spinbeam_version"] == spinbeam.__version__
    assert info["units"]["tip_deflection"] == "m"
    again = load_config(info["config"])
    assert case_to_dict(again) == case_to_dict(result.case)
    # the CSV itself stays a plain table
    frame = pd.read_csv(path)
    assert list(frame.columns)[:2] == ["t", "theta"] and len(frame) == result.t.size
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert np.allclose(data["tip_deflection"], result.tip_deflection)


def test_modal_and_convergence_tables_have_sidecars(tmp_path):
    fan = campbell({"preset": "paper-hL0.10", "model": {"terms": 6}}, [0.0, 50.0], count=2)
    fan.to_csv(tmp_path / "fan.csv")
    info = json.loads((tmp_path / "fan.csv.json").read_text())
    assert info["config"]["model"]["terms"] == 6 and "CampbellResult" in info["what"]
    study = convergence_study(
        {"preset": "paper-hL0.10"}, terms=(2, 4), families=("legendre",), response=False
    )
    study.to_csv(tmp_path / "conv.csv")
    assert json.loads((tmp_path / "conv.csv.json").read_text())["spinbeam_version"]


@pytest.mark.parametrize("suffix", ["png", "pdf", "svg"])
def test_images_carry_the_version_and_config(result, tmp_path, suffix):
    from spinbeam.outputs.plotting import figure, save_figure

    fig, ax = figure()
    result.plot(ax=ax)
    path = save_figure(fig, tmp_path / f"run.{suffix}", provenance=result.provenance())
    if suffix == "png":
        from PIL import Image

        info = Image.open(path).info
        assert info["Software"] == f"spinbeam {spinbeam.__version__}"
        assert json.loads(info["Description"])["config"]["model"]["terms"] == 6
    else:
        raw = path.read_bytes()
        assert f"spinbeam {spinbeam.__version__}".encode() in raw
        if suffix == "svg":
            assert b"spinbeam_version" in raw


def test_result_archives_and_plants_carry_provenance(result, tmp_path):
    path = result.save(tmp_path / "run")
    with np.load(path) as data:
        info = json.loads(str(data["provenance"]))
    assert info["config"]["model"]["terms"] == 6
    plant = spinbeam.linearize(result.case, modes=1)
    with np.load(plant.save(tmp_path / "plant.npz")) as data:
        assert json.loads(str(data["provenance"]))["modes"] == 1


def test_config_out_reproduces_the_run_exactly(tmp_path, cli):
    first, again, config = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "resolved.toml"
    r = cli("simulate", "--preset", "paper-hL0.10", "--drive", "torque", "--terms", "6",
            "--t-end", "0.2", "--out", first, "--config-out", config, "--quiet")  # fmt: skip
    assert r.returncode == 0, r.stderr
    text = config.read_text()
    assert "[simulation]" in text and "rtol = 1e-06" in text  # defaults written out too
    r = cli("simulate", "--config", config, "--out", again, "--quiet")
    assert r.returncode == 0, r.stderr
    assert first.read_bytes() == again.read_bytes()


def test_config_out_is_checked_before_the_work(tmp_path, cli):
    r = cli("simulate", "--preset", "paper-hL0.10", "--out", tmp_path / "a.csv",
            "--config-out", tmp_path / "a.txt")  # fmt: skip
    assert r.returncode == 2 and "--config-out" in r.stderr
    assert not (tmp_path / "a.csv").exists()


def test_toml_of_every_new_section_round_trips():
    import tomllib

    case = load_config(
        {
            "preset": "paper-hL0.05",
            "model": {"drive": "torque"},
            "initial": {"angle": 0.1, "modal_velocities": [0.0, 0.01]},
            "loads": {"tip_moment": {"times": [0, 0.1], "values": [1, 0]}, "gravity": 9.81},
            "damping": {"modal": [0.01, 0.02]},
            "control": {"law": "pd", "kp": 100.0, "kd": 5.0, "saturation": 80.0},
        }
    )
    again = load_config(tomllib.loads(case_to_toml(case)))
    assert case_to_dict(again) == case_to_dict(case)


def test_a_callable_cannot_be_written_to_toml():
    import dataclasses

    case = dataclasses.replace(
        load_config({"preset": "paper-hL0.10", "model": {"drive": "torque"}}),
        control=spinbeam.Control(law=lambda t, s: 0.0),
    )
    with pytest.raises(spinbeam.ConfigError, match=r"control\.law"):
        case_to_toml(case)


def test_reprs_are_short_and_say_what_the_result_is(result):
    text = repr(result)
    assert len(text) < 600 and text.count("\n") <= 6
    assert "variant paper" in text and "velocity drive" in text and "peak |w(L)|" in text
    assert "<table>" in result._repr_html_()
    modal = natural_frequencies({"preset": "paper-hL0.10", "damping": {"modal": 0.01}}, count=3)
    assert len(repr(modal)) < 600 and "ζ = 0.01" in repr(modal)
    fan = campbell({"preset": "paper-hL0.10", "model": {"terms": 6}}, [0.0, 100.0], count=2)
    assert len(repr(fan)) < 600 and "<ul>" in fan._repr_html_()
    assert "states" in repr(spinbeam.linearize("paper-hL0.10", modes=1))


def test_tables_and_datasets_carry_units(result):
    frame = result.to_dataframe()
    assert frame.attrs["units"]["hub_torque"] == "N m"
    assert frame.attrs["provenance"]["spinbeam_version"] == spinbeam.__version__
    ds = result.to_xarray()
    assert ds["tip_deflection"].attrs["units"] == "m" and ds["t"].attrs["units"] == "s"
    assert json.loads(ds.attrs["config"])["model"]["terms"] == 6


def test_campbell_to_xarray_has_units_and_provenance():
    fan = campbell({"preset": "paper-hL0.10", "model": {"terms": 6}}, [0.0, 50.0], count=2)
    ds = fan.to_xarray()
    assert ds["frequency"].attrs["units"] == "rad/s" and ds["spin_rate"].attrs["units"] == "rad/s"
    assert ds.attrs["spinbeam_version"] == spinbeam.__version__
    assert json.loads(ds.attrs["config"])["model"]["terms"] == 6
