"""``spinbeam simulate``: one case, its signals as CSV (or the whole result as ``.npz``)."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from spinbeam.cli.base import (
    COMMANDS,
    EXIT_FAILED,
    EXIT_OUTPUT,
    Command,
    RunFiles,
    add_case_options,
    load_case,
    renamed,
    require_output,
    signal_list,
    warn,
)
from spinbeam.core.errors import ConfigError, SpinbeamWarning
from spinbeam.inputs.config import case_to_toml
from spinbeam.outputs.io import write_text
from spinbeam.outputs.plotting import save_figure
from spinbeam.outputs.results import SimulationResult
from spinbeam.simulation.simulate import check, simulate

IMAGES = (".png", ".pdf", ".svg")


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub)
    renamed(sub, "--modes", "--terms", "the number of Ritz terms per field")
    sub.add_argument(
        "--out",
        metavar="FILE.csv",
        help="CSV of the signals, or .npz (the whole result, for load_result)",
    )
    sub.add_argument("--plot", metavar="FILE.png", help="plot the tip deflection (or --signals)")
    sub.add_argument(
        "--signals",
        metavar="NAMES",
        help="signals to plot, one panel each, e.g. tip_deflection,theta_dot,hub_torque",
    )
    sub.add_argument(
        "--config-out",
        metavar="FILE.toml",
        help="write the fully resolved configuration (every key; it reproduces the run)",
    )
    sub.add_argument(
        "--check",
        action="store_true",
        help="also rerun with 1.5x the terms and half the tolerance, and print the estimated "
        "errors of the peaks and the residual (and the energy balance, where it holds)",
    )
    sub.add_argument("--quiet", action="store_true", help="print nothing on success")


def write_result(result: SimulationResult, path: Path) -> None:
    """CSV of the signals, or (``.npz``) the whole result for :func:`spinbeam.load_result`."""
    if path.suffix.lower() == ".npz":
        result.save(path)
    else:
        result.to_csv(path)


def run(args: argparse.Namespace) -> int:
    require_output(args, ("--out", "--plot", "--config-out"))
    files = RunFiles()
    out = files.file("--out", args.out, (".csv", ".npz"), sidecar=True, partial=True)
    plot = files.file("--plot", args.plot, IMAGES)
    config_out = files.file("--config-out", args.config_out, (".toml",))
    signals = signal_list(args.signals) if args.signals else None
    case = load_case(args)
    files.case(args, case)
    files.check()
    if config_out is not None:
        write_text(config_out, case_to_toml(case))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SpinbeamWarning)
        result = simulate(case, warn=False)
        report = check(result) if args.check and result.ok else None
    for message in [*(str(w.message) for w in caught), *result.warnings]:
        warn(message)
    partial = out.with_name(out.stem + ".partial" + out.suffix) if out is not None else None
    if not result.ok:
        print(f"spinbeam simulate: error: {result.message or result.status}", file=sys.stderr)
        if result.t.size and partial is not None:
            try:
                write_result(result, partial)
            except OSError as exc:
                print(
                    f"spinbeam simulate: error: could not write the part computed to {partial}: "
                    f"{exc.strerror or exc}",
                    file=sys.stderr,
                )
                return EXIT_OUTPUT
            print(
                f"spinbeam simulate: the part computed, to t = {result.t[-1]:.6g} s, is in "
                f"{partial}",
                file=sys.stderr,
            )
        return EXIT_FAILED
    missing = [n for n in signals or () if n not in result.signals]
    if missing:
        raise ConfigError(
            "--signals", "signals this run has: " + ", ".join(result.signals), missing[0]
        )
    if out is not None and partial is not None:
        write_result(result, out)
        for stale in (partial, partial.with_name(partial.name + ".json")):
            if stale.is_file():  # left by an earlier run that diverged: no longer this output's
                stale.unlink()
    if plot is not None:
        _plot(result, signals or ["tip_deflection"], plot, args)
    if not args.quiet:
        _print_summary(result, [p for p in (out, plot, config_out) if p is not None])
    if report is not None:
        print(report)
    return 0


def _plot(result: SimulationResult, names: list[str], path: Path, args: argparse.Namespace) -> None:
    from matplotlib.figure import Figure  # optional

    case = result.case
    assert case is not None
    fig = Figure(figsize=(6.4, 1.2 + 2.0 * len(names)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True))
    for ax, name in zip(axes, names, strict=True):
        result.plot(name, ax=ax, color="C0")
        if ax is not axes[-1]:
            ax.set_xlabel("")
    m = case.model
    source = args.config if args.config is not None else f"preset {args.preset}"
    fig.suptitle(
        f"{case.name or Path(source).stem} ({source}): variant {m.variant}, {m.drive} drive, "
        f"{m.terms} {m.trial_functions} terms, {m.bending}",
        fontsize="small",
    )
    save_figure(fig, path, provenance=result.provenance())


def _print_summary(result: SimulationResult, written: list[Path]) -> None:
    case = result.case
    assert case is not None
    s = result.summary()
    m, b = case.model, case.beam
    maneuver = case.maneuver.describe() if case.maneuver is not None else ""
    print(
        f"{case.name or 'case'} (L = {b.length:g} m, h = {b.height:.5g} m, h/L = "
        f"{b.height / b.length:.4g}): {m.drive} drive, variant {m.variant}, {m.terms} "
        f"{m.trial_functions} terms, {maneuver}"
    )
    print(
        f"  peak |tip deflection| {1e3 * s['peak_tip_deflection']:.4f} mm "
        f"(during {1e3 * s['peak_tip_deflection_during']:.4f}, after "
        f"{1e3 * s['peak_tip_deflection_after']:.4f} mm)"
    )
    for line in result.residual_lines():
        print(f"  {line}")
    print(
        f"  {result.stats['steps']} steps in {result.stats['seconds']:.3f} s; wrote "
        + " and ".join(str(p) for p in written)
    )


COMMAND = COMMANDS.register(
    "simulate",
    Command("simulate", "simulate a maneuver and write the outputs as CSV", arguments, run),
)
