"""``spinbeam linearize``: the state-space model about steady spin (``.npz`` or ``.mat``)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from spinbeam.analyses.linearize import INPUTS, OUTPUTS, LinearModel, linearize
from spinbeam.cli.base import (
    COMMANDS,
    COUNT,
    FINITE,
    Command,
    RunFiles,
    add_case_options,
    add_state_option,
    flag_errors,
    load_case,
    load_run,
    param_type,
    renamed,
    state_time,
)
from spinbeam.core.errors import ConfigError

#: the API's argument names as this command's flags, in its errors
FLAGS = {"spin_rate": "--spin-rate", "time": "--time", "modes": "--truncate"}


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub, time=False, result=True)
    sub.add_argument(
        "--spin-rate",
        type=param_type(FINITE, "--spin-rate"),
        default=None,
        metavar="RATE",
        help="the steady spin rate Ω (rad/s) linearised about (default 0; not with --result)",
    )
    add_state_option(sub, "to linearise about")
    inputs = sorted({name for names in INPUTS.values() for name in names})
    outputs = list(dict.fromkeys(name for names in OUTPUTS.values() for name in names))
    sub.add_argument(
        "--inputs",
        metavar="NAMES",
        help="comma list among " + ", ".join(inputs) + " (default: all of the drive's)",
    )
    sub.add_argument(
        "--outputs",
        metavar="NAMES",
        help="comma list among " + ", ".join(outputs) + " (default: all of the drive's)",
    )
    sub.add_argument(
        "--truncate",
        type=param_type(COUNT, "--truncate"),
        metavar="K",
        help="keep the K lowest elastic modes (with the static correction; default: all)",
    )
    renamed(sub, "--modes", "--truncate", "the number of elastic modes kept")
    sub.add_argument(
        "--out", required=True, metavar="FILE.npz", help="the model: .npz (numpy) or .mat (MATLAB)"
    )
    sub.add_argument("--quiet", action="store_true", help="print nothing on success")


def run(args: argparse.Namespace) -> int:
    files = RunFiles()
    out = files.file("--out", args.out, (".npz", ".mat"))
    assert out is not None
    time = state_time(args)
    source: Any
    if args.result is not None:
        if args.spin_rate is not None:
            raise ConfigError("--spin-rate", "no spin rate with --result (its state gives it)")
        source = load_run(args, files)
        case = source.case
    else:
        case = source = load_case(args)
        files.case(args, case)
        files.check()
    with flag_errors(FLAGS):
        model = linearize(
            source, args.spin_rate, time=time, inputs=args.inputs, outputs=args.outputs,
            modes=args.truncate,
        )  # fmt: skip
    model.save(out)
    if not args.quiet:
        poles = model.poles()
        size = np.abs(poles)
        moving = size > 1e-9 * float(np.max(size)) if size.size and np.any(size) else size > 0
        slowest = float(np.min(size[moving])) if np.any(moving) else 0.0  # (the rigid pair: 0)
        print(
            f"{case.name or 'case'}: {model.drive} drive, variant {model.variant}, Ω = "
            f"{model.spin_rate:g} rad/s{_about(model)}: {model.A.shape[0]} states "
            f"({model.modes} elastic modes), inputs {', '.join(model.input_names)}, outputs "
            f"{', '.join(model.output_names)}; slowest nonzero pole {slowest:.6g} rad/s"
        )
        print(f"  wrote {out}")
    return 0


def _about(model: LinearModel) -> str:
    point = model.point
    return "" if point.source == "steady spin" else f" (about the {point.source})"


COMMAND = COMMANDS.register(
    "linearize",
    Command(
        "linearize",
        "state-space model about steady spin (A, B, C, D as .npz or .mat)",
        arguments,
        run,
    ),
)
