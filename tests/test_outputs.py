"""Outputs are checked before the work, appear whole or not at all, follow the umask, and a
failure to write says so in one line with its own exit code."""

from __future__ import annotations

import errno
import os
import signal
import stat
import subprocess
import sys
import time

import pytest

import spinbeam
from spinbeam.outputs.io import FOLDER_MARK, atomic_folder, check_output


def _one_line(r):
    return len(r.stderr.strip().splitlines()) == 1


def test_a_parent_that_is_a_file_is_refused_before_any_work(cli, tmp_path, monkeypatch):
    (tmp_path / "afile").write_text("mine")
    ran = []
    monkeypatch.setattr("spinbeam.cli.simulate.simulate", lambda case, **kw: ran.append(case))
    r = cli("simulate", "--preset", "paper-hL0.10", "--out", tmp_path / "afile" / "o.csv")
    assert r.returncode == 2 and _one_line(r) and "is a file" in r.stderr
    assert not ran  # refused before computing
    assert (tmp_path / "afile").read_text() == "mine"


def test_a_name_too_long_for_the_file_system_is_refused(cli, tmp_path):
    r = cli("simulate", "--preset", "paper-hL0.10", "--out", tmp_path / ("x" * 300 + ".csv"))
    assert r.returncode == 2 and _one_line(r) and "--out: expected names of at most" in r.stderr


def test_an_output_may_not_overwrite_the_input(cli, tmp_path):
    config = tmp_path / "case.csv"  # a TOML file with an unusual name
    config.write_text('preset = "paper-hL0.10"\n')
    r = cli("simulate", "--config", config, "--out", config)
    assert r.returncode == 2 and "does not replace an input" in r.stderr and _one_line(r)
    assert config.read_text() == 'preset = "paper-hL0.10"\n'


def test_missing_folders_are_created(cli, tmp_path):
    out = tmp_path / "new" / "deeper" / "run.csv"
    r = cli("simulate", "--preset", "paper-hL0.10", "--dt", "1e-3", "--out", out, "--quiet")
    assert r.returncode == 0 and out.is_file()


def test_a_successful_run_removes_a_stale_partial_file(cli, tmp_path):
    stale = tmp_path / "run.partial.csv"
    stale.write_text("t\n0\n")
    r = cli("simulate", "--preset", "paper-hL0.10", "--dt", "1e-3", "--out", tmp_path / "run.csv")
    assert r.returncode == 0 and not stale.exists()


def test_a_failed_write_is_one_line_with_exit_4(cli, tmp_path, monkeypatch):
    def full(path, columns, provenance=None):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr("spinbeam.outputs.results.write_csv", full)
    r = cli("simulate", "--preset", "paper-hL0.10", "--dt", "1e-3", "--out", tmp_path / "o.csv")
    assert r.returncode == 4 and _one_line(r) and "No space left on device" in r.stderr


def test_a_divergence_is_reported_even_when_its_partial_file_cannot_be_written(
    cli, tmp_path, monkeypatch
):
    def full(path, columns, provenance=None):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr("spinbeam.outputs.results.write_csv", full)
    r = cli(
        "simulate", "--preset", "spin-up", "--variant", "softening", "--out", tmp_path / "o.csv"
    )
    assert r.returncode == 4
    assert "diverged at t =" in r.stderr and "could not write the part computed" in r.stderr


def test_files_follow_the_umask(cli, tmp_path):
    old = os.umask(0o027)
    try:
        out = tmp_path / "o.csv"
        assert (
            cli("simulate", "--preset", "paper-hL0.10", "--dt", "1e-3", "--out", out).returncode
            == 0
        )
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o640


def test_a_folder_of_results_appears_whole_and_replaces_only_its_own_kind(tmp_path):
    out = tmp_path / "results"

    def fail(folder):
        (folder / "a.txt").write_text("half")
        raise RuntimeError("stopped")

    with pytest.raises(RuntimeError):
        atomic_folder(out, fail)
    assert not out.exists() and not list(tmp_path.iterdir())  # nothing left behind
    atomic_folder(out, lambda folder: (folder / "a.txt").write_text("one"))
    assert (out / "a.txt").read_text() == "one" and (out / FOLDER_MARK).is_file()
    atomic_folder(out, lambda folder: (folder / "b.txt").write_text("two"))
    assert sorted(p.name for p in out.iterdir()) == [FOLDER_MARK, "b.txt"]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(spinbeam.ConfigError, match="holds other files"):
        atomic_folder(mine, lambda folder: None)
    assert (mine / "notes.txt").read_text() == "keep"


def test_paper_refuses_a_folder_with_other_files(cli, tmp_path):
    (tmp_path / "notes.txt").write_text("keep")
    r = cli("paper", "--out", tmp_path, "--dt", "1e-3")
    assert r.returncode == 2 and _one_line(r) and "holds other files" in r.stderr
    assert (tmp_path / "notes.txt").read_text() == "keep"


def test_check_output_names_the_argument():
    with pytest.raises(spinbeam.ConfigError, match=r"^--plot: expected a file name ending in"):
        check_output("fig.jpg", "--plot", suffixes=(".png",))


@pytest.mark.parametrize("which", ["folder", "file"])
def test_a_signal_inside_the_temporary_s_creation_leaves_nothing(tmp_path, monkeypatch, which):
    # the window test_sigterm_leaves_no_temporary_file can hit on a busy machine: the
    # temporary exists but the code that would name it has not run yet
    import tempfile

    from spinbeam.outputs import io as outputs_io

    name = "mkdtemp" if which == "folder" else "mkstemp"
    real = getattr(tempfile, name)

    def interrupted(*args, **kwargs):
        real(*args, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(tempfile, name, interrupted)
    with pytest.raises(KeyboardInterrupt):
        if which == "folder":
            outputs_io.atomic_folder(tmp_path / "out", lambda tmp: None)
        else:
            outputs_io.atomic_write(tmp_path / "out.csv", lambda tmp: None)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_sigterm_leaves_no_temporary_file(tmp_path):
    out = tmp_path / "paper"
    process = subprocess.Popen(
        [sys.executable, "-m", "spinbeam", "paper", "--out", str(out), "--dt", "2e-5", "--quiet"],
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not any(
        p.name.endswith(".tmp") for p in tmp_path.iterdir()
    ):
        time.sleep(0.005)
    process.send_signal(signal.SIGTERM)  # the work has begun in the temporary folder
    _, err = process.communicate(timeout=60)
    assert process.returncode == 143 and "terminated" in err
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- coarse outputs, loud failures
def test_peaks_come_from_the_solution_not_only_the_coarse_outputs(cli, tmp_path):
    # a 0.3 s output step over a 21 ms first period: two samples, both near rest
    with pytest.warns(spinbeam.SimulationWarning, match="does not resolve the response"):
        coarse = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 0.3}})
    fine = spinbeam.run({"preset": "paper-hL0.10"})
    assert coarse.t.size == 3 and coarse.summary()["peak_tip_deflection_during"] == pytest.approx(
        fine.summary()["peak_tip_deflection_during"], rel=1e-4
    )
    assert coarse.peaks()["root_moment"] == pytest.approx(fine.peaks()["root_moment"], rel=1e-3)
    r = cli("paper", "--out", tmp_path / "p", "--dt", "0.3", "--quiet")
    assert r.returncode == 0
    rows = (tmp_path / "p" / "summary.csv").read_text().splitlines()
    assert "10.09" in (tmp_path / "p" / "summary.txt").read_text() and len(rows) > 1


def test_strict_raises_instead_of_returning_a_suspect_result():
    with pytest.raises(spinbeam.SimulationError, match="diverged at t ="):
        spinbeam.run({"preset": "spin-up", "model": {"variant": "softening"}}, strict=True)
    with pytest.raises(spinbeam.SimulationError, match="does not resolve"):
        spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 0.3}}, strict=True)
    assert spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 1e-3}}, strict=True).ok
