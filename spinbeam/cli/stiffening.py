"""``spinbeam stiffening-map``: where geometric stiffening (or large deflection) changes
the answer, over the maneuver's peak rate and time."""

from __future__ import annotations

import argparse

from spinbeam.cli.base import (
    COMMANDS,
    WORKERS,
    Command,
    RunFiles,
    add_case_options,
    grid_type,
    load_case,
    param_type,
)
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import VARIANTS
from spinbeam.studies.stiffening import (
    DEFAULT_OMEGA1_TC,
    DEFAULT_RATE_RATIOS,
    DEFAULT_VARIANTS,
    stiffening_map,
)
from spinbeam.studies.study import MAX_CASES


def _pair(text: str) -> tuple[str, str]:
    names = tuple(n.strip() for n in text.split(","))
    for name in names:  # an unknown name: the registry's error, with its hint
        if name not in VARIANTS:
            try:
                VARIANTS.get(name)
            except ConfigError as exc:
                raise argparse.ArgumentTypeError(f"expected {exc.expected}, got {name!r}") from None
    if len(names) != 2 or names[0] == names[1]:
        raise argparse.ArgumentTypeError(
            "expected two different variants, REFERENCE,OTHER, among "
            + ", ".join(VARIANTS.names())
            + f", got {text!r}"
        )
    return names[0], names[1]


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub, time=False, exclude=("--variant", "--drive"))
    sub.add_argument("--out", required=True, metavar="DIR", help="output folder")
    sub.add_argument(
        "--variants",
        type=_pair,
        default=DEFAULT_VARIANTS,
        metavar="A,B",
        help="the two variants compared, (A − B)/B (default "
        + ",".join(DEFAULT_VARIANTS)
        + "; paper,exact maps where small-deflection theory fails)",
    )
    sub.add_argument(
        "--rate-ratio",
        type=grid_type,
        default=list(DEFAULT_RATE_RATIOS),
        metavar="START:STOP:COUNT",
        help="θ̇_max/ω₁ values (log spaced; default 0.01:1.5:30)",
    )
    sub.add_argument(
        "--omega1-tc",
        type=grid_type,
        default=list(DEFAULT_OMEGA1_TC),
        metavar="START:STOP:COUNT",
        help="ω₁ t_c values (log spaced; default 1:100:30)",
    )
    sub.add_argument(
        "--workers", type=param_type(WORKERS, "--workers"), default=None, metavar="N",
        help="worker processes (default: the cores available)",
    )  # fmt: skip
    sub.add_argument("--scheduler", metavar="ADDRESS", help="as for sweep")
    sub.add_argument(
        "--oversubscribe",
        action="store_true",
        help="allow more --workers than the cores available",
    )
    sub.add_argument(
        "--max-cases",
        type=param_type(WORKERS, "--max-cases"),
        default=MAX_CASES,
        metavar="N",
        help=f"refuse maps of more cases than this (default {MAX_CASES})",
    )
    sub.add_argument("--force", action="store_true", help="replace an existing map folder")
    sub.add_argument("--quiet", action="store_true", help="print nothing")


def run(args: argparse.Namespace) -> int:
    files = RunFiles()
    out = files.folder("--out", args.out, force=args.force)
    if out.exists() and not args.force:
        raise ConfigError(
            "--out",
            "a folder that does not exist yet (a map takes minutes; --force replaces it)",
            str(out),
        )
    case = load_case(args)
    files.case(args, case)
    files.check()
    result = stiffening_map(
        case,
        rate_ratios=args.rate_ratio,
        omega1_tc=args.omega1_tc,
        variants=args.variants,
        workers=args.workers,
        scheduler=args.scheduler,
        max_cases=args.max_cases,
        quiet=args.quiet,
        oversubscribe=args.oversubscribe,
    )
    written = result.save(out, force=args.force)
    if not args.quiet:
        for note in result.notes:
            print(f"spinbeam stiffening-map: note: {note}")
        print(result.headline())
        print(result.table())
        print("wrote " + ", ".join(str(f) for f in written))
    return 0


COMMAND = COMMANDS.register(
    "stiffening-map",
    Command(
        "stiffening-map",
        "where geometric stiffening changes the answer (docs/stiffening.md)",
        arguments,
        run,
    ),
)
