"""Parameter studies: :func:`sweep` over the axes of a study, results in a Zarr store.

.. code-block:: python

    import spinbeam
    result = spinbeam.sweep("study.toml", out="study.zarr")     # or a dict of the same form
    result.dataset                                            # an xarray.Dataset
    result.to_dataframe()                                     # one row per case
    result.plot(x="maneuver.duration", var="peak_tip_deflection")
    again = spinbeam.open_sweep("study.zarr")

A study is read by :func:`spinbeam.studies.study.load_study`; its cases run in chunks
(:mod:`.engine`) and are written chunk by chunk (:mod:`.store`), so a study that is stopped,
even by SIGKILL, resumes where it left off when run again with the same arguments. Needs the
``sweep`` extra (xarray, zarr, dask.distributed, h5netcdf, tqdm); ``docs/sweeps.md`` shows
how to run a study on a cluster.
"""

from __future__ import annotations

import importlib.util
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spinbeam.core.errors import ConfigError
from spinbeam.core.progress import Progress
from spinbeam.outputs.io import atomic_write, check_output
from spinbeam.outputs.plotting import new_axes
from spinbeam.outputs.summary import SUMMARY_UNITS
from spinbeam.solvers import kernel
from spinbeam.studies.engine import Engine, check_scheduler, check_workers, run_tasks
from spinbeam.studies.location import FsspecLocation, location, store_path
from spinbeam.studies.store import StoreWriter, to_netcdf
from spinbeam.studies.study import MAX_CASES, Study, load_study

if TYPE_CHECKING:
    import matplotlib.axes
    import pandas
    import xarray

__all__ = ["SweepResult", "load_study", "open_sweep", "study_inputs", "sweep"]

ProgressCallback = Callable[[int, int], None]
_EXTRA = ("xarray", "zarr", "dask", "distributed", "h5netcdf", "tqdm")


def _require(*modules: str) -> None:
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if missing:
        raise ConfigError(
            "sweep",
            "the 'sweep' extra (" + ", ".join(missing) + " missing): pip install 'spinbeam[sweep]'",
        )


@dataclass
class SweepResult:
    """A finished study: the xarray Dataset and what this run did.

    Parameters
    ----------
    dataset
        The Dataset (lazily read from the store): one dimension per axis, named as its
        dotted key.
    computed
        Cases computed by this call (0 when opened with :func:`open_sweep`).
    seconds
        Wall time of this call.
    path
        The store it was read from: a local path, or the URL of a store on another fsspec
        filesystem (``None`` for a study held in memory).
    notes
        What the run noticed (cases refused, chunks recomputed, ...), one line each.
    """

    dataset: xarray.Dataset
    computed: int = 0
    seconds: float = 0.0
    path: Path | str | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def axes(self) -> list[str]:
        """The study's axes (dotted keys), in the Dataset's dimension order."""
        return [str(d) for d in self.dataset["status"].dims]

    def counts(self) -> dict[str, int]:
        """Number of cases per status."""
        statuses = [str(v) for v in np.asarray(self.dataset["status"].values).ravel()]
        values, counts = np.unique(np.array(statuses, dtype=object), return_counts=True)
        return {str(v): int(c) for v, c in zip(values, counts, strict=True)}

    def to_dataframe(self) -> pandas.DataFrame:
        """One row per case: the axis values, every summary quantity, status and message."""
        names = [*SUMMARY_UNITS, "status", "message"]
        frame = self.dataset[names].to_dataframe().reset_index()
        frame.attrs["units"] = {n: self.dataset[n].attrs.get("units", "") for n in SUMMARY_UNITS}
        return frame

    def failed(self) -> pandas.DataFrame:
        """The rows of :meth:`to_dataframe` whose status is not ``ok``."""
        frame = self.to_dataframe()
        return frame[frame["status"] != "ok"].reset_index(drop=True)

    def plot(
        self,
        x: str | None = None,
        y: str | None = None,
        var: str = "peak_tip_deflection",
        ax: matplotlib.axes.Axes | None = None,
        **select: Any,
    ) -> matplotlib.axes.Axes:
        """A line against axis ``x`` (one axis left) or a heat map over ``x`` and ``y`` (two).

        The other axes must be fixed by ``select`` (``**{"model.variant": "paper"}``) unless
        they have one value. Returns the axes.

        Parameters
        ----------
        x, y
            The axes to plot over (default: the study's, in order).
        var
            A summary value (:data:`spinbeam.outputs.summary.SUMMARIES`).
        ax
            Axes to draw on (default: a new figure's).
        **select
            A value for each other axis, by its dotted key.
        """
        if var not in SUMMARY_UNITS or var not in self.dataset:
            raise ConfigError("var", "one of " + ", ".join(SUMMARY_UNITS), var)
        data = self.dataset[var]
        for name, value in select.items():
            if name not in data.dims:
                raise ConfigError(name, "an axis of the study: " + ", ".join(self.axes))
            try:
                data = data.sel({name: value})
            except (KeyError, TypeError, ValueError):
                values = ", ".join(str(v) for v in self.dataset[name].values.tolist())
                raise ConfigError(name, f"one of the axis's values ({values})", value) from None
        left = [str(d) for d in data.dims if data.sizes[d] > 1]
        x = x or (left[0] if left else None)
        if x is None or x not in data.dims:
            raise ConfigError("x", "an axis of the study: " + ", ".join(map(str, data.dims)), x)
        if y is not None and (y not in data.dims or y == x):
            raise ConfigError(
                "y", "an axis of the study other than x: " + ", ".join(map(str, data.dims)), y
            )
        others = [d for d in left if d not in (x, y)]
        if others:
            raise ConfigError(
                others[0], "a value chosen with plot(..., **{axis: value}) (or a y axis)"
            )
        ax = new_axes(ax)
        unit = data.attrs.get("units", "")
        label = f"{var} ({unit})" if unit else var
        if y is None:
            series = data.squeeze(drop=True)
            xs, xlabels = _positions(series[x].values)
            ax.plot(xs, np.asarray(series.values, dtype=float), "o-", ms=3)
            ax.set_xlabel(x)
            ax.set_ylabel(label)
            _scale(ax, "x", xs, xlabels)
        else:
            grid = data.squeeze(drop=True).transpose(y, x)
            xs, xlabels = _positions(grid[x].values)
            ys, ylabels = _positions(grid[y].values)
            mesh = ax.pcolormesh(xs, ys, np.asarray(grid.values, dtype=float), shading="nearest")
            ax.figure.colorbar(mesh, ax=ax, label=label)
            ax.set_xlabel(x)
            ax.set_ylabel(y)
            _scale(ax, "x", xs, xlabels)
            _scale(ax, "y", ys, ylabels)
        return ax

    def _repr_html_(self) -> str:
        return self.dataset._repr_html_()

    def __repr__(self) -> str:
        counts = ", ".join(f"{k} {v}" for k, v in sorted(self.counts().items()))
        shape = " × ".join(f"{d} ({self.dataset.sizes[d]})" for d in self.axes) or "one case"
        return f"<SweepResult {shape}: {counts}>"


def _positions(values: np.ndarray) -> tuple[np.ndarray, list[str] | None]:
    """Where an axis's values go on a plot: the numbers themselves, or for a string (or
    boolean) axis 0, 1, 2, ... with the values as tick labels."""
    if values.dtype.kind in "iuf":
        return np.asarray(values, dtype=float), None
    return np.arange(values.size, dtype=float), [str(v) for v in values.tolist()]


def _scale(ax: Any, which: str, values: np.ndarray, labels: list[str] | None) -> None:
    """Label the ticks of a string axis; log scale for a log-spaced numeric one."""
    if labels is not None:
        getattr(ax, f"set_{which}ticks")(values, labels)
    elif _log_spaced(values):
        getattr(ax, f"set_{which}scale")("log")


def _log_spaced(values: np.ndarray) -> bool:
    if values.size < 3 or np.any(values <= 0):
        return False
    ratios = values[1:] / values[:-1]
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6) and ratios[0] > 1.5)


def study_inputs(
    source: str | Path | Mapping[str, Any] | Study, *, max_cases: int = MAX_CASES
) -> list[tuple[str, Path]]:
    """The files a study reads (its base file, tables, path values), as (what, path): the
    inputs no output of its sweep may replace (see :func:`spinbeam.outputs.io.check_clashes`).

    Parameters
    ----------
    source
        A study file (path) or a dict of the same structure.
    max_cases
        The largest study accepted.
    """
    study = source if isinstance(source, Study) else load_study(source, max_cases=max_cases)
    return study.input_files()


def sweep(
    study: str | Path | Mapping[str, Any] | Study | None = None,
    out: str | Path | None = None,
    *,
    base: str | Path | Mapping[str, Any] | None = None,
    axes: Mapping[str, Any] | None = None,
    fixed: Mapping[str, Any] | None = None,
    simulation: Mapping[str, Any] | None = None,
    histories: list[str] | tuple[str, ...] = (),
    design: Mapping[str, Any] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    netcdf: str | Path | None = None,
    task_size: int = 64,
    max_cases: int = MAX_CASES,
    progress: ProgressCallback | None = None,
    quiet: bool = True,
    oversubscribe: bool = False,
) -> SweepResult:
    """Run a parameter study and return its results.

    Parameters
    ----------
    study
        A study file (path), a dict of the same structure, or a :class:`Study`.
    out
        The Zarr store to write (created, or resumed if it holds this study): a local path,
        or a URL on any fsspec filesystem (``s3://bucket/study.zarr``; its package, e.g.
        s3fs, installed; :mod:`spinbeam.studies.location`). ``None``: a temporary store,
        loaded into memory and removed.
    base, axes, fixed, simulation, histories, design
        Instead of ``study``: its parts as arguments (``base`` a preset name, a config file
        or a config dict; ``fixed`` is the ``[set]`` table, ``histories`` the ``[output]``
        one, ``design`` the ``[design]`` one: every case's maneuver designed for it, see
        :class:`~spinbeam.analyses.design.DesignSettings`).
    workers
        Worker processes (default: every core available; 0 runs in this process; more than
        the cores only with ``oversubscribe=True``).
    scheduler
        ``"local"`` (a dask LocalCluster on 127.0.0.1) or the address of a dask scheduler.
    force
        Start afresh even if ``out`` holds results (of this or another study).
    netcdf
        Also write a netCDF copy (h5netcdf engine).
    task_size
        Cases per task (and per Zarr chunk).
    max_cases
        The largest study accepted (default :data:`~spinbeam.studies.study.MAX_CASES`).
    progress
        ``progress(done, total)`` after every task.
    quiet
        No progress output (the command line sets it from ``--quiet``).
    oversubscribe
        Allow more workers than the cores available.

    Examples
    --------
    >>> import spinbeam
    >>> result = spinbeam.sweep(base="paper-hL0.10", axes={"model.variant": ["linear", "paper"]},
    ...                         simulation={"dt": 1e-3}, workers=0)
    >>> result.counts(), sorted(result.dataset["model.variant"].values.tolist())
    ({'ok': 2}, ['linear', 'paper'])
    """
    if study is None:
        if base is None:
            raise ConfigError("study", "a study (a file, a dict or a Study) or base= and axes=")
        given = dict(base) if isinstance(base, Mapping) else str(base)
        parts: dict[str, Any] = {"base": given, "axes": dict(axes or {})}
        if fixed:
            parts["set"] = dict(fixed)
        if simulation:
            parts["simulation"] = dict(simulation)
        if histories:
            parts["output"] = {"histories": list(histories)}
        if design:
            parts["design"] = dict(design)
        study = parts
    elif any(x is not None for x in (base, axes, fixed, simulation, design)):
        raise ConfigError("base", "either a study or its parts (base=, axes=, ...), not both")
    _require("xarray", "zarr")
    if scheduler is not None:
        _require("dask", "distributed")
        check_scheduler(scheduler)
    for name, flag in (("force", force), ("quiet", quiet), ("oversubscribe", oversubscribe)):
        if not isinstance(flag, bool):
            raise ConfigError(name, "True or False", flag)
    if progress is not None and not callable(progress):
        raise ConfigError("progress", "a function progress(done, total), or None", progress)
    if isinstance(task_size, bool) or not isinstance(task_size, int) or task_size < 1:
        raise ConfigError("task_size", "a whole number of cases of at least 1", task_size)
    workers = check_workers(workers, oversubscribe=oversubscribe)
    if netcdf is not None:  # before any case runs
        check_output(netcdf, "netcdf")
    parsed = study if isinstance(study, Study) else load_study(study, max_cases=max_cases)
    start = time.perf_counter()
    temporary = out is None
    if temporary:
        scratch = Path(tempfile.mkdtemp(prefix="spinbeam-sweep-"))
        path: Path | str = scratch / "study.zarr"
    else:
        path = store_path(out)  # type: ignore[arg-type]
    options = parsed.base_case().simulation
    settings = {
        "method": options.method,
        "rtol": options.rtol,
        "compiled": kernel.available(),
        "task_size": task_size,
    }
    writer = StoreWriter(path, parsed, task_size=task_size, settings=settings)
    computed = 0
    # the engine first (a scheduler that does not answer leaves nothing behind), then the
    # store, under its lock
    with Engine(workers, scheduler) as engine, writer.lock():
        fresh = force or not writer.exists()  # a store this call creates (or starts afresh)
        todo = writer.open(force=force)
        total = parsed.size
        already = total - sum(c.size for c in todo)
        if not quiet and progress is None:
            if writer.damaged:
                print(
                    f"spinbeam sweep: {writer.damaged} chunks of {path} failed their checksums "
                    "and are computed again",
                    file=sys.stderr,
                )
            if not todo:
                print(
                    f"spinbeam sweep: {path} is already complete ({total} cases)", file=sys.stderr
                )
        reporter = Progress(
            "spinbeam sweep", total, already=already, quiet=quiet, callback=progress
        )

        def done(chunk: Any, result: dict[str, Any]) -> None:
            nonlocal computed
            writer.write(chunk, result["arrays"])
            computed += int(result["computed"])
            reporter.update(chunk.size)

        try:
            run_tasks(parsed.payload(), todo, done, engine=engine)
        except BaseException:
            if fresh and computed == 0:  # nothing was computed: leave nothing behind
                writer.remove()
            raise
        finally:
            reporter.close()
        writer.finish()
    import xarray as xr  # optional

    dataset = xr.open_zarr(writer.place.zarr_path, consolidated=True)
    if netcdf is not None:  # streamed from the store, chunk by chunk
        _require("h5netcdf")
        atomic_write(Path(netcdf), lambda tmp: to_netcdf(dataset, tmp))
    if temporary:
        dataset = dataset.load()
        shutil.rmtree(scratch, ignore_errors=True)
    return SweepResult(
        dataset=dataset,
        computed=computed,
        seconds=time.perf_counter() - start,
        path=None if temporary else path,
    )


def open_sweep(path: str | Path) -> SweepResult:
    """Open the store of a study written by :func:`sweep`.

    Parameters
    ----------
    path
        The Zarr store: a local folder, or a URL on an fsspec filesystem.

    Returns
    -------
    SweepResult
        Its dataset (lazy), counts and failures."""
    _require("xarray", "zarr")
    import xarray as xr  # optional

    place = location(path)
    if not place.exists(".zattrs"):
        raise ConfigError("path", "a sweep store written by spinbeam.sweep", str(path))
    store = path if isinstance(place, FsspecLocation) else Path(place.zarr_path)
    return SweepResult(dataset=xr.open_zarr(place.zarr_path, consolidated=True), path=store)
