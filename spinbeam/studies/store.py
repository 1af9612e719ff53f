"""The sweep store: an xarray Dataset in a Zarr store, written chunk by chunk.

Layout: one dimension per axis, named exactly as its dotted key, with the axis values as
coordinates; data variables for every summary quantity (``units`` attributes, CF style),
``status`` and ``message`` (strings), and each stored history with a ``t`` dimension.
Dataset attributes record the spinbeam version, the study's text and fingerprint, the solver
settings, and the start and end times.

**Resuming.** The store is created before any case runs: its metadata, coordinates and
statuses (``pending``) are written, the numbers are left to the fill value (NaN), so that its
size in memory does not grow with the cases or the histories. Each task covers exactly one
Zarr chunk of every variable, so tasks never share a chunk; when its region has been written,
a marker named after the chunk, holding the SHA-256 of every file of that chunk, is moved
into ``STORE/.spinbeam-done/`` by an atomic rename. A task killed at any moment leaves no
marker and is computed again; a marker is only ever present for a region written whole, and
a chunk whose files no longer match their marker (a damaged disk, a file replaced) is
computed again too.

**One writer.** Every run that writes a store holds an exclusive lock on ``.STORE.lock`` beside
it (a POSIX record lock of the process, released when it ends however it ends, and not held
by the workers it forks); a second writer is refused at once, naming the first (its pid and
host). Under the lock, temporary folders a
killed run left beside the store are removed.

**Which study.** The store records the study's content fingerprint and resolved content
(:meth:`spinbeam.studies.study.Study.content`: the base case with its tables' data, the fixed
keys, the axes, the histories, the model's version): a resumed run of a study whose content
differs is refused with what changed; the same study moved to another folder with its store
resumes.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import itertools
import json
import os
import socket
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError, printable
from spinbeam.core.signals import SIGNALS
from spinbeam.core.version import MODEL_VERSION, __version__
from spinbeam.outputs.summary import SUMMARY_UNITS
from spinbeam.studies.location import location
from spinbeam.studies.study import Study, describe_changes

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
        #: where the store lives (a local folder or an fsspec URL: :mod:`.location`)
        self.place = location(path)
        self.study = study
        self.task_size = task_size
        self.settings = settings
        self.chunks = chunks_of(study.shape, task_size)
        self.t: NDArray[np.float64] | None = None
        self._group: Any = None  # the open zarr group, once written to
        #: chunks found damaged when the store was resumed (computed again)
        self.damaged = 0
        if study.histories:
            self.t = study.base_case().simulation.output_times()

    # ------------------------------------------------------------------ layout
    def _template(self) -> Any:
        """The store's dataset before any case: the numbers as lazy NaN arrays (dask), so
        that writing it writes their metadata only, whatever the study's size."""
        import dask.array as da  # optional
        import xarray as xr  # optional

        study = self.study
        dims = tuple(study.axes)
        shape = study.shape
        step = self._step()
        coords: dict[str, Any] = {}
        for name, values in study.axes.items():
            array = np.array(values, dtype=object if isinstance(values[0], str) else None)
            coords[name] = xr.Variable((name,), array, attrs=self._coord_attrs(name))
        data: dict[str, Any] = {}
        for name, unit in SUMMARY_UNITS.items():
            lazy = da.full(shape, np.nan, chunks=step or -1)
            data[name] = xr.Variable(dims, lazy, attrs={"units": unit})
        data["status"] = xr.Variable(dims, np.full(shape, "pending", dtype=object))
        data["message"] = xr.Variable(dims, np.full(shape, "", dtype=object))
        if self.t is not None:
            coords["t"] = xr.Variable(("t",), self.t, attrs={"units": "s", "long_name": "time"})
            for name in study.histories:
                sig = SIGNALS[name]
                lazy = da.full((*shape, self.t.size), np.nan, chunks=(*step, self.t.size))
                data[name] = xr.Variable(
                    (*dims, "t"), lazy, attrs={"units": sig.unit, "long_name": sig.label}
                )
        attrs = {
            "Conventions": "CF-1.8",
            "title": "spinbeam parameter study",
            "spinbeam_version": __version__,
            "model_version": MODEL_VERSION,
            "study": study.text,
            "study_fingerprint": study.fingerprint,
            "study_content": json.dumps(study.content(), sort_keys=True, default=str),
            "solver": json.dumps(self.settings, sort_keys=True),
            "start_time": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "end_time": "",
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def _step(self) -> tuple[int, ...]:
        return next(c.shape for c in self.chunks[:1]) if self.chunks and self.study.axes else ()

    def _coord_attrs(self, name: str) -> dict[str, str]:
        unit = units_of_key(self.study, name)
        return {"units": unit} if unit else {}

    def _encoding(self) -> dict[str, Any]:
        step = self._step()
        enc: dict[str, Any] = {}
        for name in (*SUMMARY_UNITS, "status", "message"):
            enc[name] = {"chunks": step} if step else {}
        if self.t is not None:
            for name in self.study.histories:
                enc[name] = {"chunks": (*step, self.t.size)} if step else {}
        return enc

    # ------------------------------------------------------------------ lifecycle
    @property
    def lock_path(self) -> Path:
        """The lock file: beside a local store (not inside: ``--force`` replaces the store),
        in the user's cache folder for a URL (:mod:`.location`)."""
        return self.place.lock_file()

    def exists(self) -> bool:
        """Whether anything is at the store's path."""
        return self.place.exists()

    def remove(self) -> None:
        """Remove the store (a run that computed nothing leaves nothing behind)."""
        self.place.remove_all()

    @contextmanager
    def lock(self) -> Iterator[None]:
        """Hold the store's exclusive lock (see the module docstring); a ConfigError naming
        the writer that holds it."""
        key = str(self.lock_path.resolve())
        if key in _HELD:  # this process writes it already (a second fd would free the lock)
            raise ConfigError(
                "--out",
                f"a store no other sweep is writing (pid {os.getpid()}, this process, is "
                "writing it)",
                str(self.place),
            )
        handle = open(self.lock_path, "a+")  # held for the whole block
        try:
            if not _try_lock(handle):
                handle.seek(0)
                holder = printable(handle.read().strip() or "another process", 120)
                raise ConfigError(
                    "--out",
                    f"a store no other sweep is writing ({holder} is writing it; wait for it, "
                    "or stop it)",
                    str(self.place),
                )
            _HELD.add(key)
            try:
                handle.seek(0)
                handle.truncate()
                handle.write(f"pid {os.getpid()} on {socket.gethostname()}\n")
                handle.flush()
                self.place.remove_leftovers()
                yield
            finally:
                _HELD.discard(key)
        finally:
            handle.close()  # releases the lock

    def open(self, force: bool) -> list[Chunk]:
        """Create the store, or resume it; the chunks still to compute (hold :meth:`lock`)."""
        place = self.place
        if place.exists():
            metadata = place.exists(".zattrs")
            is_store = metadata and place.is_folder(DONE)
            # an object store whose creation was cut short: spinbeam's, with no chunk done
            unfinished = metadata and not is_store and self._is_ours()
            if not is_store and not unfinished and not place.is_empty_folder():
                raise ConfigError(
                    "--out",
                    "a new path or a sweep store (it exists and is not one; spinbeam replaces "
                    "only its own stores)",
                    str(place),
                )
            if is_store and not force:
                self._check_same_study(self._existing_attrs())
                return self._to_compute()
            place.remove_all()

        def write(target: str) -> None:
            with _quiet_zarr(), warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # object-dtype text encoding
                self._template().to_zarr(
                    target,
                    mode="w",
                    encoding=self._encoding(),
                    zarr_format=2,
                    consolidated=True,
                    compute=False,
                )

        place.create(write, DONE)
        return list(self.chunks)

    def _is_ours(self) -> bool:
        try:
            return self._existing_attrs().get("title") == "spinbeam parameter study"
        except ConfigError:
            return False

    def _check_same_study(self, attrs: dict[str, Any]) -> None:
        """Refuse to resume a store of another study, saying what changed."""
        stored_model = attrs.get("model_version")
        if stored_model is not None and stored_model != MODEL_VERSION:
            raise ConfigError(
                "--out",
                f"a store computed by this spinbeam model (it was made by model version "
                f"{stored_model}, this is {MODEL_VERSION}: its numbers may differ; --force "
                "starts afresh)",
                str(self.place),
            )
        if attrs.get("study_fingerprint") == self.study.fingerprint:
            return
        try:
            before = json.loads(attrs.get("study_content", "null"))
        except ValueError:
            before = None
        what = (
            describe_changes(before, self.study.content())
            if isinstance(before, dict)
            else "it holds another study"
        )
        raise ConfigError(
            "--out",
            f"a store of this study ({what}; --force starts afresh, or write another store)",
            str(self.place),
        )

    def _to_compute(self) -> list[Chunk]:
        """The chunks without a done marker, or whose files fail their marker's checksums
        (computed again; a note says how many)."""
        done = self.done()
        out, damaged = [], 0
        for chunk in self.chunks:
            marker = done.get(chunk.name)
            if marker is None:
                out.append(chunk)
            elif not self._intact(chunk, marker):
                self.place.remove(DONE, chunk.name)
                out.append(chunk)
                damaged += 1
        self.damaged = damaged
        return out

    def _existing_attrs(self) -> dict[str, Any]:
        try:
            return dict(json.loads(self.place.read_text(".zattrs")))
        except (OSError, ValueError, TypeError) as exc:
            raise ConfigError(
                "--out",
                "a readable sweep store (its metadata, .zattrs, is damaged: "
                f"{printable(exc, 80)}; --force starts afresh)",
                str(self.place),
            ) from None

    def done(self) -> dict[str, dict[str, str]]:
        """Chunk name → the checksums its done marker holds ({} for an old, empty one)."""
        out: dict[str, dict[str, str]] = {}
        for name in self.place.names(DONE):
            if name.startswith("."):
                continue  # a marker being written, or the store's CREATED
            try:
                text = self.place.read_text(DONE, name)
                out[name] = dict(json.loads(text)) if text.strip() else {}
            except (OSError, ValueError, TypeError):
                out[name] = {"": "unreadable"}
        return out

    def _chunk_files(self, chunk: Chunk) -> list[tuple[str, str]]:
        """The files of ``chunk`` in every variable, (variable, Zarr v2 key ``i.j.k``)."""
        step = self._step()
        index = [str(a // c) for a, c in zip(chunk.start, step, strict=True)]
        names = [*SUMMARY_UNITS, "status", "message"]
        files = [(n, ".".join(index) if index else "0") for n in names]
        for name in self.study.histories:
            files.append((name, ".".join([*index, "0"])))
        return files

    def _checksums(self, chunk: Chunk) -> dict[str, str]:
        out = {}
        for variable, key in self._chunk_files(chunk):
            try:
                digest = hashlib.sha256(self.place.read_bytes(variable, key)).hexdigest()
            except OSError:
                digest = "missing"
            out[f"{variable}/{key}"] = digest
        return out

    def _intact(self, chunk: Chunk, marker: dict[str, str]) -> bool:
        if not marker:  # a marker of an older spinbeam: no checksums to check
            return True
        return marker == self._checksums(chunk)

    def write(self, chunk: Chunk, arrays: dict[str, Any]) -> None:
        """Write one chunk's region, then mark it done (atomically).

        The region is exactly one Zarr chunk of every variable, so the write replaces whole
        chunk files and no two tasks ever touch the same file; zarr's array API does it
        without xarray's per-call encoding work (a third of the time).
        """
        import zarr  # optional

        if self._group is None:
            with _quiet_zarr():
                self._group = zarr.open_group(self.place.zarr_path, mode="r+", zarr_format=2)
        region = tuple(slice(a, b) for a, b in zip(chunk.start, chunk.stop, strict=True))
        with _quiet_zarr():
            for name, array in arrays.items():
                self._group[name][region] = array
        checksums = json.dumps(self._checksums(chunk), sort_keys=True)
        self.place.write_atomic(checksums, DONE, chunk.name)

    def finish(self) -> None:
        """Record the end time (once every chunk is done)."""
        import zarr  # optional

        with _quiet_zarr():
            group = zarr.open_group(self.place.zarr_path, mode="r+", zarr_format=2)
            group.attrs["end_time"] = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
            zarr.consolidate_metadata(self.place.zarr_path)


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


#: The lock files this process holds.
_HELD: set[str] = set()


def _try_lock(handle: Any) -> bool:
    """Take an exclusive, non-blocking OS lock on an open file (False if another holds it).

    A POSIX record lock (``lockf``): it belongs to this process, so the workers it forks do
    not hold it after it dies, and the system releases it when the process ends however it
    ends."""
    try:
        import fcntl  # optional (POSIX)
    except ImportError:  # pragma: no cover - Windows
        import msvcrt  # optional (Windows)

        try:
            msvcrt.locking(handle.fileno(), msvcrt.LK_NBLCK, 1)  # type: ignore[attr-defined]
        except OSError:
            return False
        return True
    try:
        fcntl.lockf(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        return False
    return True
