"""``spinbeam paper``: the paper's Figs. 2-9 reproduced into a folder."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from spinbeam.analyses.paper import reproduce
from spinbeam.cli.base import COMMANDS, COUNT, Command, RunFiles, add_case_options, param_type
from spinbeam.inputs.config import load_config
from spinbeam.outputs.io import atomic_folder

#: The case options that apply: the discretisation and the output step (the cases are the
#: paper's, with both variants and both drives).
OPTIONS = ("--terms", "--trial-functions", "--dt")


def arguments(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("--out", required=True, metavar="DIR", help="output folder")
    add_case_options(
        sub,
        source=False,
        exclude=("--variant", "--drive", "--bending", "--shear", "--rotary-inertia", "--t-end"),
    )
    sub.add_argument(
        "--format", choices=("png", "pdf", "svg"), default="png", help="image format (png)"
    )
    sub.add_argument(
        "--dpi", type=param_type(COUNT, "--dpi"), default=150, metavar="N", help="resolution"
    )
    sub.add_argument("--quiet", action="store_true", help="print nothing")


def run(args: argparse.Namespace) -> int:
    files = RunFiles()
    out = files.folder("--out", args.out)
    files.check()
    model = {k: v for k, v in (("terms", args.terms), ("trial_functions", args.trial_functions))
             if v is not None}  # fmt: skip
    if model or args.dt is not None:  # checked as config keys before any work
        extra: dict[str, Any] = {"model": model} if model else {}
        if args.dt is not None:
            extra["simulation"] = {"dt": args.dt}
        load_config("paper-hL0.10", overrides=extra)
    figures: list[Any] = []

    def write(folder: Path) -> None:
        figures.extend(
            reproduce(
                folder,
                terms=args.terms,
                trial_functions=args.trial_functions,
                dt=args.dt,
                log=None if args.quiet else print,
                image_format=args.format,
                dpi=args.dpi,
            )
        )

    atomic_folder(out, write)
    if not args.quiet:
        print(
            f"wrote {len(figures)} figures ({args.format.upper()} + CSV), summary.txt, "
            f"summary.csv and captions.md to {out}"
        )
    return 0


COMMAND = COMMANDS.register(
    "paper",
    Command("paper", "reproduce the paper's Figs. 2-9 (PNG, CSV, tables)", arguments, run),
)
