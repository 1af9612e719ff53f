"""Execution engines: where the tasks of a study run.

A task is one chunk of the study grid. It builds its cases, runs them with
:func:`spinbeam.simulation.batch.run_batch` and returns plain arrays; the process that owns the
store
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

import functools
import itertools
import multiprocessing
import os
import signal
import sys
import threading
import time
import urllib.parse
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from contextlib import contextmanager
from typing import Any

from spinbeam.core.errors import ConfigError, SpinbeamError, printable
from spinbeam.simulation.batch import CaseOutcome, nan_values, run_batch
from spinbeam.studies.store import Chunk, empty_arrays, fill
from spinbeam.studies.study import Study

__all__ = [
    "ONE_THREAD",
    "Engine",
    "available_cores",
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


#: Seconds a dask scheduler has to answer, handshake included.
CONNECT_TIMEOUT = 30.0
#: How often a pool worker checks that its parent is alive (s).
PARENT_CHECK = 1.0


class Engine:
    """Where tasks run: in this process (``workers=0``), a pool of local processes, or a dask
    cluster (``scheduler``: ``"local"`` or an address). Enter it before anything is written:
    a scheduler that does not answer (within :data:`CONNECT_TIMEOUT`, handshake included) or
    is not a dask scheduler is a one-line ConfigError. Pool workers die with this process (a
    death signal on Linux, and a watch on the parent everywhere), ignore SIGINT (the parent
    reports it once) and end quietly on SIGTERM.
    """

    def __init__(self, workers: int, scheduler: str | None = None) -> None:
        self.workers, self.scheduler = workers, scheduler
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> Engine:
        if self.scheduler is not None:
            self._client, self._cluster = _connect(self.scheduler, self.workers)
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._client is not None:
            _quietly(self._client.close)
        if self._cluster is not None:
            _quietly(self._cluster.close)

    def run(
        self,
        fn: Callable[..., Any],
        jobs: list[tuple[Any, tuple[Any, ...]]],
        done: Callable[[Any, Any], None],
        *,
        common: tuple[Any, ...] = (),
    ) -> None:
        """Run ``fn(*common, *args)`` for each ``(key, args)`` and call ``done(key, result)``
        (``common``, the arguments every job shares, goes to a dask cluster once)."""
        if not jobs:
            return
        if common:
            if self._client is not None:  # sent to every worker once, not with every task
                shared = tuple(self._client.scatter(list(common), broadcast=True, hash=False))
                jobs = [(key, (*shared, *args)) for key, args in jobs]
            else:
                jobs = [(key, (*common, *args)) for key, args in jobs]
        if self._client is not None:
            _run_dask(self._client, fn, jobs, done)
        elif self.workers == 0:
            with _one_thread(), _blas_one_thread():
                for key, args in jobs:
                    done(key, fn(*args))
        else:
            _run_pool(fn, jobs, done, workers=self.workers)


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
    with Engine(workers, scheduler) as engine:
        engine.run(compute_batch, jobs, done)


def run_tasks(payload: dict[str, Any], chunks: list[Chunk], done: Done, *, engine: Engine) -> None:
    """Run the study ``chunks`` on ``engine``; ``done(chunk, result)`` as each ends."""
    engine.run(compute_chunk, [(chunk, (chunk,)) for chunk in chunks], done, common=(payload,))


def _init_worker(parent: int) -> None:
    """A pool worker: one numerical thread, no SIGINT (the parent reports it), a quiet end
    on SIGTERM, and death with the parent.

    The environment is not enough in a forked worker: OpenBLAS started its threads when
    numpy was imported, and they spin for work after every call, so two workers of two
    threads each on two cores run slower than one. threadpoolctl resizes the pools.
    """
    os.environ.update(ONE_THREAD)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda signum, frame: os._exit(128 + signum))
    _die_with(parent)
    try:
        from threadpoolctl import threadpool_limits  # optional
    except ImportError:
        return
    threadpool_limits(1)


def _die_with(parent: int) -> None:
    """End this process when ``parent`` does: a death signal (Linux) and a watching thread
    (a parent killed with SIGKILL cannot tell its pool to stop)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes  # start-up

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the signal was set
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(PARENT_CHECK)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="spinbeam-parent-watch", daemon=True).start()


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
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=_context(),
        initializer=_init_worker,
        initargs=(os.getpid(),),
    )
    finished_cleanly = False
    try:
        with _one_thread():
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
        finished_cleanly = True
    finally:
        if finished_cleanly:
            pool.shutdown(wait=True)
        else:  # interrupted or failed: stop the workers now, not after their tasks
            processes = list(getattr(pool, "_processes", {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                _quietly(process.terminate)
            for process in processes:
                _quietly(functools.partial(process.join, 5.0))


def _quietly(call: Callable[[], Any]) -> None:
    try:
        call()
    except Exception:  # cleaning up after a failure must not hide it
        pass


def check_workers(workers: int | None, *, oversubscribe: bool = False) -> int:
    """The worker count to use: ``None`` is every available core; a whole number ≥ 0 is
    taken as given up to the available cores (more only with ``oversubscribe``: more
    processes than cores only share them, and each holds its own memory)."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 0
    ):
        raise ConfigError(
            "workers", "a whole number of worker processes (0: in this process)", workers
        )
    cores = available_cores()
    if workers is None:
        return cores
    if workers > cores and not oversubscribe:
        raise ConfigError(
            "workers",
            f"at most the {cores} cores available (more processes only share them; "
            "oversubscribe=True or --oversubscribe to run more anyway)",
            workers,
        )
    return workers


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def default_workers() -> int:
    return available_cores()


def check_scheduler(scheduler: str | None) -> None:
    """Refuse a ``scheduler`` that is neither ``None``, ``"local"`` nor a well-formed address
    ``tcp://HOST:PORT`` (or ``tls://``), before anything is written; whether it answers is
    known only on connecting (:class:`Engine`)."""
    if scheduler is None or scheduler == "local":
        return
    what = "'local' or a scheduler address tcp://HOST:PORT (or tls://HOST:PORT)"
    if not isinstance(scheduler, str):
        raise ConfigError("--scheduler", what, scheduler)
    try:
        parts = urllib.parse.urlsplit(scheduler)
        port = parts.port
    except ValueError:
        raise ConfigError("--scheduler", what, scheduler) from None
    if (
        parts.scheme not in ("tcp", "tls")
        or not parts.hostname
        or port is None
        or parts.path not in ("", "/")
        or parts.query
        or parts.fragment
    ):
        raise ConfigError("--scheduler", what, scheduler)


def _connect(scheduler: str, workers: int) -> tuple[Any, Any]:
    """A dask client of ``scheduler`` (and the LocalCluster it runs on, for ``"local"``)."""
    try:
        from dask.distributed import Client, LocalCluster  # optional
    except ImportError:
        raise ConfigError(
            "--scheduler", "dask.distributed installed: pip install 'spinbeam[sweep]'"
        ) from None
    if scheduler == "local":
        with _one_thread():
            cluster = LocalCluster(
                n_workers=max(workers, 1),
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=50,  # the workers' heartbeats at shutdown are no errors
            )
        # not the process's default scheduler: dask computations of the caller (xarray's
        # lazy arrays) must not go to a cluster that is closed when the sweep ends
        return Client(cluster, set_as_default=False), cluster
    check_scheduler(scheduler)
    outcome: dict[str, Any] = {}
    abandoned = threading.Event()

    def connect() -> None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except BaseException as exc:  # any failure is the scheduler's
            outcome["error"] = exc
            return
        if abandoned.is_set():  # it answered after we gave up on it
            _quietly(client.close)
        else:
            outcome["client"] = client

    # the whole connection, handshake included, within the timeout: an endpoint that accepts
    # and never answers would hold dask's handshake for ever
    thread = threading.Thread(target=connect, name="spinbeam-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT + 5.0)
    if thread.is_alive():
        abandoned.set()
        raise ConfigError(
            "--scheduler",
            f"a dask scheduler that answers within {CONNECT_TIMEOUT:g} s (none did)",
            scheduler,
        )
    if "client" in outcome:
        return outcome["client"], None
    exc = outcome.get("error")
    if isinstance(exc, OSError | TimeoutError):
        what = "a reachable dask scheduler"
    else:  # e.g. an HTTP server: its reply read as a frame length
        what = "a dask scheduler (the endpoint answered, but not as one)"
    detail = f"{type(exc).__name__}: {exc}" if exc is not None else "no answer"
    raise ConfigError("--scheduler", what, f"{scheduler} ({printable(detail, 120)})") from None


def _run_dask(client: Any, fn: Any, jobs: list[Any], done: Any) -> None:
    """The jobs on a dask cluster, a bounded window of them in flight (twice the cluster's
    threads, at least 4): each result is handed to ``done`` and released before the next
    job is submitted, so that neither this process nor the cluster holds more than the
    window, whatever the study's size."""
    from dask.distributed import as_completed  # optional

    threads = sum(client.nthreads().values()) or 1
    window = max(4, 2 * threads)
    queue = iter(jobs)
    with client.as_current():  # this client for this block only, not the process's default
        futures: dict[Any, Any] = {}
        for key, args in itertools.islice(queue, window):
            futures[client.submit(fn, *args, pure=False)] = key
        running = as_completed(list(futures))
        try:
            for future in running:
                key = futures.pop(future)
                result = future.result()
                future.release()
                done(key, result)
                for nxt, args in itertools.islice(queue, 1):
                    submitted = client.submit(fn, *args, pure=False)
                    futures[submitted] = nxt
                    running.add(submitted)
        except BaseException:
            for future in futures:
                _quietly(future.cancel)
            raise
