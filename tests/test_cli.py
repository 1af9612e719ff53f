"""The `spinbeam` command: outputs, exit codes, one-line errors, no partial files."""

import csv

import pytest

from spinbeam.results import COLUMNS


def test_simulate_writes_the_named_columns(cli, tmp_path):
    out = tmp_path / "run.csv"
    plot = tmp_path / "run.png"
    r = cli(
        "simulate",
        "--preset",
        "paper-hL0.10",
        "--drive",
        "torque",
        "--model",
        "linear",
        "--modes",
        "6",
        "--t-end",
        "0.2",
        "--dt",
        "1e-3",
        "--out",
        str(out),
        "--plot",
        str(plot),
    )
    assert r.returncode == 0, r.stderr
    rows = list(csv.reader(out.open()))
    assert tuple(rows[0]) == COLUMNS and len(rows) == 202
    assert plot.stat().st_size > 1000
    assert "peak |tip deflection|" in r.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["--preset", "paper-hL0.10", "--dt", "-1"], "argument --dt: expected a positive number"),
        (["--preset", "paper-hL0.10", "--modes", "0"], "argument --modes: expected a whole"),
        (["--preset", "paper-hL0.10", "--model", "nonlinear"], "argument --model: invalid choice"),
        (["--preset", "nope"], "preset: expected one of"),
        (["--config", "missing.toml"], "--config: expected an existing TOML file"),
        (["--config", "bad.toml"], "beam.length: expected a finite number > 0"),
        (["--config", "unknown.toml"], "model.varient: expected a key of [model]"),
        ([], "one of the arguments --config --preset is required"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(cli, tmp_path, args, message):
    (tmp_path / "bad.toml").write_text('preset = "paper-hL0.10"\n[beam]\nlength = nan\n')
    (tmp_path / "unknown.toml").write_text('preset = "paper-hL0.10"\n[model]\nvarient = 1\n')
    out = tmp_path / "out.csv"
    r = cli("simulate", *args, "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()


def test_existing_output_is_not_clobbered_by_bad_input(cli, tmp_path):
    out = tmp_path / "keep.csv"
    out.write_text("precious\n")
    r = cli(
        "simulate", "--preset", "paper-hL0.10", "--dt", "1.0", "--t-end", "0.5", "--out", str(out)
    )
    assert r.returncode == 2 and "simulation.dt" in r.stderr
    assert out.read_text() == "precious\n"


def test_divergence_exits_3_and_keeps_the_part_computed(cli, tmp_path):
    out = tmp_path / "run.csv"
    r = cli("simulate", "--preset", "spin-up", "--model", "softening", "--out", str(out))
    assert r.returncode == 3
    assert "diverged at t = " in r.stderr and "first bending frequency" in r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()
    partial = tmp_path / "run.partial.csv"
    assert len(partial.read_text().splitlines()) > 100


def test_small_deflection_warning_goes_to_stderr(cli, tmp_path):
    (tmp_path / "thin.toml").write_text('preset = "paper-hL0.10"\n[beam]\nheight = 0.003625\n')
    r = cli(
        "simulate",
        "--config",
        str(tmp_path / "thin.toml"),
        "--dt",
        "1e-3",
        "--out",
        str(tmp_path / "o.csv"),
    )
    assert r.returncode == 0 and "warning:" in r.stderr and "small-deflection" in r.stderr


def test_presets_and_version(cli):
    r = cli("presets")
    assert r.returncode == 0 and "paper-hL0.10" in r.stdout and "spin-up" in r.stdout
    assert cli("--version").stdout.startswith("spinbeam ")


@pytest.mark.slow
def test_paper_reproduces_figures_2_to_9(cli, tmp_path):
    out = tmp_path / "paper"
    r = cli("paper", "--out", str(out))
    assert r.returncode == 0, r.stderr
    for k in range(2, 10):
        assert (out / f"fig{k}.png").stat().st_size > 5000
        assert (out / f"fig{k}.csv").exists()
    assert "h = 0.0725 m, h/L = 0.10 (the paper's caption: 0.01)" in r.stdout
    assert "h = 0.03625 m, h/L = 0.05 (the paper's caption: 0.005)" in r.stdout
    for k in range(4, 10):
        assert f"Fig. {k}:" in r.stdout
    assert "peak |w_L| during" in r.stdout and "residual freq" in r.stdout
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert len(summary) == 12  # six simulated figures × (linear, paper)
