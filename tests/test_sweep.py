"""Parameter studies: the store's layout, a point against its single run, bad study files,
resuming after SIGKILL without recomputing, and the same numbers from every engine."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import xarray as xr

import spinbeam
from spinbeam.simulation.batch import SUMMARY_UNITS

STUDY = """
base = "paper-hL0.10"
[set]
"model.drive" = "torque"
"model.terms" = 6
[axes]
"maneuver.duration" = { start = 0.05, stop = 0.2, num = 3, scale = "log" }
"beam.height" = [0.0725, 0.03625]
"model.variant" = ["linear", "paper"]
[simulation]
t_end = 0.25
dt = 1e-3
[output]
histories = ["tip_deflection"]
"""


@pytest.fixture
def study(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY)
    return path


def test_the_store_holds_every_case_with_units_and_provenance(study, tmp_path):
    result = spinbeam.sweep(study, tmp_path / "s.zarr", workers=0, task_size=4)
    ds = xr.open_zarr(tmp_path / "s.zarr")
    assert list(ds["status"].dims) == ["maneuver.duration", "beam.height", "model.variant"]
    assert ds["maneuver.duration"].values == pytest.approx(np.geomspace(0.05, 0.2, 3))
    assert list(ds["model.variant"].values) == ["linear", "paper"]
    for name, unit in SUMMARY_UNITS.items():
        assert ds[name].attrs["units"] == unit and ds[name].shape == (3, 2, 2)
    assert ds["tip_deflection"].dims[-1] == "t" and ds["t"].size == 251
    assert ds.attrs["spinbeam_version"] == spinbeam.__version__
    assert "maneuver.duration" in ds.attrs["study"] and ds.attrs["start_time"]
    assert ds.attrs["end_time"] >= ds.attrs["start_time"]
    assert result.computed == 12 and result.counts() == {"ok": 12}
    frame = result.to_dataframe()
    assert len(frame) == 12 and set(SUMMARY_UNITS) <= set(frame.columns)
    assert frame.attrs["units"]["peak_hub_torque"] == "N m"
    assert result.failed().empty
    # a point of the study is the single run of its case
    point = {"maneuver.duration": ds["maneuver.duration"].values[1], "beam.height": 0.03625,
             "model.variant": "paper"}  # fmt: skip
    single = spinbeam.run(
        {
            "preset": "paper-hL0.10",
            "beam": {"height": 0.03625},
            "model": {"drive": "torque", "terms": 6, "variant": "paper"},
            "maneuver": {"profile": "quintic", "duration": float(point["maneuver.duration"])},
            "simulation": {"t_end": 0.25, "dt": 1e-3},
        }
    )
    stored = ds.sel(point)
    assert float(stored["peak_tip_deflection"]) == pytest.approx(
        single.summary()["peak_tip_deflection"], rel=1e-9
    )
    assert (
        np.abs(stored["tip_deflection"].values - single.tip_deflection).max()
        <= 1e-9 * abs(single.tip_deflection).max()
    )


def test_plots_and_opening_again(study, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    spinbeam.sweep(study, tmp_path / "s.zarr", workers=0, task_size=4)
    again = spinbeam.open_sweep(tmp_path / "s.zarr")
    ax = again.plot(x="maneuver.duration", **{"beam.height": 0.0725, "model.variant": "paper"})
    assert ax.get_xlabel() == "maneuver.duration" and ax.lines
    ax = again.plot(x="maneuver.duration", y="beam.height", **{"model.variant": "linear"})
    assert ax.collections
    with pytest.raises(spinbeam.ConfigError, match=r"model\.variant: expected a value chosen"):
        again.plot(x="maneuver.duration", **{"beam.height": 0.0725})
    # a string axis: its values at 0, 1, ... as tick labels, on a line and on a heat map
    fixed = {"beam.height": 0.0725, "maneuver.duration": again.dataset["maneuver.duration"][0]}
    ax = again.plot(x="model.variant", **fixed)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["linear", "paper"]
    ax = again.plot(x="maneuver.duration", y="model.variant", **{"beam.height": 0.0725})
    assert [t.get_text() for t in ax.get_yticklabels()] == ["linear", "paper"]
    # wrong choices are named: a value not on its axis, y equal to x, a text variable
    with pytest.raises(spinbeam.ConfigError, match=r"model\.variant: expected one of the axis's"):
        again.plot(x="maneuver.duration", **{"beam.height": 0.0725, "model.variant": "papr"})
    with pytest.raises(spinbeam.ConfigError, match=r"y: expected an axis of the study other"):
        again.plot(x="maneuver.duration", y="maneuver.duration", **{"model.variant": "paper"})
    with pytest.raises(spinbeam.ConfigError, match=r"var: expected one of peak_tip_deflection"):
        again.plot(x="maneuver.duration", var="status", **{"beam.height": 0.0725})
    assert "SweepResult" in repr(again) and "ok 12" in repr(again)


AXES = 'base = "paper-hL0.10"\n[axes]\n'
BAD = [
    (AXES + '"beam.lenght" = [1, 2]\n', 'axes."beam.lenght": expected a config key'),
    (AXES + '"beam.height" = []\n', 'axes."beam.height": expected at least one value'),
    (
        AXES + '"beam.height" = {start = 0.01, stop = 0.1, num = 0}\n',
        'axes."beam.height".num: expected a whole number',
    ),
    (
        AXES + '"beam.height" = {start = 0, stop = 0.1, num = 3, scale = "log"}\n',
        'axes."beam.height".start: expected a positive number',
    ),
    (AXES + '"beam.height" = ["thick", "thin"]\n', 'axes."beam.height": expected numbers'),
    ('base = "no-such-preset"\n', "base: expected a preset"),
    (AXES + '"model.variant" = [1, 2]\n', 'axes."model.variant": expected strings'),
    ('base = "paper-hL0.10"\n[sett]\n', "sett: expected one of base"),
]


@pytest.mark.parametrize("text, message", BAD, ids=[m.split(":")[0] for _t, m in BAD])
def test_bad_study_files_exit_2_naming_the_key_and_write_nothing(cli, tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out.zarr"
    r = cli("sweep", path, "--out", out, "--workers", "0")
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_study_file_that_cannot_be_read_is_named_as_the_study(cli, tmp_path):
    for path, expected in (
        (tmp_path / "missing.toml", "study: expected an existing TOML file"),
        (tmp_path, "study: expected a regular file"),
    ):
        r = cli("sweep", path, "--out", tmp_path / "out.zarr", "--workers", "0")
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
        assert expected in r.stderr, r.stderr
        assert not (tmp_path / "out.zarr").exists()


def test_a_failed_start_leaves_no_store(cli, study, tmp_path, monkeypatch):
    # a run that fails before any case is computed removes the store it made (the schedulers
    # themselves are checked before the store: tests/test_integrity.py)
    out = tmp_path / "out.zarr"

    def failing(*args, **kwargs):
        raise spinbeam.ConfigError("--scheduler", "a reachable dask scheduler", "tcp://x:1")

    monkeypatch.setattr("spinbeam.studies.sweeps.run_tasks", failing)
    r = cli("sweep", study, "--out", out, "--workers", "0")
    assert r.returncode == 2 and "a reachable dask scheduler" in r.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "argument, value, expected",
    [
        ("progress", 3, "progress: expected a function progress(done, total), or None"),
        ("quiet", "yes", "quiet: expected True or False"),
        ("force", 1, "force: expected True or False"),
        ("workers", True, "workers: expected a whole number of worker processes"),
        ("task_size", 0, "task_size: expected a whole number of cases of at least 1"),
    ],
)
def test_bad_arguments_of_the_api_are_named_before_anything_runs(
    study, tmp_path, argument, value, expected
):
    out = tmp_path / "out.zarr"
    with pytest.raises(spinbeam.ConfigError) as error:
        spinbeam.sweep(study, out, **{argument: value})
    assert str(error.value).startswith(expected)
    assert not out.exists()


def test_a_changed_study_is_refused_unless_forced(cli, study, tmp_path):
    out = tmp_path / "s.zarr"
    assert cli("sweep", study, "--out", out, "--workers", "0", "--quiet").returncode == 0
    study.write_text(STUDY.replace("num = 3", "num = 2"))
    r = cli("sweep", study, "--out", out, "--workers", "0")
    assert r.returncode == 2 and "--out: expected a store of this study" in r.stderr
    r = cli("sweep", study, "--out", out, "--workers", "0", "--force", "--quiet")
    assert r.returncode == 0 and xr.open_zarr(out)["status"].shape == (2, 2, 2)
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "notes.txt").write_text("mine")
    r = cli("sweep", study, "--out", tmp_path / "plain", "--force")
    assert r.returncode == 2 and (tmp_path / "plain" / "notes.txt").exists()


def _data(path):
    ds = xr.open_zarr(path)
    return {name: np.asarray(ds[name].values) for name in ds.data_vars}


def _same(a, b):
    assert a.keys() == b.keys()
    for name in a:
        x, y = a[name], b[name]
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), name
        else:
            assert [str(v) for v in x.ravel()] == [str(v) for v in y.ravel()], name


@pytest.mark.slow
def test_a_study_killed_by_sigkill_resumes_and_ends_identical(tmp_path):
    # 48 cases in 24 tasks: enough that the kill lands mid-way however fast the cases run
    study = tmp_path / "study.toml"
    study.write_text(STUDY.replace("num = 3", "num = 12"))
    reference = tmp_path / "reference.zarr"
    spinbeam.sweep(study, reference, workers=0, task_size=2)
    out = tmp_path / "killed.zarr"
    command = [sys.executable, "-m", "spinbeam", "sweep", str(study), "--out", str(out),
               "--workers", "1", "--task-size", "2", "--quiet"]  # fmt: skip
    process = subprocess.Popen(command, start_new_session=True)
    done = out / ".spinbeam-done"

    def finished():  # the done markers (not the store's own .created)
        return len([n for n in os.listdir(done) if not n.startswith(".")]) if done.is_dir() else 0

    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and finished() < 2:
        time.sleep(0.005)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    finished_before = finished()
    assert 2 <= finished_before < 24, "the study was not interrupted mid-way"
    resumed = spinbeam.sweep(study, out, workers=1, task_size=2)
    assert resumed.computed == 48 - 2 * finished_before  # no finished case ran again
    _same(_data(reference), _data(out))


@pytest.mark.slow
def test_one_process_two_processes_and_a_dask_cluster_give_identical_stores(study, tmp_path):
    one = spinbeam.sweep(study, tmp_path / "one.zarr", workers=1, task_size=4)
    two = spinbeam.sweep(study, tmp_path / "two.zarr", workers=2, task_size=4)
    dask = spinbeam.sweep(study, tmp_path / "dask.zarr", workers=2, scheduler="local", task_size=4)
    assert one.computed == two.computed == dask.computed == 12
    reference = _data(tmp_path / "one.zarr")
    _same(reference, _data(tmp_path / "two.zarr"))
    _same(reference, _data(tmp_path / "dask.zarr"))


def test_a_netcdf_copy_is_written_too(study, tmp_path):
    spinbeam.sweep(study, tmp_path / "s.zarr", workers=0, task_size=12, netcdf=tmp_path / "s.nc")
    copy = xr.open_dataset(tmp_path / "s.nc", engine="h5netcdf")
    assert copy["peak_tip_deflection"].shape == (3, 2, 2)
    assert str(copy["status"].values[0, 0, 0]) == "ok"


def test_a_failed_case_is_recorded_and_counted(tmp_path, cli):
    path = tmp_path / "study.toml"
    path.write_text(
        textwrap.dedent(
            """
            base = "spin-up"
            [axes]
            "model.variant" = ["paper", "softening"]
            "maneuver.duration" = [15.0, -1.0]
            """
        )
    )
    r = cli("sweep", path, "--out", tmp_path / "s.zarr", "--workers", "0")
    assert (
        r.returncode == 2
        and 'axes."maneuver.duration" value: expected a finite number > 0' in r.stderr
    )
    path.write_text(path.read_text().replace("-1.0", "7.0"))
    r = cli("sweep", path, "--out", tmp_path / "s.zarr", "--workers", "0")
    assert r.returncode == 0, r.stderr
    assert "2 diverged, 2 ok" in r.stdout
    failed = spinbeam.open_sweep(tmp_path / "s.zarr").failed()
    assert set(failed["model.variant"]) == {"softening"}
    assert all("first bending frequency" in m for m in failed["message"])


def test_an_invalid_combination_is_recorded_wherever_it_falls_in_the_order(tmp_path, cli):
    # the output step 1 ms is longer than t_end = 0.5 ms: that case is invalid, whether it is
    # the study's first case or not; a study with no valid case at all is refused
    def study(t_end):
        return {
            "base": "paper-hL0.10",
            "set": {"model.terms": 4, "simulation.dt": 1e-3},
            "axes": {"simulation.t_end": t_end, "model.variant": ["linear", "paper"]},
        }

    for order in ([5e-4, 0.01], [0.01, 5e-4]):
        ds = spinbeam.sweep(study(order), workers=0, progress=None).dataset
        status = ds["status"].sel({"simulation.t_end": 5e-4}).values.tolist()
        assert status == ["invalid", "invalid"], order
        message = str(ds["message"].sel({"simulation.t_end": 5e-4}).values[0])
        assert message.startswith("simulation.dt: expected an output step no larger than t_end")
        assert ds["status"].sel({"simulation.t_end": 0.01}).values.tolist() == ["ok", "ok"]
    path = tmp_path / "none.toml"
    path.write_text(
        'base = "paper-hL0.10"\n[set]\n"simulation.dt" = 1e-3\n'
        '[axes]\n"simulation.t_end" = [2e-4, 5e-4]\n'
    )
    r = cli("sweep", path, "--out", tmp_path / "none.zarr", "--workers", "0")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "simulation.dt: expected an output step no larger than t_end = 0.0002 s" in r.stderr
    assert not (tmp_path / "none.zarr").exists()


# ---------------------------------------------------------------- designed maneuvers
DESIGNED = """
base = "paper-hL0.05"
[set]
"model.variant" = "paper"
[design]
variant = "linear"
[axes]
"design.method" = ["zv", "zvd"]
"maneuver.duration" = [0.004, 0.05, 0.1]
[simulation]
t_end = 0.3
"""


@pytest.mark.filterwarnings("ignore::spinbeam.SmallDeflectionWarning")
def test_a_study_of_designed_maneuvers_matches_single_designs(tmp_path):
    from spinbeam.analyses.design import design

    path = tmp_path / "designed.toml"
    path.write_text(DESIGNED)
    result = spinbeam.sweep(path, out=tmp_path / "d.zarr", workers=0)
    ds = result.dataset
    # 4 ms is shorter than a ZV/ZVD shaper of this beam: recorded as invalid, with the reason
    short = ds["status"].sel({"maneuver.duration": 0.004}).values.tolist()
    assert short == ["invalid", "invalid"]
    assert "design.duration: expected more than" in str(
        ds["message"].sel({"design.method": "zvd", "maneuver.duration": 0.004}).values
    )
    config = {"preset": "paper-hL0.05", "model": {"variant": "paper"},
              "simulation": {"t_end": 0.3}}  # fmt: skip
    for method in ("zv", "zvd"):
        for duration in (0.05, 0.1):
            made = design({**config, "maneuver": {"duration": duration}}, method=method,
                          design_variant="linear")  # fmt: skip
            single = spinbeam.run(made.case.with_model(variant="paper"))
            stored = ds["peak_tip_deflection_after"].sel(
                {"design.method": method, "maneuver.duration": duration}
            )
            assert float(stored) == pytest.approx(
                single.summary()["peak_tip_deflection_after"], rel=1e-6
            )


def test_the_design_settings_are_part_of_the_study_fingerprint():
    from spinbeam.studies.study import load_study

    a = load_study({"base": "paper-hL0.05", "design": {"method": "zv"}})
    b = load_study({"base": "paper-hL0.05", "design": {"method": "zvd"}})
    plain = load_study({"base": "paper-hL0.05"})
    assert len({a.fingerprint, b.fingerprint, plain.fingerprint}) == 3
    assert a.designs and not plain.designs


@pytest.mark.parametrize(
    "study, message",
    [
        ({"design": {"metod": "zv"}}, 'design."metod": expected a design key (did you mean '),
        ({"design": {"method": "zx"}}, "design.method: expected one of 'optimal', 'zv'"),
        ({"axes": {"design.modes": [0, 1]}}, 'axes."design.modes" value: expected a whole number'),
    ],
)  # fmt: skip
def test_bad_design_keys_name_the_key(study, message):
    from spinbeam.core.errors import ConfigError
    from spinbeam.studies.study import load_study

    with pytest.raises(ConfigError) as info:
        load_study({"base": "paper-hL0.05", **study})
    assert message in str(info.value)


def _square(x):
    return x * x


def test_a_dask_run_keeps_a_bounded_window_of_tasks_in_flight():
    # a million-case study must not hold a million futures (and their results) in the main
    # process or the cluster: at most twice the cluster's threads are submitted at a time,
    # and each result is released once handed over
    from spinbeam.studies.engine import Engine

    seen, in_flight = {}, []
    with Engine(2, "local") as engine:
        client = engine._client
        window = max(4, 2 * sum(client.nthreads().values()))

        def done(key, result):
            seen[key] = result
            in_flight.append(len(client.futures))

        engine.run(_square, [(k, (k,)) for k in range(40)], done)
    assert seen == {k: k * k for k in range(40)}
    assert max(in_flight) <= window
