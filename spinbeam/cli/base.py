"""What every command of the ``spinbeam`` command line shares.

* :class:`Command` and the :data:`COMMANDS` registry: one module per command declares its
  arguments and its run function and registers itself; a plug-in adds a command the same way.
* The case-building options (:data:`CASE_OPTIONS`: ``--variant``, ``--drive``, ``--terms``,
  ``--t-end``, ...), generated from the ``checks.param`` declarations of the config keys they
  override: their types, limits, choices and help come from there, not from copies.
* Argument types built from a :class:`~spinbeam.core.checks.Param` (:func:`param_type`), and the
  parsers of lists (spin rates, log-spaced grids).
* The checks of a command's inputs and outputs before any work (:func:`check_run_files`).

Exit codes: 0 success (warnings go to stderr), 2 bad input (one line on stderr naming the
argument or config key, no output file written), 3 the simulation diverged or failed, 4 an
output could not be written after the work, 130 interrupted, 143 terminated.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import math
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

from spinbeam.core.checks import Param, params
from spinbeam.core.errors import ConfigError
from spinbeam.core.registry import Registry
from spinbeam.core.signals import check_signal_names
from spinbeam.inputs.case import Case, ModelOptions, SimulationOptions
from spinbeam.inputs.config import input_files, load_config
from spinbeam.outputs.io import Output, check_clashes, check_output, check_replaceable
from spinbeam.outputs.results import SimulationResult, load_result

__all__ = [
    "CASE_OPTIONS",
    "COMMANDS",
    "EXIT_FAILED",
    "EXIT_INPUT",
    "EXIT_OUTPUT",
    "EXIT_TERMINATED",
    "CaseOption",
    "Command",
    "Parser",
    "add_case_options",
    "check_run_files",
    "grid_type",
    "load_case",
    "param_type",
    "rates_type",
    "renamed",
    "signal_list",
]

EXIT_INPUT = 2
EXIT_FAILED = 3
EXIT_OUTPUT = 4
EXIT_TERMINATED = 143


class Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


@dataclass(frozen=True)
class Command:
    """One command: its name, one line of help, what it adds to its parser, what it runs.

    ``run(args)`` returns the exit code; it raises :class:`~spinbeam.core.errors.ConfigError`
    for bad input (exit 2). Register an instance in :data:`COMMANDS` (a plug-in's module
    does the same to add a command).
    """

    name: str
    help: str
    arguments: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


#: The commands, in the order ``spinbeam --help`` lists them.
COMMANDS: Registry[Command] = Registry("command", "command")


# ---------------------------------------------------------------------------- types
def param_type(param: Param, name: str) -> Callable[[str], Any]:
    """An argparse type for an option ``name`` whose values ``param`` declares: the text is
    read as the param's kind (a number, a whole number) and checked by the param itself, so
    the limits and the wording of the error are the config key's."""

    def parse(text: str) -> Any:
        value: Any = text
        if param.kind == "int":
            try:
                value = int(text)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"expected {param.expected()}, got {text!r}"
                ) from None
        elif param.kind in ("number", "finite"):
            try:
                value = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"expected {param.expected()}, got {text!r}"
                ) from None
        try:
            return param.check(name, value)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(f"expected {exc.expected}, got {text!r}") from None

    parse.__name__ = name.lstrip("-").replace("-", "_")  # argparse names the type in errors
    return parse


#: Limits of arguments that are not config keys, declared as the config keys are.
COUNT = Param(kind="int", minimum=1, maximum=10_000)
WORKERS = Param(kind="int", minimum=0, maximum=4096, strict=False)
POSITIVE = Param(kind="number", minimum=0.0)
FINITE = Param(kind="finite")
#: Largest number of spin rates in ``--spin-rate START:STOP:COUNT`` (raise with the Python API).
MAX_RATES = 100_000


def rates_type(text: str) -> list[float]:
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


def grid_type(text: str) -> list[float]:
    """``START:STOP:COUNT`` (log spaced) or a comma-separated list of positive numbers."""
    import numpy as np  # start-up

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


def signal_list(text: str, argument: str = "--signals") -> list[str]:
    """``--signals a,b,c``: names of output signals, checked before any work."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ConfigError(argument, "a comma list of signal names", text)
    return list(check_signal_names(names, argument))


class _Renamed(argparse.Action):
    """An option that was renamed: a one-line pointer to the new name, exit 2."""

    def __init__(self, *args: Any, replacement: str = "", why: str = "", **kwargs: Any) -> None:
        self.replacement, self.why = replacement, why
        kwargs.setdefault("nargs", "?")
        kwargs["help"] = argparse.SUPPRESS
        super().__init__(*args, **kwargs)

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        parser.error(f"{option} is now {self.replacement} ({self.why})")


def renamed(parser: argparse.ArgumentParser, old: str, new: str, why: str) -> None:
    """Make ``old`` a hidden option that points to ``new`` (one flag, one meaning)."""
    parser.add_argument(old, action=_Renamed, replacement=new, why=why, dest=f"renamed{old}")


# ---------------------------------------------------------------------------- case options
@dataclass(frozen=True)
class CaseOption:
    """A command-line option that overrides one config key."""

    flag: str
    key: str  # section.name
    group: str  # "model" (the equations) or "time" (the simulated span and its accuracy)

    @property
    def param(self) -> Param:
        section, name = self.key.split(".")
        cls = {"model": ModelOptions, "simulation": SimulationOptions}[section]
        return params(cls)[name][1]

    @property
    def dest(self) -> str:
        return self.flag.lstrip("-").replace("-", "_")


#: Every case-building option, in the order ``--help`` shows them.
CASE_OPTIONS: tuple[CaseOption, ...] = (
    CaseOption("--variant", "model.variant", "model"),
    CaseOption("--drive", "model.drive", "model"),
    CaseOption("--terms", "model.terms", "model"),
    CaseOption("--trial-functions", "model.trial_functions", "model"),
    CaseOption("--bending", "model.bending", "model"),
    CaseOption("--shear", "model.shear", "model"),
    CaseOption("--rotary-inertia", "model.rotary_inertia", "model"),
    CaseOption("--t-end", "simulation.t_end", "time"),
    CaseOption("--dt", "simulation.dt", "time"),
    CaseOption("--accuracy", "simulation.accuracy", "time"),
)


def add_case_options(
    parser: argparse.ArgumentParser,
    *,
    time: bool = True,
    exclude: Sequence[str] = (),
    source: bool = True,
    result: bool = False,
) -> None:
    """``--config FILE | --preset NAME`` (and ``--result FILE.npz`` with ``result``) and the
    :data:`CASE_OPTIONS` (without the ``time`` ones unless asked, and without ``exclude``)."""
    if source:
        group = parser.add_mutually_exclusive_group(required=True)
        group.add_argument("--config", metavar="FILE", help="TOML config file")
        group.add_argument("--preset", metavar="NAME", help="a named case (`spinbeam presets`)")
        if result:
            group.add_argument(
                "--result", metavar="FILE.npz", help="a result saved with --out FILE.npz"
            )
    for option in CASE_OPTIONS:
        if option.flag in exclude or (option.group == "time" and not time):
            continue
        p = option.param
        help_text = f"override {option.key}: {p.help_text()}".replace("%", "%%")
        if p.kind == "bool":
            parser.add_argument(
                option.flag,
                dest=option.dest,
                action=argparse.BooleanOptionalAction,
                default=None,
                help=help_text,
            )
        elif p.kind == "choice":  # checked by the param: its hints (e.g. "nonlinear")
            parser.add_argument(
                option.flag,
                dest=option.dest,
                type=param_type(p, option.flag),
                metavar="{" + ",".join(p.choice_list()) + "}",
                help=help_text,
            )
        else:
            unit = f" ({p.unit})" if p.unit else ""
            parser.add_argument(
                option.flag,
                dest=option.dest,
                type=param_type(p, option.flag),
                metavar="S" if p.unit == "s" else "N",
                help=help_text + unit,
            )
    if "--variant" not in exclude:
        renamed(parser, "--model", "--variant", "the model variant: linear, paper, exact, ...")


def overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The config overrides of the case options given."""
    out: dict[str, Any] = {}
    for option in CASE_OPTIONS:
        value = getattr(args, option.dest, None)
        if value is not None:
            section, name = option.key.split(".")
            out.setdefault(section, {})[name] = value
    return out


def load_case(args: argparse.Namespace) -> Case:
    """The case of ``--config`` or ``--preset`` with the case options applied."""
    source: Any = args.config if args.config is not None else {"preset": args.preset}
    return load_config(source, overrides=overrides(args), key="--config")


def add_state_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--time T``: with ``--result``, the time of the run's state ``what``."""
    parser.add_argument(
        "--time",
        type=param_type(FINITE, "--time"),
        metavar="S",
        help=f"with --result: the time of the run's state {what} (s; the nearest output row)",
    )


def load_run(args: argparse.Namespace, files: RunFiles) -> SimulationResult:
    """The run saved in ``--result`` (no case option with it: the run is the file's), read
    after ``files`` are checked."""
    given = [o.flag for o in CASE_OPTIONS if getattr(args, o.dest, None) is not None]
    if given:
        raise ConfigError(given[0], "no case option with --result (the run is the file's)")
    files.read("the result file", args.result)
    files.check()
    result = load_result(args.result)
    if result.case is None:
        raise ConfigError("--result", "a result whose case can be rebuilt", args.result)
    return result


def state_time(args: argparse.Namespace) -> float | None:
    """``--time``, which needs ``--result`` (and ``--result`` needs it)."""
    if args.result is None and args.time is not None:
        raise ConfigError("--time", "--result FILE.npz too (the run whose state it picks)")
    if args.result is not None and args.time is None:
        raise ConfigError("--time", "the time of the --result run's state (s)")
    return args.time


@contextlib.contextmanager
def flag_errors(names: Mapping[str, str]) -> Iterator[None]:
    """Re-raise a ConfigError of an API argument (a key of ``names``) under its flag."""
    try:
        yield
    except ConfigError as error:
        if error.key not in names:
            raise
        raise ConfigError(names[error.key], error.expected, error.got) from None


# ---------------------------------------------------------------------------- files
@dataclass
class RunFiles:
    """What a command reads and writes, for :func:`check_run_files`."""

    reads: list[tuple[str, Path]] = field(default_factory=list)
    writes: list[Output] = field(default_factory=list)

    def read(self, what: str, path: str | Path | None) -> None:
        if path is not None:
            self.reads.append((what, Path(path)))

    def case(self, args: argparse.Namespace, case: Case | None = None) -> None:
        """The config file named by ``--config`` and the files the case reads."""
        if getattr(args, "config", None) is not None:
            self.read("the config file", args.config)
        if case is not None:
            for key, path in input_files(case):
                self.read(key, path)

    def file(
        self,
        argument: str,
        path: str | Path | None,
        suffixes: tuple[str, ...],
        *,
        sidecar: bool = False,
        partial: bool = False,
    ) -> Path | None:
        """An output file (checked now), with its sidecar ``FILE.json`` and the partial
        output ``FILE.partial.EXT`` of a run that fails, when it has them."""
        if path is None:
            return None
        out = check_output(path, argument, suffixes=suffixes)
        companions = [Path(str(out) + ".json")] if sidecar else []
        if partial:
            part = out.with_name(out.stem + ".partial" + out.suffix)
            companions += [part, Path(str(part) + ".json")] if sidecar else [part]
        for other in self.writes:
            if any(_same(out, p) for p in other.paths()):
                raise ConfigError(argument, f"a file other than {other.argument}'s", str(path))
        self.writes.append(Output(argument, out, companions=tuple(companions)))
        return out

    def folder(self, argument: str, path: str | Path, *, force: bool = False) -> Path:
        """An output folder that is replaced whole (checked now)."""
        out = check_output(path, argument, folder=True)
        check_replaceable(out, argument, force=force)
        self.writes.append(Output(argument, out, folder=True))
        return out

    def check(self) -> None:
        """No output replaces or deletes an input (see
        :func:`spinbeam.outputs.io.check_clashes`)."""
        check_clashes(self.reads, self.writes)


def _same(a: Path, b: Path) -> bool:
    return a.resolve() == b.resolve()


def check_run_files(reads: Iterable[tuple[str, Path]], writes: Iterable[Output]) -> None:
    """See :func:`spinbeam.outputs.io.check_clashes`."""
    check_clashes(reads, writes)


def require_output(args: argparse.Namespace, names: Sequence[str]) -> None:
    """At least one of the output options ``names`` (e.g. ``--out``, ``--plot``)."""
    if all(getattr(args, n.lstrip("-").replace("-", "_"), None) is None for n in names):
        raise ConfigError(names[0], "an output: at least one of " + ", ".join(names))


def warn(message: str) -> None:
    """One warning line on stderr."""
    print(f"spinbeam: warning: {message}", file=sys.stderr)
