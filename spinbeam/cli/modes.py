"""``spinbeam modes``: natural frequencies against spin rate (a Campbell diagram)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from spinbeam.analyses.modal import HUBS, CampbellResult, campbell, natural_frequencies
from spinbeam.cli.base import (
    COMMANDS,
    COUNT,
    MAX_RATES,
    Command,
    RunFiles,
    add_case_options,
    add_state_option,
    flag_errors,
    load_case,
    load_run,
    param_type,
    rates_type,
    renamed,
    require_output,
    state_time,
)
from spinbeam.core.errors import ConfigError
from spinbeam.inputs.case import Case
from spinbeam.outputs.plotting import RATE_UNITS, figure, save_figure

IMAGES = (".png", ".pdf", ".svg")


def arguments(sub: argparse.ArgumentParser) -> None:
    add_case_options(sub, time=False, result=True)
    sub.add_argument(
        "--spin-rate",
        dest="spin_rate",
        type=rates_type,
        metavar="START:STOP:COUNT",
        help=f"spin rates Ω (rad/s): START:STOP:COUNT (at most {MAX_RATES}) or a comma list "
        "(with --config or --preset)",
    )
    add_state_option(sub, "whose modes are wanted (with --out or --shapes)")
    renamed(sub, "--omega", "--spin-rate", "the spin rate Ω; omega names natural frequencies")
    sub.add_argument(
        "--count",
        type=param_type(COUNT, "--count"),
        default=3,
        metavar="N",
        help="number of elastic modes to report (default 3)",
    )
    renamed(sub, "--modes", "--count", "the number of modes reported")
    sub.add_argument(
        "--hub",
        choices=HUBS,
        default=None,
        help="hub held at constant rate or free (default: free under the torque drive, "
        "clamped under the velocity drive, as the case runs)",
    )
    sub.add_argument(
        "--out",
        metavar="FILE.csv",
        help="tidy CSV: spin_rate, mode, frequency_rad_s, frequency_hz, kind, stable",
    )
    sub.add_argument("--plot", metavar="FILE.png", help="Campbell diagram")
    sub.add_argument(
        "--units",
        choices=tuple(RATE_UNITS),
        default="rad/s",
        help="units of both axes of the Campbell diagram and of the crossings printed",
    )
    sub.add_argument("--shapes", metavar="FILE.png", help="mode shapes at the first spin rate")
    sub.add_argument("--quiet", action="store_true", help="print nothing on success")


def run(args: argparse.Namespace) -> int:
    require_output(args, ("--out", "--plot", "--shapes"))
    files = RunFiles()
    out = files.file("--out", args.out, (".csv",), sidecar=True)
    plot = files.file("--plot", args.plot, IMAGES)
    shapes = files.file("--shapes", args.shapes, IMAGES)
    time = state_time(args)
    if args.result is not None:
        if args.spin_rate is not None:
            raise ConfigError("--spin-rate", "no spin rate with --result (its state gives it)")
        if plot is not None:
            raise ConfigError("--plot", "--spin-rate (a Campbell diagram; with --result one state)")
        return _at_state(args, files, time, out, shapes)
    if args.spin_rate is None:
        raise ConfigError("--spin-rate", "spin rates START:STOP:COUNT (or --result and --time)")
    case = load_case(args)
    files.case(args, case)
    files.check()
    hub = _hub(args, case)
    free_hub = hub == "free"
    result = campbell(case, args.spin_rate, free_hub=free_hub, count=args.count)
    if out is not None:
        result.to_csv(out)
    if plot is not None:
        fig, ax = figure(6.4, 4.4)
        result.plot(ax=ax, units=args.units)
        ax.set_title(
            f"{case.name or 'case'}: {case.model.bending}, variant {case.model.variant}, hub {hub}",
            fontsize="small",
        )
        save_figure(fig, plot, provenance=result.provenance())
    if shapes is not None:
        modal = natural_frequencies(
            case, float(result.spin_rates[0]), free_hub=free_hub, count=args.count
        )
        where = f"at Ω = {result.spin_rates[0]:g} rad/s"
        _plot_shapes(
            modal, shapes, args.count, f"{case.name or 'case'}: mode shapes {where}, hub {hub}"
        )
    unstable = ~(result.eigenvalues >= 0.0)
    if np.any(unstable):
        first = result.spin_rates[np.argmax(np.any(unstable, axis=1))]
        print(
            f"spinbeam modes: warning: unstable (ω² < 0) from Ω = {first:g} rad/s; "
            "those frequencies are written as nan",
            file=sys.stderr,
        )
    if not args.quiet:
        _print(case, result, hub, args, [p for p in (out, plot, shapes) if p is not None])
    return 0


def _hub(args: argparse.Namespace, case: Case) -> str:
    """``--hub``, or the hub as the case runs (free under the torque drive)."""
    return args.hub or ("free" if case.model.drive == "torque" else "clamped")


def _plot_shapes(modal: Any, path: Path, count: int, title: str) -> None:
    """The mode shapes of ``modal`` into the image ``path``."""
    fig, ax = figure(6.4, 4.0)
    modal.plot_shapes(ax=ax, count=count)
    ax.set_title(title, fontsize="small")
    save_figure(fig, path, provenance=modal.provenance())


def _at_state(
    args: argparse.Namespace, files: RunFiles, time: Any, out: Path | None, shapes: Path | None
) -> int:
    """``--result`` and ``--time``: the modes about the state the run passes through."""
    result = load_run(args, files)
    case = result.case
    assert case is not None
    hub = _hub(args, case)
    with flag_errors({"time": "--time"}):
        modal = natural_frequencies(result, time=time, free_hub=hub == "free", count=args.count)
    if out is not None:
        modal.to_csv(out)
    if shapes is not None:
        where = f"about the {modal.point.source}"
        _plot_shapes(
            modal, shapes, args.count, f"{case.name or 'case'}: mode shapes {where}, hub {hub}"
        )
    if not args.quiet:
        elastic = [k for k, kind in enumerate(modal.kinds) if kind == "elastic"]
        print(
            f"{case.name or 'case'}: variant {case.model.variant}, hub {hub}, about the "
            f"{modal.point.source}: Ω = {modal.spin_rate:.6g} rad/s"
        )
        freqs = ", ".join(f"{modal.frequencies[k]:.6g}" for k in elastic)
        print(f"  ω = {freqs} rad/s")
        print("  wrote " + ", ".join(str(p) for p in (out, shapes) if p is not None))
    return 0


def _print(
    case: Case, result: CampbellResult, hub: str, args: argparse.Namespace, written: list[Path]
) -> None:
    elastic = [k for k, kind in enumerate(result.kinds) if kind == "elastic"]
    print(
        f"{case.name or 'case'}: {case.model.bending} bending, variant {case.model.variant}, "
        f"hub {hub}, {case.model.terms} {case.model.trial_functions} terms"
    )
    for i in sorted({0, len(result.spin_rates) - 1}):
        freqs = ", ".join(f"{result.frequencies[i, k]:.6g}" for k in elastic)
        print(f"  Ω = {result.spin_rates[i]:g} rad/s: ω = {freqs} rad/s")
    if case.damping is not None and case.damping.active:
        damped = natural_frequencies(
            case, float(result.spin_rates[0]), free_hub=hub == "free", count=args.count
        )
        assert damped.damping_ratios is not None
        ratios = [damped.damping_ratios[k] for k in elastic]
        print(
            f"  damping ({case.damping.describe()}) at Ω = {result.spin_rates[0]:g} rad/s: "
            "ζ = " + ", ".join(f"{z:.4g}" for z in ratios)
        )
    if result.spin_rates[0] == 0.0 and result.stiffens:
        phi = result.southwell()["exact"]
        print("  Southwell coefficients φ (ω² = ω₀² + φ Ω²): " + ", ".join(f"{p:.6g}" for p in phi))
    crossings = result.crossings()
    if crossings:
        scale = RATE_UNITS[args.units]
        print(
            f"  crossings with the kΩ lines (Ω, ω in {args.units}): "
            + "; ".join(
                f"mode {c['mode']} × {c['order']}Ω at {c['spin_rate'] * scale:.5g}"
                for c in crossings
            )
        )
    print("  wrote " + ", ".join(str(p) for p in written))


COMMAND = COMMANDS.register(
    "modes",
    Command("modes", "natural frequencies against spin rate (Campbell)", arguments, run),
)
