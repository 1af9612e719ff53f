"""Nothing lost, nothing mixed, nothing left running: outputs never replace inputs, stores
are fingerprinted by content and written by one process at a time, killed runs leave no
process and no temporary file, schedulers fail in one line, memory stays bounded.

The kill and lock tests use real processes; the schedulers are fakes on the loopback
address."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import spinbeam

SMALL = """
base = "{base}"
[set]
"model.terms" = 4
[axes]
"maneuver.duration" = {{ start = 0.05, stop = 0.2, num = 4, scale = "log" }}
"model.variant" = ["linear", "paper"]
[simulation]
t_end = 0.2
dt = 1e-3
"""


def _one_line(r) -> bool:
    return len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


# ------------------------------------------------------------------ outputs and inputs
def _table(path: Path) -> None:
    times = np.linspace(0.0, 0.1, 11)
    path.write_text("t,theta\n" + "".join(f"{t},{0.5 * t * t}\n" for t in times))


@pytest.mark.parametrize(
    "setup, argv",
    [
        # the maneuver table the config reads, as the output
        ("table", ["simulate", "--config", "c.toml", "--out", "tab.csv"]),
        ("table", ["modes", "--config", "c.toml", "--spin-rate", "0,1", "--out", "tab.csv"]),
        # the config, as the provenance sidecar of the output
        ("sidecar", ["simulate", "--config", "out.csv.json", "--out", "out.csv"]),
        # the config, as the partial output of a run that diverges
        ("partial", ["simulate", "--config", "out.partial.csv", "--out", "out.csv"]),
        # a hard link and a symbolic link to the config
        ("hardlink", ["simulate", "--config", "c.toml", "--out", "link.csv"]),
        ("symlink", ["simulate", "--config", "c.toml", "--out", "sym.csv"]),
        # the config inside the folder the map would replace
        (
            "folder",
            [
                "stiffening-map",
                "--config",
                "map/beam.toml",
                "--out",
                "map",
                "--rate-ratio",
                "0.1",
                "--omega1-tc",
                "10",
            ],
        ),
        # the study's base file, as the netCDF copy
        ("study", ["sweep", "s.toml", "--out", "s.zarr", "--netcdf", "base.nc"]),
        # the result animated, as the animation
        ("result", ["animate", "--result", "r.gif", "--out", "r.gif"]),
    ],
)
def test_no_output_replaces_an_input(cli, tmp_path, setup, argv):
    config = 'preset = "paper-hL0.10"\n[simulation]\nt_end = 0.05\ndt = 1e-3\n'
    if setup == "table":
        _table(tmp_path / "tab.csv")
        config += '[maneuver]\nprofile = "table"\nfile = "tab.csv"\n'
        (tmp_path / "c.toml").write_text(config)
    elif setup in ("sidecar", "partial"):
        (tmp_path / argv[2]).write_text(config)
    elif setup in ("hardlink", "symlink"):
        (tmp_path / "c.toml").write_text(config)
        if setup == "hardlink":
            os.link(tmp_path / "c.toml", tmp_path / "link.csv")
        else:
            os.symlink(tmp_path / "c.toml", tmp_path / "sym.csv")
    elif setup == "folder":
        (tmp_path / "map").mkdir()
        (tmp_path / "map" / "beam.toml").write_text(config)
    elif setup == "study":
        (tmp_path / "base.nc").write_text(config)  # a TOML file with an unusual name
        (tmp_path / "s.toml").write_text(SMALL.format(base="base.nc"))
    elif setup == "result":
        (tmp_path / "r.gif").write_bytes(b"GIF89a")
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    r = cli(*argv, cwd=tmp_path)
    assert r.returncode == 2 and _one_line(r), r.stderr
    assert any(
        words in r.stderr
        for words in ("does not replace an input", "holding only what", "one spinbeam wrote")
    )
    after = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before  # nothing written, nothing removed


def test_a_folder_spinbeam_wrote_is_replaced_only_if_it_holds_nothing_else(cli, tmp_path):
    args = ["paper", "--out", tmp_path / "p", "--dt", "1e-3", "--quiet"]
    assert cli(*args).returncode == 0
    assert cli(*args).returncode == 0  # its own folder: replaced
    (tmp_path / "p" / "notes.txt").write_text("mine")
    r = cli(*args)
    assert r.returncode == 2 and _one_line(r) and "'notes.txt' is not among its files" in r.stderr
    assert (tmp_path / "p" / "notes.txt").read_text() == "mine"


def test_an_existing_map_folder_is_replaced_only_with_force(cli, tmp_path):
    args = ["stiffening-map", "--preset", "paper-hL0.10", "--out", tmp_path / "m",
            "--rate-ratio", "0.1", "--omega1-tc", "10", "--workers", "0", "--quiet"]  # fmt: skip
    assert cli(*args).returncode == 0
    r = cli(*args)
    assert r.returncode == 2 and "--force replaces it" in r.stderr
    assert cli(*args, "--force").returncode == 0


def test_a_sidecar_is_never_written_without_its_table(tmp_path, monkeypatch):
    from spinbeam.outputs import io

    calls = []

    def failing(text):
        def write(tmp):
            calls.append(tmp)
            if len(calls) == 2:
                raise OSError(28, "No space left on device")
            tmp.write_text(text)

        return write

    monkeypatch.setattr(io, "_text_writer", failing)
    with pytest.raises(OSError):
        io.write_table(tmp_path / "t.csv", {"a": [1.0, 2.0]}, provenance={"x": 1})
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # neither file, no temporaries


# ------------------------------------------------------------------ which study a store holds
def _sweep(study, out, *extra):
    return subprocess.run(
        [sys.executable, "-m", "spinbeam", "sweep", str(study), "--out", str(out), "--quiet",
         "--task-size", "2", *extra],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def test_a_resumed_study_whose_base_file_changed_is_refused_saying_what(cli, tmp_path):
    base = tmp_path / "base.toml"
    base.write_text('preset = "paper-hL0.10"\n')
    study = tmp_path / "s.toml"
    study.write_text(SMALL.format(base="base.toml"))
    out = tmp_path / "s.zarr"
    assert cli("sweep", study, "--out", out, "--workers", "0", "--quiet").returncode == 0
    # same path, other content: the fingerprint is of the content
    base.write_text('preset = "paper-hL0.10"\n[beam]\nheight = 0.03625\n')
    r = cli("sweep", study, "--out", out, "--workers", "0", "--quiet")
    assert r.returncode == 2 and _one_line(r)
    assert "the base's beam.height changed from (not set) to 0.03625" in r.stderr
    # a table the base reads, edited
    _table(tmp_path / "tab.csv")
    base.write_text('preset = "paper-hL0.10"\n[maneuver]\nprofile = "table"\nfile = "tab.csv"\n')
    study.write_text(
        'base = "base.toml"\n[axes]\n"tip.mass" = [0.1, 0.2]\n[simulation]\nt_end = 0.1\n'
    )
    assert cli("sweep", study, "--out", out, "--workers", "0", "--quiet", "--force").returncode == 0
    (tmp_path / "tab.csv").write_text((tmp_path / "tab.csv").read_text().replace("0.1,", "0.11,"))
    r = cli("sweep", study, "--out", out, "--workers", "0", "--quiet")
    assert r.returncode == 2 and "maneuver.file names a file whose content changed" in r.stderr


def test_a_study_moved_with_its_store_resumes(cli, tmp_path):
    first = tmp_path / "a"
    first.mkdir()
    (first / "base.toml").write_text('preset = "paper-hL0.10"\n')
    (first / "s.toml").write_text(SMALL.format(base="base.toml"))
    assert cli("sweep", first / "s.toml", "--out", first / "s.zarr", "--workers", "0",
               "--quiet").returncode == 0  # fmt: skip
    moved = tmp_path / "b"
    shutil.move(first, moved)
    r = cli("sweep", moved / "s.toml", "--out", moved / "s.zarr", "--workers", "0")
    assert r.returncode == 0, r.stderr
    assert "already complete" in r.stderr


def test_a_damaged_chunk_is_found_and_computed_again(cli, tmp_path):
    study = tmp_path / "s.toml"
    study.write_text(SMALL.format(base="paper-hL0.10"))
    out = tmp_path / "s.zarr"
    assert cli("sweep", study, "--out", out, "--workers", "0", "--quiet",
               "--task-size", "2").returncode == 0  # fmt: skip
    clean = xr.open_zarr(out).load()
    chunk = out / "peak_tip_deflection" / "1.0"
    chunk.write_bytes(chunk.read_bytes()[:10])  # a truncated chunk, still marked done
    r = cli("sweep", study, "--out", out, "--workers", "0", "--task-size", "2")
    assert r.returncode == 0, r.stderr
    assert "1 chunks of" in r.stderr and "failed their checksums" in r.stderr
    again = xr.open_zarr(out).load()
    assert np.array_equal(again["peak_tip_deflection"].values, clean["peak_tip_deflection"].values)


def test_a_store_with_damaged_metadata_is_one_line_with_the_way_out(cli, tmp_path):
    study = tmp_path / "s.toml"
    study.write_text(SMALL.format(base="paper-hL0.10"))
    out = tmp_path / "s.zarr"
    assert cli("sweep", study, "--out", out, "--workers", "0", "--quiet").returncode == 0
    (out / ".zattrs").write_text("{ not json")
    r = cli("sweep", study, "--out", out, "--workers", "0", "--quiet")
    assert r.returncode == 2 and _one_line(r) and "--force starts afresh" in r.stderr


# ------------------------------------------------------------------ one writer, clean kills
def _slow_study(tmp_path: Path, rtol: float = 1e-6) -> Path:
    """120 torque-drive cases: a few seconds on two workers (at a tighter ``rtol``, longer:
    for a test that must catch the sweep running)."""
    study = tmp_path / "slow.toml"
    study.write_text(
        'base = "paper-hL0.10"\n[set]\n"model.drive" = "torque"\n[axes]\n'
        '"maneuver.duration" = { start = 0.02, stop = 0.3, num = 40, scale = "log" }\n'
        '"model.variant" = ["linear", "paper", "full"]\n[simulation]\nt_end = 0.5\n'
        f"rtol = {rtol!r}\n"
    )
    return study


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True,
                         text=True)  # fmt: skip
    return [int(p) for p in out.stdout.split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie is dead
    state = subprocess.run(["ps", "-o", "stat=", "-p", str(pid)], capture_output=True, text=True)
    return bool(state.stdout.strip()) and not state.stdout.strip().startswith("Z")


def _default_sigint() -> None:
    # as from a terminal: a test runner's worker may ignore SIGINT, and a child started
    # with SIGINT ignored keeps ignoring it (Python then installs no KeyboardInterrupt)
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(study: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "spinbeam", "sweep", str(study), "--out", str(out),
         "--task-size", "4", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_default_sigint,
    )  # fmt: skip


def _wait_for(condition, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.1)
    raise AssertionError("timed out")


@pytest.mark.slow
def test_a_second_writer_is_refused_naming_the_first(tmp_path):
    study = _slow_study(tmp_path)
    out = tmp_path / "s.zarr"
    first = _start(study, out, "--workers", "1")
    try:
        _wait_for(lambda: (out / ".spinbeam-done").is_dir())
        # another study, forced, on the same store: refused at once, the first unharmed
        other = tmp_path / "other.toml"
        other.write_text(SMALL.format(base="paper-hL0.05"))
        r = _sweep(other, out, "--force", "--workers", "0")
        assert r.returncode == 2 and _one_line(r)
        assert f"pid {first.pid} on {socket.gethostname()} is writing it" in r.stderr
    finally:
        _stdout, stderr = first.communicate(timeout=600)
    assert first.returncode == 0, stderr
    assert int(xr.open_zarr(out)["status"].size) == 120


@pytest.mark.slow
def test_kill_9_of_a_sweep_leaves_no_process_and_the_next_run_resumes(tmp_path):
    study = _slow_study(tmp_path)
    out = tmp_path / "s.zarr"
    run = _start(study, out, "--workers", "2")
    _wait_for(lambda: len(_children(run.pid)) >= 2)
    workers = _children(run.pid)
    time.sleep(2.0)
    os.kill(run.pid, signal.SIGKILL)  # the parent only: its workers must follow it
    run.communicate(timeout=30)
    _wait_for(lambda: not any(_alive(p) for p in workers), timeout=15.0)
    # the lock died with its holder: the next run takes the store and finishes it
    r = _sweep(study, out, "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert set(np.unique(xr.open_zarr(out)["status"].values)) <= {"ok", "diverged"}
    assert not list(tmp_path.glob(".s.zarr.*.tmp"))


@pytest.mark.slow
@pytest.mark.parametrize(
    "signum, code, line",
    [(signal.SIGINT, 130, "spinbeam: interrupted"), (signal.SIGTERM, 143, "spinbeam: terminated")],
)
def test_a_signal_to_the_whole_group_gives_one_line(tmp_path, signum, code, line):
    study = _slow_study(tmp_path, rtol=1e-9)  # still running when the signal comes
    out = tmp_path / "s.zarr"
    run = _start(study, out, "--workers", "2", "--quiet")
    _wait_for(lambda: len(_children(run.pid)) >= 2)
    workers = _children(run.pid)
    time.sleep(1.0)
    os.killpg(run.pid, signum)  # Ctrl-C or a service manager: every process of the group
    _stdout, stderr = run.communicate(timeout=60)
    assert run.returncode == code
    assert stderr.strip().splitlines() == [line], stderr
    _wait_for(lambda: not any(_alive(p) for p in workers), timeout=15.0)


# ------------------------------------------------------------------ schedulers
class _Fake(threading.Thread):
    """A TCP endpoint on the loopback address: 'http' answers like a web server, 'silent'
    accepts and never answers."""

    def __init__(self, kind: str) -> None:
        super().__init__(daemon=True)
        self.kind = kind
        self.server = socket.socket()
        self.server.bind(("127.0.0.1", 0))
        self.server.listen(8)
        self.port = self.server.getsockname()[1]
        self.held: list[socket.socket] = []

    def run(self) -> None:
        while True:
            try:
                conn, _ = self.server.accept()
            except OSError:
                return
            if self.kind == "http":
                try:
                    conn.recv(65536)
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n" * 64)
                except OSError:
                    pass
                conn.close()
            else:
                self.held.append(conn)


@pytest.mark.parametrize("address", ["bogus", "tcp://[zz", "tcp://", "tcp://host", "tcp://h:99999"])
def test_a_malformed_scheduler_address_is_one_line_and_no_store(cli, tmp_path, address):
    study = tmp_path / "s.toml"
    study.write_text(SMALL.format(base="paper-hL0.10"))
    r = cli("sweep", study, "--out", tmp_path / "s.zarr", "--scheduler", address)
    assert r.returncode == 2 and _one_line(r) and "--scheduler: expected" in r.stderr
    assert not (tmp_path / "s.zarr").exists()


@pytest.mark.parametrize("kind", ["http", "silent", "closed"])
def test_a_scheduler_that_is_not_one_fails_cleanly_before_the_store(cli, tmp_path, monkeypatch,
                                                                    kind):  # fmt: skip
    from spinbeam.studies import engine

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", 3.0)
    if kind == "closed":
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()  # nothing listens there
    else:
        fake = _Fake(kind)
        fake.start()
        port = fake.port
    study = tmp_path / "s.toml"
    study.write_text(SMALL.format(base="paper-hL0.10"))
    start = time.monotonic()
    r = cli("sweep", study, "--out", tmp_path / "s.zarr", "--scheduler", f"tcp://127.0.0.1:{port}")
    assert r.returncode == 2 and _one_line(r) and "--scheduler" in r.stderr, r.stderr
    assert time.monotonic() - start < 30.0
    assert not (tmp_path / "s.zarr").exists()


# ------------------------------------------------------------------ sizes
def test_workers_beyond_the_cores_need_oversubscribe(cli, tmp_path):
    from spinbeam.studies.engine import available_cores

    study = tmp_path / "s.toml"
    study.write_text(SMALL.format(base="paper-hL0.10"))
    many = str(available_cores() + 14)
    r = cli("sweep", study, "--out", tmp_path / "s.zarr", "--workers", many)
    assert r.returncode == 2 and _one_line(r) and "--oversubscribe" in r.stderr
    assert not (tmp_path / "s.zarr").exists()


@pytest.mark.parametrize("special", ["/dev/zero", "fifo", "big"])
def test_a_table_is_read_only_from_a_regular_file_of_bounded_size(cli, tmp_path, special):
    if special == "fifo":
        path = tmp_path / "pipe.csv"
        os.mkfifo(path)
    elif special == "big":
        path = tmp_path / "big.csv"
        with open(path, "w") as handle:
            handle.write("t,theta\n")
            handle.truncate(300 * 2**20)  # sparse: 300 MiB of nothing
    else:
        path = Path(special)
    config = tmp_path / "c.toml"
    config.write_text(f'preset = "paper-hL0.10"\n[maneuver]\nprofile = "table"\nfile = "{path}"\n')
    r = cli("simulate", "--config", config, "--out", tmp_path / "o.csv")
    assert r.returncode == 2 and _one_line(r) and "maneuver.file" in r.stderr, r.stderr


def test_the_map_obeys_the_case_limit(cli, tmp_path):
    r = cli("stiffening-map", "--preset", "paper-hL0.10", "--out", tmp_path / "m",
            "--rate-ratio", "0.01:1:1000", "--omega1-tc", "1:100:1000")  # fmt: skip
    assert r.returncode == 2 and _one_line(r) and "at most 1000000 cases" in r.stderr


def test_a_store_template_is_written_without_holding_the_cases(tmp_path):
    # 2000 cases × 5001 history samples: 80 MB of NaN that the old template built in memory;
    # the lazy template writes metadata only
    import tracemalloc

    from spinbeam.studies.store import StoreWriter
    from spinbeam.studies.study import load_study

    study = load_study(
        {"base": "paper-hL0.10", "axes": {"tip.mass": {"start": 0.1, "stop": 1.0, "num": 2000}},
         "output": {"histories": ["tip_deflection"]}}
    )  # fmt: skip
    writer = StoreWriter(tmp_path / "s.zarr", study, task_size=64, settings={})
    tracemalloc.start()
    with writer.lock():
        writer.open(force=False)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 20e6, peak
    ds = xr.open_zarr(tmp_path / "s.zarr")
    assert ds["tip_deflection"].shape == (2000, 5001)
    assert np.isnan(float(ds["tip_deflection"][5, 7])) and str(ds["status"].values[3]) == "pending"


# ------------------------------------------------------------------ results that mean what they say
def test_a_control_law_cannot_change_the_state_it_is_shown():
    def meddling(t, state):
        state.e[:] = 0.0  # would change the integration if the state were live
        return 0.0

    with pytest.raises(spinbeam.ConfigError) as error:
        spinbeam.run({"preset": "paper-hL0.10", "model": {"drive": "torque"},
                      "control": {"law": meddling}})  # fmt: skip
    assert "control.law" in str(error.value) and "read-only" in str(error.value)


def test_check_of_a_diverged_run_says_it_cannot_estimate_an_error():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", spinbeam.SpinbeamWarning)
        result = spinbeam.run({"preset": "spin-up", "model": {"variant": "softening"}})
    assert result.status == "diverged"
    report = spinbeam.check(result)
    assert all(np.isnan(v) for v in report.changes.values())
    assert "no error estimate for a run that diverged" in str(report)


def test_a_result_file_gives_data_only(tmp_path):
    # a crafted result whose stored case names a file: load_result reads no path from it
    import json

    result = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"t_end": 0.02}})
    path = result.save(tmp_path / "r.npz")
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["metadata"]))
    secret = tmp_path / "secret.csv"
    _table(secret)
    meta["case"]["maneuver"] = {"profile": "table", "file": str(secret), "quantity": "theta"}
    arrays["metadata"] = np.array(json.dumps(meta))
    np.savez(tmp_path / "crafted.npz", **arrays)
    back = spinbeam.load_result(tmp_path / "crafted.npz")
    assert back.case is None and any("names a file" in w for w in back.warnings)


def test_a_console_that_cannot_encode_still_gets_its_files_and_lines(tmp_path):
    env = {**os.environ, "PYTHONIOENCODING": "ascii"}
    r = subprocess.run(
        [sys.executable, "-m", "spinbeam", "modes", "--preset", "paper-hL0.10", "--spin-rate",
         "0,10", "--out", str(tmp_path / "m.csv")],
        capture_output=True, text=True, env=env, timeout=120,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "m.csv").is_file() and "\\u03a9 = 0 rad/s" in r.stdout
