"""The sweep store: an xarray Dataset in a Zarr store, written chunk by chunk.

Layout: one dimension per axis, named exactly as its dotted key, with the axis values as
coordinates; data variables for every summary quantity (``units`` attributes, CF style),
``status`` and ``message`` (strings), and each stored history with a ``t`` dimension.
Dataset attributes record the spinbeam version, the study's text and fingerprint, the solver
settings, and the start and end times.

**Resuming.** The store is created whole (every value NaN, every status ``pending``) before
any case runs. Each task covers exactly one Zarr chunk of every variable, so tasks never share
a chunk; when its region has been written, an empty marker file named after the chunk is
moved into ``STORE/.spinbeam-done/`` by an atomic rename. A task killed at any moment leaves
no marker and is computed again; a marker is only ever present for a region written whole.
"""

from __future__ import annotations

import datetime as _dt
import itertools
import json
import os
import shutil
import tempfile
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.batch import SUMMARY_UNITS
from spinbeam.errors import ConfigError
from spinbeam.signals import SIGNALS
from spinbeam.studies.study import Study
from spinbeam.version import __version__

__all__ = ["Chunk", "StoreWriter", "chunks_of", "to_netcdf", "units_of_key"]

DONE = ".spinbeam-done"


@dataclass(frozen=True)
class Chunk:
    """A hyper-rectangle of the study grid: ``start`` and ``stop`` per axis."""

    start: tuple[int, ...]
    stop: tuple[int, ...]

    @property
    def name(self) -> str:
        return "c" + "_".join(str(s) for s in self.start) if self.start else "c"

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(b - a for a, b in zip(self.start, self.stop, strict=True))

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.shape else 1

    def indices(self) -> list[tuple[int, ...]]:
        return list(
            itertools.product(*(range(a, b) for a, b in zip(self.start, self.stop, strict=True)))
        )


def chunk_shape(shape: tuple[int, ...], target: int) -> tuple[int, ...]:
    """Chunks of about ``target`` cases: trailing axes whole, the next one split."""
    out = [1] * len(shape)
    size = 1
    for axis in range(len(shape) - 1, -1, -1):
        n = shape[axis]
        if size * n <= target:
            out[axis] = n
            size *= n
        else:
            out[axis] = max(1, target // size)
            break
    return tuple(out)


def chunks_of(shape: tuple[int, ...], target: int) -> list[Chunk]:
    """The chunks covering ``shape``, in C order."""
    if not shape:
        return [Chunk((), ())]
    step = chunk_shape(shape, target)
    starts = itertools.product(*(range(0, n, c) for n, c in zip(shape, step, strict=True)))
    return [
        Chunk(tuple(s), tuple(min(a + c, n) for a, c, n in zip(s, step, shape, strict=True)))
        for s in starts
    ]


def units_of_key(study: Study, key: str) -> str:
    p = study._keys.get(key)
    return p.unit if p is not None and p.unit else ""


@contextmanager
def _quiet_zarr() -> Iterator[None]:
    """zarr notes that the marker folder is not part of the hierarchy: it is not meant to be."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*not recognized as a component of a Zarr")
        yield


class StoreWriter:
    """Create, resume and fill the Zarr store of a study."""

    def __init__(self, path: str | Path, study: Study, *, task_size: int, settings: dict[str, Any]):
        self.path = Path(path)
        self.study = study
        self.task_size = task_size
        self.settings = settings
        self.chunks = chunks_of(study.shape, task_size)
        self.t: NDArray[np.float64] | None = None
        self._group: Any = None  # the open zarr group, once written to
        if study.histories:
            self.t = study.base_case().simulation.output_times()

    # ------------------------------------------------------------------ layout
    def _template(self) -> Any:
        import xarray as xr  # optional

        study = self.study
        dims = tuple(study.axes)
        shape = study.shape
        coords: dict[str, Any] = {}
        for name, values in study.axes.items():
            array = np.array(values, dtype=object if isinstance(values[0], str) else None)
            coords[name] = xr.Variable((name,), array, attrs=self._coord_attrs(name))
        data: dict[str, Any] = {}
        for name, unit in SUMMARY_UNITS.items():
            data[name] = xr.Variable(dims, np.full(shape, np.nan), attrs={"units": unit})
        data["status"] = xr.Variable(dims, np.full(shape, "pending", dtype=object))
        data["message"] = xr.Variable(dims, np.full(shape, "", dtype=object))
        if self.t is not None:
            coords["t"] = xr.Variable(("t",), self.t, attrs={"units": "s", "long_name": "time"})
            for name in study.histories:
                sig = SIGNALS[name]
                data[name] = xr.Variable(
                    (*dims, "t"),
                    np.full((*shape, self.t.size), np.nan),
                    attrs={"units": sig.unit, "long_name": sig.label},
                )
        attrs = {
            "Conventions": "CF-1.8",
            "title": "spinbeam parameter study",
            "spinbeam_version": __version__,
            "study": study.text,
            "study_fingerprint": study.fingerprint,
            "solver": json.dumps(self.settings, sort_keys=True),
            "start_time": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "end_time": "",
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def _coord_attrs(self, name: str) -> dict[str, str]:
        unit = units_of_key(self.study, name)
        return {"units": unit} if unit else {}

    def _encoding(self) -> dict[str, Any]:
        step = next(c.shape for c in self.chunks[:1]) if self.chunks and self.study.axes else ()
        enc: dict[str, Any] = {}
        for name in (*SUMMARY_UNITS, "status", "message"):
            enc[name] = {"chunks": step} if step else {}
        if self.t is not None:
            for name in self.study.histories:
                enc[name] = {"chunks": (*step, self.t.size)} if step else {}
        return enc

    # ------------------------------------------------------------------ lifecycle
    def open(self, force: bool) -> list[Chunk]:
        """Create the store, or resume it; the chunks still to compute."""
        if self.path.exists():
            is_store = (self.path / ".zattrs").is_file() and (self.path / DONE).is_dir()
            empty = self.path.is_dir() and not any(self.path.iterdir())
            if not is_store and not empty:
                raise ConfigError(
                    "--out",
                    "a new path or a sweep store (it exists and is not one)",
                    str(self.path),
                )
            if is_store and not force:
                attrs = self._existing_attrs()
                if attrs.get("study_fingerprint") != self.study.fingerprint:
                    raise ConfigError(
                        "--out",
                        "a store of this study (it holds another study; use --force to start "
                        "afresh)",
                        str(self.path),
                    )
                done = self.done()
                return [c for c in self.chunks if c.name not in done]
            shutil.rmtree(self.path)
        tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.", dir=self.path.parent))
        try:
            self._template().to_zarr(
                tmp, mode="w", encoding=self._encoding(), zarr_format=2, consolidated=True
            )
            (tmp / DONE).mkdir()
            os.replace(tmp, self.path)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return list(self.chunks)

    def _existing_attrs(self) -> dict[str, Any]:
        path = self.path / ".zattrs"
        try:
            return dict(json.loads(path.read_text(encoding="utf-8")))
        except (OSError, ValueError):
            raise ConfigError(
                "--out", "a new path or a sweep store (it exists and is not one)", str(self.path)
            ) from None

    def done(self) -> set[str]:
        folder = self.path / DONE
        return {p.name for p in folder.iterdir()} if folder.is_dir() else set()

    def write(self, chunk: Chunk, arrays: dict[str, Any]) -> None:
        """Write one chunk's region, then mark it done (atomically).

        The region is exactly one Zarr chunk of every variable, so the write replaces whole
        chunk files and no two tasks ever touch the same file; zarr's array API does it
        without xarray's per-call encoding work (a third of the time).
        """
        import zarr  # optional

        if self._group is None:
            with _quiet_zarr():
                self._group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
        region = tuple(slice(a, b) for a, b in zip(chunk.start, chunk.stop, strict=True))
        with _quiet_zarr():
            for name, array in arrays.items():
                self._group[name][region] = array
        marker = self.path / DONE / f".{chunk.name}.tmp"
        marker.write_text("")
        os.replace(marker, self.path / DONE / chunk.name)

    def finish(self) -> None:
        """Record the end time (once every chunk is done)."""
        import zarr  # optional

        with _quiet_zarr():
            group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
            group.attrs["end_time"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
            zarr.consolidate_metadata(str(self.path))


def to_netcdf(dataset: Any, path: str | Path) -> None:
    """Write ``dataset`` as netCDF-4 (h5netcdf engine). Text held as Python objects (the
    statuses, messages and string axes) is written as NumPy Unicode: xarray 2025.1 to 2025.3
    (within the ``sweep`` extra's bounds) refuse object text for netCDF."""
    out = dataset.copy()
    for name in list(out.variables):
        if out.variables[name].dtype == object:
            out[name] = out.variables[name].astype(str)
    out.to_netcdf(path, engine="h5netcdf")


def empty_arrays(study: Study, chunk: Chunk, steps: int | None) -> dict[str, Any]:
    shape = chunk.shape
    out: dict[str, Any] = {name: np.full(shape, np.nan) for name in SUMMARY_UNITS}
    out["status"] = np.full(shape, "", dtype=object)
    out["message"] = np.full(shape, "", dtype=object)
    if steps is not None:
        for name in study.histories:
            out[name] = np.full((*shape, steps), np.nan)
    return out


def fill(
    arrays: dict[str, Any], local: tuple[int, ...], outcome: Any, histories: Sequence[str]
) -> None:
    for name in SUMMARY_UNITS:
        arrays[name][local] = outcome.values.get(name, np.nan)
    arrays["status"][local] = outcome.status
    arrays["message"][local] = outcome.message
    for name in histories:
        series = outcome.histories.get(name)
        if series is not None:
            arrays[name][local] = series
