"""Execution engines: where the tasks of a study run.

A task is one chunk of the study grid. It builds its cases, runs them with
:func:`spinbeam.batch.run_batch` and returns plain arrays; the process that owns the store
writes them. Engines differ only in where tasks run:

* ``local`` (default): a pool of worker processes on this machine (``workers``);
* ``dask``: a dask.distributed cluster, either one you started (``tcp://HOST:PORT``) or a
  ``LocalCluster`` on the loopback address (``scheduler="local"``);
* ``inline``: in this process (for debugging and tests).

Every engine computes each chunk in a fresh-process environment with one BLAS thread, from the
same data, in the same order, so the numbers are bit-identical whichever engine and however
many workers.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from typing import Any

from spinbeam.batch import CaseOutcome, nan_values, run_batch
from spinbeam.errors import ConfigError, SpinbeamError
from spinbeam.studies.store import Chunk, empty_arrays, fill
from spinbeam.studies.study import Study

__all__ = [
    "ONE_THREAD",
    "check_scheduler",
    "check_workers",
    "compute_batch",
    "compute_chunk",
    "map_batches",
    "run_tasks",
]

#: Environment that keeps numerical libraries to one thread per worker process (results must
#: not depend on how a library splits a sum between threads).
ONE_THREAD = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMEXPR_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}


def compute_chunk(payload: dict[str, Any], chunk: Chunk) -> dict[str, Any]:
    """Run the cases of ``chunk``; return its arrays and how many cases ran."""
    study = Study.from_payload(payload)
    steps = None
    if study.histories:
        steps = study.base_case().simulation.output_times().size
    arrays = empty_arrays(study, chunk, steps)
    cases: list[Any] = []
    where: list[tuple[int, ...]] = []
    for index in chunk.indices():
        local = tuple(i - a for i, a in zip(index, chunk.start, strict=True))
        try:
            cases.append(study.case(index))
            where.append(local)
        except SpinbeamError as exc:
            fill(arrays, local, CaseOutcome("invalid", str(exc), nan_values()), ())
    with _blas_one_thread():  # whichever engine runs the task, and wherever
        outcomes = run_batch(cases, histories=study.histories)
    for local, outcome in zip(where, outcomes, strict=True):
        fill(arrays, local, outcome, study.histories)
    return {"arrays": arrays, "computed": chunk.size}


@contextmanager
def _one_thread() -> Iterator[None]:
    saved = {k: os.environ.get(k) for k in ONE_THREAD}
    os.environ.update(ONE_THREAD)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


Done = Callable[[Chunk, dict[str, Any]], None]


def compute_batch(configs: list[dict[str, Any]], histories: tuple[str, ...] = ()) -> list[Any]:
    """Run a list of case configs (a task of :func:`map_batches`); their outcomes."""
    with _blas_one_thread():
        outcomes = run_batch(configs, histories=histories)
    for o in outcomes:
        o.result = None
    return outcomes


def map_batches(
    batches: list[list[dict[str, Any]]],
    done: Callable[[int, list[Any]], None],
    *,
    workers: int,
    scheduler: str | None = None,
    histories: tuple[str, ...] = (),
) -> None:
    """Run batches of case configs on the chosen engine; ``done(index, outcomes)`` for each."""
    jobs = [(k, (batch, histories)) for k, batch in enumerate(batches)]
    _dispatch(compute_batch, jobs, done, workers=workers, scheduler=scheduler)


def run_tasks(
    payload: dict[str, Any],
    chunks: list[Chunk],
    done: Done,
    *,
    workers: int,
    scheduler: str | None,
) -> None:
    """Run the study ``chunks`` on the chosen engine; ``done(chunk, result)`` as each ends."""
    jobs = [(chunk, (payload, chunk)) for chunk in chunks]
    _dispatch(compute_chunk, jobs, done, workers=workers, scheduler=scheduler)


def _dispatch(
    fn: Callable[..., Any],
    jobs: list[tuple[Any, tuple[Any, ...]]],
    done: Callable[[Any, Any], None],
    *,
    workers: int,
    scheduler: str | None,
) -> None:
    """Run ``fn(*args)`` for each ``(key, args)`` and call ``done(key, result)``."""
    if not jobs:
        return
    if scheduler is not None:
        _run_dask(fn, jobs, done, workers=workers, scheduler=scheduler)
    elif workers == 0:
        with _one_thread(), _blas_one_thread():
            for key, args in jobs:
                done(key, fn(*args))
    else:
        _run_pool(fn, jobs, done, workers=workers)


def _init_worker() -> None:
    """Keep the worker's numerical libraries to one thread.

    The environment is not enough in a forked worker: OpenBLAS started its threads when
    numpy was imported, and they spin for work after every call, so two workers of two
    threads each on two cores run slower than one. threadpoolctl resizes the pools.
    """
    os.environ.update(ONE_THREAD)
    try:
        from threadpoolctl import threadpool_limits  # optional
    except ImportError:
        return
    threadpool_limits(1)


@contextmanager
def _blas_one_thread() -> Iterator[None]:
    """One BLAS/OpenMP thread inside the block (for the inline engine)."""
    try:
        from threadpoolctl import threadpool_limits  # optional
    except ImportError:
        yield
        return
    with threadpool_limits(1):
        yield


def _context() -> Any:
    # fork on Linux (no re-import of the caller's __main__, compiled kernels inherited);
    # spawn where fork is unsafe or missing (macOS, Windows)
    methods = multiprocessing.get_all_start_methods()
    use = "fork" if "fork" in methods and sys.platform.startswith("linux") else "spawn"
    return multiprocessing.get_context(use)


def _run_pool(fn: Any, jobs: list[Any], done: Any, *, workers: int) -> None:
    context = _context()
    with (
        _one_thread(),
        ProcessPoolExecutor(
            max_workers=workers, mp_context=context, initializer=_init_worker
        ) as pool,
    ):
        queue = list(jobs)
        pending: dict[Any, Any] = {}
        while queue and len(pending) < 2 * workers:
            key, args = queue.pop(0)
            pending[pool.submit(fn, *args)] = key
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                key = pending.pop(future)
                done(key, future.result())
                if queue:
                    nxt, args = queue.pop(0)
                    pending[pool.submit(fn, *args)] = nxt


def check_workers(workers: int | None) -> None:
    """Refuse a worker count that is not ``None`` (every core) or a whole number ≥ 0."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 0
    ):
        raise ConfigError(
            "workers", "a whole number of worker processes (0: in this process)", workers
        )


def check_scheduler(scheduler: str | None) -> None:
    """Refuse a ``scheduler`` that is neither ``None``, ``"local"`` nor a scheduler address
    (checked before anything is written; whether it answers is known only on connecting)."""
    if scheduler is None or scheduler == "local":
        return
    if not isinstance(scheduler, str) or not scheduler.startswith(
        ("tcp://", "tls://", "inproc://")
    ):
        raise ConfigError("--scheduler", "'local' or an address such as tcp://HOST:PORT", scheduler)


def _run_dask(fn: Any, jobs: list[Any], done: Any, *, workers: int, scheduler: str) -> None:
    try:
        from dask.distributed import Client, LocalCluster, as_completed  # optional
    except ImportError:
        raise ConfigError(
            "--scheduler", "dask.distributed installed: pip install 'spinbeam[sweep]'"
        ) from None
    cluster = None
    with _one_thread():
        if scheduler == "local":
            cluster = LocalCluster(
                n_workers=max(workers, 1),
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=40,
            )
            client = Client(cluster)
        else:
            check_scheduler(scheduler)
            try:
                client = Client(scheduler, timeout=30)
            except OSError as exc:
                raise ConfigError(
                    "--scheduler", "a reachable dask scheduler", f"{scheduler}: {exc}"
                ) from None
    try:
        futures = {client.submit(fn, *args, pure=False): key for key, args in jobs}
        for future in as_completed(futures):
            done(futures[future], future.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)
