"""The ``spinbeam`` command. Thin: it parses, calls the API, prints and sets the exit code.

Exit codes: 0 success (warnings go to stderr), 2 bad input (one line on stderr naming the
argument or config key, no output file written), 3 the simulation diverged or failed (the
part computed goes to ``OUT.partial.csv``, never to ``OUT``).

Flags have one meaning each: ``--terms`` is the number of Ritz terms, ``--count`` the number of
modes reported, ``--spin-rate`` the spin rate Ω, ``--variant`` the model variant. The older
spellings keep working: ``--model`` (= ``--variant``), ``simulate --modes`` (= ``--terms``,
with a deprecation warning, since the paper calls its terms "modes"), ``modes``/``converge
--modes`` (= ``--count``) and ``--omega`` (= ``--spin-rate``).

Plug-ins (trial-function families, maneuver profiles, variants) published as packages are
loaded from the entry-point group ``spinbeam.plugins`` before the arguments are parsed.
"""

from __future__ import annotations

import argparse
import itertools
import math
import signal
import sys
import threading
import warnings
from collections.abc import Sequence
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from spinbeam.animation import animate, check_animation_output, magnification
from spinbeam.config import case_to_toml, load_config
from spinbeam.convergence import convergence_study
from spinbeam.errors import ConfigError, SpinbeamError, SpinbeamWarning, printable
from spinbeam.inputs import BENDING, DRIVES, MAX_TERMS
from spinbeam.io import atomic_folder, check_output, check_replaceable, write_text
from spinbeam.linearize import linearize
from spinbeam.modal import campbell, natural_frequencies
from spinbeam.paper import reproduce
from spinbeam.plotting import RATE_UNITS, figure, save_figure
from spinbeam.presets import describe_preset, preset_names
from spinbeam.provenance import record
from spinbeam.registry import FAMILIES, VARIANTS
from spinbeam.report import report_html
from spinbeam.results import load_result
from spinbeam.signals import SIGNALS
from spinbeam.simulate import check, simulate
from spinbeam.stiffening import DEFAULT_OMEGA1_TC, DEFAULT_RATE_RATIOS, stiffening_map
from spinbeam.studies import sweep
from spinbeam.studies.study import MAX_CASES
from spinbeam.version import __version__

__all__ = ["build_parser", "main"]

EXIT_INPUT = 2
EXIT_FAILED = 3
EXIT_OUTPUT = 4
EXIT_TERMINATED = 143


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


class _DeprecatedTerms(argparse.Action):
    """``simulate --modes N``: the paper's word for Ritz terms; same as ``--terms``."""

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        print(
            "spinbeam simulate: warning: --modes is deprecated, use --terms (the number of "
            "Ritz terms per field)",
            file=sys.stderr,
        )
        namespace.modes = values


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _terms(text: str) -> int:
    what = f"expected a whole number from 1 to {MAX_TERMS}, got {text!r}"
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(what) from None
    if not 1 <= value <= MAX_TERMS:
        raise argparse.ArgumentTypeError(what)
    return value


#: Largest number of spin rates in ``--spin-rate START:STOP:COUNT`` (raise with the Python API).
MAX_RATES = 100_000


def _rates(text: str) -> list[float]:
    """``START:STOP:COUNT`` (inclusive, evenly spaced) or a comma-separated list (rad/s)."""
    what = (
        f"expected START:STOP:COUNT or a comma-separated list of spin rates (rad/s), got {text!r}"
    )
    try:
        if ":" in text:
            start, stop, count = text.split(":")
            n = int(count)
            a, b = float(start), float(stop)
            if n < 1 or not (math.isfinite(a) and math.isfinite(b)) or (n > 1 and b <= a):
                raise ValueError
            if n > MAX_RATES:
                raise argparse.ArgumentTypeError(
                    f"expected at most {MAX_RATES} spin rates, got COUNT = {n}"
                )
            values = [a + (b - a) * k / (n - 1) for k in range(n)] if n > 1 else [a]
        else:
            values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(what) from None
    if len(values) > MAX_RATES:
        raise argparse.ArgumentTypeError(f"expected at most {MAX_RATES} spin rates")
    if not all(math.isfinite(v) for v in values) or any(
        b <= a for a, b in itertools.pairwise(values)
    ):
        raise argparse.ArgumentTypeError(what + " (finite, increasing)")
    return values


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1 or value > 10_000:
        raise argparse.ArgumentTypeError(f"expected a whole number from 1 to 10000, got {text!r}")
    return value


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0 or value > 4096:
        raise argparse.ArgumentTypeError(f"expected a whole number from 0 to 4096, got {text!r}")
    return value


def _count_large(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, got {text!r}")
    return value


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


def _case_source(sub: argparse.ArgumentParser) -> None:
    group = sub.add_mutually_exclusive_group(required=True)
    group.add_argument("--config", metavar="FILE", help="TOML config file")
    group.add_argument("--preset", metavar="NAME", help="a named case (see `spinbeam presets`)")


def _model_overrides(sub: argparse.ArgumentParser, *, drive: bool = True) -> None:
    if drive:
        sub.add_argument("--drive", choices=DRIVES, help="override model.drive")
    sub.add_argument(
        "--variant",
        "--model",
        dest="variant",
        choices=VARIANTS.names(),
        help="override model.variant (--model is the same)",
    )
    sub.add_argument(
        "--terms", type=_terms, metavar="N", help="Ritz terms per field (override model.terms)"
    )
    sub.add_argument(
        "--trial-functions", choices=FAMILIES.names(), help="override model.trial_functions"
    )


def _physics_options(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("--bending", choices=BENDING, help="override model.bending")
    sub.add_argument(
        "--shear",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="Timoshenko shear deformation (--no-shear: Euler-Bernoulli)",
    )
    sub.add_argument(
        "--rotary-inertia",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="rotary inertia of the sections",
    )


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    model: dict[str, Any] = {}
    for attr, key in (
        ("drive", "drive"),
        ("variant", "variant"),
        ("terms", "terms"),
        ("trial_functions", "trial_functions"),
        ("bending", "bending"),
        ("shear", "shear"),
        ("rotary_inertia", "rotary_inertia"),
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
    source: Any = args.config if args.config is not None else {"preset": args.preset}
    return load_config(source, overrides=_overrides(args))


def _check_out(
    path: str, suffixes: tuple[str, ...], argument: str, args: argparse.Namespace | None = None
) -> Path:
    """An output file, checked before any work (see :func:`spinbeam.io.check_output`)."""
    inputs = [getattr(args, "config", None), getattr(args, "study", None)] if args else []
    return check_output(path, argument, suffixes=suffixes, inputs=inputs)


def _check_folder(path: str, argument: str, args: argparse.Namespace) -> Path:
    """An output folder (replaced whole when written), checked before any work."""
    inputs = [getattr(args, "config", None), getattr(args, "study", None)]
    out = check_output(path, argument, folder=True, inputs=inputs)
    check_replaceable(out, argument)
    return out


def _same(a: Path, b: Path) -> bool:
    return a.resolve() == b.resolve()


# ---------------------------------------------------------------------------- commands
def _write_result(result: Any, path: Path) -> None:
    """CSV of the signals, or (``.npz``) the whole result for :func:`spinbeam.load_result`."""
    if path.suffix.lower() == ".npz":
        result.save(path)
    else:
        result.to_csv(path)


def _signal_list(text: str) -> list[str]:
    """``--signals a,b,c``: names of output signals, checked before any work."""
    import difflib  # start-up

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ConfigError("--signals", "a comma list of signal names", text)
    for name in names:
        if name not in SIGNALS:
            close = difflib.get_close_matches(name, list(SIGNALS), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError("--signals", "signal names among " + ", ".join(SIGNALS) + hint, name)
    return names


def _simulate(args: argparse.Namespace) -> int:
    if args.modes is not None:
        if args.terms is not None and args.terms != args.modes:
            raise ConfigError("--modes", f"no conflict with --terms {args.terms}", args.modes)
        args.terms = args.modes
    out = _check_out(args.out, (".csv", ".npz"), "--out", args)
    plot = _check_out(args.plot, (".png", ".pdf", ".svg"), "--plot", args) if args.plot else None
    if plot is not None and _same(plot, out):
        raise ConfigError("--plot", "a file other than --out", args.plot)
    config_out = (
        _check_out(args.config_out, (".toml",), "--config-out", args) if args.config_out else None
    )
    if config_out is not None and any(_same(config_out, p) for p in (out, plot) if p):
        raise ConfigError("--config-out", "a file other than --out and --plot", args.config_out)
    signals = _signal_list(args.signals) if args.signals else None
    case = _load(args)
    if config_out is not None:
        write_text(config_out, case_to_toml(case))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SpinbeamWarning)
        result = simulate(case, warn=False)
        report = check(result) if args.check and result.ok else None
    for message in [*(str(w.message) for w in caught), *result.warnings]:
        print(f"spinbeam: warning: {message}", file=sys.stderr)
    partial = out.with_name(out.stem + ".partial" + out.suffix)
    if not result.ok:
        print(f"spinbeam simulate: error: {result.message or result.status}", file=sys.stderr)
        if result.t.size:
            try:
                _write_result(result, partial)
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
    _write_result(result, out)
    for stale in (partial, partial.with_name(partial.name + ".json")):
        if stale.is_file():  # left by an earlier run that diverged: no longer this output's
            stale.unlink()
    if plot is not None:
        from matplotlib.figure import Figure  # optional

        names = signals or ["tip_deflection"]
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
        save_figure(fig, plot, provenance=result.provenance())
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
            f"{1e3 * s['peak_tip_deflection_after']:.4f} mm)"
        )
        modes = result.residual(3)
        if modes:
            print(
                "  residual vibration after the maneuver: "
                + "; ".join(
                    f"mode {r.mode} at {r.frequency_rad_s:.2f} rad/s, "
                    f"{1e3 * r.tip_amplitude:.4g} mm"
                    for r in modes
                )
            )
        print(
            f"  {result.stats['steps']} steps in {result.stats['seconds']:.3f} s; wrote {out}"
            + (f" and {plot}" if plot else "")
        )
    if report is not None:
        print(report)
    return 0


def _paper(args: argparse.Namespace) -> int:
    out = _check_folder(args.out, "--out", args)
    if args.terms is not None or args.trial_functions is not None:
        load_config({"preset": "paper-hL0.10"}, overrides=_overrides(args))  # validate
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


def _modes(args: argparse.Namespace) -> int:
    out = _check_out(args.out, (".csv",), "--out", args)
    images = (".png", ".pdf", ".svg")
    plot = _check_out(args.plot, images, "--plot", args) if args.plot else None
    shapes = _check_out(args.shapes, images, "--shapes", args) if args.shapes else None
    case = _load(args)
    free_hub = args.hub == "free"
    result = campbell(case, args.spin_rate, free_hub=free_hub, count=args.count)
    result.to_csv(out)
    shapes = (
        _check_out(args.shapes, (".png", ".pdf", ".svg"), "--shapes", args) if args.shapes else None
    )
    if plot is not None:
        fig, ax = figure(6.4, 4.4)
        result.plot(ax=ax, units=args.units)
        ax.set_title(
            f"{case.name or 'case'}: {case.model.bending}, variant "
            f"{case.model.variant}, hub {args.hub}",
            fontsize="small",
        )
        save_figure(fig, plot, provenance=result.provenance())
    if shapes is not None:
        modal = natural_frequencies(
            case, float(result.spin_rates[0]), free_hub=free_hub, count=args.count
        )
        fig, ax = figure(6.4, 4.0)
        modal.plot_shapes(ax=ax, count=args.count)
        ax.set_title(
            f"{case.name or 'case'}: mode shapes at Ω = {result.spin_rates[0]:g} rad/s, "
            f"hub {args.hub}", fontsize="small",
        )  # fmt: skip
        save_figure(fig, shapes, provenance=modal.provenance())
    unstable = ~(result.eigenvalues >= 0.0)
    if np.any(unstable):
        first = result.spin_rates[np.argmax(np.any(unstable, axis=1))]
        print(
            f"spinbeam modes: warning: unstable (ω² < 0) from Ω = {first:g} rad/s; "
            "those frequencies are written as nan",
            file=sys.stderr,
        )
    if not args.quiet:
        elastic = [k for k, kind in enumerate(result.kinds) if kind == "elastic"]
        print(
            f"{case.name or 'case'}: {case.model.bending} bending, variant "
            f"{case.model.variant}, hub {args.hub}, {case.model.terms} "
            f"{case.model.trial_functions} terms"
        )
        for i in sorted({0, len(result.spin_rates) - 1}):
            freqs = ", ".join(f"{result.frequencies[i, k]:.6g}" for k in elastic)
            print(f"  Ω = {result.spin_rates[i]:g} rad/s: ω = {freqs} rad/s")
        if case.damping is not None and case.damping.active:
            damped = natural_frequencies(
                case, float(result.spin_rates[0]), free_hub=free_hub, count=args.count
            )
            assert damped.damping_ratios is not None
            ratios = [damped.damping_ratios[k] for k in elastic]
            print(
                f"  damping ({case.damping.describe()}) at Ω = {result.spin_rates[0]:g} rad/s: "
                "ζ = " + ", ".join(f"{z:.4g}" for z in ratios)
            )
        if result.spin_rates[0] == 0.0 and case.model.variant != "linear":
            phi = result.southwell()["exact"]
            print(
                "  Southwell coefficients φ (ω² = ω₀² + φ Ω²): "
                + ", ".join(f"{p:.6g}" for p in phi)
            )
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
        written = [str(p) for p in (out, plot, shapes) if p is not None]
        print("  wrote " + ", ".join(written))
    return 0


def _report(args: argparse.Namespace) -> int:
    out = _check_out(args.out, (".html",), "--out", args)
    case = _load(args)
    write_text(out, report_html(case))
    if not args.quiet:
        print(f"wrote {out} (self-contained: open it in any browser)")
    return 0


def _animate(args: argparse.Namespace) -> int:
    out = check_animation_output(args.out)
    _check_out(args.out, (".gif", ".mp4"), "--out", args)
    if args.result is not None:
        result = load_result(args.result)
        if result.case is None:
            raise ConfigError("--result", "a result whose case can be rebuilt", args.result)
    else:
        case = _load(args)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SpinbeamWarning)
            result = simulate(case, warn=False)
    signals = _signal_list(args.signals) if args.signals else ["theta", "tip_deflection"]
    animate(
        result, out, frame=args.frame, scale=args.scale, frames=args.frames, fps=args.fps,
        signals=signals,
    )  # fmt: skip
    if not args.quiet:
        factor = args.scale if args.scale is not None else magnification(result)
        print(
            f"wrote {out}: {args.frames} frames at {args.fps} per second, {args.frame} frame, "
            f"deflection × {factor:.3g}"
        )
    return 0


def _linearize(args: argparse.Namespace) -> int:
    out = _check_out(args.out, (".npz", ".mat"), "--out", args)
    case = _load(args)
    model = linearize(
        case,
        args.spin_rate,
        inputs=args.inputs,
        outputs=args.outputs,
        modes=args.modes,
    )
    model.save(out)
    if not args.quiet:
        poles = model.poles()
        slowest = float(np.min(np.abs(poles[np.abs(poles) > 0]))) if np.any(poles) else 0.0
        print(
            f"{case.name or 'case'}: {model.drive} drive, variant {model.variant}, Ω = "
            f"{model.spin_rate:g} rad/s: {model.A.shape[0]} states ({model.modes} elastic "
            f"modes), inputs {', '.join(model.input_names)}, outputs "
            f"{', '.join(model.output_names)}; slowest nonzero pole {slowest:.6g} rad/s"
        )
        print(f"  wrote {out}")
    return 0


def _converge(args: argparse.Namespace) -> int:
    out = _check_out(args.out, (".csv",), "--out", args) if args.out else None
    plot = _check_out(args.plot, (".png", ".pdf", ".svg"), "--plot", args) if args.plot else None
    for family in args.families:
        if family not in FAMILIES:
            raise ConfigError("--families", "names from " + ", ".join(FAMILIES.names()), family)
    case = _load(args)
    study = convergence_study(
        case,
        args.terms_list,
        args.families,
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


def _sweep(args: argparse.Namespace) -> int:
    out = check_output(args.out, "--out", folder=True, inputs=[args.study])
    if out.suffix.lower() not in (".zarr", ""):
        raise ConfigError("--out", "a store path ending in .zarr (or with no suffix)", args.out)
    if args.netcdf is not None:
        _check_out(args.netcdf, (".nc",), "--netcdf", args)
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


def _grid(text: str) -> list[float]:
    """``START:STOP:COUNT`` (log spaced) or a comma-separated list of positive numbers."""
    what = (
        f"expected START:STOP:COUNT (log spaced) or a comma list of positive numbers, got {text!r}"
    )
    try:
        if ":" in text:
            start, stop, count = text.split(":")
            a, b, n = float(start), float(stop), int(count)
            if not (0 < a < b and math.isfinite(b)) or not 1 <= n <= 1000:
                raise ValueError
            values = list(np.geomspace(a, b, n)) if n > 1 else [a]
        else:
            values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(what) from None
    if not values or not all(math.isfinite(v) and v > 0 for v in values):
        raise argparse.ArgumentTypeError(what)
    if any(b <= a for a, b in itertools.pairwise(values)):
        raise argparse.ArgumentTypeError(what + " (increasing)")
    return [float(v) for v in values]


def _stiffening(args: argparse.Namespace) -> int:
    out = _check_folder(args.out, "--out", args)
    source: Any = args.config if args.config is not None else {"preset": args.preset}
    result = stiffening_map(
        source,
        rate_ratios=args.rate_ratio,
        omega1_tc=args.omega1_tc,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    files = result.save(out)
    if not args.quiet:
        print(
            f"{result.case.name or 'case'}: ω₁ = {result.omega1:.6g} rad/s; "
            f"{result.dataset['status'].size} points per variant"
        )
        print(result.table())
        print("wrote " + ", ".join(str(f) for f in files))
    return 0


def _presets(args: argparse.Namespace) -> int:
    for name in preset_names():
        print(f"{name:<14} {describe_preset(name)}")
    return 0


# ---------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``spinbeam`` command."""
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
    _physics_options(sim)
    sim.add_argument(
        "--modes",
        type=_terms,
        action=_DeprecatedTerms,
        metavar="N",
        help="deprecated: the number of Ritz terms (the paper's 'modes'); use --terms",
    )
    sim.add_argument("--t-end", type=_positive_float, metavar="S", help="override t_end (s)")
    sim.add_argument("--dt", type=_positive_float, metavar="S", help="override the output step (s)")
    sim.add_argument(
        "--out",
        required=True,
        metavar="FILE.csv",
        help="output: CSV of the signals, or .npz (the whole result, for load_result)",
    )
    sim.add_argument(
        "--plot", metavar="FILE.png", help="also plot the tip deflection (or --signals)"
    )
    sim.add_argument(
        "--signals",
        metavar="NAMES",
        help="signals to plot, one panel each, e.g. tip_deflection,theta_dot,hub_torque",
    )
    sim.add_argument(
        "--config-out",
        metavar="FILE.toml",
        help="write the fully resolved configuration (every key; it reproduces the run)",
    )
    sim.add_argument(
        "--check",
        action="store_true",
        help="also rerun with 1.5x the terms and half the tolerance, and print the estimated "
        "errors of the peaks and the residual (and the energy balance, where it holds)",
    )
    sim.add_argument("--quiet", action="store_true", help="print nothing on success")
    sim.set_defaults(handler=_simulate)

    pap = subs.add_parser("paper", help="reproduce the paper's Figs. 2-9 (PNG, CSV, tables)")
    pap.add_argument("--out", required=True, metavar="DIR", help="output folder")
    pap.add_argument("--terms", type=_terms, metavar="N", help="Ritz terms (default 12)")
    pap.add_argument(
        "--trial-functions",
        choices=FAMILIES.names(),
        help="trial functions (default legendre; 'modes' with --terms 2 is the "
        "paper's own discretisation)",
    )
    pap.add_argument("--dt", type=_positive_float, metavar="S", help="output step (s)")
    pap.add_argument(
        "--format", choices=("png", "pdf", "svg"), default="png", help="image format (png)"
    )
    pap.add_argument("--dpi", type=_count, default=150, metavar="N", help="raster resolution")
    pap.add_argument("--quiet", action="store_true", help="print nothing")
    pap.set_defaults(handler=_paper)

    mod = subs.add_parser("modes", help="natural frequencies against spin rate (Campbell)")
    _case_source(mod)
    _model_overrides(mod, drive=False)
    _physics_options(mod)
    mod.add_argument(
        "--spin-rate",
        "--omega",
        dest="spin_rate",
        type=_rates,
        required=True,
        metavar="START:STOP:COUNT",
        help=f"spin rates Ω (rad/s): START:STOP:COUNT (at most {MAX_RATES}) or a comma list "
        "(--omega is the same)",
    )
    mod.add_argument(
        "--count",
        "--modes",
        dest="count",
        type=_count,
        default=3,
        metavar="N",
        help="number of elastic modes to report (default 3; --modes is the same)",
    )
    mod.add_argument(
        "--hub",
        choices=("clamped", "free"),
        default="clamped",
        help="hub held at constant rate (default) or free",
    )
    mod.add_argument(
        "--out",
        required=True,
        metavar="FILE.csv",
        help="tidy CSV: spin_rate, mode, frequency_rad_s, frequency_hz, kind, stable",
    )
    mod.add_argument("--plot", metavar="FILE.png", help="Campbell diagram")
    mod.add_argument(
        "--units",
        choices=tuple(RATE_UNITS),
        default="rad/s",
        help="units of both axes of the Campbell diagram and of the crossings printed",
    )
    mod.add_argument("--shapes", metavar="FILE.png", help="mode shapes at the first spin rate")
    mod.add_argument("--quiet", action="store_true", help="print nothing on success")
    mod.set_defaults(handler=_modes)

    rep = subs.add_parser("report", help="a self-contained HTML report of one case")
    _case_source(rep)
    _model_overrides(rep)
    rep.add_argument("--out", required=True, metavar="FILE.html", help="the report")
    rep.add_argument("--quiet", action="store_true", help="print nothing on success")
    rep.set_defaults(handler=_report)

    ani = subs.add_parser(
        "animate", help="animate the hub and the deformed beam (GIF, or MP4 with ffmpeg)"
    )
    source = ani.add_mutually_exclusive_group(required=True)
    source.add_argument("--config", metavar="FILE", help="TOML config file (simulated first)")
    source.add_argument("--preset", metavar="NAME", help="a named case (simulated first)")
    source.add_argument("--result", metavar="FILE.npz", help="a result saved with --out FILE.npz")
    _model_overrides(ani)
    ani.add_argument("--out", required=True, metavar="FILE.gif", help=".gif or .mp4")
    ani.add_argument("--frame", choices=("hub", "inertial"), default="hub",
                     help="draw in the hub frame (default) or the inertial frame")  # fmt: skip
    ani.add_argument("--scale", type=_positive_float, metavar="K",
                     help="magnify the deflection K times (default: to 15 %% of L)")  # fmt: skip
    ani.add_argument("--frames", type=_count, default=100, metavar="N", help="frames (100)")
    ani.add_argument("--fps", type=_count, default=20, metavar="N", help="frames per second")
    ani.add_argument("--signals", metavar="NAMES", help="signals printed on each frame")
    ani.add_argument("--quiet", action="store_true", help="print nothing on success")
    ani.set_defaults(handler=_animate)

    lin = subs.add_parser(
        "linearize", help="state-space model about steady spin (A, B, C, D as .npz or .mat)"
    )
    _case_source(lin)
    _model_overrides(lin)
    _physics_options(lin)
    lin.add_argument(
        "--spin-rate",
        type=_finite_float,
        default=0.0,
        metavar="RATE",
        help="the steady spin rate Ω (rad/s) linearised about (default 0)",
    )
    lin.add_argument(
        "--inputs",
        metavar="NAMES",
        help="comma list among hub_torque (torque drive) or hub_acceleration (velocity "
        "drive), tip_force, tip_moment (default: all)",
    )
    lin.add_argument(
        "--outputs",
        metavar="NAMES",
        help="comma list among theta, theta_dot, tip_deflection, tip_slope, root_moment, "
        "root_shear, hub_torque (velocity drive) (default: all)",
    )
    lin.add_argument(
        "--modes",
        type=_count,
        metavar="K",
        help="keep the K lowest elastic modes (with the static correction; default: all)",
    )
    lin.add_argument(
        "--out", required=True, metavar="FILE.npz", help="the model: .npz (numpy) or .mat (MATLAB)"
    )
    lin.add_argument("--quiet", action="store_true", help="print nothing on success")
    lin.set_defaults(handler=_linearize)

    con = subs.add_parser(
        "converge",
        help="frequencies and tip response against the number "
        "of Ritz terms, per trial-function family",
    )
    _case_source(con)
    _model_overrides(con)
    _physics_options(con)
    con.add_argument(
        "--terms-list",
        type=_int_list,
        default=[2, 4, 6, 8, 12, 16, 20],
        metavar="N,N,...",
        help="numbers of terms (default 2,4,6,8,12,16,20)",
    )
    con.add_argument(
        "--families",
        type=lambda t: t.split(","),
        default=["legendre", "modes", "monomial"],
        metavar="F,F,...",
        help="trial-function families (default legendre,modes,monomial)",
    )
    con.add_argument(
        "--spin-rate",
        "--omega",
        dest="spin_rate",
        type=_finite_float,
        default=0.0,
        metavar="W",
        help="spin rate Ω for the frequencies (rad/s, default 0; --omega is the same)",
    )
    con.add_argument(
        "--count",
        "--modes",
        dest="count",
        type=_count,
        default=3,
        metavar="N",
        help="number of frequencies (default 3; --modes is the same)",
    )
    con.add_argument(
        "--no-response", action="store_true", help="frequencies only (skip the simulations)"
    )
    con.add_argument("--out", metavar="FILE.csv", help="also write the table as CSV")
    con.add_argument("--plot", metavar="FILE.png", help="plot errors against n")
    con.set_defaults(handler=_converge)

    swp = subs.add_parser("sweep", help="run a parameter study into a Zarr store (docs/sweeps.md)")
    swp.add_argument("study", metavar="STUDY.toml", help="the study file")
    swp.add_argument("--out", required=True, metavar="STORE.zarr", help="the store (resumed)")
    swp.add_argument(
        "--workers",
        type=_workers,
        default=None,
        metavar="N",
        help="worker processes (default: all cores)",
    )
    swp.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="'local' (a dask LocalCluster on 127.0.0.1) or a dask scheduler tcp://HOST:PORT",
    )
    swp.add_argument("--force", action="store_true", help="start afresh in an existing store")
    swp.add_argument("--netcdf", metavar="FILE.nc", help="also write a netCDF copy")
    swp.add_argument(
        "--task-size", type=_count, default=64, metavar="N", help="cases per task (default 64)"
    )
    swp.add_argument(
        "--max-cases",
        type=_count_large,
        default=MAX_CASES,
        metavar="N",
        help=f"refuse studies larger than this (default {MAX_CASES})",
    )
    swp.add_argument("--quiet", action="store_true", help="no progress and no summary")
    swp.set_defaults(handler=_sweep)

    stf = subs.add_parser(
        "stiffening-map",
        help="where geometric stiffening changes the answer (docs/stiffening.md)",
    )
    _case_source(stf)
    stf.add_argument("--out", required=True, metavar="DIR", help="output folder")
    stf.add_argument(
        "--rate-ratio",
        type=_grid,
        default=list(DEFAULT_RATE_RATIOS),
        metavar="START:STOP:COUNT",
        help="θ̇_max/ω₁ values (log spaced; default 0.01:1.5:30)",
    )
    stf.add_argument(
        "--omega1-tc",
        type=_grid,
        default=list(DEFAULT_OMEGA1_TC),
        metavar="START:STOP:COUNT",
        help="ω₁ t_c values (log spaced; default 1:100:30)",
    )
    stf.add_argument("--workers", type=_workers, default=None, metavar="N", help="worker processes")
    stf.add_argument("--scheduler", metavar="ADDRESS", help="as for sweep")
    stf.add_argument("--quiet", action="store_true", help="print nothing")
    stf.set_defaults(handler=_stiffening)

    pre = subs.add_parser("presets", help="list the named cases")
    pre.set_defaults(handler=_presets)
    return parser


def load_plugins() -> list[str]:
    """Import the modules of the entry-point group ``spinbeam.plugins``; their names."""
    loaded = []
    for point in entry_points(group="spinbeam.plugins"):
        try:
            point.load()
        except Exception as exc:  # a broken plug-in must not break the command
            print(f"spinbeam: warning: plug-in {point.name} failed to load: {exc}", file=sys.stderr)
        else:
            loaded.append(point.name)
    return loaded


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    load_plugins()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors
        return int(exc.code or 0)
    previous = _on_sigterm()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default")
            warnings.showwarning = _show_warning
            return int(args.handler(args))
    except ConfigError as exc:
        print(f"spinbeam {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except SpinbeamError as exc:
        print(f"spinbeam {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as exc:  # writing an output failed (disk full, removed folder, ...)
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        print(
            f"spinbeam {args.command}: error: could not write{where}: {exc.strerror or exc}",
            file=sys.stderr,
        )
        return EXIT_OUTPUT
    except KeyboardInterrupt:
        print("spinbeam: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print("spinbeam: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _show_warning(message: Warning | str, category: type[Warning], *args: Any, **kw: Any) -> None:
    """Warnings as one line each on stderr (no file and line of spinbeam's source)."""
    print(f"spinbeam: warning: {printable(message, 1000)}", file=sys.stderr)


class _Terminated(BaseException):
    """SIGTERM, raised where the process is so that temporary files are removed."""


def _on_sigterm() -> Any:
    """Turn SIGTERM into an exception (in the main thread); the previous handler."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum: int, frame: Any) -> None:
        raise _Terminated()

    return signal.signal(signal.SIGTERM, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
