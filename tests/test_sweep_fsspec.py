"""Sweep stores on fsspec filesystems: a URL instead of a local folder.

fsspec's in-memory filesystem (``memory://``) stands in for an object store: it has no
folders to rename and no file locks, like S3. The store on it must hold exactly what the
local store holds, resume, recompute a damaged chunk, recreate a store whose creation was cut
short, and refuse what is not a store, as a local one does.
"""

import uuid

import fsspec
import numpy as np
import pytest

import spinbeam
from spinbeam import ConfigError

xr = pytest.importorskip("xarray")
pytest.importorskip("zarr")

STUDY = {
    "base": "paper-hL0.10",
    "set": {"model.drive": "velocity", "model.terms": 6},
    "axes": {"maneuver.duration": [0.05, 0.1, 0.2], "model.variant": ["linear", "paper"]},
    "simulation": {"t_end": 0.25, "dt": 1e-3},
    "output": {"histories": ["tip_deflection"]},
}


@pytest.fixture
def url():
    """A fresh store URL on the in-memory filesystem, removed afterwards."""
    name = f"memory://spinbeam-tests/{uuid.uuid4().hex}/study.zarr"
    yield name
    fs, root = fsspec.core.url_to_fs(name)
    if fs.exists(root.rsplit("/", 1)[0]):
        fs.rm(root.rsplit("/", 1)[0], recursive=True)


def _data(result):
    ds = result.dataset
    return {name: np.asarray(ds[name].values) for name in ds.data_vars}


def _same(a, b):
    assert a.keys() == b.keys()
    for name in a:
        if a[name].dtype.kind == "f":
            assert np.array_equal(a[name], b[name], equal_nan=True), name
        else:
            assert [str(v) for v in a[name].ravel()] == [str(v) for v in b[name].ravel()], name


def test_a_store_on_an_fsspec_filesystem_holds_what_a_local_one_does(url, tmp_path):
    local = spinbeam.sweep(STUDY, tmp_path / "local.zarr", workers=0, task_size=2)
    remote = spinbeam.sweep(STUDY, url, workers=0, task_size=2)
    assert remote.path == url and remote.computed == 6 and remote.counts() == {"ok": 6}
    _same(_data(local), _data(remote))
    opened = spinbeam.open_sweep(url)
    _same(_data(local), _data(opened))
    assert opened.dataset.attrs["study_fingerprint"] == local.dataset.attrs["study_fingerprint"]
    fs, root = fsspec.core.url_to_fs(url)
    markers = [p.rsplit("/", 1)[-1] for p in fs.ls(f"{root}/.spinbeam-done", detail=False)]
    assert sorted(markers) == [".created", "c0_0", "c1_0", "c2_0"]
    assert not list(tmp_path.glob(".local.zarr.*.tmp"))  # nothing left beside the local one


def test_it_resumes_and_recomputes_a_damaged_chunk(url):
    first = spinbeam.sweep(STUDY, url, workers=0, task_size=2)
    again = spinbeam.sweep(STUDY, url, workers=0, task_size=2)
    assert again.computed == 0
    fs, root = fsspec.core.url_to_fs(url)
    fs.pipe_file(f"{root}/peak_tip_deflection/1.0", b"not a chunk")  # a damaged object
    repaired = spinbeam.sweep(STUDY, url, workers=0, task_size=2, quiet=True)
    assert repaired.computed == 2  # that chunk's two cases, and only those
    _same(_data(first), _data(repaired))


def test_a_store_whose_creation_was_cut_short_is_created_again(url):
    spinbeam.sweep(STUDY, url, workers=0, task_size=2)
    fs, root = fsspec.core.url_to_fs(url)
    fs.rm(f"{root}/.spinbeam-done", recursive=True)  # as if killed before the last write
    again = spinbeam.sweep(STUDY, url, workers=0, task_size=2)
    assert again.computed == 6 and again.counts() == {"ok": 6}


def test_what_is_not_a_store_is_refused_and_left_alone(url):
    fs, root = fsspec.core.url_to_fs(url)
    fs.pipe_file(f"{root}/notes.txt", b"mine")
    with pytest.raises(ConfigError, match=r"^--out: expected a new path or a sweep store"):
        spinbeam.sweep(STUDY, url, workers=0, force=True)
    assert fs.cat_file(f"{root}/notes.txt") == b"mine"
    with pytest.raises(ConfigError, match=r"^path: expected a sweep store"):
        spinbeam.open_sweep(url)


def test_a_netcdf_copy_is_a_local_file(url):
    with pytest.raises(ConfigError, match=r"^netcdf: expected a local path"):
        spinbeam.sweep(STUDY, url, workers=0, netcdf="memory://x/s.nc")
    fs, root = fsspec.core.url_to_fs(url)
    assert not fs.exists(root)  # refused before the store was made


def test_a_file_url_is_the_local_path(tmp_path):
    store = tmp_path / "s.zarr"
    result = spinbeam.sweep(STUDY, f"file://{store}", workers=0, task_size=6)
    assert (store / ".zattrs").is_file() and result.counts() == {"ok": 6}
    assert spinbeam.open_sweep(store).dataset["status"].size == 6


def test_spinbeam_sweep_writes_to_a_url(url, tmp_path, cli):
    study = tmp_path / "study.toml"
    study.write_text(
        'base = "paper-hL0.10"\n[set]\n"model.terms" = 6\n[axes]\n'
        '"model.variant" = ["linear", "paper"]\n[simulation]\nt_end = 0.2\ndt = 1e-3\n'
    )
    r = cli("sweep", study, "--out", url, "--workers", "0", "--quiet")
    assert r.returncode == 0, r.stderr
    assert spinbeam.open_sweep(url).counts() == {"ok": 2}
    r = cli("sweep", study, "--out", "nosuchprotocol://bucket/s.zarr", "--workers", "0")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "--out: expected a store path or an fsspec URL whose filesystem is installed" in r.stderr
    r = cli("sweep", study, "--out", url.replace(".zarr", ".nc"), "--workers", "0")
    assert r.returncode == 2 and "--out: expected a store path ending in .zarr" in r.stderr
    # the other outputs are local files: a URL is refused, not made a local 's3:/…' folder
    for args in (
        ["sweep", study, "--out", tmp_path / "s.zarr", "--netcdf", "memory://x/s.nc"],
        ["simulate", "--preset", "paper-hL0.10", "--out", "s3://bucket/run.csv"],
    ):
        r = cli(*args)
        assert r.returncode == 2 and "expected a local path" in r.stderr, r.stderr
    assert not (tmp_path / "s.zarr").exists() and not (tmp_path / "s3:").exists()


def test_one_writer_per_url_on_this_machine(url, tmp_path, monkeypatch):
    from spinbeam.studies.store import StoreWriter
    from spinbeam.studies.study import load_study

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    study = load_study(STUDY)
    first = StoreWriter(url, study, task_size=2, settings={})
    second = StoreWriter(url, study, task_size=2, settings={})
    assert first.lock_path == second.lock_path
    assert first.lock_path.parent == tmp_path / "cache" / "spinbeam" / "locks"
    with first.lock():
        with pytest.raises(ConfigError, match=r"^--out: expected a store no other sweep"):
            with second.lock():
                pass
    with second.lock():  # released with the first
        pass
