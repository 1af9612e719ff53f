"""The ``spinbeam`` command. Thin: it parses, calls the API, prints and sets the exit code.

Exit codes: 0 success (warnings go to stderr), 2 bad input (one line on stderr naming the
argument or config key, no output file written), 3 the simulation diverged or failed (the
part computed goes to ``OUT.partial.csv``, never to ``OUT``).
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from spinbeam.errors import ConfigError, SmallDeflectionWarning, SpinbeamError

__all__ = ["main"]

EXIT_INPUT = 2
EXIT_FAILED = 3


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _terms(text: str) -> int:
    from spinbeam.inputs import MAX_TERMS

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number from 1 to {MAX_TERMS}, got {text!r}"
        ) from None
    if not 1 <= value <= MAX_TERMS:
        raise argparse.ArgumentTypeError(
            f"expected a whole number from 1 to {MAX_TERMS}, got {text!r}"
        )
    return value


def _case_source(sub: argparse.ArgumentParser) -> None:
    group = sub.add_mutually_exclusive_group(required=True)
    group.add_argument("--config", metavar="FILE", help="TOML config file")
    group.add_argument("--preset", metavar="NAME", help="a named case (see `spinbeam presets`)")


def _model_overrides(sub: argparse.ArgumentParser, *, drive: bool = True) -> None:
    from spinbeam.basis import family_names
    from spinbeam.inputs import DRIVES, VARIANTS

    if drive:
        sub.add_argument("--drive", choices=DRIVES, help="override model.drive")
    sub.add_argument("--model", choices=VARIANTS, help="override model.variant")
    sub.add_argument(
        "--terms", type=_terms, metavar="N", help="Ritz terms per field (override model.terms)"
    )
    sub.add_argument(
        "--trial-functions", choices=family_names(), help="override model.trial_functions"
    )


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    model: dict[str, Any] = {}
    for attr, key in (
        ("drive", "drive"),
        ("model", "variant"),
        ("terms", "terms"),
        ("trial_functions", "trial_functions"),
    ):
        value = getattr(args, attr, None)
        if value is not None:
            model[key] = value
    out: dict[str, Any] = {"model": model} if model else {}
    simulation = {
        k: v
        for k, v in (("t_end", getattr(args, "t_end", None)), ("dt", getattr(args, "dt", None)))
        if v is not None
    }
    if simulation:
        out["simulation"] = simulation
    return out


def _load(args: argparse.Namespace) -> Any:
    from spinbeam.config import load_config

    source: Any = args.config if args.config is not None else {"preset": args.preset}
    return load_config(source, overrides=_overrides(args))


def _check_out(path: str, suffixes: tuple[str, ...], argument: str) -> Path:
    out = Path(path)
    if out.suffix.lower() not in suffixes:
        raise ConfigError(argument, "a file name ending in " + " or ".join(suffixes), path)
    if out.exists() and out.is_dir():
        raise ConfigError(argument, "a file path, not a folder", path)
    return out


# ---------------------------------------------------------------------------- commands
def _simulate(args: argparse.Namespace) -> int:
    from spinbeam.simulate import simulate

    out = _check_out(args.out, (".csv",), "--out")
    plot = _check_out(args.plot, (".png", ".pdf", ".svg"), "--plot") if args.plot else None
    case = _load(args)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SmallDeflectionWarning)
        result = simulate(case)
    for w in caught:
        print(f"spinbeam: warning: {w.message}", file=sys.stderr)
    if not result.ok:
        partial = out.with_name(out.stem + ".partial.csv")
        if result.t.size:
            result.to_csv(partial)
        print(
            f"spinbeam simulate: error: {result.message or result.status}"
            + (
                f" (the part computed, to t = {result.t[-1]:.6g} s, is in {partial})"
                if result.t.size
                else ""
            ),
            file=sys.stderr,
        )
        return EXIT_FAILED
    result.to_csv(out)
    if plot is not None:
        from spinbeam.plotting import figure, save_figure

        fig, ax = figure()
        result.plot("tip_deflection", ax=ax, color="C0")
        ax.set_title(case.name or "tip deflection", fontsize="small")
        save_figure(fig, plot)
    if not args.quiet:
        s = result.summary()
        m = case.model
        b = case.beam
        print(
            f"{case.name or 'case'} (L = {b.length:g} m, h = {b.height:.5g} m, h/L = "
            f"{b.height / b.length:.4g}): {m.drive} drive, variant {m.variant}, {m.terms} "
            f"{m.trial_functions} terms, {case.maneuver.describe()}"
        )
        print(
            f"  peak |tip deflection| {1e3 * s['peak_tip_deflection']:.4f} mm "
            f"(during {1e3 * s['peak_tip_deflection_during']:.4f}, after "
            f"{1e3 * s['peak_tip_deflection_after']:.4f} mm); residual "
            f"{s['residual_frequency_rad_s']:.2f} rad/s"
        )
        print(
            f"  {result.stats['steps']} steps in {result.stats['seconds']:.3f} s; wrote {out}"
            + (f" and {plot}" if plot else "")
        )
    return 0


def _paper(args: argparse.Namespace) -> int:
    from spinbeam.paper import reproduce

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", "a folder (it exists as a file)", args.out)
    if args.terms is not None or args.trial_functions is not None:
        from spinbeam.config import load_config

        load_config({"preset": "paper-hL0.10"}, overrides=_overrides(args))  # validate
    figures = reproduce(
        out,
        terms=args.terms,
        trial_functions=args.trial_functions,
        dt=args.dt,
        log=None if args.quiet else print,
    )
    if not args.quiet:
        print(f"wrote {len(figures)} figures (PNG + CSV), summary.txt and summary.csv to {out}")
    return 0


def _presets(args: argparse.Namespace) -> int:
    from spinbeam.presets import describe_preset, preset_names

    for name in preset_names():
        print(f"{name:<14} {describe_preset(name)}")
    return 0


# ---------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``spinbeam`` command."""
    from spinbeam import __version__

    parser = _Parser(
        prog="spinbeam",
        description="Dynamics of a flexible beam on a rotating "
        "hub (Timoshenko beam, tip body, centrifugal stiffening).",
    )
    parser.add_argument("--version", action="version", version=f"spinbeam {__version__}")
    subs = parser.add_subparsers(
        dest="command", required=True, parser_class=_Parser, metavar="COMMAND"
    )

    sim = subs.add_parser("simulate", help="simulate a maneuver and write the outputs as CSV")
    _case_source(sim)
    _model_overrides(sim)
    sim.add_argument(
        "--modes",
        type=_terms,
        dest="terms",
        metavar="N",
        help="number of Ritz terms (the paper's 'modes'); same as --terms",
    )
    sim.add_argument("--t-end", type=_positive_float, metavar="S", help="override t_end (s)")
    sim.add_argument("--dt", type=_positive_float, metavar="S", help="override the output step (s)")
    sim.add_argument("--out", required=True, metavar="FILE.csv", help="output CSV")
    sim.add_argument("--plot", metavar="FILE.png", help="also plot the tip deflection")
    sim.add_argument("--quiet", action="store_true", help="print nothing on success")
    sim.set_defaults(handler=_simulate)

    pap = subs.add_parser("paper", help="reproduce the paper's Figs. 2-9 (PNG, CSV, tables)")
    pap.add_argument("--out", required=True, metavar="DIR", help="output folder")
    pap.add_argument("--terms", type=_terms, metavar="N", help="Ritz terms (default 12)")
    from spinbeam.basis import family_names

    pap.add_argument(
        "--trial-functions",
        choices=family_names(),
        help="trial functions (default legendre; 'modes' with --terms 2 is the "
        "paper's own discretisation)",
    )
    pap.add_argument("--dt", type=_positive_float, metavar="S", help="output step (s)")
    pap.add_argument("--quiet", action="store_true", help="print nothing")
    pap.set_defaults(handler=_paper)

    pre = subs.add_parser("presets", help="list the named cases")
    pre.set_defaults(handler=_presets)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except ConfigError as exc:
        print(f"spinbeam {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except SpinbeamError as exc:
        print(f"spinbeam {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("spinbeam: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
