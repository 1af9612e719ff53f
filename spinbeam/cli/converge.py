"""``spinbeam converge``: frequencies and the tip response against the number of terms."""

from __future__ import annotations

import argparse

from spinbeam.analyses.convergence import DEFAULT_TERMS, convergence_study
from spinbeam.cli.base import (
    COMMANDS,
    COUNT,
    FINITE,
    Command,
    RunFiles,
    add_case_options,
    load_case,
    param_type,
    renamed,
)
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import FAMILIES
from spinbeam.inputs.case import MAX_TERMS
from spinbeam.outputs.plotting import figure, save_figure
from spinbeam.outputs.provenance import record


def _int_list(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",")]
    except ValueError:
        values = []
    if not values or len(values) > 100 or not all(1 <= v <= MAX_TERMS for v in values):
        raise argparse.ArgumentTypeError(
            "expected a comma-separated list of at most 100 whole numbers from 1 to "
            f"{MAX_TERMS}, got {text!r}"
        )
    return values


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub, exclude=("--terms", "--trial-functions"))
    sub.add_argument(
        "--terms-list",
        type=_int_list,
        default=list(DEFAULT_TERMS),
        metavar="N,N,...",
        help="numbers of terms (default " + ",".join(map(str, DEFAULT_TERMS)) + ")",
    )
    sub.add_argument(
        "--families",
        type=lambda t: t.split(","),
        default=None,
        metavar="F,F,...",
        help="trial-function families (default: every registered one, "
        + ",".join(FAMILIES.names())
        + ")",
    )
    sub.add_argument(
        "--spin-rate",
        type=param_type(FINITE, "--spin-rate"),
        default=0.0,
        metavar="RATE",
        help="spin rate Ω for the frequencies (rad/s, default 0)",
    )
    renamed(sub, "--omega", "--spin-rate", "the spin rate Ω; omega names natural frequencies")
    sub.add_argument(
        "--count",
        type=param_type(COUNT, "--count"),
        default=3,
        metavar="N",
        help="number of frequencies (default 3)",
    )
    renamed(sub, "--modes", "--count", "the number of frequencies reported")
    sub.add_argument(
        "--no-response", action="store_true", help="frequencies only (skip the simulations)"
    )
    sub.add_argument("--out", metavar="FILE.csv", help="also write the table as CSV")
    sub.add_argument("--plot", metavar="FILE.png", help="plot errors against n")


def run(args: argparse.Namespace) -> int:
    files = RunFiles()
    out = files.file("--out", args.out, (".csv",), sidecar=True)
    plot = files.file("--plot", args.plot, (".png", ".pdf", ".svg"))
    families = args.families if args.families is not None else list(FAMILIES.names())
    for family in families:
        if family not in FAMILIES:
            raise ConfigError("--families", "names from " + ", ".join(FAMILIES.names()), family)
    case = load_case(args)
    files.case(args, case)
    files.check()
    study = convergence_study(
        case,
        args.terms_list,
        families,
        spin_rate=args.spin_rate,
        count=args.count,
        response=not args.no_response,
    )
    print(study.table())
    if out is not None:
        study.to_csv(out)
    if plot is not None:
        fig, ax = figure(6.4, 4.4)
        study.plot(ax=ax)
        save_figure(fig, plot, provenance=record(case, what="spinbeam convergence study"))
    return 0


COMMAND = COMMANDS.register(
    "converge",
    Command(
        "converge",
        "frequencies and tip response against the number of Ritz terms, per trial-function family",
        arguments,
        run,
    ),
)
