"""The `spinbeam` command: outputs, exit codes, one-line errors, no partial files, and the
flags that keep old spellings working. In-process (``cli``), except where a real process is
the point (``run_cli``)."""

import csv

import pytest
from conftest import run_cli

from spinbeam.outputs.results import COLUMNS as ALL_COLUMNS

# the small-deflection variants have no axial signals (those are the exact variant's)
#: columns only some runs have: the exact variant's, and those of loads and damping
CONDITIONAL = ("tip_axial_displacement", "root_axial_force", "load_work", "dissipated_work")
COLUMNS = tuple(c for c in ALL_COLUMNS if c not in CONDITIONAL)


def test_simulate_writes_the_named_columns(cli, tmp_path):
    out = tmp_path / "run.csv"
    plot = tmp_path / "run.png"
    r = cli(
        "simulate", "--preset", "paper-hL0.10", "--drive", "torque", "--variant", "linear",
        "--terms", "6", "--t-end", "0.2", "--dt", "1e-3", "--out", out, "--plot", plot,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = list(csv.reader(out.read_text().splitlines()))
    assert tuple(rows[0]) == COLUMNS and len(rows) == 202
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "peak |tip deflection|" in r.stdout


@pytest.mark.parametrize(
    "command, old, new",
    [
        (("simulate", "--out", "run.csv"), ("--modes", "6"), "--terms"),
        (("simulate", "--out", "run.csv"), ("--model", "linear"), "--variant"),
        (("modes", "--spin-rate", "0,10", "--out", "m.csv"), ("--modes", "2"), "--count"),
        (("modes", "--out", "m.csv"), ("--omega", "0,10"), "--spin-rate"),
        (("converge", "--no-response"), ("--omega", "10"), "--spin-rate"),
        (("converge", "--no-response"), ("--modes", "2"), "--count"),
        (("linearize", "--out", "p.npz"), ("--modes", "2"), "--truncate"),
    ],
)
def test_renamed_flags_point_to_their_new_name(cli, tmp_path, command, old, new):
    # one flag, one meaning: --terms for Ritz terms, --count for modes reported, --truncate
    # for the modes a plant keeps, --spin-rate for Ω, --variant for the model variant
    r = cli(command[0], "--preset", "paper-hL0.10", *command[1:], *old, cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and f"{old[0]} is now {new}" in lines[0], r.stderr
    assert not any(tmp_path.iterdir())


def test_the_case_options_are_on_every_command_that_builds_a_case():
    from spinbeam.cli import build_parser
    from spinbeam.cli.base import CASE_OPTIONS

    parser = build_parser()
    subs = next(a for a in parser._actions if a.dest == "command").choices
    flags = {name: {o for a in sub._actions for o in a.option_strings} for name, sub in
             subs.items()}  # fmt: skip
    every = {"--config", "--preset", "--variant", "--drive", "--terms", "--bending", "--shear"}
    timed = {"--t-end", "--dt"}
    for name in ("simulate", "report", "animate"):
        assert every | timed <= flags[name], name
    assert (every - {"--terms"}) | timed | {"--terms-list"} <= flags["converge"]
    for name in ("modes", "linearize"):
        assert every <= flags[name], name
    # the options come from the config keys' declarations: the same limits and words
    terms = next(o for o in CASE_OPTIONS if o.flag == "--terms")
    assert terms.param.maximum == 60


@pytest.mark.parametrize(
    "args, message",
    [
        (["--preset", "paper-hL0.10", "--dt", "-1"], "argument --dt: expected a finite number > 0"),
        (["--preset", "paper-hL0.10", "--terms", "0"], "argument --terms: expected a whole"),
        (["--preset", "nope"], "preset: expected one of"),
        (["--config", "missing.toml"], "--config: expected an existing TOML file"),
        (["--config", "bad.toml"], "beam.length: expected a finite number > 0"),
        (["--config", "unknown.toml"], "model.varient: expected a key of [model]"),
        (["--config", "."], "--config: expected a regular file"),
        ([], "one of the arguments --config --preset is required"),
        # the paper's words for its models point to the variants
        (["--preset", "paper-hL0.10", "--variant", "nonlinear"], "(for 'nonlinear' use 'paper')"),
        (["--preset", "paper-hL0.10", "--variant", "papr"], "(did you mean 'paper'?)"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(cli, tmp_path, args, message):
    (tmp_path / "bad.toml").write_text('preset = "paper-hL0.10"\n[beam]\nlength = nan\n')
    (tmp_path / "unknown.toml").write_text('preset = "paper-hL0.10"\n[model]\nvarient = 1\n')
    out = tmp_path / "out.csv"
    r = cli("simulate", *args, "--out", out, cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()


def test_existing_output_is_not_clobbered_by_bad_input(cli, tmp_path):
    out = tmp_path / "keep.csv"
    out.write_text("precious\n")
    r = cli("simulate", "--preset", "paper-hL0.10", "--dt", "1.0", "--t-end", "0.5", "--out", out)
    assert r.returncode == 2 and "simulation.dt" in r.stderr
    assert out.read_text() == "precious\n"


def test_divergence_exits_3_and_keeps_the_part_computed(tmp_path):
    # a real process: the installed command's exit code
    out = tmp_path / "run.csv"
    r = run_cli("simulate", "--preset", "spin-up", "--variant", "softening", "--out", str(out))
    assert r.returncode == 3
    assert "diverged at t = " in r.stderr and "first bending frequency" in r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()
    partial = tmp_path / "run.partial.csv"
    rows = list(csv.reader(partial.open()))
    assert tuple(rows[0]) == COLUMNS and len(rows) > 100


def test_small_deflection_warning_goes_to_stderr(cli, tmp_path):
    (tmp_path / "thin.toml").write_text('preset = "paper-hL0.10"\n[beam]\nheight = 0.003625\n')
    r = cli(
        "simulate", "--config", tmp_path / "thin.toml", "--dt", "1e-3", "--out", tmp_path / "o.csv"
    )
    assert r.returncode == 0 and "warning:" in r.stderr and "small-deflection" in r.stderr


def test_presets_and_version(cli):
    r = cli("presets")
    assert r.returncode == 0 and "paper-hL0.10" in r.stdout and "spin-up" in r.stdout
    r = run_cli("--version")
    assert r.returncode == 0 and r.stdout.startswith("spinbeam 0.")


@pytest.mark.slow
def test_paper_reproduces_figures_2_to_9(cli, tmp_path):
    out = tmp_path / "paper"
    r = cli("paper", "--out", out)
    assert r.returncode == 0, r.stderr
    for k in range(2, 10):
        assert (out / f"fig{k}.png").read_bytes()[:4] == b"\x89PNG"
        rows = list(csv.reader((out / f"fig{k}.csv").open()))
        assert rows[0][0] == "t" and len(rows) == 5002
    assert "h = 0.0725 m, h/L = 0.10 (the paper's caption: 0.01)" in r.stdout
    assert "h = 0.03625 m, h/L = 0.05 (the paper's caption: 0.005)" in r.stdout
    for k in range(4, 10):
        assert f"Fig. {k}:" in r.stdout
    assert "peak |w_L| during" in r.stdout and "residual freq" in r.stdout
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert len(summary) == 12  # six simulated figures × (linear, paper)
    assert {row["model"] for row in summary} == {"linear", "nonlinear (paper)"}


def test_modes_writes_a_tidy_table_and_a_campbell_plot(cli, tmp_path):
    out, plot = tmp_path / "modes.csv", tmp_path / "campbell.png"
    r = cli(
        "modes", "--preset", "paper-hL0.10", "--spin-rate", "0:300:7", "--count", "2",
        "--out", out, "--plot", plot,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0])[:4] == ["spin_rate", "mode", "frequency_rad_s", "frequency_hz"]
    assert rows[1]["omega"] == rows[1]["spin_rate"]  # the former column name lives on
    assert len(rows) == 7 * 2
    assert float(rows[0]["frequency_rad_s"]) == pytest.approx(299.087, abs=1e-3)
    assert plot.read_bytes()[:4] == b"\x89PNG"
    assert "Southwell" in r.stdout


def test_modes_with_a_free_hub(cli, tmp_path):
    out = tmp_path / "free.csv"
    r = cli(
        "modes", "--preset", "paper-hL0.05", "--spin-rate", "0,50", "--count", "2", "--hub",
        "free",
        "--bending", "out-of-plane", "--no-shear", "--out", out,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    assert rows[0]["kind"] == "rigid" and rows[0]["mode"] == "0"
    assert float(rows[0]["frequency_rad_s"]) == 0.0
    assert len(rows) == 2 * 3


def test_modes_warns_about_instability(cli, tmp_path):
    r = cli(
        "modes", "--preset", "spin-up", "--variant", "softening", "--spin-rate", "0:6:7",
        "--out", tmp_path / "m.csv",
    )  # fmt: skip
    assert r.returncode == 0 and "unstable (ω² < 0) from Ω = 4 rad/s" in r.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--spin-rate", "5:1:3"], "argument --spin-rate: expected START:STOP:COUNT"),
        (["--spin-rate", "a,b"], "argument --spin-rate: expected"),
        (["--spin-rate", "0:1:100000000"], "expected at most 100000 spin rates"),
        (["--spin-rate", "0:1:3", "--hub", "loose"], "argument --hub: invalid choice"),
        (["--spin-rate", "0:1:3", "--count", "0"], "argument --count: expected a whole"),
    ],
)
def test_modes_bad_arguments(cli, tmp_path, args, message):
    out = tmp_path / "m.csv"
    r = cli("modes", "--preset", "paper-hL0.10", *args, "--out", out)
    assert r.returncode == 2 and message in r.stderr and not out.exists()
    assert len(r.stderr.strip().splitlines()) == 1


def test_converge_prints_errors_against_independent_references(cli, tmp_path):
    out = tmp_path / "conv.csv"
    r = cli(
        "converge", "--preset", "paper-hL0.10", "--terms-list", "2,6,10",
        "--families", "legendre,modes", "--no-response", "--out", out,
        "--plot", tmp_path / "conv.png",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "frequency reference (closed form, Ω = 0 rad/s)" in r.stdout
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 6 and {row["family"] for row in rows} == {"legendre", "modes"}
    r = cli("converge", "--preset", "paper-hL0.10", "--families", "chebyshev")
    assert r.returncode == 2 and "--families: expected names from" in r.stderr
