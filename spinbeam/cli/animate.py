"""``spinbeam animate``: the hub and the deformed beam, frame by frame (GIF or MP4)."""

from __future__ import annotations

import argparse
import warnings

from spinbeam.cli.base import (
    COMMANDS,
    COUNT,
    POSITIVE,
    Command,
    RunFiles,
    add_case_options,
    load_case,
    load_run,
    param_type,
    signal_list,
)
from spinbeam.core.errors import SpinbeamWarning
from spinbeam.outputs.animation import animate, check_animation_output, magnification
from spinbeam.simulation.simulate import simulate


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub, result=True)
    sub.add_argument("--out", required=True, metavar="FILE.gif", help=".gif or .mp4")
    sub.add_argument(
        "--frame",
        choices=("hub", "inertial"),
        default="hub",
        help="draw in the hub frame (default) or the inertial frame",
    )
    sub.add_argument(
        "--scale",
        type=param_type(POSITIVE, "--scale"),
        metavar="K",
        help="magnify the deflection K times (default: to 15 %% of L)",
    )
    sub.add_argument(
        "--frames", type=param_type(COUNT, "--frames"), default=100, metavar="N", help="frames"
    )
    sub.add_argument(
        "--fps", type=param_type(COUNT, "--fps"), default=20, metavar="N", help="frames per second"
    )
    sub.add_argument("--signals", metavar="NAMES", help="signals printed on each frame")
    sub.add_argument("--quiet", action="store_true", help="print nothing on success")


def run(args: argparse.Namespace) -> int:
    check_animation_output(args.out)
    files = RunFiles()
    out = files.file("--out", args.out, (".gif", ".mp4"))
    assert out is not None
    signals = signal_list(args.signals) if args.signals else ["theta", "tip_deflection"]
    if args.result is not None:
        result = load_run(args, files)
    else:
        case = load_case(args)
        files.case(args, case)
        files.check()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SpinbeamWarning)
            result = simulate(case, warn=False)
    animate(
        result,
        out,
        frame=args.frame,
        scale=args.scale,
        frames=args.frames,
        fps=args.fps,
        signals=signals,
        progress=not args.quiet,
    )
    if not args.quiet:
        factor = args.scale if args.scale is not None else magnification(result)
        print(
            f"wrote {out}: {args.frames} frames at {args.fps} per second, {args.frame} frame, "
            f"deflection × {factor:.3g}"
        )
    return 0


COMMAND = COMMANDS.register(
    "animate",
    Command(
        "animate", "animate the hub and the deformed beam (GIF, or MP4 with ffmpeg)", arguments, run
    ),
)
