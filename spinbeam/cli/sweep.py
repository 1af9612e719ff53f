"""``spinbeam sweep``: a parameter study into a resumable Zarr store."""

from __future__ import annotations

import argparse
import math
from pathlib import Path, PurePosixPath

from spinbeam.cli.base import (
    COMMANDS,
    COUNT,
    WORKERS,
    Command,
    RunFiles,
    param_type,
)
from spinbeam.core.checks import Param
from spinbeam.core.errors import ConfigError
from spinbeam.outputs.io import Output, check_output
from spinbeam.studies import study_inputs, sweep
from spinbeam.studies.location import store_path
from spinbeam.studies.study import MAX_CASES

CASES = Param(kind="int", minimum=1, maximum=10**12)


def arguments(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("study", metavar="STUDY.toml", help="the study file")
    sub.add_argument(
        "--out",
        required=True,
        metavar="STORE.zarr",
        help="the store (resumed): a local path, or an fsspec URL such as s3://bucket/s.zarr",
    )
    sub.add_argument(
        "--workers",
        type=param_type(WORKERS, "--workers"),
        default=None,
        metavar="N",
        help="worker processes (default: the cores available)",
    )
    sub.add_argument(
        "--oversubscribe",
        action="store_true",
        help="allow more --workers than the cores available",
    )
    sub.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="'local' (a dask LocalCluster on 127.0.0.1) or a dask scheduler tcp://HOST:PORT",
    )
    sub.add_argument("--force", action="store_true", help="start afresh in an existing store")
    sub.add_argument("--netcdf", metavar="FILE.nc", help="also write a netCDF copy")
    sub.add_argument(
        "--task-size",
        type=param_type(COUNT, "--task-size"),
        default=64,
        metavar="N",
        help="cases per task (default 64)",
    )
    sub.add_argument(
        "--max-cases",
        type=param_type(CASES, "--max-cases"),
        default=MAX_CASES,
        metavar="N",
        help=f"refuse studies larger than this (default {MAX_CASES})",
    )
    sub.add_argument("--quiet", action="store_true", help="no progress and no summary")


def run(args: argparse.Namespace) -> int:
    where = store_path(args.out)
    remote = isinstance(where, str)  # a store on another fsspec filesystem: no local checks
    out: Path | str = where if remote else check_output(where, "--out", folder=True)
    if PurePosixPath(str(out)).suffix.lower() not in (".zarr", ""):
        raise ConfigError("--out", "a store path ending in .zarr (or with no suffix)", args.out)
    files = RunFiles()
    files.read("the study file", args.study)
    for what, path in study_inputs(args.study, max_cases=args.max_cases):
        files.read(what, path)
    if not remote:
        files.writes.append(Output("--out", Path(out), folder=True))
    files.file("--netcdf", args.netcdf, (".nc",))
    files.check()
    result = sweep(
        args.study,
        out,
        workers=args.workers,
        scheduler=args.scheduler,
        force=args.force,
        netcdf=args.netcdf,
        task_size=args.task_size,
        max_cases=args.max_cases,
        quiet=args.quiet,
        oversubscribe=args.oversubscribe,
    )
    if not args.quiet:
        counts = ", ".join(f"{v} {k}" for k, v in sorted(result.counts().items()))
        rate = result.computed / result.seconds if result.seconds > 0 else math.inf
        print(
            f"{result.dataset['status'].size} cases ({counts}); computed {result.computed} "
            f"in {result.seconds:.1f} s ({rate:.1f} cases/s); wrote {out}"
            + (f" and {args.netcdf}" if args.netcdf else "")
        )
    return 0


COMMAND = COMMANDS.register(
    "sweep",
    Command("sweep", "run a parameter study into a Zarr store (docs/sweeps.md)", arguments, run),
)
